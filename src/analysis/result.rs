//! What an analysis of one frame found: every estimate it computed, keyed by
//! [`EstimateKind`], the closed forms beside them, and a record of what each numerically
//! delicate step did, of the work done and of the stages that ran.

use crate::contact::{Contact, Coordination};
use crate::estimate::fabric::{ConditionStats, Fabric, LocalCounts, LocalFabrics, LocalPolicy};
use crate::estimate::network::NetworkReport;
use crate::estimate::{ClosedForm, Estimate, EstimateKind};
use crate::packing::Stats;
use crate::plan::Stage;
use crate::tensor::Isotropic;
use crate::volume::Volumes;
use serde::Serialize;

/// The work an analysis did, counted (not timed): which stages ran and how large they were.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Work {
    /// Local fabrics built (one per particle when the piece-wise estimate or per-particle
    /// fabric output asked for them, else zero).
    pub local_fabrics: usize,
    /// Whether the global fabric was built.
    pub global_fabric: bool,
    /// Unknowns of the network system (zero when it did not run).
    pub network_dofs: usize,
    /// Unknowns per particle in the network system (`d` without rotations).
    pub network_dof_per_particle: usize,
    /// Contacts whose geometric (prestress) stiffness was assembled.
    pub prestress_terms: usize,
    /// Particles held on an affine wall in the network response.
    pub wall_particles: usize,
}

/// Per-particle data, kept when the plan writes per-particle fields.
#[derive(Debug, Clone)]
pub struct ParticleData {
    /// The contacts the estimates used (rattlers' removed when asked).
    pub contacts: Vec<Contact>,
    /// Local fabrics (always built for per-particle output).
    pub local: LocalFabrics,
    /// The network's fluctuating translations per basis strain, when it ran.
    pub fluctuations: Option<Vec<Vec<[f64; 3]>>>,
}

/// The closed forms next to one estimate.
#[derive(Debug, Clone, Serialize)]
pub struct ClosedFormComparison {
    /// Which closed form: eqns 42/43 or 44/45.
    pub form: ClosedForm,
    /// With `r` the mean radius.
    pub nominal_radius: Isotropic,
    /// With `r` the mean of `|l|/2`.
    pub mean_half_branch: Isotropic,
    /// With `r² = mean(|l|²/4)`: for Voigt with uniform stiffness this is an identity.
    pub rms_half_branch: Isotropic,
    /// The contact set the closed form was evaluated on: the one the estimate used.
    pub contacts: crate::closed_form::ContactSetStats,
    /// `(computed - closed form) / closed form` for `E`, against the rms form.
    pub deviation_youngs: f64,
    /// The same for `ν` (absolute difference, `ν` may be zero).
    pub deviation_poisson: f64,
    /// The same for `B`.
    pub deviation_bulk: f64,
}

/// The radii the closed forms can use, over the contacts the estimates used.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Radii {
    /// Mean particle radius.
    pub nominal: f64,
    /// Mean `|l|/2` over contacts.
    pub mean_half_branch: f64,
    /// `sqrt(mean(|l|²/4))`.
    pub rms_half_branch: f64,
}

/// The result of analysing one frame.
#[derive(Debug, Clone)]
pub struct AnalysisResult {
    /// Particles.
    pub particles: usize,
    /// 2 or 3.
    pub dimension: usize,
    /// The contacts the estimates used.
    pub contacts: usize,
    /// Coordination and rattlers.
    pub coordination: Coordination,
    /// Volumes.
    pub volumes: Volumes,
    /// Per-contact stiffness statistics.
    pub kn: Stats,
    /// Per-contact stiffness statistics.
    pub ks: Stats,
    /// Contacts with zero stiffness.
    pub zero_stiffness: usize,
    /// The global fabric.
    pub fabric: Option<Fabric>,
    /// The local fabric classes (when the piece-wise estimate ran).
    pub local: Option<LocalCounts>,
    /// Condition numbers and inversion residuals of the local fabrics that enter the
    /// piece-wise estimates.
    pub local_conditions: Option<ConditionStats>,
    /// The policy for local fabrics.
    pub local_policy: LocalPolicy,
    /// The estimates, in the order of [`EstimateKind::ALL`].
    pub estimates: Vec<Estimate>,
    /// What the network solve did, when it ran.
    pub network: Option<NetworkReport>,
    /// With walls as bodies: the walls, their contacts, the moduli they impose and the rest
    /// stress (the network row then has no periodic tensor).
    pub walls: Option<crate::wall::stage::WallAnalysis>,
    /// Closed forms beside each of the paper's estimates.
    pub closed_forms: Vec<(EstimateKind, ClosedFormComparison)>,
    /// Radii used by the closed forms.
    pub radii: Radii,
    /// Whether `kn`, `ks` are the same for every contact (the closed forms assume so; with a
    /// non-uniform law they are evaluated at the mean stiffnesses).
    pub uniform_stiffness: bool,
    /// Every stage the executor ran, in order, with its wall time in seconds.
    pub timings: Vec<(Stage, f64)>,
    /// Sentences about what was done to keep the numbers finite.
    pub notes: Vec<String>,
    /// For each estimate other than Voigt: the smallest eigenvalue of `C_voigt - C_estimate`
    /// over the largest of `C_voigt`. Non-negative (to rounding) means the estimate lies below
    /// Voigt in the energy sense for every strain.
    pub below_voigt: Vec<(EstimateKind, f64)>,
    /// What was computed, counted.
    pub work: Work,
    /// Per-particle data, when the plan keeps it.
    pub particle_data: Option<ParticleData>,
}

impl AnalysisResult {
    /// One estimate, when it was computed.
    pub fn estimate(&self, kind: EstimateKind) -> Option<&Estimate> {
        self.estimates.iter().find(|e| e.kind == kind)
    }

    /// The closed forms beside one estimate, when it has them.
    pub fn closed_form(&self, kind: EstimateKind) -> Option<&ClosedFormComparison> {
        self.closed_forms
            .iter()
            .find(|(k, _)| *k == kind)
            .map(|(_, c)| c)
    }

    /// How far below Voigt an estimate lies (see [`AnalysisResult::below_voigt`]).
    pub fn below_voigt(&self, kind: EstimateKind) -> Option<f64> {
        self.below_voigt
            .iter()
            .find(|(k, _)| *k == kind)
            .map(|(_, v)| *v)
    }

    /// The wall time of a stage, when it ran.
    pub fn timing(&self, stage: Stage) -> Option<f64> {
        self.timings
            .iter()
            .find(|(s, _)| *s == stage)
            .map(|(_, t)| *t)
    }

    /// The stages that ran, in order.
    pub fn stages(&self) -> Vec<Stage> {
        self.timings.iter().map(|(s, _)| *s).collect()
    }
}
