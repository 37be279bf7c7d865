//! Application code: what the `granmod` command line does around the library's pipeline.
//! Scenes (the TOML file format, the runner over a trajectory, the files a run writes), the
//! cost tables, the paper's figures, the report writers (tables, JSON records, time series,
//! per-particle files, plots), the SVG chart primitive and the progress bars.
//!
//! The core (`config`, `plan`, `analysis`, `estimate`, `contact`, `io`, ...) never depends on
//! this module.

pub mod chart;
pub mod cost;
pub mod memory;
pub mod output_guard;
pub mod paper;
pub mod progress;
pub mod report;
pub mod scene;
