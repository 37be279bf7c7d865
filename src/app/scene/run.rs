//! The runner: reads the frames a scene selects (streamed; a time series is analysed in
//! parallel batches of frames), plans the run once from the first frame, has the executor run
//! that plan's stages on each frame, and keeps what the outputs need: one summary row per
//! frame, the full record of each frame when JSON is asked for, and the last frame in full for
//! the per-particle fields.

use super::{InputSpec, Scene};
use crate::analysis::{AnalysisResult, execute};
use crate::app::report::series::SeriesRow;
use crate::cell::{Boundary, Dim};
use crate::contact::{Contacts, DetectOptions, detect, from_list};
use crate::error::{Error, Result};
use crate::io::{DumpReader, LocalLayout, ReadOptions, read_contacts};
use crate::packing::Packing;
use crate::plan::{DataShape, Plan};
use rayon::prelude::*;
use serde::Serialize;

/// What the contact stage did, counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ContactWork {
    /// kd-trees built (zero when the contacts come from a list).
    pub trees: usize,
    /// Periodic images put into the trees.
    pub ghosts: usize,
    /// Candidate pairs examined.
    pub candidates: usize,
}

/// One analysed frame.
#[derive(Debug)]
pub struct FrameResult {
    /// 0-based frame index in the dump.
    pub index: usize,
    /// The engine's timestep.
    pub timestep: u64,
    /// Where the contacts came from.
    pub contacts_source: String,
    /// The contact stage's work.
    pub contact_work: ContactWork,
    /// The analysis.
    pub analysis: AnalysisResult,
    /// The contacts (for the plots of the last frame).
    pub contacts: Contacts,
}

/// A finished run.
#[derive(Debug)]
pub struct RunResult {
    /// The plan that ran.
    pub plan: Plan,
    /// One row per frame, in frame order.
    pub series: Vec<SeriesRow>,
    /// The full record of every frame (only when JSON output is asked for).
    pub records: Vec<serde_json::Value>,
    /// The last frame, in full.
    pub last: FrameResult,
    /// The last frame's packing (with the scene's periodicity).
    pub last_packing: Packing,
}

impl Scene {
    fn read_options(&self) -> Result<ReadOptions> {
        Ok(ReadOptions {
            dim: dim_of(self.input.dim)?,
            default_radius: self.input.radius,
            keep_other_columns: self.io().keep_other_columns,
        })
    }

    /// The shape of the first selected frame, for planning (reads that one frame).
    pub fn data_shape(&self) -> Result<DataShape> {
        let first = match self.input.frames {
            f if f.is_series() => crate::io::FrameSelection::First,
            f => f,
        };
        let (_, p) = open_dump(&self.input)?.read_one(first, &self.read_options()?)?;
        Ok(DataShape::of(&p))
    }

    /// The plan for this scene on its data (reads the first selected frame).
    pub fn plan(&self) -> Result<Plan> {
        Ok(self.plan_for(&self.data_shape()?))
    }
}

/// Options of the runner that are not part of the scene (how it reports on itself).
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Show progress bars (they are drawn only on a terminal).
    pub progress: bool,
    /// Called once with the plan, as soon as the first frame has been read (before any
    /// analysis): `--explain` prints it from here rather than reading that frame twice.
    pub on_plan: Option<fn(&Plan)>,
}

/// Run a scene.
pub fn run(scene: &Scene, ro: RunOptions) -> Result<RunResult> {
    scene.validate()?;
    let read = scene.read_options()?;
    let reader = open_dump(&scene.input)?;
    let sel = scene.input.frames;
    let keep_records = scene.output.json.is_some() || scene.output.format == super::Format::Json;
    let threads = rayon::current_num_threads().max(1);
    // Silent for --quiet and file-only runs (and, in `progress`, when stderr is no terminal).
    let show = ro.progress
        && scene.output.progress
        && matches!(
            scene.output.format,
            super::Format::Table | super::Format::Json
        );
    // A frame counter for a series; a spinner for one frame (a large read, a network solve).
    let bar = if sel.is_series() {
        crate::app::progress::frames(show)
    } else {
        crate::app::progress::spinner(
            show,
            &format!("reading and analysing {}", scene.input.dump.display()),
        )
    };

    let mut frames: Box<dyn Iterator<Item = Result<(usize, Packing)>>> = if sel.is_series() {
        Box::new(reader.packings(sel, read))
    } else {
        Box::new(std::iter::once(reader.read_one(sel, &read)))
    };
    let mut plan = None;
    let mut series = Vec::new();
    let mut records = Vec::new();
    let mut last: Option<(FrameResult, Packing)> = None;
    loop {
        // A batch of frames in memory at a time: each is analysed on its own thread of the
        // pool (and the stages inside parallelize further), in frame order.
        let mut batch = Vec::with_capacity(threads);
        for f in frames.by_ref().take(threads) {
            let (index, mut p) = f?;
            let plan = plan.get_or_insert_with(|| {
                let made = scene.plan_for(&DataShape::of(&p));
                if let Some(report) = ro.on_plan {
                    report(&made);
                }
                made
            });
            crate::wall::checks::forced_periodic(
                &p.cell,
                plan.periodic,
                plan.config.policies.force_periodic,
            )?;
            set_periodic(&mut p, plan.periodic);
            batch.push((index, p));
        }
        if batch.is_empty() {
            break;
        }
        let Some(plan) = plan.as_ref() else { break };
        let done: Vec<Result<(FrameResult, Packing)>> = batch
            .into_par_iter()
            .map(|(index, p)| {
                let r = analyse_frame(scene, plan, index, &p)?;
                Ok((r, p))
            })
            .collect();
        for d in done {
            let (r, p) = d?;
            series.push(SeriesRow::new(r.index, r.timestep, &r.analysis));
            if keep_records {
                records.push(crate::app::report::record::frame(scene, &r)?);
            }
            bar.inc(1);
            last = Some((r, p));
        }
    }
    bar.finish_and_clear();
    let (Some(plan), Some((last, last_packing))) = (plan, last) else {
        return Err(Error::Invalid(format!(
            "{}: the frame selection `{sel}` names no frame",
            scene.input.dump.display()
        )));
    };
    Ok(RunResult {
        plan,
        series,
        records,
        last,
        last_packing,
    })
}

/// Apply the scene's periodic axes to a frame.
pub(super) fn set_periodic(p: &mut Packing, periodic: [bool; 3]) {
    for (k, per) in periodic.iter().enumerate() {
        let was = p.cell.boundary[k][0] == Boundary::Periodic;
        if *per != was {
            let b = if *per {
                Boundary::Periodic
            } else {
                Boundary::Fixed
            };
            p.cell.boundary[k] = [b, b];
        }
    }
}

pub(super) fn analyse_frame(
    scene: &Scene,
    plan: &Plan,
    index: usize,
    p: &Packing,
) -> Result<FrameResult> {
    // A single `last` frame is the last one of the contact dump too; otherwise frame k of
    // the dump is frame k of the contact dump.
    let frame = (scene.input.frames != crate::io::FrameSelection::Last).then_some(index);
    let FrameContacts { source, contacts } = contacts_of(&scene.input, frame, p)?;
    let analysis = execute(plan, p, &contacts)?;
    Ok(FrameResult {
        index,
        timestep: p.timestep,
        contacts_source: source,
        contact_work: ContactWork {
            trees: contacts.trees,
            ghosts: contacts.ghosts,
            candidates: contacts.candidates,
        },
        analysis,
        contacts,
    })
}

/// A frame's contacts and where they came from.
#[derive(Debug)]
pub struct FrameContacts {
    /// `kd-tree`, or the contact dump's path.
    pub source: String,
    /// The contacts (with the engine's force on each when the contact dump has force
    /// columns).
    pub contacts: Contacts,
}

impl InputSpec {
    /// The contacts of the one frame a single-frame command reads (`--frame`): the contact
    /// dump's frame follows the dump's, its last frame for `last`.
    pub fn contacts_of_frame(&self, p: &Packing) -> Result<FrameContacts> {
        let frame = match self.frames {
            crate::io::FrameSelection::Last => None,
            crate::io::FrameSelection::Index(k) => Some(k),
            _ => Some(0),
        };
        contacts_of(self, frame, p)
    }

    /// Read the one frame a single-frame command names.
    pub fn read_frame(&self) -> Result<(usize, Packing)> {
        let read = ReadOptions {
            dim: dim_of(self.dim)?,
            default_radius: self.radius,
            keep_other_columns: true,
        };
        open_dump(self)?.read_one(self.frames, &read)
    }
}

/// Open the input's dump with the options some formats need (`columns`, `box`).
fn open_dump(input: &InputSpec) -> Result<DumpReader> {
    let src = crate::io::SourceOptions::from_flags(
        input.columns.as_deref(),
        input.box_bounds.as_deref(),
    )?;
    DumpReader::open_with(&input.dump, &src)
}

fn dim_of(d: Option<u8>) -> Result<Option<Dim>> {
    match d {
        None => Ok(None),
        Some(2) => Ok(Some(Dim::Two)),
        Some(3) => Ok(Some(Dim::Three)),
        Some(d) => Err(Error::Invalid(format!("dim = {d}: expected 2 or 3"))),
    }
}

/// The contacts of a frame: from the input's contact dump (its frame `frame`, or its last
/// frame for `None`), or searched.
pub fn contacts_of(input: &InputSpec, frame: Option<usize>, p: &Packing) -> Result<FrameContacts> {
    match &input.contacts {
        None => Ok(FrameContacts {
            source: "kd-tree".into(),
            contacts: detect(
                p,
                &DetectOptions {
                    tolerance: input.contact_tol,
                },
            )?,
        }),
        Some(path) => {
            let layout = match &input.contact_columns {
                Some(s) => LocalLayout::Spec(s.clone()),
                None => LocalLayout::Auto,
            };
            let list = read_contacts(path, frame, &layout)?;
            let pairs = list.indices(p, path)?;
            let mut c = from_list(p, &pairs)?;
            // The engines write the force on the entry's first particle; the contact's `b`
            // is the larger index, so the force on b is minus that when the first is `a`.
            c.forces = match (&list.force, &c.source) {
                (Some(f), Some(src)) => Some(
                    src.iter()
                        .zip(&c.list)
                        .map(|(&k, ct)| {
                            let s = if pairs[k].0 == ct.a { -1.0 } else { 1.0 };
                            f[k].map(|v| s * v)
                        })
                        .collect(),
                ),
                _ => None,
            };
            Ok(FrameContacts {
                source: path.display().to_string(),
                contacts: c,
            })
        }
    }
}
