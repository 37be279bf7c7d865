//! Reaching a target pressure with the cell held fixed during each minimisation: energy
//! minimisations at a fixed packing fraction (FIRE, no cell degree of freedom), with the
//! fraction between them moved by a safeguarded secant on the measured pressure.
//!
//! Why: with the cell as a degree of freedom, FIRE keeps the cell and the particles
//! exchanging energy near jamming, and the packing goes on rearranging for tens of thousands
//! of steps before the residual starts to fall (2000 spheres at p = 1e-3: 70 000 steps with the
//! residual between 0.01 and 0.5, then 2500 steps from 1e-3 to 1e-6). At a fixed fraction a
//! jammed packing relaxes without that exchange, and near jamming the pressure is close to
//! linear in the fraction (`P ∝ φ - φ_J` for harmonic springs), so a few warm-started
//! minimisations reach it. The unknown is the log cell edge `e = ln L`; the first move uses the
//! affine stiffness `dP/de` of the current contacts (an upper bound of the relaxed one, so the
//! first move falls short of the target instead of unjamming), later moves the secant through
//! the last two relaxed states, kept inside the bracket of edges known to be above and below
//! the target.

use super::fire::{self, Run};
use super::forces::System;
use super::{GenerateOptions, Target};
use crate::error::Result;

/// Loosest force tolerance of an intermediate minimisation (relative to the mean contact force).
const LOOSE_TOL: f64 = 1e-2;
/// Outer iterations before the cell coordinate takes over.
const MAX_OUTER: usize = 30;
/// Bracket width (in the log edge) below which the cell coordinate takes over.
const MIN_BRACKET: f64 = 1e-13;

/// A relaxed state: log edge and reduced pressure.
#[derive(Clone, Copy)]
struct Point {
    e: f64,
    p: f64,
}

/// Minimise at fixed fractions until the pressure is `p` (to `opts.pressure_tol`) and the
/// residual is below `opts.force_tol`.
pub(crate) fn to_pressure(sys: &mut System, opts: &GenerateOptions, p: f64) -> Result<Run> {
    let (mut steps, mut rebuilds) = (0, 0);
    let relax = |sys: &mut System, tol: f64, steps_done: usize| -> Result<Run> {
        // A fraction target holds the cell fixed where it stands (its value is not read).
        let o = GenerateOptions {
            target: Target::Fraction(0.5),
            force_tol: tol,
            max_steps: opts.max_steps.saturating_sub(steps_done),
            ..opts.clone()
        };
        fire::minimise(sys, &o)
    };
    let mut tol = LOOSE_TOL.max(opts.force_tol);
    let mut prev: Option<Point> = None;
    let (mut above, mut below): (Option<f64>, Option<f64>) = (None, None);
    for _ in 0..MAX_OUTER {
        let run = relax(sys, tol, steps)?;
        steps += run.steps;
        rebuilds += run.rebuilds;
        let now = Point {
            e: sys.edge.ln(),
            p: run.pressure,
        };
        let miss = now.p / p - 1.0;
        let pressure_ok = miss.abs() < opts.pressure_tol;
        if (pressure_ok && tol <= opts.force_tol && run.converged) || steps >= opts.max_steps {
            return Ok(Run {
                converged: pressure_ok && run.converged,
                steps,
                rebuilds,
                ..run
            });
        }
        // Far from the target a loose minimisation steers the secant well enough (measured:
        // 13 194 steps in all against 18 359 with every move relaxed to 1e-3, 2000 spheres);
        // tighten with the pressure's approach, and fully once the pressure is there.
        tol = if pressure_ok {
            opts.force_tol
        } else {
            (1e-2 * miss.abs()).clamp(opts.force_tol, LOOSE_TOL)
        };
        if pressure_ok {
            continue;
        }
        if now.p > p {
            above = Some(now.e);
        } else {
            below = Some(now.e);
        }
        if let (Some(a), Some(b)) = (above, below)
            && (a - b).abs() < MIN_BRACKET
        {
            break;
        }
        let next = next_edge(sys, now, prev, p, above, below);
        prev = Some(now);
        scale(sys, (next - now.e).exp());
    }
    // The pressure can jump across the target where a small change of the fraction makes
    // the packing rearrange, so that no fixed fraction meets it (on 256 spheres, 60 moves
    // left it 4e-5 off): let the cell move, from a state already close to the target.
    let cell = GenerateOptions {
        target: Target::Pressure(p),
        max_steps: opts.max_steps.saturating_sub(steps),
        ..opts.clone()
    };
    let run = fire::minimise(sys, &cell)?;
    Ok(Run {
        steps: steps + run.steps,
        rebuilds: rebuilds + run.rebuilds,
        ..run
    })
}

/// The next log edge: secant through the last two states (affine slope at the first), kept
/// strictly inside the bracket (bisection when the secant leaves it).
fn next_edge(
    sys: &System,
    now: Point,
    prev: Option<Point>,
    p: f64,
    above: Option<f64>,
    below: Option<f64>,
) -> f64 {
    let slope = match prev {
        Some(q) if q.p != now.p && q.e != now.e => (now.p - q.p) / (now.e - q.e),
        _ => affine_slope(sys),
    };
    let mut e = if slope < 0.0 {
        now.e + (p - now.p) / slope
    } else {
        f64::NAN
    };
    if let (Some(a), Some(b)) = (above, below) {
        let (lo, hi) = (a.min(b), a.max(b));
        if !(e > lo && e < hi) {
            e = 0.5 * (lo + hi);
        }
    } else if !e.is_finite() {
        // No usable slope and one side only: a small step towards the target.
        e = now.e + if now.p > p { 1e-3 } else { -1e-3 };
    }
    e
}

/// `dP/de` of an affine change of the log edge `e`, from the current contacts: at scale `s`,
/// `P(s) d V = (s Σ σ|l| - s² Σ |l|²) s^-d` (`σ = r_i + r_j`), differentiated at `s = 1`;
/// close to `-Σ |l|² / (d V)` since `σ ≈ |l|`.
fn affine_slope(sys: &System) -> f64 {
    let d = sys.dim.n() as f64;
    let (mut a, mut b) = (0.0, 0.0);
    for (i, j, l, _) in sys.touching_pairs() {
        let len = super::forces::norm(l);
        let sigma = sys.radii[i] + sys.radii[j];
        a += sigma * len;
        b += len * len;
    }
    // P(s) d V0 = (s a - s² b) s^-d; derivative at s = 1.
    let raw = ((1.0 - d) * a - (2.0 - d) * b) / (d * sys.volume());
    raw * sys.d_mean.powi(d as i32 - 2)
}

/// Scale the cell and every centre by `s`.
fn scale(sys: &mut System, s: f64) {
    sys.edge *= s;
    for x in sys.x.iter_mut() {
        for v in x.iter_mut() {
            *v *= s;
        }
    }
}
