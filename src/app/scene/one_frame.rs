//! One frame already in memory, analysed exactly as a run of a scene analyses a frame (the
//! scene's periodic axes applied, its contacts searched or the ones handed over), so that a
//! front end holding packings (the Python module) gets the [`RunResult`] whose record and
//! series row are the command line's for the same scene and frame.

use super::Scene;
use super::run::{Completion, ContactWork, FrameResult, RunResult, analyse_frame, set_periodic};
use crate::analysis::execute;
use crate::app::report::series::SeriesRow;
use crate::contact::Contacts;
use crate::error::Result;
use crate::packing::Packing;
use crate::plan::Plan;

/// Contacts the caller found itself, with the name the record gives their source.
#[derive(Debug)]
pub struct GivenContacts {
    /// Where they came from, for the record's `contacts_from`.
    pub source: String,
    /// The contacts, of the packing as given (before the scene's periodic axes are applied).
    pub contacts: Contacts,
}

/// Analyse frame `index` of `scene` from a packing in memory under `plan` (normally
/// `scene.plan_for(&DataShape::of(&packing))`). Without `contacts` they come from the scene's
/// input, as in [`super::run::run`].
pub fn run_packing(
    scene: &Scene,
    plan: Plan,
    index: usize,
    mut packing: Packing,
    contacts: Option<GivenContacts>,
) -> Result<RunResult> {
    scene.validate()?;
    crate::wall::checks::forced_periodic(
        &packing.cell,
        plan.periodic,
        plan.config.policies.force_periodic,
    )?;
    set_periodic(&mut packing, plan.periodic);
    let last = match contacts {
        None => analyse_frame(scene, &plan, index, &packing)?,
        Some(GivenContacts { source, contacts }) => FrameResult {
            index,
            timestep: packing.timestep,
            contacts_source: source,
            contact_work: ContactWork {
                trees: contacts.trees,
                ghosts: contacts.ghosts,
                candidates: contacts.candidates,
            },
            analysis: execute(&plan, &packing, &contacts)?,
            contacts,
        },
    };
    Ok(RunResult {
        plan,
        series: vec![SeriesRow::new(last.index, last.timestep, &last.analysis)],
        records: Vec::new(),
        last,
        last_packing: packing,
        completion: Completion::Complete,
        series_file: None,
    })
}
