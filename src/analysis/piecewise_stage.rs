//! The local fabrics and the piece-wise estimates, as the plan builds them: streamed (each
//! local fabric built, used and dropped) for the paper's form alone, stored when the
//! energy-consistent form or the per-particle output needs them.

use super::{RESIDUAL_WARNING, Record};
use crate::estimate::fabric::{self, ConditionStats, LocalCounts, LocalFabrics, LocalPolicy};
use crate::estimate::piecewise::{PiecewiseForm, piecewise, piecewise_streamed};
use crate::estimate::soft::ContactUse;
use crate::estimate::{Estimate, FrameView};
use crate::plan::{self, Plan, Stage};

/// What the local-fabric stage leaves for the result.
pub(super) struct LocalOutcome {
    /// The local fabric classes, when they were built.
    pub counts: Option<LocalCounts>,
    /// Their conditions.
    pub conditions: Option<ConditionStats>,
    /// The fabrics, when the per-particle output keeps them.
    pub kept: Option<LocalFabrics>,
}

/// Build the local fabrics and the piece-wise estimates the plan names.
pub(super) fn run(
    plan: &Plan,
    net: &FrameView,
    used: ContactUse,
    rec: &mut Record,
    estimates: &mut Vec<Estimate>,
) -> LocalOutcome {
    let policy = plan.config.policies.local_fabric;
    let (counts, conditions, kept) = match plan.local_fabrics {
        plan::LocalFabrics::None => {
            return LocalOutcome {
                counts: None,
                conditions: None,
                kept: None,
            };
        }
        plan::LocalFabrics::Streamed => {
            // The paper's form alone needs no stored local fabrics: the streamed pass builds
            // each one inside the estimate, so its time is the piece-wise stage's.
            rec.done(Stage::LocalFabrics);
            let (e, summary) = piecewise_streamed(net, policy);
            rec.work.local_fabrics = net.n_particles;
            estimates.push(e.with_contacts(used));
            rec.done(Stage::Piecewise);
            (summary.counts, summary.conditions, None)
        }
        plan::LocalFabrics::Stored => {
            let local = fabric::local(net, policy);
            rec.work.local_fabrics = local.fabrics.len();
            rec.done(Stage::LocalFabrics);
            if plan.runs(Stage::Piecewise) {
                estimates.push(piecewise(net, &local, PiecewiseForm::Paper).with_contacts(used));
                rec.done(Stage::Piecewise);
            }
            if plan.runs(Stage::PiecewiseEnergy) {
                estimates.push(
                    piecewise(net, &local, PiecewiseForm::EnergyConsistent).with_contacts(used),
                );
                rec.done(Stage::PiecewiseEnergy);
            }
            let (counts, conditions) = (local.counts, local.conditions);
            (counts, conditions, plan.particle_data.then_some(local))
        }
    };
    let piecewise_runs = plan.runs(Stage::Piecewise) || plan.runs(Stage::PiecewiseEnergy);
    note_conditions(plan, policy, &counts, &conditions, piecewise_runs, rec);
    LocalOutcome {
        counts: Some(counts),
        conditions: Some(conditions),
        kept,
    }
}

fn note_conditions(
    plan: &Plan,
    policy: LocalPolicy,
    c: &LocalCounts,
    conditions: &ConditionStats,
    piecewise_runs: bool,
    rec: &mut Record,
) {
    if conditions.max_residual > RESIDUAL_WARNING {
        rec.note(format!(
            "a local fabric inversion has a relative residual of {:.3e} (above {RESIDUAL_WARNING:.0e}): its inverse is unreliable",
            conditions.max_residual
        ));
    }
    if c.non_finite > 0 {
        rec.note(format!(
            "{} particles have a local fabric with non-finite components (a non-finite branch vector or a zero local volume): left out of the piece-wise estimates",
            c.non_finite
        ));
    }
    if c.singular + c.ill_conditioned > 0 {
        rec.note(format!(
            "{} particles have a singular and {} an ill-conditioned local fabric (condition above {:.0e}); policy {:?} applied to them; {} have no contacts and contribute nothing",
            c.singular,
            c.ill_conditioned,
            LocalPolicy::condition_limit(),
            policy,
            c.no_contacts
        ));
    }
    let worst = conditions.max_regular;
    if worst > 1e3 && piecewise_runs {
        rec.note(format!(
            "the worst invertible local fabric in the piece-wise estimate has condition number {worst:.3e}: such particles (usually rattlers resting on a few nearly coplanar contacts) dominate the piece-wise flexibility{}",
            if plan.config.policies.remove_rattlers {
                ""
            } else {
                "; --remove-rattlers (with a stricter --rattler-min) leaves such particles out"
            }
        ));
    }
}
