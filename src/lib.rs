//! # granmod
//!
//! The micromechanics of granular packings: granmod reads sphere and disk packings written by
//! DEM engines (LAMMPS, LIGGGHTS), builds their contact network, and computes the elastic
//! tensors of Liao, Chang, Young & Chang (1997), "Stress-strain relationship for granular
//! materials based on the hypothesis of best fit" (Voigt, best fit, piece-wise fit), with the
//! paper's closed forms beside them, and the exact quasi-static response of the network.
//!
//! Every analysis has the same shape: configure it ([`AnalysisConfig`]), compute it on a frame
//! ([`analyze`]), read the results ([`AnalysisResult`], keyed by [`EstimateKind`]):
//!
//! ```
//! use granmod::{AnalysisConfig, ContactLaw, EstimateKind, FrameSelection, Tangential};
//!
//! let packing = granmod::read_packing(
//!     "fixtures/lmp_hooke_history/packing.dump.gz".as_ref(),
//!     FrameSelection::Last,
//!     &Default::default(),
//! )?;
//! let contacts = granmod::detect(&packing, &Default::default())?;
//! let config = AnalysisConfig::new(ContactLaw::Linear { kn: 1e5, ks: Tangential::Ratio(2.0 / 7.0) })
//!     .with_estimates(&[EstimateKind::Voigt, EstimateKind::Network]);
//! let result = granmod::analyze(&packing, &contacts, &config)?;
//! let network = result.estimate(EstimateKind::Network).expect("the plan computes it");
//! println!("B = {:.4e}, G = {:.4e}", network.moduli.bulk, network.moduli.shear);
//! let voigt = result.estimate(EstimateKind::Voigt).expect("the plan computes it");
//! assert!(voigt.moduli.shear > network.moduli.shear); // Voigt is an upper bound
//! # Ok::<(), granmod::Error>(())
//! ```
//!
//! Data flows one way:
//!
//! ```text
//! dump file ─► io ─► Packing ─► contact::detect ─► Contacts ─┐
//! AnalysisConfig + the frame's shape ─► plan::Plan ───────────┤ (the only place that decides)
//!                                                             ▼
//! analysis::execute: PreparedFrame (volumes V^a, kn, ks, coordination, rattlers)
//!   ─► estimate::{voigt, best_fit, piecewise, network} ─► Tensor4 / SymTensor4 ─► moduli
//!   ─► AnalysisResult (estimates by EstimateKind, closed forms, notes, timings by Stage)
//! ```
//!
//! The core modules below hold the pipeline; [`app`] holds what the command line does around
//! it (scene files and trajectories, reports, cost tables, the paper's figures).

pub mod analysis;
pub mod app;
pub mod cell;
mod chunked;
pub mod closed_form;
pub mod config;
pub mod contact;
pub mod error;
pub mod estimate;
pub mod fields;
pub mod generate;
pub mod groups;
pub mod io;
pub mod packing;
pub mod plan;
pub mod prestress;
pub mod tensor;
#[cfg(test)]
mod test_rng;
pub mod tile;
mod vec3;
pub mod volume;
pub mod wall;

pub use analysis::{AnalysisResult, PreparedFrame, analyze, execute};
pub use cell::{Cell, Dim};
pub use config::{AnalysisConfig, Switch, Walls};
pub use contact::law::{Material, Tangential};
pub use contact::{ContactLaw, Contacts, DetectOptions, detect};
pub use error::{Error, ParseErrorKind, Result};
pub use estimate::network::Solver;
pub use estimate::{Estimate, EstimateKind};
pub use io::{DumpReader, FrameSelection, ReadOptions, read_packing};
pub use packing::Packing;
pub use plan::{Plan, Stage};
pub use tensor::Isotropic;
