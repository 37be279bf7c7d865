//! A jamming generator: isotropic random packings of soft frictionless spheres (3D) or disks
//! (2D) in a periodic cubic (square) cell, made by minimising the harmonic contact energy with
//! FIRE (Bitzek et al. 2006) from a seeded random start, either at a fixed packing fraction or
//! at a target pressure (the enthalpy `U + pV`, with the cell's log-size as one more degree of
//! freedom). The jammed packings of O'Hern, Silbert, Liu & Nagel (2003) are made this way.
//!
//! Units: the normal stiffness is `kn = 1` and lengths are as given by the size distribution
//! (monodisperse: diameter 1; bidisperse: 1 and 1.4). Pressures are reduced by `kn / d̄` in 3D
//! and by `kn` in 2D (`d̄` the number-mean diameter), so `p = 1e-3` means a mean overlap of the
//! order of `1e-3 d̄` whatever the sizes.
//!
//! Results depend on the seed only, not on the thread count: forces are summed per particle
//! over its neighbour list in a fixed order, and every global sum runs over particles in index
//! order.

pub mod analyze;
pub mod cli;
mod fire;
mod forces;
mod neighbours;
mod order;
pub mod output;
mod secant;
mod sizes;
mod start;

use crate::cell::{Cell, Dim};
use crate::contact::{Contact, Contacts, Coordination, RattlerCriterion};
use crate::error::{Error, Result};
use crate::packing::Packing;
use serde::Serialize;

pub use sizes::Sizes;

/// What the minimisation holds fixed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Target {
    /// Reduced pressure `P d̄ / kn` (3D) or `P / kn` (2D); the cell size is a degree of freedom.
    Pressure(f64),
    /// Packing fraction (solid volume over cell volume, overlaps not subtracted); the cell is
    /// fixed.
    Fraction(f64),
}

impl std::str::FromStr for Target {
    type Err = Error;
    /// `p=1e-3` (pressure) or `phi=0.64` (packing fraction).
    fn from_str(s: &str) -> Result<Target> {
        let bad = || {
            Error::Invalid(format!(
                "target `{s}`: expected p=PRESSURE (e.g. p=1e-3) or phi=FRACTION (e.g. phi=0.65)"
            ))
        };
        let (key, value) = s.split_once('=').ok_or_else(bad)?;
        let v: f64 = value.trim().parse().map_err(|_| bad())?;
        let t = match key.trim() {
            "p" | "pressure" => Target::Pressure(v),
            "phi" | "fraction" => Target::Fraction(v),
            _ => return Err(bad()),
        };
        t.check()?;
        Ok(t)
    }
}

impl Target {
    fn check(self) -> Result<()> {
        match self {
            Target::Pressure(p) if p.is_finite() && p > 0.0 && p < 1.0 => Ok(()),
            Target::Fraction(f) if f.is_finite() && f > 0.0 && f < 1.5 => Ok(()),
            t => Err(Error::Invalid(format!(
                "target {t:?}: a pressure must lie in (0, 1) (units kn/d), a fraction in (0, 1.5)"
            ))),
        }
    }
}

/// How a pressure target is reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
pub enum PressureControl {
    /// The enthalpy `U + pV` minimised with the cell's log-size as one more FIRE coordinate.
    Cell,
    /// Energy minimisations at fixed packing fractions, the fraction moved between them by a
    /// secant on the measured pressure (after a first jamming with the cell coordinate).
    Fraction,
}

/// Everything the generator needs.
#[derive(Debug, Clone, Serialize)]
pub struct GenerateOptions {
    /// Number of particles.
    pub n: usize,
    /// Spheres or disks.
    pub dim: Dim,
    /// The size distribution.
    pub sizes: Sizes,
    /// Pressure or packing fraction.
    pub target: Target,
    /// Seed of the random start.
    pub seed: u64,
    /// Packing fraction of the random start (overlaps allowed).
    pub start_fraction: f64,
    /// Converged when the largest net force on a particle is below `force_tol` times the mean
    /// contact force.
    pub force_tol: f64,
    /// Converged (at a pressure target) when `|P / p - 1|` is below this.
    pub pressure_tol: f64,
    /// Give up after this many FIRE steps (the record then says `converged: false`).
    pub max_steps: usize,
    /// Verlet skin in units of `d̄`.
    pub skin: f64,
    /// How a pressure target is reached.
    pub control: PressureControl,
    /// Pressure of the first (jamming) stage of a pressure target; `None`: the control's
    /// default (`FIRST_STAGE_PRESSURE`, `FIRST_STAGE_PRESSURE_FRACTION`).
    pub first_pressure: Option<f64>,
}

impl GenerateOptions {
    /// Defaults for `n` particles in `dim` at `target`: monodisperse, seed 1.
    pub fn new(n: usize, dim: Dim, target: Target) -> GenerateOptions {
        GenerateOptions {
            n,
            dim,
            sizes: Sizes::Mono,
            target,
            seed: 1,
            start_fraction: match dim {
                Dim::Three => 0.5,
                Dim::Two => 0.7,
            },
            force_tol: 1e-6,
            pressure_tol: 1e-6,
            max_steps: 2_000_000,
            skin: 0.3,
            control: PressureControl::Cell,
            first_pressure: None,
        }
    }

    fn check(&self) -> Result<()> {
        self.target.check()?;
        let bad = |what: String| Err(Error::Invalid(what));
        if self.n < 2 {
            return bad(format!("--n {}: at least 2 particles", self.n));
        }
        if !(self.start_fraction > 0.0 && self.start_fraction < 1.5) {
            return bad(format!(
                "start fraction {}: expected a value in (0, 1.5)",
                self.start_fraction
            ));
        }
        if !(self.force_tol > 0.0) || !(self.pressure_tol > 0.0) {
            return bad("tolerances must be positive".into());
        }
        if let Some(q) = self.first_pressure
            && !(q.is_finite() && q > 0.0 && q < 1.0)
        {
            return bad(format!("first pressure {q}: expected a value in (0, 1)"));
        }
        if !(self.skin > 0.0 && self.skin <= 2.0) {
            return bad(format!("skin {}: expected a value in (0, 2]", self.skin));
        }
        crate::contact::detect::check_particle_count(self.n)
    }
}

/// What a generation did and reached: the protocol record written beside the dump.
#[derive(Debug, Clone, Serialize)]
pub struct Protocol {
    /// The options it ran with.
    pub options: GenerateOptions,
    /// The contact law (`harmonic`, `kn = 1`).
    pub law: &'static str,
    /// Number-mean diameter `d̄`, the length unit of the reduced pressure.
    pub mean_diameter: f64,
    /// Final reduced pressure (`P d̄ / kn` in 3D, `P / kn` in 2D), from the contact virial.
    pub pressure: f64,
    /// Largest net force on a particle (units `kn d̄`).
    pub max_force: f64,
    /// `max_force` over the mean contact force.
    pub residual: f64,
    /// Energy per particle (units `kn d̄²`).
    pub energy_per_particle: f64,
    /// Whether both tolerances were met.
    pub converged: bool,
    /// FIRE steps taken.
    pub steps: usize,
    /// Neighbour-list rebuilds.
    pub rebuilds: usize,
    /// Cell edge (length units).
    pub cell_edge: f64,
    /// Packing fraction (overlaps not subtracted).
    pub fraction: f64,
    /// Contacts (pairs with positive overlap).
    pub contacts: usize,
    /// Mean coordination `2 Nc / N`, every particle counted.
    pub z: f64,
    /// Mean coordination without rattlers (iterative removal below `d + 1` contacts).
    pub z_without_rattlers: f64,
    /// Rattlers (left in place).
    pub rattlers: usize,
    /// Mean overlap over the mean diameter.
    pub mean_overlap: f64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// A generated packing, its contacts (from the generator's own neighbour list) and the record.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The packing: ids 1..N, one type per species, positions folded into the cell.
    pub packing: Packing,
    /// Every pair with positive overlap, sorted by `(a, b)`, in granmod's contact format.
    pub contacts: Contacts,
    /// The protocol.
    pub protocol: Protocol,
}

/// Generate a packing.
pub fn generate(opts: &GenerateOptions) -> Result<Generated> {
    opts.check()?;
    let clock = std::time::Instant::now();
    let radii = opts.sizes.radii(opts.n)?;
    let mut sys = start::random(opts, &radii)?;
    let run = minimise_in_stages(&mut sys, opts)?;
    let packing = sys.packing(opts.sizes.types(opts.n));
    let contacts = contacts_of(&sys, &packing)?;
    let coordination = Coordination::new(&contacts, RattlerCriterion::default_for(opts.dim, false));
    let d_mean = opts.sizes.mean_diameter();
    let mean_overlap = if contacts.is_empty() {
        0.0
    } else {
        contacts.list.iter().map(|c| c.overlap).sum::<f64>() / contacts.len() as f64
    };
    let protocol = Protocol {
        options: opts.clone(),
        law: "harmonic",
        mean_diameter: d_mean,
        pressure: run.pressure,
        max_force: run.max_force,
        residual: run.residual,
        energy_per_particle: run.energy / opts.n as f64,
        converged: run.converged,
        steps: run.steps,
        rebuilds: run.rebuilds,
        cell_edge: sys.edge,
        fraction: packing.volume_fraction(),
        contacts: contacts.len(),
        z: coordination.mean,
        z_without_rattlers: coordination.mean_without_rattlers,
        rattlers: coordination.rattlers,
        mean_overlap: mean_overlap / d_mean,
        seconds: clock.elapsed().as_secs_f64(),
    };
    Ok(Generated {
        packing,
        contacts,
        protocol,
    })
}

/// Pressure of the first stage with the cell coordinate throughout: jamming happens here,
/// where it is quick.
const FIRST_STAGE_PRESSURE: f64 = 1e-2;
/// Pressure of the first stage of a fraction-controlled run. Measured on 2000 spheres at
/// p = 2.18e-3 (seeds 1-4, docs/generate.md): jamming first at 3e-2 took 16 252 FIRE steps
/// in all and gave phi = 0.6492 (5e-2: 16 677 steps, phi 0.6507, the quick quench leaving the
/// packing denser than the LAMMPS fixture's 0.6450 by more than 0.005; 1e-2: 32 304 steps,
/// phi 0.6434, as slow as the cell coordinate throughout, 31 775).
const FIRST_STAGE_PRESSURE_FRACTION: f64 = 3e-2;
/// Tolerance of the intermediate stages (the last stage uses the user's).
const STAGE_TOL: f64 = 1e-3;

/// The minimisations of a run. At a pressure target below [`FIRST_STAGE_PRESSURE`] the packing
/// is first jammed at that pressure and then decompressed a decade at a time: compressing a
/// loose start straight to a low pressure leaves the cell creeping at `P ≈ p` for 10^5 steps
/// while the unjammed structure slowly compacts, where one decade of decompression of a
/// jammed packing converges in a few thousand.
fn stages(opts: &GenerateOptions) -> Vec<GenerateOptions> {
    let Target::Pressure(p) = opts.target else {
        return vec![opts.clone()];
    };
    let mut out = Vec::new();
    let mut q = opts.first_pressure.unwrap_or(match opts.control {
        PressureControl::Cell => FIRST_STAGE_PRESSURE,
        PressureControl::Fraction => FIRST_STAGE_PRESSURE_FRACTION,
    });
    while q > 10.0 * p * (1.0 + 1e-9) {
        out.push(GenerateOptions {
            target: Target::Pressure(q),
            force_tol: opts.force_tol.max(STAGE_TOL),
            pressure_tol: opts.pressure_tol.max(STAGE_TOL),
            ..opts.clone()
        });
        q /= 10.0;
    }
    out.push(opts.clone());
    out
}

fn minimise_in_stages(sys: &mut forces::System, opts: &GenerateOptions) -> Result<fire::Run> {
    let (mut steps, mut rebuilds) = (0, 0);
    let mut last = None;
    for (k, stage) in stages(opts).into_iter().enumerate() {
        // The particles move by about a diameter on the way to jamming: keep the slots in
        // spatial order for each stage (the seed's random start has none).
        sys.reorder()?;
        let stage = GenerateOptions {
            max_steps: opts.max_steps.saturating_sub(steps),
            ..stage
        };
        let run = match (stage.control, stage.target) {
            (PressureControl::Fraction, Target::Pressure(p)) => {
                if k == 0 {
                    let jam = jam_loosely(sys, &stage)?;
                    steps += jam.steps;
                    rebuilds += jam.rebuilds;
                }
                let stage = GenerateOptions {
                    max_steps: opts.max_steps.saturating_sub(steps),
                    ..stage
                };
                secant::to_pressure(sys, &stage, p)?
            }
            _ => fire::minimise(sys, &stage)?,
        };
        steps += run.steps;
        rebuilds += run.rebuilds;
        last = Some(run);
    }
    let mut run = last.ok_or_else(|| Error::Invalid("no minimisation stage".into()))?;
    run.steps = steps;
    run.rebuilds = rebuilds;
    Ok(run)
}

/// The first jamming of a fraction-controlled run: the cell coordinate brings a loose start to
/// the stage's pressure, to the intermediate stages' tolerance.
fn jam_loosely(sys: &mut forces::System, stage: &GenerateOptions) -> Result<fire::Run> {
    let loose = GenerateOptions {
        force_tol: stage.force_tol.max(STAGE_TOL),
        pressure_tol: stage.pressure_tol.max(STAGE_TOL),
        ..stage.clone()
    };
    fire::minimise(sys, &loose)
}

/// The contacts in granmod's format, from the generator's neighbour list (no second search),
/// between the seed's indices and sorted by them.
fn contacts_of(sys: &forces::System, packing: &Packing) -> Result<Contacts> {
    let pairs = sys.touching_pairs();
    let mut list: Vec<Contact> = pairs
        .into_iter()
        .map(|(s, t, l, image)| {
            let overlap = sys.radii[s] + sys.radii[t] - crate::generate::forces::norm(l);
            let (a, b) = (sys.order[s], sys.order[t]);
            // Seen from the other end, the branch vector and the image change sign.
            if a < b {
                Contact::new(a, b, l, overlap, image)
            } else {
                Contact::new(b, a, l.map(|v| -v), overlap, image.map(|v| -v))
            }
        })
        .collect();
    list.sort_unstable_by_key(|c| (c.a(), c.b()));
    let candidates = sys.neighbours.pairs();
    if list.iter().any(|c| c.length() == 0.0) {
        return Err(Error::Invalid("two particles at the same point".into()));
    }
    Ok(Contacts {
        n_particles: packing.len(),
        dim: packing.dim(),
        list,
        coincident: Vec::new(),
        tolerance: 0.0,
        candidates,
        source: None,
        ghosts: 0,
        trees: 0,
        forces: None,
    })
}

/// The cell of a generated packing: `[0, L)` on every axis, periodic; in 2D the z extent is
/// `[-0.5, 0.5] d̄`, as LAMMPS wants for `dimension 2`.
fn cell_of(dim: Dim, edge: f64, d_mean: f64) -> Cell {
    match dim {
        Dim::Three => Cell::orthogonal([0.0; 3], [edge; 3], [true; 3], dim),
        Dim::Two => Cell::orthogonal(
            [0.0, 0.0, -0.5 * d_mean],
            [edge, edge, 0.5 * d_mean],
            [true; 3],
            dim,
        ),
    }
}
