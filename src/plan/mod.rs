//! The planner: from a configuration, the shape of the data (dimension, periodic axes, size)
//! and what the run reads and writes, the stages that must run, each with the reason it runs,
//! and the stages left out with the reason they are not needed.
//!
//! This is the only place that decides stages. The executor ([`crate::analysis::execute`])
//! runs exactly the stages of a [`Plan`] and records each one it ran, and `--explain` prints
//! the same plan, so the plan a user reads is the plan that ran.

mod explain;

use crate::cell::Dim;
use crate::config::{AnalysisConfig, Switch, Walls};
use crate::estimate::EstimateKind;
use crate::estimate::network::{Preconditioner, Solver};
use crate::io::FrameSelection;
use crate::packing::Packing;
use serde::Serialize;
use std::path::PathBuf;

/// Without an explicit request, the network row runs only up to this many particles: the
/// sparse factorization took 0.5 s and 180 MB for 2000 spheres but 34 s and 3.4 GB for 16 000
/// (`examples/network_scaling.rs`), and a user analysing 10^7 spheres must not wait for it
/// unasked.
pub const NETWORK_AUTO_LIMIT: usize = 20_000;

/// Without an explicit request, the network row runs up to this many particles, by the
/// matrix-free CG above [`NETWORK_AUTO_LIMIT`] (see [`auto_solver`]): 128 000 frictional spheres
/// took 22.6 s (29.4 s of CPU) to the default 1e-10 and 2 kB per particle on a shared machine
/// (docs/performance.md, "Network solve at scale").
pub const NETWORK_CG_AUTO_LIMIT: usize = 150_000;

/// The preconditioner of the CG an automatic network row switches to above
/// [`NETWORK_AUTO_LIMIT`] (docs/performance.md, "Two-level preconditioner").
pub const AUTO_PRECONDITIONER: Preconditioner = Preconditioner::BlockJacobi;

/// The solver of an automatic network row: the scene's, except that a direct solver above
/// [`NETWORK_AUTO_LIMIT`] particles becomes CG at the default tolerance (the direct solve
/// grows as N² in time and needs ~200 kB per particle; CG runs in a few hundred bytes). An
/// explicitly asked-for network row keeps the scene's solver.
pub fn auto_solver(scene: Solver, switch: Switch, particles: usize) -> Solver {
    match scene {
        Solver::Direct if switch == Switch::Auto && particles > NETWORK_AUTO_LIMIT => Solver::Cg {
            tol: crate::config::DEFAULT_TOL,
            max_iter: crate::config::DEFAULT_MAX_ITER,
            precond: AUTO_PRECONDITIONER,
        },
        s => s,
    }
}

/// What the planner needs to know of the data: read off the first selected frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DataShape {
    /// 2 or 3.
    pub dim: Dim,
    /// The box's periodic axes (before any override by the configuration).
    pub periodic: [bool; 3],
    /// Particles in the frame.
    pub particles: usize,
}

impl DataShape {
    /// The shape of a packing.
    pub fn of(p: &Packing) -> DataShape {
        DataShape {
            dim: p.dim(),
            periodic: p.cell.periodic(),
            particles: p.len(),
        }
    }
}

/// Where a run's contacts come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactSource {
    /// A kd-tree search of the packing.
    Search,
    /// A contact dump (`dump local`).
    List(PathBuf),
    /// Handed over by the caller (a library call with its own contacts).
    Given,
}

/// What a run reads and writes, as far as it decides stages: the part of a scene beside its
/// [`AnalysisConfig`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Io {
    /// The input, for the report (a path, or `in-memory packing`).
    pub input: String,
    /// The frames read.
    #[serde(serialize_with = "crate::config::display_fromstr::serialize")]
    pub frames: FrameSelection,
    /// Where the contacts come from.
    pub contacts: ContactSource,
    /// Whether per-particle fields are written (they need the local fabrics and the network's
    /// fluctuations of the last frame).
    pub particle_fields: bool,
    /// Whether the per-particle fields include a local strain (it needs the network response).
    pub local_strain: bool,
    /// Whether the dump's other columns are kept (only a per-particle dump writes them back).
    pub keep_other_columns: bool,
    /// The outputs, as a sentence for the report.
    pub outputs: String,
}

impl Io {
    /// A library call on one packing and the contacts its caller hands over: nothing read,
    /// nothing written.
    pub fn in_memory() -> Io {
        Io {
            input: "in-memory packing".into(),
            frames: FrameSelection::Last,
            contacts: ContactSource::Given,
            particle_fields: false,
            local_strain: false,
            keep_other_columns: false,
            outputs: "the result is returned to the caller".into(),
        }
    }
}

/// One stage of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Read the selected frames, streamed one at a time.
    Read,
    /// Override the box's periodic flags.
    Periodicity,
    /// kd-tree contact search.
    ContactSearch,
    /// Contacts from a `dump local`.
    ContactList,
    /// `V`, `e`, `V^a`.
    Volumes,
    /// `kn`, `ks` per contact.
    Stiffness,
    /// Coordination and rattlers.
    Coordination,
    /// The global fabric `F` and `A = F⁻¹`.
    GlobalFabric,
    /// Eqn 26.
    Voigt,
    /// Eqn 30.
    BestFit,
    /// Local fabrics `F^a`, `A^a`.
    LocalFabrics,
    /// Eqn 32.
    Piecewise,
    /// The energy-consistent piece-wise variant.
    PiecewiseEnergy,
    /// The exact network response.
    Network,
    /// The closed forms (eqns 42-45) beside the paper's estimates.
    ClosedForms,
    /// Per-particle fields (coordination, local fabric, local volume, local strain, rattlers).
    ParticleFields,
    /// Files and standard output.
    Write,
}

impl Stage {
    /// The stage that computes an estimate.
    pub fn of(kind: EstimateKind) -> Stage {
        match kind {
            EstimateKind::Voigt => Stage::Voigt,
            EstimateKind::BestFit => Stage::BestFit,
            EstimateKind::Piecewise => Stage::Piecewise,
            EstimateKind::PiecewiseEnergy => Stage::PiecewiseEnergy,
            EstimateKind::Network => Stage::Network,
        }
    }

    /// Whether the executor runs this stage on each frame (the others belong to the run
    /// around it: reading, the contact stage, writing).
    pub fn per_frame_analysis(self) -> bool {
        !matches!(
            self,
            Stage::Read
                | Stage::Periodicity
                | Stage::ContactSearch
                | Stage::ContactList
                | Stage::ParticleFields
                | Stage::Write
        )
    }
}

/// A stage that runs, or one that does not, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Step {
    /// The stage.
    pub stage: Stage,
    /// Whether it runs.
    pub runs: bool,
    /// Why (or why not).
    pub why: String,
}

/// How the local fabrics are built, when they are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LocalFabrics {
    /// Not built.
    None,
    /// Built, used and dropped one particle at a time (the paper's piece-wise form alone).
    Streamed,
    /// Built and kept: the energy-consistent form needs both ends of every contact, and
    /// per-particle output writes them.
    Stored,
}

/// How the network system is set up, when it runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NetworkPlan {
    /// Unknowns per particle: `d` translations, plus `1` (2D) or `3` (3D) rotations.
    pub dof_per_particle: usize,
    /// Whether rotations are unknowns.
    pub rotations: bool,
    /// Whether the geometric stiffness of the contact forces is added.
    pub prestress: bool,
    /// Whether particles on the faces of non-periodic axes are held on affine walls.
    pub walls: bool,
    /// Walls as rigid bodies, when the plan chose them (then `walls` is false).
    pub bodies: Option<WallBodies>,
    /// The solver.
    pub solver: Solver,
}

/// Why and where the walls are bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct WallBodies {
    /// The non-periodic axes whose box faces are the walls, ascending (none when the scene
    /// declares them).
    pub box_axes: [bool; 3],
    /// Walls the scene declares (`[[walls]]`, or a wall file).
    pub declared: usize,
    /// Whether the configuration asked for bodies (`walls = "bodies"`) rather than the plan
    /// choosing them.
    pub asked: bool,
}

/// Walls as bodies when asked for, or (for `auto`) when walls are present: declared ones, or
/// the faces of every axis of a 3D box that the box's own flags and the plan both leave open
/// (a slab between two walls, a triaxial cell of six).
fn wall_bodies(
    config: &AnalysisConfig,
    data: &DataShape,
    periodic: [bool; 3],
) -> Option<WallBodies> {
    let open: Vec<usize> = (0..data.dim.n())
        .filter(|k| !periodic[*k] && !data.periodic[*k])
        .collect();
    let mut box_axes = [false; 3];
    if config.walls.is_empty() {
        open.iter().for_each(|&k| box_axes[k] = true);
    }
    let present = data.dim == Dim::Three && (!config.walls.is_empty() || !open.is_empty());
    let asked = config.effects.walls == Walls::Bodies;
    (asked || (config.effects.walls == Walls::Auto && present)).then_some(WallBodies {
        box_axes,
        declared: config.walls.len(),
        asked,
    })
}

/// The plan of a run: the configuration it carries out, every stage with whether it runs and
/// why, and the decisions the executor follows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// The configuration the plan carries out.
    #[serde(skip)]
    pub config: AnalysisConfig,
    /// Every stage, in order, with whether it runs and why.
    pub steps: Vec<Step>,
    /// The frames read.
    #[serde(serialize_with = "crate::config::display_fromstr::serialize")]
    pub frames: FrameSelection,
    /// The periodic axes the contact search and the volumes use.
    pub periodic: [bool; 3],
    /// Whether the contact search makes periodic images.
    pub periodic_images: bool,
    /// Whether tangential springs enter (the configuration keeps them and the law has them).
    pub tangential: bool,
    /// How the local fabrics are built.
    pub local_fabrics: LocalFabrics,
    /// The network set-up, when it runs.
    pub network: Option<NetworkPlan>,
    /// Whether the local fabrics and the network's fluctuations are kept for per-particle
    /// output.
    pub particle_data: bool,
}

impl Plan {
    /// Plan a configuration for data of this shape, read and written as `io` says.
    pub fn new(config: &AnalysisConfig, data: &DataShape, io: &Io) -> Plan {
        let periodic = config.effects.periodic.unwrap_or(data.periodic);
        let d = data.dim.n();
        let images = periodic[..d].iter().any(|p| *p) && io.contacts == ContactSource::Search;
        let tangential = config.effects.tangential && config.law.has_tangential();
        let e = &config.estimates;
        let local_fabrics = if e.piecewise_energy || io.particle_fields {
            LocalFabrics::Stored
        } else if e.piecewise {
            LocalFabrics::Streamed
        } else {
            LocalFabrics::None
        };
        let run_network = match e.network {
            Switch::On => true,
            Switch::Off => false,
            Switch::Auto => data.particles <= NETWORK_CG_AUTO_LIMIT,
        };
        let rotations = tangential && config.effects.rotations != Switch::Off;
        let bodies = wall_bodies(config, data, periodic);
        let affine =
            matches!(config.effects.walls, Walls::Affine | Walls::Auto) && bodies.is_none();
        let network = run_network.then(|| NetworkPlan {
            dof_per_particle: d + match (rotations, data.dim) {
                (false, _) => 0,
                (true, Dim::Two) => 1,
                (true, Dim::Three) => 3,
            },
            rotations,
            prestress: config.effects.prestress,
            walls: affine && periodic[..d].iter().any(|p| !*p),
            bodies,
            solver: auto_solver(config.network, e.network, data.particles),
        });
        let mut plan = Plan {
            config: config.clone(),
            steps: Vec::new(),
            frames: io.frames,
            periodic,
            periodic_images: images,
            tangential,
            local_fabrics,
            network,
            particle_data: io.particle_fields,
        };
        plan.steps = explain::steps(&plan, data, io);
        plan
    }

    /// The plan of a library call on one packing and the contacts its caller hands over.
    pub fn for_packing(config: &AnalysisConfig, p: &Packing) -> Plan {
        Plan::new(config, &DataShape::of(p), &Io::in_memory())
    }

    /// Whether a stage runs.
    pub fn runs(&self, stage: Stage) -> bool {
        self.steps.iter().any(|s| s.stage == stage && s.runs)
    }

    /// Whether the plan computes an estimate.
    pub fn computes(&self, kind: EstimateKind) -> bool {
        self.runs(Stage::of(kind))
    }

    /// The per-frame stages that run, in order: what the executor records on every frame.
    pub fn analysis_stages(&self) -> Vec<Stage> {
        self.steps
            .iter()
            .filter(|s| s.runs && s.stage.per_frame_analysis())
            .map(|s| s.stage)
            .collect()
    }
}
