//! The one configuration of an analysis: the contact law, the effects the computation
//! includes, the estimates, the network solver and the policies for hard cases.
//!
//! [`AnalysisConfig`] is what every front end fills in: the scene file's `[law]`, `[effects]`,
//! `[estimates]`, `[network]` and `[policies]` tables are its serde form (a scene adds only
//! `[input]` and `[output]`), its enums are the values of the command line's flags (clap's
//! `ValueEnum`), and the Python module takes its fields as keywords. No front end defines an
//! option of its own, so there is nothing to convert and nothing to drift apart.
//!
//! ```toml
//! [law]
//! kind = "linear"                  # linear, hertz-lammps, hertz-mindlin
//! kn = 1e5
//! ks = 28571.428571428572
//!
//! [effects]
//! prestress = true
//!
//! [estimates]
//! piecewise = false
//! network = true                   # true, false or "auto"
//! ```

pub(crate) mod display_fromstr;
pub(crate) mod law_table;
pub(crate) mod solver_table;
mod switch;

pub use solver_table::{DEFAULT_MAX_ITER, DEFAULT_TOL, SolverKind};
pub use switch::Switch;

use crate::contact::ContactLaw;
use crate::estimate::EstimateKind;
use crate::estimate::fabric::LocalPolicy;
use crate::estimate::network::Solver;
use crate::estimate::soft::SoftPolicy;
use crate::volume::VolumeMethod;
use serde::{Deserialize, Serialize};

/// Everything an analysis needs besides the data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisConfig {
    /// The contact law (`[law]`: `kind` and that kind's parameters).
    #[serde(with = "law_table")]
    pub law: ContactLaw,
    /// Which physical effects the computation includes.
    #[serde(default)]
    pub effects: Effects,
    /// Which estimates are computed.
    #[serde(default)]
    pub estimates: Estimates,
    /// How the exact network response is solved (`[network]`: `solver`, `tol`, `max_iter`).
    #[serde(default = "direct_solver", with = "solver_table")]
    pub network: Solver,
    /// What to do in the hard cases.
    #[serde(default)]
    pub policies: Policies,
    /// The wall planes (`[[walls]]`); none = the box's non-periodic faces.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<crate::wall::WallSpec>,
}

impl AnalysisConfig {
    /// The defaults for a law: Voigt, best fit, piece-wise and (for packings up to
    /// [`crate::plan::NETWORK_CG_AUTO_LIMIT`] particles) the network response, no prestress,
    /// rattlers kept, walls decided by the plan, the direct solver (CG above
    /// [`crate::plan::NETWORK_AUTO_LIMIT`] particles: [`crate::plan::auto_solver`]).
    pub fn new(law: ContactLaw) -> AnalysisConfig {
        AnalysisConfig {
            law,
            effects: Effects::default(),
            estimates: Estimates::default(),
            network: Solver::Direct,
            policies: Policies::default(),
            walls: Vec::new(),
        }
    }

    /// The same configuration computing exactly these estimates.
    pub fn with_estimates(self, kinds: &[EstimateKind]) -> AnalysisConfig {
        AnalysisConfig {
            estimates: Estimates::only(kinds),
            ..self
        }
    }

    /// Check what can be checked without data: the law's parameters and the solver's.
    pub fn validate(&self) -> crate::Result<()> {
        self.law.validate()?;
        solver_table::validate(&self.network)
    }
}

/// What the boundary of a non-periodic axis does in the network response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Walls {
    /// The plan decides: `bodies` when walls are present (the scene declares `[[walls]]`, or
    /// the box's own flags leave exactly one axis of a 3D box non-periodic), `affine`
    /// otherwise.
    #[default]
    Auto,
    /// Particles touching a face of the box move with the mean strain (rigid, affine walls).
    Affine,
    /// No walls: the faces are free surfaces (a slab's in-plane response).
    Free,
    /// Walls as rigid bodies ([`crate::wall`]): sphere–wall springs to planes, one of which
    /// moves; every particle translates and rotates, and the walls' moduli are reported.
    Bodies,
}

/// The effects the computation includes. Each enters only when asked for (or, for `auto`,
/// when the data has it), and costs nothing otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Effects {
    /// Particle rotations in the network response: `auto` = when some contact has tangential
    /// stiffness.
    #[serde(default)]
    pub rotations: Switch,
    /// Tangential springs; `false` sets `ks = 0` (a frictionless analysis of any packing).
    #[serde(default = "yes")]
    pub tangential: bool,
    /// The geometric stiffness of the contact forces (from the overlaps and the law, or from
    /// the contact dump's force columns).
    #[serde(default)]
    pub prestress: bool,
    /// Periodic axes; absent = the box's own flags.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periodic: Option<[bool; 3]>,
    /// The boundary along non-periodic axes.
    #[serde(default)]
    pub walls: Walls,
    /// The contact arms of the rotations (`proportional`, `liggghts`: R - δ/2, `lammps`: R);
    /// with prestress their change acts on the tangential forces.
    #[serde(default)]
    pub moment_arms: crate::estimate::network::MomentArms,
}

pub(crate) fn direct_solver() -> Solver {
    Solver::Direct
}

pub(crate) fn yes() -> bool {
    true
}

impl Default for Effects {
    fn default() -> Self {
        Effects {
            rotations: Switch::Auto,
            tangential: true,
            prestress: false,
            periodic: None,
            walls: Walls::Auto,
            moment_arms: crate::estimate::network::MomentArms::Proportional,
        }
    }
}

/// Which estimates are computed (`[estimates]`: one key per [`EstimateKind`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Estimates {
    /// Eqn 26.
    #[serde(default = "yes")]
    pub voigt: bool,
    /// Eqn 30.
    #[serde(default = "yes")]
    pub best_fit: bool,
    /// Eqn 32 (the paper's form).
    #[serde(default = "yes")]
    pub piecewise: bool,
    /// The energy-consistent piece-wise variant.
    #[serde(default)]
    pub piecewise_energy: bool,
    /// The exact network response: `auto` = for packings up to
    /// [`crate::plan::NETWORK_CG_AUTO_LIMIT`] particles (by CG above
    /// [`crate::plan::NETWORK_AUTO_LIMIT`]).
    #[serde(default)]
    pub network: Switch,
}

impl Default for Estimates {
    fn default() -> Self {
        Estimates {
            voigt: true,
            best_fit: true,
            piecewise: true,
            piecewise_energy: false,
            network: Switch::Auto,
        }
    }
}

impl Estimates {
    /// Exactly these estimates (the network row on if listed, off otherwise).
    pub fn only(kinds: &[EstimateKind]) -> Estimates {
        let has = |k| kinds.contains(&k);
        Estimates {
            voigt: has(EstimateKind::Voigt),
            best_fit: has(EstimateKind::BestFit),
            piecewise: has(EstimateKind::Piecewise),
            piecewise_energy: has(EstimateKind::PiecewiseEnergy),
            network: if has(EstimateKind::Network) {
                Switch::On
            } else {
                Switch::Off
            },
        }
    }
}

/// What to do in the hard cases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Policies {
    /// Singular local fabrics: `pinv`, `exclude` or `regularize:LAMBDA`.
    #[serde(default, with = "display_fromstr")]
    pub local_fabric: LocalPolicy,
    /// Contacts of near-zero stiffness in best fit and piece-wise: `keep`, `drop:FLOOR` or
    /// `clamp:FLOOR` (a fraction of the median kn; see `docs/soft-contacts.md`).
    #[serde(default, with = "display_fromstr")]
    pub soft_contacts: SoftPolicy,
    /// Leave rattlers and their contacts out of every estimate.
    #[serde(default)]
    pub remove_rattlers: bool,
    /// Rattlers have fewer than this many contacts after repeated removal; absent = `d + 1`
    /// without friction, 2 with it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rattler_min: Option<usize>,
    /// How `V` is measured.
    #[serde(default)]
    pub volume: VolumeMethod,
    /// Accept `periodic` making periodic an axis the box has non-periodic.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub force_periodic: bool,
}

impl Default for Policies {
    fn default() -> Self {
        Policies {
            local_fabric: LocalPolicy::PseudoInverse,
            soft_contacts: SoftPolicy::DEFAULT,
            remove_rattlers: false,
            rattler_min: None,
            volume: VolumeMethod::Cell,
            force_periodic: false,
        }
    }
}
