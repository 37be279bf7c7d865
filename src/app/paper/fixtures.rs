//! The estimates on a DEM fixture over a range of `Ks/Kn` (Fig. 6, and the points of
//! Figs 1-4): Voigt, best fit, piece-wise and the exact network response, for a linear law
//! with `kn` fixed and `ks = ratio · kn`, with the energy-sense ordering of the tensors.

use crate::analysis::analyze;
use crate::cell::Dim;
use crate::config::AnalysisConfig;
use crate::contact::law::Tangential;
use crate::contact::{ContactLaw, Contacts, Coordination, DetectOptions, RattlerCriterion, detect};
use crate::error::{Error, Result};
use crate::estimate::EstimateKind;
use crate::io::{FrameSelection, ReadOptions, read_packing};
use crate::packing::Packing;
use crate::plan::Stage;
use crate::tensor::{Isotropic, SymTensor4};
use std::path::Path;

/// Normal stiffness of the sweep (the fixtures' own `kn`); the moduli scale with it.
pub const KN: f64 = 1e5;

/// One fixture, read and with its contacts, rattlers left out.
pub struct Fixture {
    /// Folder name.
    pub name: String,
    /// The last frame.
    pub packing: Packing,
    /// Contacts between non-rattlers.
    pub contacts: Contacts,
    /// Contacts found before the rattlers were left out.
    pub all_contacts: usize,
    /// Rattlers left out (fewer than 2 contacts after repeated removal, the frictional
    /// criterion).
    pub rattlers: usize,
}

impl Fixture {
    /// Read `dir/packing.dump.gz` (or `dir/packing.dump`), detect its contacts and leave out
    /// the contacts of rattlers: a particle resting on a single contact has a singular local
    /// fabric, and the piece-wise estimate would be that particle's pseudo-inverse, not the
    /// packing's.
    pub fn load(dir: &Path) -> Result<Fixture> {
        let path = ["packing.dump.gz", "packing.dump"]
            .iter()
            .map(|f| dir.join(f))
            .find(|p| p.exists())
            .ok_or_else(|| {
                Error::Invalid(format!(
                    "{}: no packing.dump.gz or packing.dump in this fixture folder",
                    dir.display()
                ))
            })?;
        let packing = read_packing(&path, FrameSelection::Last, &ReadOptions::default())?;
        let all = detect(&packing, &DetectOptions::default())?;
        let coord = Coordination::new(&all, RattlerCriterion::Iterative(2));
        let mut contacts = all.clone();
        contacts
            .list
            .retain(|c| !coord.rattler[c.a()] && !coord.rattler[c.b()]);
        contacts.source = None;
        Ok(Fixture {
            name: dir
                .file_name()
                .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into()),
            packing,
            all_contacts: all.len(),
            contacts,
            rattlers: coord.rattlers,
        })
    }

    /// The dimension.
    pub fn dim(&self) -> Dim {
        self.packing.dim()
    }

    /// `sqrt(mean |l|²/4)` over the contacts used: the radius with which the Voigt closed form
    /// is an identity on any packing.
    pub fn rms_half_branch(&self) -> f64 {
        let n = self.contacts.len().max(1) as f64;
        (self
            .contacts
            .list
            .iter()
            .map(|c| c.length().powi(2) / 4.0)
            .sum::<f64>()
            / n)
            .sqrt()
    }
}

/// The estimates at one `Ks/Kn`.
#[derive(Debug, Clone)]
pub struct SweepRow {
    /// `Ks/Kn`.
    pub ratio: f64,
    /// Voigt (eqn 26).
    pub voigt: Isotropic,
    /// Best fit (eqn 30).
    pub best_fit: Isotropic,
    /// Piece-wise (eqn 32).
    pub piecewise: Isotropic,
    /// The exact network response.
    pub network: Isotropic,
    /// Smallest eigenvalue of `C_voigt - C_network` over the largest of `C_voigt`: `>= 0`
    /// when Voigt is above the network for every strain.
    pub voigt_minus_network: f64,
    /// The same for `C_network - C_piecewise`.
    pub network_minus_piecewise: f64,
    /// Network solve, seconds.
    pub network_seconds: f64,
}

fn lowest(a: &SymTensor4, b: &SymTensor4, scale: f64) -> f64 {
    a.minus(b).eigenvalues().first().copied().unwrap_or(0.0) / scale
}

/// Run the four estimates at each ratio.
pub fn sweep(fx: &Fixture, ratios: &[f64]) -> Result<Vec<SweepRow>> {
    ratios
        .iter()
        .map(|&ratio| {
            let config = AnalysisConfig::new(ContactLaw::Linear {
                kn: KN,
                ks: Tangential::Ratio(ratio),
            })
            .with_estimates(&[
                EstimateKind::Voigt,
                EstimateKind::BestFit,
                EstimateKind::Piecewise,
                EstimateKind::Network,
            ]);
            let a = analyze(&fx.packing, &fx.contacts, &config)?;
            let get = |name: EstimateKind| {
                a.estimate(name).ok_or_else(|| {
                    Error::Invalid(format!(
                        "{}: the {name} estimate did not run at Ks/Kn = {ratio}: {}",
                        fx.name,
                        a.notes.join("; ")
                    ))
                })
            };
            let (v, b, p, n) = (
                get(EstimateKind::Voigt)?,
                get(EstimateKind::BestFit)?,
                get(EstimateKind::Piecewise)?,
                get(EstimateKind::Network)?,
            );
            let top = v.stiffness.eigenvalues().last().copied().unwrap_or(1.0);
            let secs = a.timing(Stage::Network).unwrap_or(0.0);
            Ok(SweepRow {
                ratio,
                voigt: v.moduli,
                best_fit: b.moduli,
                piecewise: p.moduli,
                network: n.moduli,
                voigt_minus_network: lowest(&v.stiffness, &n.stiffness, top),
                network_minus_piecewise: lowest(&n.stiffness, &p.stiffness, top),
                network_seconds: secs,
            })
        })
        .collect()
}
