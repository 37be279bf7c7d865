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
//! dump file ─► io ─► Packing ─► contact::detect ─► Contacts ─► contact::law ─► kn, ks
//!                      └──────► volume (V, e, V^a) ──┐
//!                                                    ▼
//!   estimate::{voigt, best_fit, piecewise, network} ─► Tensor4 / SymTensor4 ─► moduli, report
//! ```
//!
//! The whole pipeline on a shipped fixture:
//!
//! ```
//! use granmod::analysis::{analyze, AnalysisOptions};
//! use granmod::contact::{detect, ContactLaw, DetectOptions, law::Tangential};
//! use granmod::io::{read_packing, FrameSelection, ReadOptions};
//!
//! let p = read_packing("fixtures/lmp_hooke_history/packing.dump.gz".as_ref(),
//!                      FrameSelection::Last, &ReadOptions::default())?;
//! let contacts = detect(&p, &DetectOptions::default())?;
//! let opts = AnalysisOptions {
//!     estimates: "voigt,best-fit,network".parse()?,
//!     ..AnalysisOptions::new(ContactLaw::Linear { kn: 1e5, ks: Tangential::Ratio(2.0 / 7.0) })
//! };
//! let a = analyze(&p, &contacts, &opts)?;
//! for e in &a.estimates {
//!     println!("{:10} E = {:.4e}  nu = {:.4}", e.name, e.moduli.youngs, e.moduli.poisson);
//! }
//! assert!(a.estimates[0].moduli.bulk > a.estimates[2].moduli.bulk); // Voigt above the network
//! # Ok::<(), granmod::Error>(())
//! ```

pub mod analysis;
pub mod cell;
pub mod closed_form;
pub mod contact;
pub mod cost;
pub mod error;
pub mod estimate;
pub mod fields;
pub mod groups;
pub mod io;
pub mod packing;
pub mod paper;
pub mod plot;
pub mod prestress;
pub mod progress;
pub mod report;
pub mod scene;
pub mod tensor;
pub mod tile;
pub mod volume;

pub use cell::{Cell, Dim};
pub use error::{Error, ParseErrorKind, Result};
pub use packing::Packing;
