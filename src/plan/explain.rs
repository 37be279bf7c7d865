//! The reasons of a plan: one sentence per stage, saying why it runs or why it is left out,
//! written from the decisions [`Plan::new`] made (never deciding anything itself), and the
//! plan's text form that `--explain` prints.

use super::{ContactSource, DataShape, Io, LocalFabrics, Plan, Stage, Step};
use crate::config::Switch;
use crate::estimate::EstimateKind;
use std::fmt;

/// Every stage of `plan`, in order, with whether it runs and why.
pub(super) fn steps(plan: &Plan, data: &DataShape, io: &Io) -> Vec<Step> {
    let mut steps = Vec::new();
    let mut step = |stage, runs, why: String| steps.push(Step { stage, runs, why });
    step(Stage::Read, true, read(io));
    let d = data.dim.n();
    let overridden = plan.periodic != data.periodic;
    step(
        Stage::Periodicity,
        overridden,
        if overridden {
            format!(
                "the scene sets the periodic axes to {} (the box says {})",
                flags(plan.periodic, d),
                flags(data.periodic, d)
            )
        } else {
            format!("the box's own periodic axes, {}", flags(plan.periodic, d))
        },
    );
    let (search, list) = contact_steps(plan, io);
    step(Stage::ContactSearch, search.0, search.1);
    step(Stage::ContactList, list.0, list.1);
    let c = &plan.config;
    step(Stage::Volumes, true, format!("{:?}", c.policies.volume));
    step(Stage::Stiffness, true, stiffness(plan));
    step(
        Stage::Coordination,
        true,
        if c.policies.remove_rattlers {
            "rattlers are removed from every estimate".into()
        } else {
            "coordination and rattlers are reported".into()
        },
    );
    let e = &c.estimates;
    step(Stage::Voigt, e.voigt, asked(e.voigt, EstimateKind::Voigt));
    step(
        Stage::GlobalFabric,
        true,
        if e.best_fit {
            "best fit inverts it; the report gives its anisotropy".into()
        } else {
            "the report and the time series give its anisotropy (one pass over the contacts)".into()
        },
    );
    step(
        Stage::BestFit,
        e.best_fit,
        asked(e.best_fit, EstimateKind::BestFit),
    );
    step(
        Stage::LocalFabrics,
        plan.local_fabrics != LocalFabrics::None,
        local_fabrics(plan, io),
    );
    step(
        Stage::Piecewise,
        e.piecewise,
        asked(e.piecewise, EstimateKind::Piecewise),
    );
    step(
        Stage::PiecewiseEnergy,
        e.piecewise_energy,
        asked(e.piecewise_energy, EstimateKind::PiecewiseEnergy),
    );
    step(Stage::Network, plan.network.is_some(), network(plan, data));
    let paper = e.voigt || e.best_fit || e.piecewise || e.piecewise_energy;
    step(
        Stage::ClosedForms,
        paper,
        if paper {
            "eqns 42-45 for this packing's own N, V, kn, ks and radius, beside the paper's estimates".into()
        } else {
            "none of the paper's estimates is computed".into()
        },
    );
    step(
        Stage::ParticleFields,
        io.particle_fields,
        particle_fields(plan, io),
    );
    step(Stage::Write, true, io.outputs.clone());
    steps
}

fn read(io: &Io) -> String {
    if io.contacts == ContactSource::Given {
        return format!("{}, handed over by the caller", io.input);
    }
    format!(
        "frames `{}` of {}{}{}",
        io.frames,
        io.input,
        if io.frames.is_series() {
            ", streamed, analysed in parallel batches, written as a time series"
        } else {
            ""
        },
        if io.keep_other_columns {
            "; the dump's other columns are kept for the particles dump"
        } else {
            "; the dump's other columns (velocities, forces, ...) are dropped: no output writes them"
        }
    )
}

type Reason = (bool, String);

fn contact_steps(plan: &Plan, io: &Io) -> (Reason, Reason) {
    match &io.contacts {
        ContactSource::List(path) => (
            (false, "the contacts come from a contact dump".into()),
            (true, format!("from {}", path.display())),
        ),
        ContactSource::Given => (
            (false, "the caller handed the contacts over".into()),
            (false, "the caller handed the contacts over".into()),
        ),
        ContactSource::Search => (
            (
                true,
                if plan.periodic_images {
                    "a cell list if the radii lie within a factor of two, else a kd-tree per radius class; with the periodic images near the faces".into()
                } else {
                    "a cell list if the radii lie within a factor of two, else a kd-tree per radius class; no periodic axis, so no periodic images".into()
                },
            ),
            (
                false,
                "no contact dump given: the contacts are searched".into(),
            ),
        ),
    }
}

fn stiffness(plan: &Plan) -> String {
    if plan.tangential {
        "normal and tangential springs".into()
    } else if plan.config.effects.tangential {
        "normal springs; the law has no tangential stiffness".into()
    } else {
        "normal springs only: the scene leaves tangential springs out".into()
    }
}

fn local_fabrics(plan: &Plan, io: &Io) -> String {
    let e = &plan.config.estimates;
    match plan.local_fabrics {
        LocalFabrics::None => "no piece-wise estimate and no per-particle output".into(),
        LocalFabrics::Streamed => {
            "the piece-wise estimate inverts one per particle (streamed: none is kept)".into()
        }
        LocalFabrics::Stored if e.piecewise || e.piecewise_energy => format!(
            "the piece-wise estimate inverts one per particle (kept: {})",
            if io.particle_fields {
                "the per-particle output writes them"
            } else {
                "the energy-consistent form needs both ends of every contact"
            }
        ),
        LocalFabrics::Stored => "the per-particle output holds the local fabric eigenvalues".into(),
    }
}

fn network(plan: &Plan, data: &DataShape) -> String {
    match (&plan.network, plan.config.estimates.network) {
        (Some(n), _) => format!(
            "{} unknowns per particle ({}){}{}; {:?} solver{}",
            n.dof_per_particle,
            if n.rotations {
                "translations and rotations: contacts have tangential springs"
            } else if plan.tangential {
                "translations only: the scene turns rotations off"
            } else {
                "translations only: no tangential springs, so rotations do no work"
            },
            if n.prestress {
                "; prestress: the incremental stiffness of the contact law, (a) the normal force's geometric term, and with the engine's tangential forces (b) their geometric terms and (c) the Hertz history term, (d) the scene's moment arms; the tangent of the contact virial's rate; negative modes named"
            } else {
                ""
            },
            match &n.bodies {
                Some(b) => crate::wall::explain::bodies(b, &plan.config),
                None if n.walls => {
                    "; particles on the faces of non-periodic axes held on affine walls".into()
                }
                None => String::new(),
            },
            n.solver,
            if n.solver != plan.config.network {
                format!(
                    " (automatic: {} particles is above the direct solver's automatic limit of {})",
                    data.particles,
                    super::NETWORK_AUTO_LIMIT
                )
            } else {
                String::new()
            }
        ),
        (None, Switch::Off) => "not asked for".into(),
        _ => format!(
            "{} particles is above the automatic limit of {}",
            data.particles,
            super::NETWORK_CG_AUTO_LIMIT
        ),
    }
}

fn particle_fields(plan: &Plan, io: &Io) -> String {
    if !io.particle_fields {
        return "no vtu or particles output asked for".into();
    }
    format!(
        "coordination, rattler flag, local volume, local fabric eigenvalues{}{}",
        match (io.local_strain, plan.network.is_some()) {
            (true, true) => ", local strain under the scene's loading",
            (true, false) => " (no local strain: it needs the network response)",
            _ => "",
        },
        if plan.network.as_ref().is_some_and(|n| n.prestress) {
            ", the worst unstable mode where the prestressed stiffness has one"
        } else {
            ""
        }
    )
}

fn asked(on: bool, kind: EstimateKind) -> String {
    format!("estimates.{kind} = {on}")
}

fn flags(p: [bool; 3], d: usize) -> String {
    p[..d].iter().map(|b| if *b { 'p' } else { 'f' }).collect()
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
