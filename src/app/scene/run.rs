//! The runner: reads the frames a scene selects (streamed; the frames of a time series are
//! analysed in parallel, a few at a time, with the results kept in frame order), plans the run
//! once from the first frame, has the executor run that plan's stages on each frame, and keeps
//! what the outputs need: one summary row per frame (written to the series file as soon as it
//! and the rows before it are done), the full record of each frame when JSON is asked for,
//! and the last frame in full for the per-particle fields.
//!
//! Faults lose nothing done: a stop (Ctrl-C, SIGTERM) starts no new frame, finishes the frames
//! under way and ends the run with the frames done; a truncated or corrupt frame ends it with
//! the complete frames before it ([`Completion`]).

use super::ordered::ordered;
use super::series_stream::SeriesStream;
use super::{InputSpec, Scene};
use crate::analysis::{AnalysisResult, execute};
use crate::app::output_guard::Named;
use crate::app::report::series::SeriesRow;
use crate::cell::{Boundary, Dim};
use crate::contact::{Contacts, DetectOptions, detect, from_list};
use crate::error::{Error, Result};
use crate::io::{DumpReader, LocalLayout, ReadOptions, read_contacts};
use crate::packing::Packing;
use crate::plan::{DataShape, Plan};
use serde::Serialize;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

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
    /// How the run ended.
    pub completion: Completion,
    /// The series file, already written (streamed during the run).
    pub series_file: Option<std::path::PathBuf>,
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

/// Options of the runner that are not part of the scene (how it reports on itself, how it
/// treats faults of its input, and what it follows).
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Show progress bars (they are drawn only on a terminal).
    pub progress: bool,
    /// Called once with the plan, as soon as the first frame has been read (before any
    /// analysis): `--explain` prints it from here rather than reading that frame twice.
    pub on_plan: Option<fn(&Plan)>,
    /// A truncated or corrupt frame is an error (no output), instead of an incomplete input
    /// whose complete frames before it are analysed and written.
    pub strict: bool,
    /// Follow a dump that is still being written: wait for new frames until the file has not
    /// grown for this long (text dumps only).
    pub follow: Option<std::time::Duration>,
    /// Set (to the signal's number) when the run should stop: no new frame is started, the
    /// frames under way are finished and written, and the run ends [`Completion::Interrupted`].
    pub stop: Option<Arc<AtomicUsize>>,
    /// Inputs of the run besides the scene's own (the scene file), which no output may be.
    pub extra_inputs: Vec<Named>,
}

/// How a run ended, when it produced results.
#[derive(Debug)]
pub enum Completion {
    /// Every selected frame was analysed.
    Complete,
    /// A stop was asked for (Ctrl-C, SIGTERM): the frames before it were analysed.
    Interrupted {
        /// The signal's number.
        signal: usize,
    },
    /// The input has a truncated or corrupt frame: the complete frames before it were analysed
    /// (not with [`RunOptions::strict`], where this is an error).
    InputIncomplete(Error),
}

/// Run a scene.
pub fn run(scene: &Scene, ro: RunOptions) -> Result<RunResult> {
    scene.validate()?;
    crate::app::output_guard::check_scene(scene, &ro.extra_inputs)?;
    let read = scene.read_options()?;
    let reader = open_reader(&scene.input, &ro)?;
    let sel = scene.input.frames;
    let threads = rayon::current_num_threads().max(1);
    let bar = progress_bar(scene, &ro);
    let mut frames: Box<dyn Iterator<Item = Result<(usize, Packing)>>> = if sel.is_series() {
        Box::new(reader.packings(sel, read))
    } else {
        Box::new(std::iter::once(reader.read_one(sel, &read)))
    };
    let mut out = Collected::new(scene)?;
    let plan = std::sync::OnceLock::new();
    let mut read_error = None;
    let mut items = frames.by_ref().map_while(|f| match f {
        Ok((index, p)) => {
            let plan = plan.get_or_init(|| {
                let made = scene.plan_for(&DataShape::of(&p));
                if let Some(report) = ro.on_plan {
                    report(&made);
                }
                made
            });
            Some((index, p, plan))
        }
        Err(e) => {
            read_error = Some(e);
            None
        }
    });
    let stopped = || {
        ro.stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed) != 0)
    };
    let work = |(index, mut p, plan): (usize, Packing, &Plan)| {
        crate::wall::checks::forced_periodic(
            &p.cell,
            plan.periodic,
            plan.config.policies.force_periodic,
        )?;
        set_periodic(&mut p, plan.periodic);
        analyse_frame(scene, plan, index, &p).map(|r| (r, p))
    };
    ordered(&mut items, threads, &stopped, &work, &mut |done| {
        bar.inc(1);
        out.take(scene, done)
    });
    drop(items);
    bar.finish_and_clear();
    let signal = ro.stop.as_ref().map_or(0, |s| s.load(Ordering::Relaxed));
    out.finish(scene, plan.into_inner(), read_error, signal, ro.strict)
}

/// The progress display: a frame counter for a series; a spinner for one frame (a large read,
/// a network solve). Silent for --quiet and file-only runs (and, in `progress`, when stderr
/// is no terminal).
fn progress_bar(scene: &Scene, ro: &RunOptions) -> indicatif::ProgressBar {
    let show = ro.progress
        && scene.output.progress
        && matches!(
            scene.output.format,
            super::Format::Table | super::Format::Json
        );
    if scene.input.frames.is_series() {
        crate::app::progress::frames(show)
    } else {
        crate::app::progress::spinner(
            show,
            &format!("reading and analysing {}", scene.input.dump.display()),
        )
    }
}

/// Open the scene's dump, following it when asked (text dumps only).
fn open_reader(input: &InputSpec, ro: &RunOptions) -> Result<DumpReader> {
    let Some(timeout) = ro.follow else {
        return open_dump(input);
    };
    let path = &input.dump;
    if crate::io::source::detect(path)? != crate::io::DumpFormat::Text {
        return Err(Error::Invalid(format!(
            "--follow reads text dumps (plain, .gz, .zst) as they grow; {} is not one",
            path.display()
        )));
    }
    let f = crate::io::follow::FollowReader::open(path, timeout, ro.stop.clone())?;
    DumpReader::from_reader(std::io::BufReader::with_capacity(1 << 20, f), path)
}

/// What the frames of a run leave, gathered in frame order as they complete.
struct Collected {
    series: Vec<SeriesRow>,
    stream: SeriesStream,
    records: Vec<serde_json::Value>,
    keep_records: bool,
    last: Option<(FrameResult, Packing)>,
    error: Option<Error>,
}

impl Collected {
    fn new(scene: &Scene) -> Result<Collected> {
        Ok(Collected {
            series: Vec::new(),
            stream: SeriesStream::create(scene.output.series.as_deref())?,
            records: Vec::new(),
            keep_records: scene.output.json.is_some() || scene.output.format == super::Format::Json,
            last: None,
            error: None,
        })
    }

    /// Keep one analysed frame (its row is written at once); `false` after an error.
    fn take(&mut self, scene: &Scene, done: Result<(FrameResult, Packing)>) -> bool {
        if self.error.is_some() {
            return false;
        }
        let kept = done.and_then(|(r, p)| {
            let row = SeriesRow::new(r.index, r.timestep, &r.analysis);
            self.stream.push(&row)?;
            self.series.push(row);
            if self.keep_records {
                self.records
                    .push(crate::app::report::record::frame(scene, &r)?);
            }
            self.last = Some((r, p));
            Ok(())
        });
        match kept {
            Ok(()) => true,
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }

    /// The run's result: an error (the series' temporary file removed), or the frames done
    /// with how the run ended (the series file put in place).
    fn finish(
        self,
        scene: &Scene,
        plan: Option<Plan>,
        read_error: Option<Error>,
        signal: usize,
        strict: bool,
    ) -> Result<RunResult> {
        if let Some(e) = self.error {
            return Err(e);
        }
        // A followed file ends where the stop found it, possibly inside a frame: the stop
        // is then why the run ended.
        let completion = match read_error {
            Some(e) if !e.is_input_content() => return Err(e),
            _ if signal != 0 && self.last.is_some() => Completion::Interrupted { signal },
            Some(e) if strict || self.last.is_none() => return Err(e),
            Some(e) => Completion::InputIncomplete(e),
            None if signal != 0 => Completion::Interrupted { signal },
            None => Completion::Complete,
        };
        let (Some(plan), Some((last, last_packing))) = (plan, self.last) else {
            let why = if signal != 0 {
                format!("stopped by signal {signal} before any frame was analysed")
            } else {
                format!(
                    "the frame selection `{}` names no frame",
                    scene.input.frames
                )
            };
            return Err(Error::Invalid(format!(
                "{}: {why}",
                scene.input.dump.display()
            )));
        };
        let series_file = self.stream.finish(&self.series)?;
        Ok(RunResult {
            plan,
            series: self.series,
            records: self.records,
            last,
            last_packing,
            completion,
            series_file,
        })
    }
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
                            let s = if pairs[k].0 == ct.a() { -1.0 } else { 1.0 };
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
