//! The executor: one analysis of one frame, running exactly the stages of a [`Plan`], from a
//! packing and its contacts to every estimate the plan names, with the closed forms beside
//! them and a record of what each numerically delicate step did.
//!
//! Each stage is a function of its own; [`execute`] calls them in the plan's order and records
//! each one it ran (with its time) in [`AnalysisResult::timings`], so that a test can compare
//! the stages that ran with the plan that was printed.

mod compare;
mod network_stage;
mod notes;
mod piecewise_stage;
pub mod prepared;
pub mod result;

pub use network_stage::boundary_particles;
pub use prepared::PreparedFrame;
pub use result::{AnalysisResult, ClosedFormComparison, ParticleData, Radii, Work};

use crate::config::AnalysisConfig;
use crate::contact::Contacts;
use crate::error::Result;
use crate::estimate::fabric::{self, Fabric};
use crate::estimate::{FrameView, best_fit::best_fit, soft, voigt::voigt};
use crate::packing::{Packing, Stats};
use crate::plan::{Plan, Stage};
use crate::volume::volumes;
use std::time::Instant;

/// Inversion residuals (`‖A G A - A‖ / ‖A‖`) above this get a note: a sound inversion in double
/// precision leaves about `condition × 1e-16`, so this flags a condition near `1e6` and worse
/// rounding, or a wrong inverse.
pub const RESIDUAL_WARNING: f64 = 1e-10;

/// Analyse one packing and its contacts under a configuration: plan it (as a library call:
/// the contacts are handed over, nothing is written) and execute the plan.
pub fn analyze(
    packing: &Packing,
    contacts: &Contacts,
    config: &AnalysisConfig,
) -> Result<AnalysisResult> {
    execute(&Plan::for_packing(config, packing), packing, contacts)
}

/// The record the stages leave: their times, the notes and the work counts.
struct Record {
    timings: Vec<(Stage, f64)>,
    notes: Vec<String>,
    work: Work,
    clock: Instant,
}

impl Record {
    fn new(notes: Vec<String>) -> Record {
        Record {
            timings: Vec::new(),
            notes,
            work: Work::default(),
            clock: Instant::now(),
        }
    }

    /// A stage has finished: record it with the time since the previous one.
    fn done(&mut self, stage: Stage) {
        self.timings
            .push((stage, self.clock.elapsed().as_secs_f64()));
        self.clock = Instant::now();
    }

    fn note(&mut self, s: String) {
        self.notes.push(s);
    }
}

/// Run the stages of `plan` on one frame.
pub fn execute(plan: &Plan, packing: &Packing, contacts: &Contacts) -> Result<AnalysisResult> {
    let mut rec = Record::new(packing.warnings.clone());
    let frame = prepare(plan, packing, contacts, &mut rec)?;
    let net = frame.view();
    // Voigt and the network read every contact; best fit and piece-wise one selection under
    // the soft-contact policy. Each estimate records the set it used.
    let (all, flex) = soft::select_both(&net, &packing.radii, plan.config.policies.soft_contacts);
    // The statistics of the frame's whole contact set, when the Voigt selection kept it.
    let frame_stats =
        matches!(all.contacts, std::borrow::Cow::Borrowed(_)).then_some(all.report.stats);
    let all_used = all.report;
    drop(all);
    let fnet = flex.network(&net);
    let mut estimates = Vec::new();
    if plan.runs(Stage::Voigt) {
        estimates.push(voigt(&net).with_contacts(all_used));
        rec.done(Stage::Voigt);
    }
    let fabric = global_fabric(plan, &fnet, &mut rec);
    if let (true, Some(f)) = (plan.runs(Stage::BestFit), &fabric) {
        estimates.push(best_fit(&fnet, f).with_contacts(flex.report));
        rec.done(Stage::BestFit);
    }
    let local = piecewise_stage::run(plan, &fnet, flex.report, &mut rec, &mut estimates);
    let NetworkOutcome {
        network,
        walls,
        fluctuations,
    } = network_stages(plan, packing, &frame, &mut rec, &mut estimates, all_used)?;
    notes::on_estimates(&estimates, net.dim, &mut rec.notes);
    let flexibilities =
        plan.runs(Stage::BestFit) || plan.local_fabrics != crate::plan::LocalFabrics::None;
    rec.notes.extend(soft::note(&flex.report, flexibilities));
    let (kn, ks) = (Stats::of(&frame.kn), Stats::of(&frame.ks));
    let uniform = kn.min == kn.max && ks.min == ks.max;
    let (radii, closed_forms) =
        compare::closed_forms(plan, packing, &frame, frame_stats, &estimates, &mut rec);
    let below_voigt = compare::below_voigt(&estimates);
    let particle_data = local.kept.map(|local| ParticleData {
        contacts: fnet.contacts.to_vec(),
        local,
        fluctuations,
    });
    Ok(AnalysisResult {
        particles: packing.len(),
        dimension: packing.dim().n(),
        contacts: frame.contacts.len(),
        zero_stiffness: frame.zero_stiffness,
        coordination: frame.coordination,
        volumes: frame.volumes,
        kn,
        ks,
        fabric,
        local: local.counts,
        local_conditions: local.conditions,
        local_policy: plan.config.policies.local_fabric,
        estimates,
        network,
        walls,
        closed_forms,
        radii,
        uniform_stiffness: uniform,
        timings: rec.timings,
        notes: rec.notes,
        below_voigt,
        work: rec.work,
        particle_data,
    })
}

/// What the network stage leaves beside its row of estimates.
#[derive(Default)]
struct NetworkOutcome {
    network: Option<crate::estimate::network::NetworkReport>,
    walls: Option<crate::wall::stage::WallAnalysis>,
    fluctuations: Option<Vec<Vec<[f64; 3]>>>,
}

/// The network row as the plan has it: walls as bodies, the periodic network (its estimate
/// pushed onto `estimates`, over the contacts `used`), or nothing (with a note where the
/// automatic limit left it out).
fn network_stages(
    plan: &Plan,
    packing: &Packing,
    frame: &PreparedFrame,
    rec: &mut Record,
    estimates: &mut Vec<crate::estimate::Estimate>,
    used: soft::ContactUse,
) -> Result<NetworkOutcome> {
    match plan.network {
        Some(np) if np.bodies.is_some() => {
            let walls = crate::wall::stage::run(plan, &np, packing, frame, &mut rec.notes)?;
            rec.done(Stage::Network);
            Ok(NetworkOutcome {
                walls: Some(walls),
                ..NetworkOutcome::default()
            })
        }
        Some(np) => {
            let r = network_stage::run(plan, &np, packing, frame, rec)?;
            estimates.push(r.estimate.with_contacts(used));
            Ok(NetworkOutcome {
                network: Some(r.report),
                fluctuations: plan.particle_data.then_some(r.fluctuations),
                ..NetworkOutcome::default()
            })
        }
        None => {
            if plan.config.estimates.network == crate::config::Switch::Auto {
                rec.note(format!(
                    "the network row was skipped: {} particles is above the automatic limit of {}; ask for it with --estimates ...,network",
                    packing.len(),
                    crate::plan::NETWORK_CG_AUTO_LIMIT
                ));
            }
            Ok(NetworkOutcome::default())
        }
    }
}

/// The volumes, stiffness and coordination stages: the frame every estimate reads.
fn prepare<'a>(
    plan: &Plan,
    packing: &Packing,
    contacts: &'a Contacts,
    rec: &mut Record,
) -> Result<PreparedFrame<'a>> {
    let vols = volumes(packing, plan.config.policies.volume)?;
    rec.done(Stage::Volumes);
    let stiffness = prepared::stiffness(plan, packing, contacts)?;
    if !plan.config.effects.tangential {
        rec.note("tangential springs left out (ks = 0 on every contact)".into());
    }
    rec.done(Stage::Stiffness);
    let coordination = prepared::coordination(plan, packing, contacts, &stiffness);
    let frame = PreparedFrame::assemble(plan, contacts, vols, stiffness, coordination);
    if plan.config.policies.remove_rattlers {
        rec.note(format!(
            "{} rattlers and their {} contacts left out of every estimate",
            frame.coordination.rattlers, frame.removed_contacts
        ));
    }
    if frame.zero_stiffness > 0 {
        rec.note(format!(
            "{} contacts have zero normal stiffness (Hertz law at zero overlap): they carry nothing and are left out of the fabrics and the sums of every estimate",
            frame.zero_stiffness
        ));
    }
    rec.done(Stage::Coordination);
    Ok(frame)
}

/// The global fabric: always built (the report gives its anisotropy); a failure matters only
/// when best fit needs it.
fn global_fabric(plan: &Plan, net: &FrameView, rec: &mut Record) -> Option<Fabric> {
    let needed = plan.runs(Stage::BestFit);
    if net.contacts.is_empty() && !needed {
        rec.done(Stage::GlobalFabric);
        return None;
    }
    let fabric = match fabric::global(net) {
        Ok(f) => Some(f),
        Err(e) => {
            if needed {
                rec.note(format!("best fit skipped: {e}"));
            }
            None
        }
    };
    if let (true, Some(f)) = (needed, &fabric) {
        if f.condition > 1e8 {
            rec.note(format!(
                "the global fabric is ill-conditioned (condition number {:.3e})",
                f.condition
            ));
        }
        if f.residual > RESIDUAL_WARNING {
            rec.note(format!(
                "the global fabric inversion has a relative residual of {:.3e} (above {RESIDUAL_WARNING:.0e})",
                f.residual
            ));
        }
    }
    rec.work.global_fabric = fabric.is_some();
    rec.done(Stage::GlobalFabric);
    fabric
}
