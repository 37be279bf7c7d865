//! The `granmod` command line: argument parsing and printing only; the library does the work.

use clap::{Parser, Subcommand};
use granmod::contact::law::Tangential;
use granmod::io::{DumpReader, FrameSelection, ReadOptions, write};
use granmod::report::info::PackingInfo;
use granmod::scene::{
    Effects, Estimates, Format, InputSpec, LawSpec, Loading, NetworkSpec, Outputs, Policies, Scene,
    SolverKind, Switch, VolumeSpec, Walls,
};
use granmod::{Dim, Error};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "granmod",
    version,
    about = "Micromechanics of granular packings from LAMMPS and LIGGGHTS dumps"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How to pick and read a frame; shared by every command that reads a dump.
#[derive(clap::Args)]
struct Input {
    /// A LAMMPS or LIGGGHTS text dump (`dump atom` / `dump custom`), plain or .gz.
    file: PathBuf,
    /// Which frame: first, last, or a 0-based index.
    #[arg(long, default_value = "last")]
    frame: String,
    /// Force the dimension (2 or 3) instead of detecting it.
    #[arg(long)]
    dim: Option<u8>,
    /// Radius for dumps that carry none (`dump atom`).
    #[arg(long)]
    radius: Option<f64>,
}

impl Input {
    fn read(&self) -> Result<(usize, granmod::Packing), Error> {
        let sel: FrameSelection = self.frame.parse()?;
        DumpReader::open(&self.file)?.read_one(sel, &self.options()?)
    }

    fn options(&self) -> Result<ReadOptions, Error> {
        let dim = match self.dim {
            None => None,
            Some(2) => Some(Dim::Two),
            Some(3) => Some(Dim::Three),
            Some(d) => return Err(Error::Invalid(format!("--dim {d}: expected 2 or 3"))),
        };
        Ok(ReadOptions {
            dim,
            default_radius: self.radius,
            keep_other_columns: true,
        })
    }
}

/// Where the contacts come from and how they are read.
#[derive(clap::Args)]
struct Network {
    /// Take contacts from this `dump local` instead of searching (the same frame's timestep).
    #[arg(long, value_name = "FILE")]
    contacts_from: Option<PathBuf>,
    /// Columns of the contact dump: e.g. `id1=1,id2=2,dist=3` (1-based numbers or names).
    #[arg(long, value_name = "SPEC")]
    contact_columns: Option<String>,
    /// Pairs with |l| <= r_a + r_b + TOL are contacts (length units).
    #[arg(long, default_value_t = 0.0)]
    contact_tol: f64,
}

impl Network {
    /// The input part of a scene: the dump, its frames, and where the contacts come from.
    fn spec(&self, input: &Input) -> Result<InputSpec, Error> {
        Ok(InputSpec {
            dump: input.file.clone(),
            frames: input.frame.parse()?,
            dim: input.dim,
            radius: input.radius,
            contacts: self.contacts_from.clone(),
            contact_columns: self.contact_columns.clone(),
            contact_tol: self.contact_tol,
        })
    }

    fn contacts(
        &self,
        input: &Input,
        p: &granmod::Packing,
    ) -> Result<granmod::scene::run::FrameContacts, Error> {
        let spec = self.spec(input)?;
        // The contact dump's frame follows --frame: its last frame for `last`.
        let frame = match spec.frames {
            granmod::io::FrameSelection::Last => None,
            granmod::io::FrameSelection::Index(k) => Some(k),
            _ => Some(0),
        };
        granmod::scene::run::contacts_of(&spec, frame, p)
    }
}

/// The analysis flags of `analyze`: each sets one key of the scene it stands for.
#[derive(clap::Args)]
struct AnalyzeFlags {
    /// Which estimates: voigt,best-fit,piecewise,piecewise-energy,network (default: the
    /// first three, and network for packings of at most 20 000 particles).
    #[arg(long)]
    estimates: Option<String>,
    /// Linear solver of the network row: direct or cg.
    #[arg(long, default_value = "direct")]
    solver: String,
    /// Relative residual of the CG solver.
    #[arg(long, default_value_t = 1e-10)]
    tol: f64,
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
    periodic: Option<String>,
    /// Boundary of non-periodic axes in the network row: affine (rigid walls) or free.
    #[arg(long, default_value = "affine")]
    walls: String,
    /// Leave rattlers (and their contacts) out of every estimate.
    #[arg(long)]
    remove_rattlers: bool,
    /// Rattlers: fewer than K contacts after repeated removal (default: d + 1 without
    /// friction, 2 with tangential stiffness).
    #[arg(long, value_name = "K")]
    rattler_min: Option<usize>,
    /// Local fabric policy for the piece-wise estimate: pinv, exclude, or regularize:LAMBDA.
    #[arg(long, default_value = "pinv")]
    local_policy: String,
    /// V from the cell or from the convex hull of the particles: cell or convex-hull.
    #[arg(long, default_value = "cell")]
    volume: String,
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
    /// Loading for the per-particle local strain: isotropic, uniaxial or shear-xy.
    #[arg(long)]
    loading: Option<String>,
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

fn choice<T: Copy>(flag: &str, value: &str, options: &[(&str, T)]) -> Result<T, Error> {
    options
        .iter()
        .find(|(name, _)| *name == value)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
            Error::Invalid(format!("--{flag} {value}: expected {}", names.join(", ")))
        })
}

fn periodic_flags(f: &str) -> Result<[bool; 3], Error> {
    let bad = || {
        Error::Invalid(format!(
            "--periodic {f}: expected one letter p or f per axis, e.g. ppf"
        ))
    };
    let chars: Vec<char> = f.chars().collect();
    if !(2..=3).contains(&chars.len()) {
        return Err(bad());
    }
    let mut p = [false; 3];
    for (k, c) in chars.iter().enumerate() {
        p[k] = match c {
            'p' => true,
            'f' => false,
            _ => return Err(bad()),
        };
    }
    Ok(p)
}

impl AnalyzeFlags {
    /// The scene these flags (with the input, contact and law flags) stand for.
    fn scene(&self, input: &Input, network: &Network, law: &Law) -> Result<Scene, Error> {
        let estimates = match &self.estimates {
            Some(s) => Estimates::from_set(s.parse()?),
            None => Estimates::default(),
        };
        let loading = match self.loading.as_deref() {
            None => None,
            Some(s) => Some(choice(
                "loading",
                s,
                &[
                    ("isotropic", Loading::Isotropic),
                    ("uniaxial", Loading::Uniaxial),
                    ("shear-xy", Loading::ShearXy),
                ],
            )?),
        };
        let scene = Scene {
            input: network.spec(input)?,
            law: law.spec()?,
            effects: Effects {
                rotations: if self.no_rotations {
                    Switch::Off
                } else {
                    Switch::Auto
                },
                tangential: !self.no_tangential,
                prestress: self.prestress,
                moment_arms: self.moment_arms,
                periodic: self.periodic.as_deref().map(periodic_flags).transpose()?,
                walls: choice(
                    "walls",
                    &self.walls,
                    &[("affine", Walls::Affine), ("free", Walls::Free)],
                )?,
            },
            estimates,
            network: NetworkSpec {
                solver: choice(
                    "solver",
                    &self.solver,
                    &[("direct", SolverKind::Direct), ("cg", SolverKind::Cg)],
                )?,
                tol: self.tol,
                ..NetworkSpec::default()
            },
            policies: Policies {
                local_fabric: self
                    .local_policy
                    .parse()
                    .map_err(|e| Error::Invalid(format!("--local-policy: {e}")))?,
                remove_rattlers: self.remove_rattlers,
                rattler_min: self.rattler_min,
                volume: choice(
                    "volume",
                    &self.volume,
                    &[
                        ("cell", VolumeSpec::Cell),
                        ("convex-hull", VolumeSpec::ConvexHull),
                    ],
                )?,
            },
            output: Outputs {
                format: if self.json {
                    Format::Json
                } else if self.quiet {
                    Format::Quiet
                } else {
                    Format::Table
                },
                json: self.json_out.clone(),
                csv: self.csv.clone(),
                series: self.series.clone(),
                plots: self.plots.clone(),
                vtu: self.vtu.clone(),
                particles: self.particles.clone(),
                loading,
                progress: true,
            },
        };
        // What can be checked without the data (the law, the solver settings) is checked now.
        scene.analysis_options()?;
        Ok(scene)
    }
}

/// Run a scene: print what `show` asks for, then the results.
fn run_scene(scene: &Scene, show: &Show) -> Result<(), Error> {
    if show.print_scene {
        emit(&scene.to_toml()?);
    }
    if show.dry_run {
        if show.explain {
            emit(&scene.plan()?.to_string());
        }
        return Ok(());
    }
    fn explain(plan: &granmod::scene::Plan) {
        emit(&plan.to_string());
    }
    let opts = granmod::scene::run::RunOptions {
        progress: !show.no_progress,
        on_plan: show.explain.then_some(explain as fn(&granmod::scene::Plan)),
    };
    let r = granmod::scene::run::run(scene, opts)?;
    for path in granmod::scene::outputs::write_files(scene, &r)? {
        eprintln!("wrote {path}");
    }
    emit(&granmod::scene::outputs::stdout_text(scene, &r)?);
    Ok(())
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
    hertz: Option<String>,
    /// LAMMPS gran/hertz/history constants `Kn,Kt`.
    #[arg(long, value_name = "KN,KT", conflicts_with_all = ["kn", "ks", "ks_ratio", "hertz"])]
    hertz_lammps: Option<String>,
}

impl Law {
    /// The scene's law for these flags.
    fn spec(&self) -> Result<LawSpec, Error> {
        let num = |s: &str, what: &str| -> Result<f64, Error> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| Error::Invalid(format!("{what}: `{s}` is not a number")))
        };
        let spec = if let Some(spec) = &self.hertz {
            let mut materials = Vec::new();
            for part in spec.split(',') {
                let (e, nu) = part
                    .split_once(':')
                    .ok_or_else(|| Error::Invalid(format!("--hertz `{part}`: expected E:nu")))?;
                materials.push(granmod::contact::law::Material {
                    youngs_modulus: num(e, "--hertz E")?,
                    poisson_ratio: num(nu, "--hertz nu")?,
                });
            }
            LawSpec::hertz_mindlin(materials)
        } else if let Some(spec) = &self.hertz_lammps {
            let (kn, kt) = spec.split_once(',').ok_or_else(|| {
                Error::Invalid(format!("--hertz-lammps `{spec}`: expected Kn,Kt"))
            })?;
            LawSpec::hertz_lammps(num(kn, "--hertz-lammps Kn")?, num(kt, "--hertz-lammps Kt")?)
        } else if let Some(kn) = self.kn {
            let ks = match (self.ks, self.ks_ratio) {
                (Some(v), _) => Tangential::Value(v),
                (None, Some(r)) => Tangential::Ratio(r),
                (None, None) => {
                    return Err(Error::Invalid("--kn needs --ks or --ks-ratio".into()));
                }
            };
            LawSpec::linear(kn, ks)
        } else {
            return Err(Error::Invalid(
                "give a contact law: --kn K --ks K (or --ks-ratio R), --hertz E:nu, or --hertz-lammps Kn,Kt".into(),
            ));
        };
        spec.law()?;
        Ok(spec)
    }

    fn law(&self) -> Result<granmod::contact::ContactLaw, Error> {
        self.spec()?.law()
    }
}

#[derive(Subcommand)]
enum Command {
    /// The contact network: counts, overlaps, coordination, rattlers, void ratio; writes the list.
    Contacts {
        #[command(flatten)]
        input: Input,
        #[command(flatten)]
        network: Network,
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
    },
    /// The elastic estimates of Liao et al. (1997): Voigt, best fit, piece-wise, the exact
    /// network response; closed forms. The flags stand for a scene (`--print-scene`).
    Analyze {
        #[command(flatten)]
        input: Input,
        #[command(flatten)]
        network: Network,
        #[command(flatten)]
        law: Law,
        #[command(flatten)]
        flags: Box<AnalyzeFlags>,
        #[command(flatten)]
        show: Show,
    },
    /// Run a scene file (TOML): input, law, effects, estimates, policies, outputs.
    Run {
        /// The scene.
        scene: PathBuf,
        #[command(flatten)]
        show: Show,
    },
    /// What accuracy costs in time: every estimate and CG tolerance against the exact response.
    Cost {
        #[command(flatten)]
        input: Input,
        #[command(flatten)]
        network: Network,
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
    },
    /// Tile a periodic packing NX x NY x NZ times and write it as a dump (for large tests).
    Tile {
        #[command(flatten)]
        input: Input,
        /// Copies along a, b, c, e.g. 10x10x10 (NXxNY in 2D).
        #[arg(long)]
        reps: String,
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
    /// Recompute the paper's Figs 1-6 (2D and 3D) as SVG charts and CSV tables in OUT.
    Paper {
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
    },
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Info { input, json } => {
            let (index, p) = input.read()?;
            let frames = (input.frame == "last").then_some(index + 1);
            let info = PackingInfo::new(&input.file.display().to_string(), index, frames, &p);
            emit_result(json, &info)?;
        }
        Command::Contacts {
            input,
            network,
            rattler_min,
            csv,
            local,
            json,
        } => {
            let (_, p) = input.read()?;
            let found = network.contacts(&input, &p)?;
            let (source, c) = (found.source, found.contacts);
            use granmod::contact::{Coordination, RattlerCriterion};
            // Without a law the friction is unknown: show the frictionless criterion (d + 1)
            // and the frictional one (2) unless the user chose.
            let frictionless = RattlerCriterion::Iterative(p.dim().n() + 1);
            let z = Coordination::new(
                &c,
                rattler_min.map_or(frictionless, RattlerCriterion::Iterative),
            );
            let v = granmod::volume::volumes(&p, granmod::volume::VolumeMethod::Cell)?;
            let mut summary =
                granmod::report::contacts::ContactSummary::new(&source, &p, &c, &z, &v);
            if rattler_min.is_none() {
                let alt = Coordination::new(&c, RattlerCriterion::Iterative(2));
                summary.alternative =
                    Some((alt.criterion, alt.rattlers, alt.mean_without_rattlers));
            }
            if let Some(path) = &csv {
                write::write_file(path, |w| write::write_contacts_csv(w, &p, &c))?;
            }
            if let Some(path) = &local {
                write::write_file(path, |w| write::write_contacts_local(w, &p, &c))?;
            }
            emit_result(json, &summary)?;
        }
        Command::Analyze {
            input,
            network,
            law,
            flags,
            show,
        } => run_scene(&flags.scene(&input, &network, &law)?, &show)?,
        Command::Run { scene, show } => run_scene(&Scene::read(&scene)?, &show)?,
        Command::Cost {
            input,
            network,
            law,
            csv,
            plots,
            json,
        } => {
            let (_, p) = input.read()?;
            let c = network.contacts(&input, &p)?.contacts;
            let opts = granmod::cost::CostOptions {
                law: law.law()?,
                ..Default::default()
            };
            let rows = granmod::cost::cost(&p, &c, &opts)?;
            if let Some(path) = &csv {
                write::write_file(path, |w| {
                    std::io::Write::write_all(w, granmod::cost::csv(&rows).as_bytes())
                })?;
            }
            if let Some(dir) = &plots {
                let [time_error, groups] = granmod::cost::charts(&rows);
                for (name, chart) in [("cost_time_error", time_error), ("cost_groups", groups)] {
                    for path in granmod::report::plots::write(dir, name, &chart)? {
                        eprintln!("wrote {}", path.display());
                    }
                }
            }
            if json {
                emit(&format!("{}\n", to_json(&rows)?));
            } else {
                emit(&granmod::cost::table(&rows));
            }
        }
        Command::Tile { input, reps, out } => {
            let (_, p) = input.read()?;
            let bad = || {
                Error::Invalid(format!(
                    "--reps {reps}: expected NXxNYxNZ such as 4x4x4 (NXxNY in 2D)"
                ))
            };
            let mut r = [1usize; 3];
            let parts: Vec<&str> = reps.split('x').collect();
            if parts.len() != p.dim().n() {
                return Err(bad());
            }
            for (k, s) in parts.iter().enumerate() {
                r[k] = s.parse().map_err(|_| bad())?;
            }
            let t = granmod::tile::tile(&p, r)?;
            write::write_file(&out, |w| write::write_dump(w, &t, &[]))?;
            eprintln!("wrote {} particles to {}", t.len(), out.display());
        }
        Command::Paper {
            out,
            groups,
            seed,
            ratios_per_decade,
            fixtures,
        } => {
            let opts = granmod::paper::PaperOptions {
                groups,
                seed,
                ratios_per_decade,
                fixtures,
                ..Default::default()
            };
            for f in granmod::paper::write_all(&out, &opts)? {
                println!("{}", f.display());
            }
        }
    }
    Ok(())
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

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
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
