//! The `granmod` command line: argument parsing and printing only; the library does the work.

use clap::{Parser, Subcommand};
use granmod::app::scene::{Format, InputSpec, Loading, Outputs, Scene};
use granmod::cell::PeriodicFlags;
use granmod::config::{AnalysisConfig, Effects, Estimates, Policies, SolverKind, Switch, Walls};
use granmod::contact::law::parse_hertz_lammps;
use granmod::estimate::fabric::LocalPolicy;
use granmod::io::{FrameSelection, write};
use granmod::volume::VolumeMethod;
use granmod::{ContactLaw, Error, EstimateKind, Solver, Tangential};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

#[derive(Parser)]
#[command(
    name = "granmod",
    version,
    about = "Micromechanics of granular packings from LAMMPS and LIGGGHTS dumps",
    after_help = EXIT_STATUS
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The exit statuses, for `--help`.
const EXIT_STATUS: &str = "Exit status: 0 done; 1 error (nothing written but complete files); \
3 input incomplete: a truncated or corrupt frame, reported with its file, line, frame and \
timestep, the complete frames before it analysed and written (--strict makes it an error); \
130 or 143 stopped by Ctrl-C or SIGTERM: no new frame started, the frames done written \
whole (a second Ctrl-C quits at once).";

/// The exit status of a run whose input was incomplete (see [`EXIT_STATUS`]).
const EXIT_INPUT_INCOMPLETE: u8 = 3;

/// How a run treats a faulty input, and following a dump that is still being written.
#[derive(clap::Args)]
struct Faults {
    /// A truncated or corrupt frame is an error and nothing is written, instead of an
    /// incomplete input whose complete frames before it are analysed (exit status 3).
    #[arg(long)]
    strict: bool,
    /// Analyse a text dump an engine is still writing, each frame as soon as it is complete
    /// (with `--frame all`), until the file has not grown for --follow-timeout seconds or
    /// Ctrl-C.
    #[arg(long)]
    follow: bool,
    /// Seconds without new data after which --follow ends.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 30.0,
        requires = "follow"
    )]
    follow_timeout: f64,
}

impl Faults {
    fn follow(&self) -> Result<Option<std::time::Duration>, Error> {
        if !self.follow {
            return Ok(None);
        }
        std::time::Duration::try_from_secs_f64(self.follow_timeout)
            .map(Some)
            .map_err(|_| {
                Error::Invalid(format!(
                    "--follow-timeout {}: expected a number of seconds, 0 or more",
                    self.follow_timeout
                ))
            })
    }
}

/// Catch SIGINT and SIGTERM for a run: the first sets the returned flag to the signal's
/// number (the runner then starts no new frame); a second one ends the process at once.
fn catch_stop_signals() -> Result<Arc<AtomicUsize>, Error> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = Arc::new(AtomicUsize::new(0));
    let flag = Arc::new(std::sync::atomic::AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        let status = 128 + sig;
        signal_hook::flag::register_conditional_shutdown(sig, status, flag.clone())
            .and_then(|_| signal_hook::flag::register(sig, flag.clone()))
            .and_then(|_| signal_hook::flag::register_usize(sig, stop.clone(), sig as usize))
            .map_err(|e| Error::Invalid(format!("catching signal {sig}: {e}")))?;
    }
    Ok(stop)
}

/// How to pick and read a frame; shared by every command that reads a dump.
#[derive(clap::Args)]
struct Input {
    /// A LAMMPS or LIGGGHTS dump: text (plain, .gz, .zst), LAMMPS binary (.bin), LIGGGHTS
    /// VTK (.vtk, .vtu, .vtp), or a file set: `run.%.dump` (one file per MPI rank) or
    /// `run.*.dump` (one file per frame; quote it from the shell).
    file: PathBuf,
    /// Which frame: first, last, or a 0-based index (`all`, `every:K` for a series).
    #[arg(long, default_value = "last")]
    frame: FrameSelection,
    /// Force the dimension (2 or 3) instead of detecting it.
    #[arg(long)]
    dim: Option<u8>,
    /// Radius for dumps that carry none (`dump atom`).
    #[arg(long)]
    radius: Option<f64>,
    /// Column names of a binary dump from before LAMMPS 2021 (e.g. id,type,x,y,z,radius).
    #[arg(long)]
    columns: Option<String>,
    /// The box of a VTK dump, "xlo xhi ylo yhi zlo zhi [xy xz yz] [pp pp pp]" (else its
    /// `_boundingBox` file, taken as periodic).
    #[arg(long = "box", value_name = "BOUNDS")]
    box_bounds: Option<String>,
}

/// Where the contacts come from and how they are read.
#[derive(clap::Args)]
struct ContactFlags {
    /// Take contacts from this `dump local` instead of searching (the same frame's timestep).
    #[arg(long, value_name = "FILE")]
    contacts_from: Option<PathBuf>,
    /// Columns of the contact dump: e.g. `id1=1,id2=2,dist=3` (1-based numbers or names);
    /// `fx,fy,fz` the force, `ftx,fty,ftz` a second part added to it (LAMMPS `pair/local fx
    /// fy fz p1 p2 p3` of a granular pair style: `fx=5,fy=6,fz=7,ftx=8,fty=9,ftz=10`).
    #[arg(long, value_name = "SPEC")]
    contact_columns: Option<String>,
    /// Pairs with |l| <= r_a + r_b + TOL are contacts (length units).
    #[arg(long, default_value_t = 0.0)]
    contact_tol: f64,
}

impl Input {
    /// The input part of a scene: the dump, its frames, and where the contacts come from.
    fn spec(&self, c: &ContactFlags) -> InputSpec {
        InputSpec {
            dump: self.file.clone(),
            frames: self.frame,
            dim: self.dim,
            radius: self.radius,
            contacts: c.contacts_from.clone(),
            contact_columns: c.contact_columns.clone(),
            contact_tol: c.contact_tol,
            columns: self.columns.clone(),
            box_bounds: self.box_bounds.clone(),
        }
    }

    fn alone(&self) -> InputSpec {
        self.spec(&ContactFlags {
            contacts_from: None,
            contact_columns: None,
            contact_tol: 0.0,
        })
    }
}

/// The contact law, from flags.
#[derive(clap::Args, Clone)]
struct Law {
    /// Linear law: normal stiffness (LAMMPS gran/hooke `Kn`).
    #[arg(long)]
    kn: Option<f64>,
    /// Linear law: tangential stiffness (LAMMPS gran/hooke `Kt`).
    #[arg(long)]
    ks: Option<f64>,
    /// Linear law: tangential stiffness as a ratio of kn.
    #[arg(long, conflicts_with = "ks")]
    ks_ratio: Option<f64>,
    /// Hertz-Mindlin from Young's modulus and Poisson ratio, per type: `E:nu[,E:nu...]`.
    #[arg(long, value_name = "E:NU,...", conflicts_with_all = ["kn", "ks", "ks_ratio"])]
    hertz: Option<granmod::contact::law::Materials>,
    /// LAMMPS gran/hertz/history constants `Kn,Kt`.
    #[arg(long, value_name = "KN,KT", value_parser = parse_hertz_lammps,
          conflicts_with_all = ["kn", "ks", "ks_ratio", "hertz"])]
    hertz_lammps: Option<ContactLaw>,
}

impl Law {
    fn law(&self) -> Result<ContactLaw, Error> {
        let law = match (&self.hertz, &self.hertz_lammps, self.kn) {
            (Some(m), _, _) => ContactLaw::HertzMindlin {
                materials: m.0.clone(),
            },
            (_, Some(law), _) => law.clone(),
            (_, _, Some(kn)) => ContactLaw::Linear {
                kn,
                ks: match (self.ks, self.ks_ratio) {
                    (Some(v), _) => Tangential::Value(v),
                    (None, Some(r)) => Tangential::Ratio(r),
                    (None, None) => return Err(Error::Invalid("--kn needs --ks or --ks-ratio".into())),
                },
            },
            _ => return Err(Error::Invalid(
                "give a contact law: --kn K --ks K (or --ks-ratio R), --hertz E:nu, or --hertz-lammps Kn,Kt".into(),
            )),
        };
        law.validate()?;
        Ok(law)
    }
}

/// The analysis flags of `analyze`: each sets one key of the scene it stands for.
#[derive(clap::Args)]
struct AnalyzeFlags {
    /// Which estimates (comma-separated; default: voigt, best-fit, piecewise, and network for
    /// packings of at most 20 000 particles).
    #[arg(long, value_delimiter = ',')]
    estimates: Option<Vec<EstimateKind>>,
    /// Linear solver of the network row.
    #[arg(long, value_enum, default_value_t = SolverKind::Direct)]
    solver: SolverKind,
    /// Relative residual of the CG solver.
    #[arg(long, default_value_t = granmod::config::DEFAULT_TOL)]
    tol: f64,
    /// Preconditioner of the CG solver: block-jacobi, or two-level (block-Jacobi smoothing
    /// and a coarse space of rigid cluster motions, whose iteration count does not grow with
    /// the packing's size).
    #[arg(long, value_enum, default_value_t = granmod::estimate::network::Preconditioner::default())]
    precond: granmod::estimate::network::Preconditioner,
    /// Leave out particle rotations in the network row (they enter only when ks > 0).
    #[arg(long)]
    no_rotations: bool,
    /// Leave out the tangential springs (ks = 0 on every contact).
    #[arg(long)]
    no_tangential: bool,
    /// Add the force-dependent terms of the engine's incremental stiffness to the network row:
    /// the normal force's geometric term, and with the engine's tangential forces (a contact
    /// dump with force columns) their geometric terms and the Hertz history term.
    #[arg(long)]
    prestress: bool,
    /// Contact arms of the rotations: proportional (|l| split by the radii), liggghts
    /// (R - δ/2) or lammps (the full radii).
    #[arg(long, value_enum, default_value = "proportional")]
    moment_arms: granmod::estimate::network::MomentArms,
    /// Periodic axes, overriding the box: one letter per axis, p (periodic) or f, e.g. ppf.
    #[arg(long, value_name = "FLAGS")]
    periodic: Option<PeriodicFlags>,
    /// Boundary of non-periodic axes in the network row (auto: walls as bodies when the box's
    /// own flags leave one axis of a 3D box non-periodic, or a wall file is given).
    #[arg(long, value_enum, default_value_t = Walls::Auto)]
    walls: Walls,
    /// The wall planes as a TOML file of [[walls]] entries (point, normal, optional kn, kt,
    /// moves), instead of the box's non-periodic faces.
    #[arg(long, value_name = "FILE")]
    wall_file: Option<PathBuf>,
    /// Accept --periodic making periodic an axis the box has non-periodic (f/s/m): contacts
    /// across that axis then join the two walls' layers.
    #[arg(long)]
    force_periodic: bool,
    /// Leave rattlers (and their contacts) out of every estimate.
    #[arg(long)]
    remove_rattlers: bool,
    /// Rattlers: fewer than K contacts after repeated removal (default: d + 1 without
    /// friction, 2 with tangential stiffness).
    #[arg(long, value_name = "K")]
    rattler_min: Option<usize>,
    /// Local fabric policy for the piece-wise estimate: pinv, exclude, or regularize:LAMBDA.
    #[arg(long, default_value = "pinv")]
    local_policy: LocalPolicy,
    /// Contacts of near-zero stiffness in best fit and piece-wise: keep, drop:FLOOR or
    /// clamp:FLOOR, FLOOR a fraction of the median kn (see docs/soft-contacts.md).
    #[arg(long, default_value = "drop:1e-3")]
    soft_contacts: granmod::estimate::soft::SoftPolicy,
    /// V from the cell or from the convex hull of the particles.
    #[arg(long, value_enum, default_value_t = VolumeMethod::Cell)]
    volume: VolumeMethod,
    /// Print the full record as JSON.
    #[arg(long)]
    json: bool,
    /// Print only the result (one line per estimate; a CSV row per frame for a series).
    #[arg(long, short)]
    quiet: bool,
    /// Write the full record (every frame) as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    json_out: Option<PathBuf>,
    /// Write the moduli of every frame and estimate as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the time series (one row per frame; .json for JSON, else CSV).
    #[arg(long, value_name = "FILE")]
    series: Option<PathBuf>,
    /// Write SVG plots into DIR.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Write per-particle fields of the last frame as VTU (ParaView).
    #[arg(long, value_name = "FILE")]
    vtu: Option<PathBuf>,
    /// Write per-particle fields of the last frame as a LAMMPS dump with extra columns (OVITO).
    #[arg(long, value_name = "FILE")]
    particles: Option<PathBuf>,
    /// Loading for the per-particle local strain.
    #[arg(long, value_enum)]
    loading: Option<Loading>,
}

impl AnalyzeFlags {
    /// The scene these flags (with the input and law flags) stand for.
    fn scene(&self, input: InputSpec, law: &Law) -> Result<Scene, Error> {
        let config = AnalysisConfig {
            law: law.law()?,
            effects: Effects {
                rotations: if self.no_rotations {
                    Switch::Off
                } else {
                    Switch::Auto
                },
                tangential: !self.no_tangential,
                prestress: self.prestress,
                moment_arms: self.moment_arms,
                periodic: self.periodic.map(|p| p.0),
                walls: self.walls,
            },
            estimates: self
                .estimates
                .as_deref()
                .map_or_else(Estimates::default, Estimates::only),
            network: Solver::from_kind_with(
                self.solver,
                self.tol,
                granmod::config::DEFAULT_MAX_ITER,
                self.precond,
            )?,
            policies: Policies {
                local_fabric: self.local_policy,
                soft_contacts: self.soft_contacts,
                remove_rattlers: self.remove_rattlers,
                rattler_min: self.rattler_min,
                volume: self.volume,
                force_periodic: self.force_periodic,
            },
            walls: match &self.wall_file {
                Some(f) => granmod::wall::file::read_wall_file(f)?,
                None => Vec::new(),
            },
        };
        let output = Outputs {
            format: match (self.json, self.quiet) {
                (true, _) => Format::Json,
                (false, true) => Format::Quiet,
                _ => Format::Table,
            },
            json: self.json_out.clone(),
            csv: self.csv.clone(),
            series: self.series.clone(),
            plots: self.plots.clone(),
            vtu: self.vtu.clone(),
            particles: self.particles.clone(),
            loading: self.loading,
            progress: true,
        };
        let scene = Scene {
            input,
            config,
            output,
        };
        scene.validate()?;
        Ok(scene)
    }
}

/// How a run shows itself besides its results.
#[derive(clap::Args)]
struct Show {
    /// Print the plan (which stages run, and why) before running.
    #[arg(long)]
    explain: bool,
    /// Print the scene that runs, as TOML, before running.
    #[arg(long)]
    print_scene: bool,
    /// Print the plan and/or the scene only; do not run.
    #[arg(long)]
    dry_run: bool,
    /// No progress bars.
    #[arg(long)]
    no_progress: bool,
}

/// Run a scene: print what `show` asks for, then the results; the exit status says whether
/// the run went to its end (see [`EXIT_STATUS`]). `scene_file` is an input no output may be.
fn run_scene(
    scene: &Scene,
    show: &Show,
    faults: &Faults,
    scene_file: Option<&std::path::Path>,
) -> Result<ExitCode, Error> {
    use granmod::app::output_guard::Named;
    use granmod::app::scene::{outputs, run};
    if show.print_scene {
        emit(&scene.to_toml()?);
    }
    if show.dry_run {
        if show.explain {
            emit(&scene.plan()?.to_string());
        }
        return Ok(ExitCode::SUCCESS);
    }
    fn explain(plan: &granmod::Plan) {
        emit(&plan.to_string());
    }
    let stop = catch_stop_signals()?;
    let opts = run::RunOptions {
        progress: !show.no_progress,
        on_plan: show.explain.then_some(explain as fn(&granmod::Plan)),
        strict: faults.strict,
        follow: faults.follow()?,
        stop: Some(stop.clone()),
        extra_inputs: scene_file
            .map(|f| vec![Named::new("scene file", f)])
            .unwrap_or_default(),
    };
    let r = match run::run(scene, opts) {
        Ok(r) => r,
        Err(e) => {
            return match stop.load(Ordering::Relaxed) {
                0 => Err(e),
                sig => {
                    eprintln!("granmod: {e}");
                    Ok(ExitCode::from(128 + sig as u8))
                }
            };
        }
    };
    for path in outputs::write_files(scene, &r)? {
        eprintln!("wrote {path}");
    }
    emit(&outputs::stdout_text(scene, &r)?);
    if let Some(ending) = outputs::ending(scene, &r) {
        eprintln!("{ending}");
    }
    Ok(match r.completion {
        run::Completion::Complete => ExitCode::SUCCESS,
        run::Completion::Interrupted { signal } => ExitCode::from(128 + signal as u8),
        run::Completion::InputIncomplete(_) => ExitCode::from(EXIT_INPUT_INCOMPLETE),
    })
}

#[derive(Subcommand)]
enum Command {
    /// The contact network: counts, overlaps, coordination, rattlers, void ratio; writes the list.
    Contacts(ContactsArgs),
    /// The elastic estimates of Liao et al. (1997): Voigt, best fit, piece-wise, the exact
    /// network response; closed forms. The flags stand for a scene (`--print-scene`).
    Analyze {
        #[command(flatten)]
        input: Input,
        #[command(flatten)]
        contacts: ContactFlags,
        #[command(flatten)]
        law: Law,
        #[command(flatten)]
        flags: Box<AnalyzeFlags>,
        #[command(flatten)]
        show: Show,
        #[command(flatten)]
        faults: Faults,
    },
    /// Run a scene file (TOML): input, law, effects, estimates, policies, outputs.
    Run {
        /// The scene.
        scene: PathBuf,
        #[command(flatten)]
        show: Show,
        #[command(flatten)]
        faults: Faults,
    },
    /// What accuracy costs in time: every estimate and CG tolerance against the exact response
    /// (the direct solve up to 20 000 particles, CG to 1e-12 beyond).
    Cost(CostArgs),
    /// Tile a periodic packing NX x NY x NZ times and write it as a dump (for large tests).
    Tile {
        #[command(flatten)]
        input: Input,
        /// Copies along a, b, c, e.g. 10x10x10 (NXxNY in 2D).
        #[arg(long)]
        reps: granmod::tile::Reps,
        /// Output dump (.gz to compress).
        #[arg(long, short)]
        out: PathBuf,
    },
    /// A first look at a dump frame: particles, dimension, cell, radii, volume fraction, void ratio.
    Info {
        #[command(flatten)]
        input: Input,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Make a jammed isotropic random packing (FIRE, harmonic, periodic cell) and write it as a
    /// dump with its protocol in OUT.json.
    Generate(Box<granmod::generate::cli::GenerateArgs>),
    /// Recompute the paper's Figs 1-6 (2D and 3D) as SVG charts and CSV tables in OUT.
    Paper(PaperArgs),
}

/// `granmod contacts`.
#[derive(clap::Args)]
struct ContactsArgs {
    #[command(flatten)]
    input: Input,
    #[command(flatten)]
    contacts: ContactFlags,
    /// Rattlers: particles left with fewer than K contacts after removing rattlers
    /// repeatedly (default d + 1, for frictionless packings; 2 suits frictional ones).
    #[arg(long, value_name = "K")]
    rattler_min: Option<usize>,
    /// Write the contacts as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the contacts as a LAMMPS `dump local` (named columns; .gz to compress).
    #[arg(long, value_name = "FILE")]
    local: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

impl ContactsArgs {
    /// Search (or read) the frame's contacts, write the lists asked for, print the summary.
    fn run(self) -> Result<(), Error> {
        let spec = self.input.spec(&self.contacts);
        guard(&spec, &[("--csv", &self.csv), ("--local", &self.local)])?;
        let (_, p) = spec.read_frame()?;
        let found = spec.contacts_of_frame(&p)?;
        let c = &found.contacts;
        if let Some(path) = &self.csv {
            write::write_file(path, |w| write::write_contacts_csv(w, &p, c))?;
        }
        if let Some(path) = &self.local {
            write::write_file(path, |w| write::write_contacts_local(w, &p, c))?;
        }
        let summary = granmod::app::report::contacts::ContactSummary::compute(
            &found.source,
            &p,
            c,
            self.rattler_min,
        )?;
        emit_result(self.json, &summary)
    }
}

/// `granmod cost`.
#[derive(clap::Args)]
struct CostArgs {
    #[command(flatten)]
    input: Input,
    #[command(flatten)]
    contacts: ContactFlags,
    #[command(flatten)]
    law: Law,
    /// Write the table as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the charts (time against error; piece-wise error against groups) as SVG + CSV
    /// into DIR.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

impl CostArgs {
    /// Time every estimate and solver setting against the exact response; print the table.
    fn run(self) -> Result<(), Error> {
        use granmod::app::cost;
        let spec = self.input.spec(&self.contacts);
        guard(&spec, &[("--csv", &self.csv)])?;
        let (_, p) = spec.read_frame()?;
        let c = spec.contacts_of_frame(&p)?.contacts;
        let opts = cost::CostOptions {
            law: self.law.law()?,
            exact_by: cost::ExactBy::for_particles(p.len()),
            ..Default::default()
        };
        let rows = cost::cost(&p, &c, &opts)?;
        for path in cost::write_files(&rows, self.csv.as_deref(), self.plots.as_deref())? {
            eprintln!("wrote {}", path.display());
        }
        if self.json {
            emit(&format!("{}\n", to_json(&rows)?));
        } else {
            emit(&cost::table(&rows));
        }
        Ok(())
    }
}

/// `granmod paper`.
#[derive(clap::Args)]
struct PaperArgs {
    /// Output folder (created).
    #[arg(long, short)]
    out: PathBuf,
    /// Random particle groups per set in Fig. 5 (the paper used 800).
    #[arg(long, default_value_t = 800)]
    groups: usize,
    /// Seed of the random groups.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Ks/Kn values per decade in the sweeps from 1e-3 to 1.
    #[arg(long, default_value_t = 4)]
    ratios_per_decade: usize,
    /// The fixtures folder (lmp_2d_disks/, lmp_hooke_history/, lmp_hooke_frictionless/).
    #[arg(long, default_value = "fixtures")]
    fixtures: PathBuf,
}

impl PaperArgs {
    /// Write the paper's figures and tables; print the files written.
    fn run(self) -> Result<(), Error> {
        let opts = granmod::app::paper::PaperOptions {
            groups: self.groups,
            seed: self.seed,
            ratios_per_decade: self.ratios_per_decade,
            fixtures: self.fixtures,
            ..Default::default()
        };
        for f in granmod::app::paper::write_all(&self.out, &opts)? {
            println!("{}", f.display());
        }
        Ok(())
    }
}

fn run(cli: Cli) -> Result<ExitCode, Error> {
    match cli.command {
        Command::Info { input, json } => {
            let (index, p) = input.alone().read_frame()?;
            let frames = (input.frame == FrameSelection::Last).then_some(index + 1);
            let file = input.file.display().to_string();
            let info = granmod::app::report::info::PackingInfo::new(&file, index, frames, &p);
            emit_result(json, &info)?;
        }
        Command::Contacts(args) => args.run()?,
        Command::Analyze {
            input,
            contacts,
            law,
            flags,
            show,
            faults,
        } => {
            return run_scene(
                &flags.scene(input.spec(&contacts), &law)?,
                &show,
                &faults,
                None,
            );
        }
        Command::Run {
            scene,
            show,
            faults,
        } => return run_scene(&Scene::read(&scene)?, &show, &faults, Some(&scene)),
        Command::Cost(args) => args.run()?,
        Command::Tile { input, reps, out } => {
            guard(&input.alone(), &[("--out", &Some(out.clone()))])?;
            let (_, p) = input.alone().read_frame()?;
            let t = granmod::tile::tile(&p, reps.for_dim(p.dim())?)?;
            write::write_file(&out, |w| write::write_dump(w, &t, &[]))?;
            eprintln!("wrote {} particles to {}", t.len(), out.display());
        }
        Command::Generate(args) => emit(&granmod::generate::cli::run(&args)?),
        Command::Paper(args) => args.run()?,
    }
    Ok(ExitCode::SUCCESS)
}

/// Refuse, before any work, outputs that name an input's file or each other.
fn guard(input: &InputSpec, outputs: &[(&str, &Option<PathBuf>)]) -> Result<(), Error> {
    use granmod::app::output_guard::{Named, check, input_files};
    let outs: Vec<Named> = outputs
        .iter()
        .filter_map(|(role, p)| p.as_deref().map(|p| Named::new(*role, p)))
        .collect();
    check(&input_files(input), &outs)
}

/// Print to standard output; a closed pipe (`granmod ... | head`) ends the program quietly.
fn emit(s: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(s.as_bytes()).and_then(|_| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("granmod: error: writing to standard output: {e}");
        std::process::exit(1);
    }
}

/// Print a result as JSON or as its table.
fn emit_result<T: serde::Serialize + std::fmt::Display>(json: bool, v: &T) -> Result<(), Error> {
    if json {
        emit(&format!("{}\n", to_json(v)?));
    } else {
        emit(&v.to_string());
    }
    Ok(())
}

fn to_json<T: serde::Serialize>(v: &T) -> Result<String, Error> {
    serde_json::to_string_pretty(v).map_err(|e| Error::Invalid(format!("JSON: {e}")))
}

/// Large blocks on huge pages (see `granmod::app::memory`).
#[global_allocator]
static HEAP: granmod::app::memory::HugePageHeap = granmod::app::memory::HugePageHeap;

fn main() -> ExitCode {
    granmod::app::memory::reuse_freed_memory();
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("granmod: error: {e}");
            let mut src = std::error::Error::source(&e);
            while let Some(s) = src {
                eprintln!("  caused by: {s}");
                src = s.source();
            }
            ExitCode::FAILURE
        }
    }
}
