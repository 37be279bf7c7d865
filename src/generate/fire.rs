//! FIRE minimisation (Bitzek, Koskinen, Gähler, Moseler & Gumbsch, PRL 97, 170201, 2006; with
//! the semi-implicit Euler form and the half-step back-off of Guénolé et al., Comput. Mater.
//! Sci. 175, 2020) of the harmonic energy, or at a pressure target of the
//! enthalpy `U + p V` with the cell's log-size `ε = ln L` as one more degree of freedom.
//!
//! The cell coordinate is `q = c ε` with `c = √N d̄`: its generalised force `-∂H/∂ε / c =
//! (Σ f|l| - d V p) / c` is then of the order of one particle's force and its stiffness of the
//! order of one contact's, so one time step suits both (ASE's cell filter uses `c = N`, which
//! makes the cell mode `N` times softer and slow to settle).

use super::forces::{System, Totals};
use super::{GenerateOptions, Target};
use crate::error::Result;
use rayon::prelude::*;

const N_MIN: usize = 5;
const F_INC: f64 = 1.1;
const F_DEC: f64 = 0.5;
const ALPHA0: f64 = 0.1;
const F_ALPHA: f64 = 0.99;
const DT0: f64 = 0.05;
/// Measured on 2000 spheres at p = 1e-3 (fraction control, seeds 1-8, mean FIRE steps):
/// 0.35: 19 366; 0.5: 14 832; 0.6: 12 550; 0.8: 10^5 and more (unstable; seeds 1-4). 0.5
/// keeps a margin below the instability, whose onset moves down with the stiffest local
/// configuration a larger packing may hold.
const DT_MAX: f64 = 0.5;
/// Particles per parallel work item of the update.
const CHUNK: usize = super::forces::CHUNK;

/// What a minimisation reached.
pub(crate) struct Run {
    pub pressure: f64,
    pub max_force: f64,
    pub residual: f64,
    pub energy: f64,
    pub converged: bool,
    pub steps: usize,
    pub rebuilds: usize,
}

/// Dynamical state besides the positions: velocities and the cell coordinate's velocity.
struct Motion {
    v: Vec<[f64; 3]>,
    f: Vec<[f64; 3]>,
    vb: f64,
    fb: f64,
    dt: f64,
    alpha: f64,
    since_negative: usize,
}

/// The coefficients of one step's fused particle update (see [`step`]).
#[derive(Clone, Copy)]
struct Update {
    /// Back-off move `-dt/2` along the old velocities (zero without a back-off).
    back: f64,
    /// Weight of the old velocities in the new ones (zero after a back-off).
    keep: f64,
    dt: f64,
    /// The mixing `(1 - α)` and `α |v|/|F|`.
    one_minus_alpha: f64,
    mix: f64,
    /// Affine scalings of the cell after the back-off and after the move.
    s_back: f64,
    s_move: f64,
}

/// One FIRE step after the forces of the current positions (and the power sums `t`) are
/// known; returns the largest squared displacement since the last neighbour build.
///
/// The step is one pass over the particles: `|v + dt F|²`, which the mixing needs before any
/// velocity is updated, is `|v|² + 2 dt F·v + dt² |F|²` from the force pass's sums.
fn step(sys: &mut System, m: &mut Motion, t: &Totals, box_scale: Option<f64>) -> f64 {
    let power = t.fv + m.fb * m.vb;
    let backoff = !(power > 0.0);
    if backoff {
        m.since_negative = 0;
        m.dt *= F_DEC;
        m.alpha = ALPHA0;
    } else {
        m.since_negative += 1;
        if m.since_negative > N_MIN {
            m.dt = (m.dt * F_INC).min(DT_MAX);
            m.alpha *= F_ALPHA;
        }
    }
    let dt = m.dt;
    let cell_scale = |h: f64, vb: f64| box_scale.map_or(1.0, |c| (h * vb / c).exp());
    // Back off half a step (the last move overshot the valley floor) and stop.
    let (back, s_back, keep, vv, fv) = if backoff {
        (-0.5 * dt, cell_scale(-0.5 * dt, m.vb), 0.0, 0.0, 0.0)
    } else {
        (0.0, 1.0, 1.0, t.vv, t.fv)
    };
    let vb = keep * m.vb + dt * m.fb;
    // Mix after the velocity update (the semi-implicit Euler form of Guénolé et al.).
    let f2 = t.ff + m.fb * m.fb;
    let v2 = (vv + 2.0 * dt * fv + dt * dt * t.ff).max(0.0) + vb * vb;
    let (one_minus_alpha, mix) = if f2 > 0.0 {
        (1.0 - m.alpha, m.alpha * (v2 / f2).sqrt())
    } else {
        (1.0, 0.0)
    };
    m.vb = one_minus_alpha * vb + mix * m.fb;
    let u = Update {
        back,
        keep,
        dt,
        one_minus_alpha,
        mix,
        s_back,
        s_move: cell_scale(dt, m.vb),
    };
    sys.edge *= u.s_back * u.s_move;
    advance(sys, m, u)
}

/// The particle part of a step: velocities and positions, in one pass; returns the largest
/// squared displacement since the last neighbour build.
fn advance(sys: &mut System, m: &mut Motion, u: Update) -> f64 {
    let (x_ref, edge_ref) = sys.neighbours.reference();
    let s_ref = sys.edge / edge_ref;
    sys.x
        .par_chunks_mut(CHUNK)
        .zip(m.v.par_chunks_mut(CHUNK))
        .zip(m.f.par_chunks(CHUNK))
        .zip(x_ref.par_chunks(CHUNK))
        .map(|(((x, v), f), r)| {
            let mut drift2 = 0.0f64;
            for (((x, v), f), r) in x.iter_mut().zip(v.iter_mut()).zip(f).zip(r) {
                let mut d2 = 0.0;
                for k in 0..3 {
                    let w = u.one_minus_alpha * (u.keep * v[k] + u.dt * f[k]) + u.mix * f[k];
                    let y = ((x[k] + u.back * v[k]) * u.s_back + u.dt * w) * u.s_move;
                    let d = y - s_ref * r[k];
                    d2 += d * d;
                    x[k] = y;
                    v[k] = w;
                }
                drift2 = drift2.max(d2);
            }
            drift2
        })
        .reduce(|| 0.0, f64::max)
}

/// Minimise to the target of `opts`.
pub(crate) fn minimise(sys: &mut System, opts: &GenerateOptions) -> Result<Run> {
    let n = sys.x.len();
    let d = sys.dim.n() as f64;
    let box_scale = match opts.target {
        Target::Pressure(_) => Some((n as f64).sqrt() * sys.d_mean),
        Target::Fraction(_) => None,
    };
    let mut m = Motion {
        v: vec![[0.0; 3]; n],
        f: vec![[0.0; 3]; n],
        vb: 0.0,
        fb: 0.0,
        dt: DT0,
        alpha: ALPHA0,
        since_negative: 0,
    };
    let mut rebuilds = 0;
    let mut steps = 0;
    // Unknown at the start (the caller may have moved the particles): measured.
    let mut drift2 = None;
    loop {
        let rebuilt = match drift2 {
            Some(d2) => sys.refresh_after(d2)?,
            None => sys.refresh()?,
        };
        if rebuilt {
            rebuilds += 1;
        }
        let t = sys.forces(&mut m.f, &m.v);
        let pressure = sys.reduced_pressure(&t);
        if let (Some(c), Target::Pressure(p)) = (box_scale, opts.target) {
            let p_raw = p / sys.d_mean.powi(d as i32 - 2);
            m.fb = (t.virial - d * sys.volume() * p_raw) / c;
        }
        let done = converged(&t, pressure, opts);
        if done || steps >= opts.max_steps {
            return Ok(Run {
                pressure,
                max_force: t.max_force,
                residual: residual(&t),
                energy: t.energy,
                converged: done,
                steps,
                rebuilds,
            });
        }
        drift2 = Some(step(sys, &mut m, &t, box_scale));
        steps += 1;
    }
}

fn residual(t: &Totals) -> f64 {
    let f = t.mean_contact_force();
    if f > 0.0 { t.max_force / f } else { 0.0 }
}

fn converged(t: &Totals, pressure: f64, opts: &GenerateOptions) -> bool {
    match opts.target {
        Target::Pressure(p) => {
            t.contacts > 0
                && residual(t) < opts.force_tol
                && (pressure / p - 1.0).abs() < opts.pressure_tol
        }
        // Below jamming the overlaps vanish altogether; above it the forces balance.
        Target::Fraction(_) => t.contacts == 0 || residual(t) < opts.force_tol,
    }
}
