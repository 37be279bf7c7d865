//! The `granmod` command line: argument parsing and printing only; the library does the work.

use clap::{Parser, Subcommand};
use granmod::io::{DumpReader, FrameSelection, ReadOptions, write};
use granmod::report::info::PackingInfo;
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

/// Contacts, where they came from, and the engine's forces aligned with them (when the
/// contact dump has force columns).
type ContactsWithForces = (String, granmod::contact::Contacts, Option<Vec<[f64; 3]>>);

impl Network {
    fn contacts(&self, p: &granmod::Packing) -> Result<ContactsWithForces, Error> {
        match &self.contacts_from {
            None => Ok((
                "kd-tree".into(),
                granmod::contact::detect(
                    p,
                    &granmod::contact::DetectOptions {
                        tolerance: self.contact_tol,
                    },
                )?,
                None,
            )),
            Some(path) => {
                let layout = match &self.contact_columns {
                    Some(s) => granmod::io::LocalLayout::Spec(s.clone()),
                    None => granmod::io::LocalLayout::Auto,
                };
                let list = granmod::io::read_contacts(path, None, &layout)?;
                let pairs = list.indices(p, path)?;
                let c = granmod::contact::from_list(p, &pairs)?;
                let forces = match (&list.force, &c.source) {
                    (Some(f), Some(src)) => Some(src.iter().map(|&k| f[k]).collect()),
                    _ => None,
                };
                Ok((path.display().to_string(), c, forces))
            }
        }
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
    hertz: Option<String>,
    /// LAMMPS gran/hertz/history constants `Kn,Kt`.
    #[arg(long, value_name = "KN,KT", conflicts_with_all = ["kn", "ks", "ks_ratio", "hertz"])]
    hertz_lammps: Option<String>,
}

impl Law {
    fn law(&self) -> Result<granmod::contact::ContactLaw, Error> {
        use granmod::contact::ContactLaw;
        use granmod::contact::law::{Material, Tangential};
        let num = |s: &str, what: &str| -> Result<f64, Error> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| Error::Invalid(format!("{what}: `{s}` is not a number")))
        };
        let law = if let Some(spec) = &self.hertz {
            let mut materials = Vec::new();
            for part in spec.split(',') {
                let (e, nu) = part
                    .split_once(':')
                    .ok_or_else(|| Error::Invalid(format!("--hertz `{part}`: expected E:nu")))?;
                materials.push(Material {
                    youngs_modulus: num(e, "--hertz E")?,
                    poisson_ratio: num(nu, "--hertz nu")?,
                });
            }
            ContactLaw::HertzMindlin { materials }
        } else if let Some(spec) = &self.hertz_lammps {
            let (kn, kt) = spec.split_once(',').ok_or_else(|| {
                Error::Invalid(format!("--hertz-lammps `{spec}`: expected Kn,Kt"))
            })?;
            ContactLaw::HertzLammps {
                kn: num(kn, "--hertz-lammps Kn")?,
                kt: num(kt, "--hertz-lammps Kt")?,
            }
        } else if let Some(kn) = self.kn {
            let ks = match (self.ks, self.ks_ratio) {
                (Some(v), _) => Tangential::Value(v),
                (None, Some(r)) => Tangential::Ratio(r),
                (None, None) => {
                    return Err(Error::Invalid("--kn needs --ks or --ks-ratio".into()));
                }
            };
            ContactLaw::Linear { kn, ks }
        } else {
            return Err(Error::Invalid(
                "give a contact law: --kn K --ks K (or --ks-ratio R), --hertz E:nu, or --hertz-lammps Kn,Kt".into(),
            ));
        };
        law.validate()?;
        Ok(law)
    }
}

fn describe_law(law: &granmod::contact::ContactLaw) -> String {
    use granmod::contact::ContactLaw;
    use granmod::contact::law::Tangential;
    match law {
        ContactLaw::Linear {
            kn,
            ks: Tangential::Value(ks),
        } => format!("linear, kn = {kn:e}, ks = {ks:e} (ks/kn = {:.4})", ks / kn),
        ContactLaw::Linear {
            kn,
            ks: Tangential::Ratio(r),
        } => format!("linear, kn = {kn:e}, ks = {r} kn"),
        ContactLaw::HertzLammps { kn, kt } => format!(
            "Hertz (LAMMPS gran/hertz/history Kn = {kn:e}, Kt = {kt:e}), tangent stiffness at the current overlap"
        ),
        ContactLaw::HertzMindlin { materials } => format!(
            "Hertz-Mindlin tangent stiffness, {}",
            materials
                .iter()
                .enumerate()
                .map(|(k, m)| format!(
                    "type {}: E = {:e}, nu = {}",
                    k + 1,
                    m.youngs_modulus,
                    m.poisson_ratio
                ))
                .collect::<Vec<_>>()
                .join("; ")
        ),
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
    /// The elastic estimates of Liao et al. (1997): Voigt, best fit, piece-wise; closed forms.
    Analyze {
        #[command(flatten)]
        input: Input,
        #[command(flatten)]
        network: Network,
        #[command(flatten)]
        law: Law,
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
        /// Add the geometric stiffness of the contact forces (from the overlaps) to the network row.
        #[arg(long)]
        prestress: bool,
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
        /// Print the full record as JSON.
        #[arg(long)]
        json: bool,
        /// Print only the result (one line per estimate, or the JSON).
        #[arg(long, short)]
        quiet: bool,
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
            let (source, c, _) = network.contacts(&p)?;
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
            estimates,
            local_policy,
            remove_rattlers,
            rattler_min,
            solver,
            tol,
            no_rotations,
            prestress,
            json,
            quiet,
        } => {
            use granmod::estimate::network::{NetworkOptions, Solver};
            let solver = match solver.as_str() {
                "direct" => Solver::Direct,
                "cg" if tol > 0.0 && tol < 1.0 => Solver::Cg {
                    tol,
                    max_iter: 100_000,
                },
                "cg" => return Err(Error::Invalid(format!("--tol {tol}: expected 0 < tol < 1"))),
                s => {
                    return Err(Error::Invalid(format!(
                        "--solver {s}: expected direct or cg"
                    )));
                }
            };
            use granmod::estimate::fabric::LocalPolicy;
            let law = law.law()?;
            let local_policy = match local_policy.as_str() {
                "pinv" | "pseudo-inverse" => LocalPolicy::PseudoInverse,
                "exclude" => LocalPolicy::Exclude,
                s => match s.strip_prefix("regularize:").map(str::parse::<f64>) {
                    Some(Ok(l)) if l > 0.0 && l.is_finite() => LocalPolicy::Regularize(l),
                    _ => {
                        return Err(Error::Invalid(format!(
                            "--local-policy {s}: expected pinv, exclude or regularize:LAMBDA with LAMBDA > 0"
                        )));
                    }
                },
            };
            let (index, p) = input.read()?;
            let (source, c, forces) = network.contacts(&p)?;
            let opts = granmod::analysis::AnalysisOptions {
                contact_forces: forces,
                law: law.clone(),
                estimates: match &estimates {
                    Some(s) => s.parse()?,
                    None => Default::default(),
                },
                local_policy,
                volume: granmod::volume::VolumeMethod::Cell,
                remove_rattlers,
                rattler_min,
                network: NetworkOptions {
                    rotations: !no_rotations,
                    solver,
                },
                prestress,
            };
            let a = granmod::analysis::analyze(&p, &c, &opts)?;
            if json {
                let input = serde_json::json!({
                    "file": input.file.display().to_string(),
                    "frame": index,
                    "timestep": p.timestep,
                    "contacts_from": source,
                });
                let law = serde_json::to_value(&law).map_err(|e| Error::Invalid(e.to_string()))?;
                println!(
                    "{}",
                    to_json(&granmod::report::analysis::to_json(&a, input, law))?
                );
            } else if quiet {
                emit(&granmod::report::analysis::quiet(&a));
            } else {
                let header = format!(
                    "granmod analyze {} (frame {index}, timestep {}; contacts: {source})",
                    input.file.display(),
                    p.timestep
                );
                print!(
                    "{}",
                    granmod::report::analysis::table(&a, &header, &describe_law(&law))
                );
            }
        }
        Command::Cost {
            input,
            network,
            law,
            csv,
            json,
        } => {
            let (_, p) = input.read()?;
            let (_, c, _) = network.contacts(&p)?;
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
