//! The `granmod generate` command's flags and what it prints; the CLI only forwards them here.

use super::{GenerateOptions, Target};
use crate::cell::Dim;
use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Flags of `granmod generate`.
#[derive(clap::Args, Debug, Clone)]
pub struct GenerateArgs {
    /// Number of particles.
    #[arg(long, short)]
    pub n: usize,
    /// Dimension: 3 (spheres) or 2 (disks).
    #[arg(long, default_value_t = 3)]
    pub dim: u8,
    /// Target: p=PRESSURE (units kn/d̄ in 3D, kn in 2D) or phi=FRACTION.
    #[arg(long, default_value = "p=1e-3")]
    pub target: String,
    /// Sizes: mono, bi (50:50 at 1:1.4), or DIAMETER:FRACTION,... by number.
    #[arg(long, default_value = "mono")]
    pub sizes: String,
    /// Seed of the random start.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Stop when the largest net force is below TOL times the mean contact force.
    #[arg(long, default_value_t = 1e-6)]
    pub force_tol: f64,
    /// Stop (at a pressure target) when |P/p - 1| is below this.
    #[arg(long, default_value_t = 1e-6)]
    pub pressure_tol: f64,
    /// Give up after this many FIRE steps (the record says converged: false).
    #[arg(long, default_value_t = 2_000_000)]
    pub max_steps: usize,
    /// Packing fraction of the random start.
    #[arg(long)]
    pub start_fraction: Option<f64>,
    /// Verlet skin in units of the mean diameter.
    #[arg(long, default_value_t = 0.3)]
    pub skin: f64,
    /// Pressure of the first (jamming) stage of a pressure target; default 1e-2 with
    /// `--control cell`, 3e-2 with `--control fraction` (see docs/generate.md).
    #[arg(long)]
    pub first_pressure: Option<f64>,
    /// How a pressure target is reached: the cell size as a FIRE coordinate (`cell`), or
    /// fixed-fraction minimisations moved by a secant on the pressure (`fraction`: 2-3 times
    /// fewer steps, denser packings; see docs/generate.md).
    #[arg(long, value_enum, default_value = "cell")]
    pub control: super::PressureControl,
    /// Output dump (.gz to compress); the protocol goes to OUT.json.
    #[arg(long, short)]
    pub out: PathBuf,
    /// Analyse the result on the generator's own contacts (Voigt, best fit, network).
    #[arg(long)]
    pub then_analyze: bool,
    /// Normal stiffness the analysis uses (the packing itself does not depend on it).
    #[arg(long, default_value_t = 1.0)]
    pub kn: f64,
}

impl GenerateArgs {
    /// The generator's options for these flags.
    pub fn options(&self) -> Result<GenerateOptions> {
        let dim = match self.dim {
            2 => Dim::Two,
            3 => Dim::Three,
            d => return Err(Error::Invalid(format!("--dim {d}: expected 2 or 3"))),
        };
        let target: Target = self.target.parse()?;
        let mut o = GenerateOptions::new(self.n, dim, target);
        o.sizes = self.sizes.parse()?;
        o.seed = self.seed;
        o.force_tol = self.force_tol;
        o.pressure_tol = self.pressure_tol;
        o.max_steps = self.max_steps;
        o.control = self.control;
        o.skin = self.skin;
        o.first_pressure = self.first_pressure;
        if let Some(f) = self.start_fraction {
            o.start_fraction = f;
        }
        Ok(o)
    }
}

/// Run `granmod generate`: generate, write the dump and its record, optionally analyse;
/// returns the text to print.
pub fn run(args: &GenerateArgs) -> Result<String> {
    let opts = args.options()?;
    if !(args.kn > 0.0 && args.kn.is_finite()) {
        return Err(Error::Invalid(format!(
            "--kn {}: expected a positive number",
            args.kn
        )));
    }
    let g = super::generate(&opts)?;
    let mut s = String::new();
    for path in super::output::write_outputs(&g, &args.out)? {
        let _ = writeln!(s, "wrote {}", path.display());
    }
    let p = &g.protocol;
    let _ = writeln!(
        s,
        "{} particles, phi = {:.6}, p = {:.6e}, z = {:.4} ({:.4} without {} rattlers), residual {:.2e}, {} FIRE steps, {:.2} s{}",
        opts.n,
        p.fraction,
        p.pressure,
        p.z,
        p.z_without_rattlers,
        p.rattlers,
        p.residual,
        p.steps,
        p.seconds,
        if p.converged {
            ""
        } else {
            " — NOT CONVERGED (see the record)"
        }
    );
    if args.then_analyze {
        let a = super::analyze::analyze_generated(&g, args.kn, false)?;
        let law = format!("harmonic, kn = {}, ks = 0, prestress on", args.kn);
        let header = format!(
            "analysis of {} (contacts from the generator)",
            args.out.display()
        );
        s.push_str(&crate::app::report::table::table(&a, &header, &law));
    }
    Ok(s)
}
