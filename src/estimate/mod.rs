//! The estimates of the paper, each an 81-component tensor with the moduli it implies:
//! [`voigt`] (eqn 26), [`best_fit`] (eqn 30), [`piecewise`] (eqn 32, and its energy-consistent
//! variant), built on the global and local fabrics of [`fabric`]; and the kinematic and static
//! relations users apply to DEM data directly ([`kinematics`]: eqns 9, 13, 21, 22).

pub mod assemble;
pub mod best_fit;
pub mod fabric;
pub mod incidence;
pub mod kinematics;
pub mod network;
pub mod piecewise;
mod regular;
pub mod soft;
pub mod sym3;
pub mod voigt;

use crate::cell::Dim;
use crate::contact::Contact;
use crate::tensor::{InversionReport, Isotropic, SymTensor4, SymmetryDefects, Tensor4};
pub(crate) use crate::vec3::{cross, dot, norm};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A prepared frame as the estimates read it ([`crate::analysis::PreparedFrame::view`]): the
/// contact network's geometry, stiffness and volumes.
#[derive(Debug, Clone, Copy)]
pub struct FrameView<'a> {
    /// 2D or 3D.
    pub dim: Dim,
    /// Assembly volume `V` (area in 2D).
    pub volume: f64,
    /// Number of particles.
    pub n_particles: usize,
    /// The contacts.
    pub contacts: &'a [Contact],
    /// Normal stiffness per contact.
    pub kn: &'a [f64],
    /// Tangential stiffness per contact.
    pub ks: &'a [f64],
    /// Local volumes `V^a` per particle.
    pub local_volume: &'a [f64],
}

impl FrameView<'_> {
    /// [`uniform_stiffness`] of the view's contacts.
    pub fn uniform_stiffness(&self) -> Option<(f64, f64)> {
        uniform_stiffness(self.kn, self.ks)
    }
}

/// The one `(kn, ks)` of every contact, where all contacts have the same (a linear law);
/// `None` otherwise, or without contacts. Values compare as numbers, so the positive
/// stiffnesses the split weights take are then the same bits on every contact. A pass that
/// stops at the first contact that differs: the sums over contacts' ends then need not read
/// two more cache lines and divide twice for each end, and the closed forms know they hold
/// exactly ([`crate::closed_form::ContactSetStats::uniform`]).
pub fn uniform_stiffness(kn: &[f64], ks: &[f64]) -> Option<(f64, f64)> {
    let (&kn0, &ks0) = (kn.first()?, ks.first()?);
    let same = |v: &[f64], x: f64| v.par_iter().all(|y| *y == x);
    let (kn_same, ks_same) = rayon::join(|| same(kn, kn0), || same(ks, ks0));
    (kn_same && ks_same).then_some((kn0, ks0))
}

/// Which estimate: the identity of a row of results, of a flag value and of a scene key.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum EstimateKind {
    /// Eqn 26: uniform strain.
    Voigt,
    /// Eqn 30: the best fit of the contact displacements to a uniform strain.
    #[value(alias = "best_fit", alias = "bestfit")]
    BestFit,
    /// Eqn 32: the piece-wise best fit, in the paper's form.
    #[value(alias = "piece-wise")]
    Piecewise,
    /// The energy-consistent piece-wise variant.
    #[value(alias = "piecewise_energy")]
    PiecewiseEnergy,
    /// The exact quasi-static response of the contact network.
    #[value(alias = "exact")]
    Network,
}

impl EstimateKind {
    /// Every estimate, in the order they are computed and reported.
    pub const ALL: [EstimateKind; 5] = [
        EstimateKind::Voigt,
        EstimateKind::BestFit,
        EstimateKind::Piecewise,
        EstimateKind::PiecewiseEnergy,
        EstimateKind::Network,
    ];

    /// The name in reports, JSON records and scene keys (`best_fit`, ...).
    pub fn name(self) -> &'static str {
        match self {
            EstimateKind::Voigt => "voigt",
            EstimateKind::BestFit => "best_fit",
            EstimateKind::Piecewise => "piecewise",
            EstimateKind::PiecewiseEnergy => "piecewise_energy",
            EstimateKind::Network => "network",
        }
    }

    /// Whether the estimate is one of the paper's (with a closed form for isotropic fabrics).
    pub fn closed_form(self) -> Option<ClosedForm> {
        match self {
            EstimateKind::Voigt => Some(ClosedForm::Voigt),
            EstimateKind::BestFit | EstimateKind::Piecewise | EstimateKind::PiecewiseEnergy => {
                Some(ClosedForm::BestFit)
            }
            EstimateKind::Network => None,
        }
    }
}

impl std::str::FromStr for EstimateKind {
    type Err = crate::Error;
    /// A name as reports and scenes write it (`best_fit`) or as the command line does
    /// (`best-fit`).
    fn from_str(s: &str) -> crate::Result<EstimateKind> {
        <EstimateKind as clap::ValueEnum>::from_str(s.trim(), true).map_err(|_| {
            crate::Error::Invalid(format!(
                "unknown estimate `{s}`: expected voigt, best-fit, piecewise, piecewise-energy, network"
            ))
        })
    }
}

impl std::fmt::Display for EstimateKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // `pad`, not `write_str`: the report's table aligns the names with `{:<17}`.
        f.pad(self.name())
    }
}

/// The paper's closed forms for isotropic fabrics and uniform stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ClosedForm {
    /// Eqns 42 (3D) and 43 (2D).
    Voigt,
    /// Eqns 44 (3D) and 45 (2D).
    BestFit,
}

impl std::fmt::Display for ClosedForm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            ClosedForm::Voigt => "voigt",
            ClosedForm::BestFit => "best_fit",
        })
    }
}

/// Whether an estimate's defining sum is a stiffness or a flexibility.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Sum {
    /// `σ = C : ε`.
    Stiffness,
    /// `ε = H : σ`.
    Flexibility,
}

/// One estimate of the elastic tensor.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// Which estimate.
    pub kind: EstimateKind,
    /// What `raw` is.
    pub sum: Sum,
    /// The tensor as the paper's sum defines it, unsymmetrized (for a flexibility with `ks = 0`
    /// contacts, the finite part only).
    pub raw: Tensor4,
    /// The symmetric flexibility (finite part), for flexibility estimates.
    pub flexibility: Option<SymTensor4>,
    /// The symmetric stiffness: the symmetrized `C`, or the inverse of the symmetrized `H`.
    pub stiffness: SymTensor4,
    /// What the inversion did, for flexibility estimates.
    pub inversion: Option<InversionReport>,
    /// Isotropic projection of the stiffness.
    pub moduli: Isotropic,
    /// Relative norm of the non-isotropic part of the stiffness.
    pub anisotropy: f64,
    /// Symmetry defects of `raw`.
    pub defects: SymmetryDefects,
    /// Contacts whose compliance is infinite (`ks = 0` in a flexibility).
    pub infinite_compliance_contacts: usize,
    /// Which contacts the estimate used (set by [`Estimate::with_contacts`]).
    pub contacts: Option<soft::ContactUse>,
}

impl Estimate {
    /// An estimate from a stiffness sum.
    pub fn from_stiffness(kind: EstimateKind, raw: Tensor4, sym: SymTensor4) -> Estimate {
        Estimate {
            kind,
            sum: Sum::Stiffness,
            defects: raw.symmetry_defects(),
            raw,
            flexibility: None,
            moduli: sym.isotropic(),
            anisotropy: sym.anisotropy(),
            stiffness: sym,
            inversion: None,
            infinite_compliance_contacts: 0,
            contacts: None,
        }
    }

    /// The estimate with the record of the contacts it used.
    pub fn with_contacts(mut self, used: soft::ContactUse) -> Estimate {
        self.contacts = Some(used);
        self
    }

    /// An estimate from a flexibility sum, inverted on the symmetric subspace (in the limit
    /// of infinite compliance for the part `infinite`).
    pub fn from_flexibility(kind: EstimateKind, sums: assemble::Sums) -> Estimate {
        let assemble::Sums {
            raw,
            sym,
            infinite,
            n_infinite,
        } = sums;
        let (stiffness, report) = sym.limit_inverse((n_infinite > 0).then_some(&infinite));
        Estimate {
            kind,
            sum: Sum::Flexibility,
            defects: raw.symmetry_defects(),
            raw,
            moduli: stiffness.isotropic(),
            anisotropy: stiffness.anisotropy(),
            stiffness,
            flexibility: Some(sym),
            inversion: Some(report),
            infinite_compliance_contacts: n_infinite,
            contacts: None,
        }
    }
}
/// A unit vector orthogonal to `n` and a second completing the right-handed frame (3D), or
/// the in-plane tangent (2D).
pub(crate) fn tangents(dim: Dim, n: [f64; 3]) -> ([f64; 3], Option<[f64; 3]>) {
    match dim {
        Dim::Two => ([-n[1], n[0], 0.0], None),
        Dim::Three => {
            // Cross with the axis least aligned with n, for a well-conditioned frame.
            let a = if n[0].abs() <= n[1].abs() && n[0].abs() <= n[2].abs() {
                [1.0, 0.0, 0.0]
            } else if n[1].abs() <= n[2].abs() {
                [0.0, 1.0, 0.0]
            } else {
                [0.0, 0.0, 1.0]
            };
            let t1 = cross(n, a);
            let k = norm(t1);
            let t1 = [t1[0] / k, t1[1] / k, t1[2] / k];
            (t1, Some(cross(n, t1)))
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    /// A network to own for a [`FrameView`]: `m` random contacts among `n` particles (sorted
    /// by `(a, b)` with `a ≤ b`, as the searches give them), branch vectors of length about
    /// one in every direction, all with stiffness `(kn, ks)`, local volumes in `[1, 2)`.
    pub(crate) struct Network {
        pub(crate) n: usize,
        pub(crate) contacts: Vec<Contact>,
        pub(crate) kn: Vec<f64>,
        pub(crate) ks: Vec<f64>,
        pub(crate) local_volume: Vec<f64>,
    }

    impl Network {
        /// The estimates' view of the network.
        pub(crate) fn view(&self) -> FrameView<'_> {
            FrameView {
                dim: Dim::Three,
                volume: self.local_volume.iter().sum(),
                n_particles: self.n,
                contacts: &self.contacts,
                kn: &self.kn,
                ks: &self.ks,
                local_volume: &self.local_volume,
            }
        }
    }

    /// See [`Network`].
    pub(crate) fn random_network(n: usize, m: usize, kn: f64, ks: f64, seed: u64) -> Network {
        let mut rng = Lcg::new(seed);
        let mut contacts: Vec<Contact> = (0..m)
            .map(|_| {
                let (p, q) = (rng.index() % n, rng.index() % n);
                let l = [0; 3].map(|_| 2.0 * rng.unit() - 1.0);
                Contact::new(
                    p.min(q),
                    p.max(q).max(p.min(q) + 1).min(n - 1),
                    l,
                    0.0,
                    [0; 3],
                )
            })
            .collect();
        contacts.sort_by_key(|c| (c.a(), c.b()));
        Network {
            n,
            kn: vec![kn; m],
            ks: vec![ks; m],
            local_volume: (0..n).map(|_| 1.0 + rng.unit()).collect(),
            contacts,
        }
    }

    #[test]
    fn uniform_stiffness_is_found_only_where_every_contact_has_it() {
        let net = random_network(50, 200, 2.0, 0.5, 3);
        assert_eq!(net.view().uniform_stiffness(), Some((2.0, 0.5)));
        for at in [0, 77, 199] {
            for (kn_off, ks_off) in [(true, false), (false, true)] {
                let mut other = random_network(50, 200, 2.0, 0.5, 3);
                if kn_off {
                    other.kn[at] = f64::from_bits(2.0f64.to_bits() + 1);
                }
                if ks_off {
                    other.ks[at] = -0.5;
                }
                assert_eq!(other.view().uniform_stiffness(), None, "contact {at}");
            }
        }
        let empty = random_network(5, 0, 1.0, 1.0, 4);
        assert_eq!(empty.view().uniform_stiffness(), None);
    }
}
