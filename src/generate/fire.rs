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
const DT_MAX: f64 = 0.35;
/// Fixed chunk of the dot products: the partial sums do not depend on the thread count.
const CHUNK: usize = 4096;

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

/// `(F·v, |F|², |v|²)` over particles and the cell coordinate, in fixed-order chunks.
fn powers(m: &Motion) -> (f64, f64, f64) {
    let parts: Vec<[f64; 3]> =
        m.f.par_chunks(CHUNK)
            .zip(m.v.par_chunks(CHUNK))
            .map(|(f, v)| {
                let mut s = [0.0; 3];
                for (a, b) in f.iter().zip(v) {
                    for k in 0..3 {
                        s[0] += a[k] * b[k];
                        s[1] += a[k] * a[k];
                        s[2] += b[k] * b[k];
                    }
                }
                s
            })
            .collect();
    let mut s = [m.fb * m.vb, m.fb * m.fb, m.vb * m.vb];
    for p in parts {
        for k in 0..3 {
            s[k] += p[k];
        }
    }
    (s[0], s[1], s[2])
}

/// One FIRE step after the forces of the current positions are known.
fn step(sys: &mut System, m: &mut Motion, box_scale: Option<f64>) {
    let (power, _, _) = powers(m);
    if power > 0.0 {
        m.since_negative += 1;
        if m.since_negative > N_MIN {
            m.dt = (m.dt * F_INC).min(DT_MAX);
            m.alpha *= F_ALPHA;
        }
    } else {
        m.since_negative = 0;
        m.dt *= F_DEC;
        m.alpha = ALPHA0;
        // Back off half a step: the last move overshot the valley floor.
        let h = -0.5 * m.dt;
        move_by(sys, m, h, box_scale);
        m.v.par_iter_mut().for_each(|v| *v = [0.0; 3]);
        m.vb = 0.0;
    }
    let dt = m.dt;
    m.v.par_iter_mut().zip(&m.f).for_each(|(v, f)| {
        for k in 0..3 {
            v[k] += dt * f[k];
        }
    });
    m.vb += dt * m.fb;
    // Mix after the velocity update (the semi-implicit Euler form of Guénolé et al.).
    let (_, f2, v2) = powers(m);
    if f2 > 0.0 {
        let a = m.alpha;
        let scale = a * (v2 / f2).sqrt();
        m.v.par_iter_mut().zip(&m.f).for_each(|(v, f)| {
            for k in 0..3 {
                v[k] = (1.0 - a) * v[k] + scale * f[k];
            }
        });
        m.vb = (1.0 - a) * m.vb + scale * m.fb;
    }
    move_by(sys, m, dt, box_scale);
}

/// Positions `x += h v`; the cell (if it moves) by `ε += h vb / c`, scaling every centre.
fn move_by(sys: &mut System, m: &Motion, h: f64, box_scale: Option<f64>) {
    sys.x.par_iter_mut().zip(&m.v).for_each(|(x, v)| {
        for k in 0..3 {
            x[k] += h * v[k];
        }
    });
    if let Some(c) = box_scale {
        let s = (h * m.vb / c).exp();
        sys.edge *= s;
        sys.x.par_iter_mut().for_each(|x| {
            for v in x.iter_mut() {
                *v *= s;
            }
        });
    }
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
    loop {
        if sys.refresh()? {
            rebuilds += 1;
        }
        let t = sys.forces(&mut m.f);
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
        step(sys, &mut m, box_scale);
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
