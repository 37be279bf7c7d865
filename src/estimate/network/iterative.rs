//! Conjugate gradients for all strain columns in lockstep: one product with the stiffness per
//! iteration serves every column, each column keeps its own step lengths and stops on its own
//! residual. Every reduction is summed over fixed chunks of rows in a fixed order, so the
//! result has the same bits for any number of threads.
//!
//! The matrix may be singular (the translations of a periodic cell, floppy modes): the
//! right-hand sides lie in its range, and the translations are projected out of the residual
//! and the preconditioned residual so that rounding cannot accumulate along them.

use rayon::prelude::*;

/// Rows per reduction chunk (fixed, so that sums do not depend on the thread count).
const ROWS: usize = 4096;

/// Per-column sums `Σ_g a[g][b] · c[g][b]`, deterministic.
pub(super) fn dots(a: &[f64], c: &[f64], m: usize) -> Vec<f64> {
    let parts: Vec<Vec<f64>> = a
        .par_chunks(ROWS * m)
        .zip(c.par_chunks(ROWS * m))
        .map(|(x, y)| {
            let mut s = vec![0.0; m];
            for (xr, yr) in x.chunks(m).zip(y.chunks(m)) {
                for b in 0..m {
                    s[b] += xr[b] * yr[b];
                }
            }
            s
        })
        .collect();
    let mut out = vec![0.0; m];
    for s in parts {
        for b in 0..m {
            out[b] += s[b];
        }
    }
    out
}

/// The null space to keep out of the iterates: `d` translation directions over the rows of
/// `rows[i]` (one list per direction; empty when the problem has no such null space).
pub(super) struct Translations {
    /// Per direction, the rows (particle unknowns) it is one on.
    pub rows: Vec<Vec<usize>>,
}

impl Translations {
    /// Removes the component along each translation from every column of `v`.
    pub fn project(&self, v: &mut [f64], m: usize) {
        for rows in &self.rows {
            if rows.is_empty() {
                continue;
            }
            let mut mean = vec![0.0; m];
            for &g in rows {
                for b in 0..m {
                    mean[b] += v[g * m + b];
                }
            }
            for s in &mut mean {
                *s /= rows.len() as f64;
            }
            for &g in rows {
                for b in 0..m {
                    v[g * m + b] -= mean[b];
                }
            }
        }
    }
}

/// How the lockstep solve ended.
pub(super) struct CgOutcome {
    /// Iterations per column.
    pub iterations: Vec<usize>,
}

/// Solves `A x = r` from `x` (updated in place) for every column, with the residual `r`
/// given on entry (it is overwritten). `apply(v, out)` is the product, `precond(r, z)` the
/// preconditioner; `bnorm` the norms the tolerance is relative to.
#[allow(clippy::too_many_arguments)]
pub(super) fn block_cg(
    m: usize,
    x: &mut [f64],
    r: &mut [f64],
    bnorm: &[f64],
    tol: f64,
    max_iter: usize,
    apply: &dyn Fn(&[f64], &mut [f64]),
    precond: &dyn Fn(&[f64], &mut [f64]),
    null: &Translations,
) -> CgOutcome {
    let len = x.len();
    let mut w = vec![0.0; len];
    precond(r, &mut w);
    null.project(&mut w, m);
    let mut p = w.clone();
    let mut rz = dots(r, &w, m);
    let mut active: Vec<bool> = (0..m)
        .map(|b| bnorm[b] > 0.0 && dots_col(r, m, b) > (tol * bnorm[b]).powi(2))
        .collect();
    let mut iterations = vec![0; m];
    for _ in 0..max_iter {
        if !active.iter().any(|a| *a) {
            break;
        }
        apply(&p, &mut w);
        let pap = dots(&p, &w, m);
        let alpha: Vec<f64> = (0..m)
            .map(|b| {
                if active[b] && pap[b] > 0.0 {
                    rz[b] / pap[b]
                } else {
                    0.0
                }
            })
            .collect();
        for b in 0..m {
            if active[b] && pap[b] <= 0.0 {
                active[b] = false;
            }
        }
        axpy_pair(x, r, &p, &w, &alpha, m);
        let rr = dots(r, r, m);
        for b in 0..m {
            if active[b] {
                iterations[b] += 1;
                if rr[b].sqrt() <= tol * bnorm[b] {
                    active[b] = false;
                }
            }
        }
        precond(r, &mut w);
        null.project(&mut w, m);
        let rz2 = dots(r, &w, m);
        let beta: Vec<f64> = (0..m)
            .map(|b| if active[b] { rz2[b] / rz[b] } else { 0.0 })
            .collect();
        rz = rz2;
        p.par_chunks_mut(m)
            .zip(w.par_chunks(m))
            .with_min_len(1024)
            .for_each(|(pr, zr)| {
                for b in 0..m {
                    if active[b] {
                        pr[b] = zr[b] + beta[b] * pr[b];
                    }
                }
            });
    }
    CgOutcome { iterations }
}

/// `Σ_g v[g][b]²` for one column (start-up only).
fn dots_col(v: &[f64], m: usize, b: usize) -> f64 {
    dots(v, v, m)[b]
}

/// `x += α p`, `r -= α w`, column by column.
fn axpy_pair(x: &mut [f64], r: &mut [f64], p: &[f64], w: &[f64], alpha: &[f64], m: usize) {
    x.par_chunks_mut(m)
        .zip(r.par_chunks_mut(m))
        .zip(p.par_chunks(m).zip(w.par_chunks(m)))
        .with_min_len(1024)
        .for_each(|((xr, rr), (pr, wr))| {
            for b in 0..m {
                xr[b] += alpha[b] * pr[b];
                rr[b] -= alpha[b] * wr[b];
            }
        });
}
