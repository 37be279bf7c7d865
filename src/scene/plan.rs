//! The planner: from a scene and the shape of its data (dimension, periodic axes, size), the
//! stages that must run, each with the reason it runs, and the stages left out with the reason
//! they are not needed. The runner follows the plan; `--explain` prints it.

use super::{Scene, Switch, Walls};
use crate::analysis::NETWORK_AUTO_LIMIT;
use crate::cell::Dim;
use crate::io::FrameSelection;
use serde::Serialize;
use std::fmt;

/// What the planner needs to know of the data: read off the first selected frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DataShape {
    /// 2 or 3.
    pub dim: Dim,
    /// The box's periodic axes (before any override by the scene).
    pub periodic: [bool; 3],
    /// Particles in the frame.
    pub particles: usize,
}

/// One stage of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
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
    /// Per-particle fields (coordination, local fabric, local volume, local strain, rattlers).
    ParticleFields,
    /// Files and standard output.
    Write,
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

/// How the network system is set up, when it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct NetworkPlan {
    /// Unknowns per particle: `d` translations, plus `1` (2D) or `3` (3D) rotations.
    pub dof_per_particle: usize,
    /// Whether rotations are unknowns.
    pub rotations: bool,
    /// Whether the geometric stiffness of the contact forces is added.
    pub prestress: bool,
    /// Whether particles on the faces of non-periodic axes are held on affine walls.
    pub walls: bool,
}

/// The plan of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Every stage, in order, with whether it runs and why.
    pub steps: Vec<Step>,
    /// The frames read.
    #[serde(serialize_with = "super::display_fromstr::serialize")]
    pub frames: FrameSelection,
    /// The periodic axes the contact search and the volumes use.
    pub periodic: [bool; 3],
    /// Whether the contact search makes periodic images.
    pub periodic_images: bool,
    /// The network set-up, when it runs.
    pub network: Option<NetworkPlan>,
}

impl Plan {
    /// Plan a scene for data of this shape.
    pub fn new(scene: &Scene, data: &DataShape) -> Plan {
        let mut steps = Vec::new();
        let mut step = |stage, runs, why: String| steps.push(Step { stage, runs, why });
        let d = data.dim.n();
        let frames = scene.input.frames;
        step(
            Stage::Read,
            true,
            format!(
                "frames `{frames}` of {}{}{}",
                scene.input.dump.display(),
                if frames.is_series() {
                    ", streamed, analysed in parallel batches, written as a time series"
                } else {
                    ""
                },
                if scene.output.particles.is_some() {
                    "; the dump's other columns are kept for the particles dump"
                } else {
                    "; the dump's other columns (velocities, forces, ...) are dropped: no output writes them"
                }
            ),
        );
        let periodic = scene.effects.periodic.unwrap_or(data.periodic);
        let overridden = periodic != data.periodic;
        step(
            Stage::Periodicity,
            overridden,
            if overridden {
                format!(
                    "the scene sets the periodic axes to {} (the box says {})",
                    flags(periodic, d),
                    flags(data.periodic, d)
                )
            } else {
                format!("the box's own periodic axes, {}", flags(periodic, d))
            },
        );
        let images = periodic[..d].iter().any(|p| *p);
        match &scene.input.contacts {
            Some(path) => {
                step(
                    Stage::ContactSearch,
                    false,
                    "the contacts come from a contact dump".into(),
                );
                step(Stage::ContactList, true, format!("from {}", path.display()));
            }
            None => {
                step(
                    Stage::ContactSearch,
                    true,
                    if images {
                        "kd-tree per radius class, with the periodic images near the faces".into()
                    } else {
                        "kd-tree per radius class; no periodic axis, so no periodic images".into()
                    },
                );
                step(
                    Stage::ContactList,
                    false,
                    "no contact dump given: the contacts are searched".into(),
                );
            }
        }
        step(Stage::Volumes, true, format!("{:?}", scene.policies.volume));
        let tangential = scene.effects.tangential && scene.law.tangential();
        step(
            Stage::Stiffness,
            true,
            if tangential {
                "normal and tangential springs".into()
            } else if scene.effects.tangential {
                "normal springs; the law has no tangential stiffness".into()
            } else {
                "normal springs only: the scene leaves tangential springs out".into()
            },
        );
        step(
            Stage::Coordination,
            true,
            if scene.policies.remove_rattlers {
                "rattlers are removed from every estimate".into()
            } else {
                "coordination and rattlers are reported".into()
            },
        );
        let e = &scene.estimates;
        step(
            Stage::GlobalFabric,
            true,
            if e.best_fit {
                "best fit inverts it; the report gives its anisotropy".into()
            } else {
                "the report and the time series give its anisotropy (one pass over the contacts)"
                    .into()
            },
        );
        step(Stage::Voigt, e.voigt, asked(e.voigt, "voigt"));
        step(Stage::BestFit, e.best_fit, asked(e.best_fit, "best_fit"));
        let fields = scene.output.particle_fields();
        let local = e.piecewise || e.piecewise_energy || fields;
        step(
            Stage::LocalFabrics,
            local,
            if e.piecewise || e.piecewise_energy {
                "the piece-wise estimate inverts one per particle".into()
            } else if fields {
                "the per-particle output holds the local fabric eigenvalues".into()
            } else {
                "no piece-wise estimate and no per-particle output".into()
            },
        );
        step(
            Stage::Piecewise,
            e.piecewise,
            asked(e.piecewise, "piecewise"),
        );
        step(
            Stage::PiecewiseEnergy,
            e.piecewise_energy,
            asked(e.piecewise_energy, "piecewise_energy"),
        );
        let run_network = match e.network {
            Switch::On => true,
            Switch::Off => false,
            Switch::Auto => data.particles <= NETWORK_AUTO_LIMIT,
        };
        let rotations = run_network && tangential && scene.effects.rotations != Switch::Off;
        let walls = scene.effects.walls == Walls::Affine && periodic[..d].iter().any(|p| !*p);
        let network = run_network.then_some(NetworkPlan {
            dof_per_particle: d + match (rotations, data.dim) {
                (false, _) => 0,
                (true, Dim::Two) => 1,
                (true, Dim::Three) => 3,
            },
            rotations,
            prestress: scene.effects.prestress,
            walls,
        });
        step(
            Stage::Network,
            run_network,
            match (&network, e.network) {
                (Some(n), _) => format!(
                    "{} unknowns per particle ({}){}{}; {:?} solver",
                    n.dof_per_particle,
                    if rotations {
                        "translations and rotations: contacts have tangential springs"
                    } else if tangential {
                        "translations only: the scene turns rotations off"
                    } else {
                        "translations only: no tangential springs, so rotations do no work"
                    },
                    if n.prestress {
                        "; prestress: the incremental stiffness of the contact law, (a) the normal force's geometric term, and with the engine's tangential forces (b) their geometric terms and (c) the Hertz history term, (d) the scene's moment arms; the tangent of the contact virial's rate; negative modes named"
                    } else {
                        ""
                    },
                    if n.walls {
                        "; particles on the faces of non-periodic axes held on affine walls"
                    } else {
                        ""
                    },
                    scene.network.solver
                ),
                (None, Switch::Off) => "not asked for".into(),
                _ => format!(
                    "{} particles is above the automatic limit of {NETWORK_AUTO_LIMIT}",
                    data.particles
                ),
            },
        );
        let strain = scene.output.loading.is_some();
        step(
            Stage::ParticleFields,
            fields,
            if fields {
                format!(
                    "coordination, rattler flag, local volume, local fabric eigenvalues{}",
                    match (strain, run_network) {
                        (true, true) => ", local strain under the scene's loading",
                        (true, false) => " (no local strain: it needs the network response)",
                        _ => "",
                    }
                )
            } else {
                "no vtu or particles output asked for".into()
            },
        );
        step(Stage::Write, true, outputs(scene));
        Plan {
            steps,
            frames,
            periodic,
            periodic_images: images && scene.input.contacts.is_none(),
            network,
        }
    }

    /// Whether a stage runs.
    pub fn runs(&self, stage: Stage) -> bool {
        self.steps.iter().any(|s| s.stage == stage && s.runs)
    }
}

fn asked(on: bool, name: &str) -> String {
    if on {
        format!("estimates.{name} = true")
    } else {
        format!("estimates.{name} = false")
    }
}

fn flags(p: [bool; 3], d: usize) -> String {
    let s: String = p[..d].iter().map(|b| if *b { 'p' } else { 'f' }).collect();
    s
}

fn outputs(scene: &Scene) -> String {
    let o = &scene.output;
    let mut parts = vec![format!("{:?} on standard output", o.format).to_lowercase()];
    let files = [
        ("json", &o.json),
        ("csv", &o.csv),
        ("series", &o.series),
        ("plots", &o.plots),
        ("vtu", &o.vtu),
        ("particles", &o.particles),
    ];
    for (name, path) in files {
        if let Some(p) = path {
            parts.push(format!("{name} {}", p.display()));
        }
    }
    parts.join("; ")
}

impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "plan:")?;
        for s in &self.steps {
            let name = serde_json::to_value(s.stage)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            writeln!(
                f,
                "  {} {:<17} {}",
                if s.runs { "run " } else { "skip" },
                name,
                s.why
            )?;
        }
        Ok(())
    }
}
