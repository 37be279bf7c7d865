//! # granmod
//!
//! The micromechanics of granular packings: granmod reads sphere and disk packings written by
//! DEM engines (LAMMPS, LIGGGHTS), builds their contact network, and computes the elastic
//! tensors of Liao, Chang, Young & Chang (1997), "Stress-strain relationship for granular
//! materials based on the hypothesis of best fit".
//!
//! Data flows one way:
//!
//! ```text
//! dump file ─► io ─► Packing { cell, ids, positions, radii, types, fields }
//! ```
//!
//! ```no_run
//! use granmod::io::{read_packing, FrameSelection, ReadOptions};
//! let p = read_packing("fixtures/lmp_hooke_history/packing.dump.gz".as_ref(),
//!                      FrameSelection::Last, &ReadOptions::default())?;
//! println!("{} particles, void ratio {:.4}", p.len(), p.void_ratio());
//! # Ok::<(), granmod::Error>(())
//! ```

pub mod analysis;
pub mod cell;
pub mod closed_form;
pub mod contact;
pub mod error;
pub mod estimate;
pub mod io;
pub mod packing;
pub mod report;
pub mod tensor;
pub mod tile;
pub mod volume;

pub use cell::{Cell, Dim};
pub use error::{Error, ParseErrorKind, Result};
pub use packing::Packing;
