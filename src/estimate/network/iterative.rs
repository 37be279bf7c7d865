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
    match m {
        6 => dots_m::<6>(a, c).to_vec(),
        3 => dots_m::<3>(a, c).to_vec(),
        m => unreachable!("strain columns are 6 (3D) or 3 (2D), not {m}"),
    }
}

/// [`dots`] with the column count known to the compiler (the columns are the SIMD lanes).
fn dots_m<const M: usize>(a: &[f64], c: &[f64]) -> [f64; M] {
    let parts: Vec<[f64; M]> = a
        .par_chunks(ROWS * M)
        .zip(c.par_chunks(ROWS * M))
        .map(|(x, y)| {
            let mut s = [0.0; M];
            for (xr, yr) in x.chunks_exact(M).zip(y.chunks_exact(M)) {
                for b in 0..M {
                    s[b] += xr[b] * yr[b];
                }
            }
            s
        })
        .collect();
    sum_in_order(parts)
}

/// The per-column sums of the chunks' partial sums, added in chunk order (the order that keeps
/// the bits independent of the thread count).
fn sum_in_order<const M: usize>(parts: Vec<[f64; M]>) -> [f64; M] {
    let mut out = [0.0; M];
    for s in parts {
        for b in 0..M {
            out[b] += s[b];
        }
    }
    out
}

/// The null space to keep out of the iterates: up to three translation directions, each one
/// on a set of rows (empty when the problem has no such null space).
pub(super) struct Translations {
    /// Per row (particle unknown): `1 + i` if translation `i` is one on it, else 0.
    pub dir: Vec<u8>,
    /// Rows per direction.
    pub count: [usize; 3],
}

/// Per-direction, per-column sums over the rows of each translation.
type DirSums = [[f64; 6]; 3];

impl Translations {
    /// No null space.
    pub fn none(rows: usize) -> Self {
        Translations {
            dir: vec![0; rows],
            count: [0; 3],
        }
    }

    fn is_empty(&self) -> bool {
        self.count.iter().all(|c| *c == 0)
    }

    /// The mean of every column of `v` over each direction's rows, from its sums.
    fn means(&self, sums: &DirSums) -> DirSums {
        let mut out = [[0.0; 6]; 3];
        for i in 0..3 {
            if self.count[i] > 0 {
                for b in 0..6 {
                    out[i][b] = sums[i][b] / self.count[i] as f64;
                }
            }
        }
        out
    }

    /// Removes the component along each translation from every column of `v`.
    pub fn project(&self, v: &mut [f64], m: usize) {
        match m {
            6 => self.project_m::<6>(v),
            3 => self.project_m::<3>(v),
            m => unreachable!("strain columns are 6 (3D) or 3 (2D), not {m}"),
        }
    }

    fn project_m<const M: usize>(&self, v: &mut [f64]) {
        if self.is_empty() {
            return;
        }
        let mean = self.means(&self.sums::<M>(v, v).1);
        v.par_chunks_mut(ROWS * M)
            .zip(self.dir.par_chunks(ROWS))
            .for_each(|(vc, dc)| {
                for (row, &k) in vc.chunks_exact_mut(M).zip(dc) {
                    if k > 0 {
                        for (x, s) in row.iter_mut().zip(&mean[k as usize - 1]) {
                            *x -= s;
                        }
                    }
                }
            });
    }

    /// `Σ_g a[g][b] z[g][b]` per column, and the sums of `z` and of `a` over each direction's
    /// rows (one pass over both vectors, fixed chunks: deterministic).
    fn sums<const M: usize>(&self, a: &[f64], z: &[f64]) -> ([f64; M], DirSums, DirSums) {
        let parts: Vec<([f64; M], DirSums, DirSums)> = a
            .par_chunks(ROWS * M)
            .zip(z.par_chunks(ROWS * M))
            .zip(self.dir.par_chunks(ROWS))
            .map(|((ac, zc), dc)| {
                let (mut s, mut zs, mut as_) = ([0.0; M], [[0.0; 6]; 3], [[0.0; 6]; 3]);
                for ((ar, zr), &k) in ac.chunks_exact(M).zip(zc.chunks_exact(M)).zip(dc) {
                    for b in 0..M {
                        s[b] += ar[b] * zr[b];
                    }
                    if k > 0 {
                        let i = k as usize - 1;
                        for b in 0..M {
                            zs[i][b] += zr[b];
                            as_[i][b] += ar[b];
                        }
                    }
                }
                (s, zs, as_)
            })
            .collect();
        let (mut s, mut zs, mut as_) = ([0.0; M], [[0.0; 6]; 3], [[0.0; 6]; 3]);
        for (ps, pz, pa) in parts {
            for b in 0..M {
                s[b] += ps[b];
            }
            for i in 0..3 {
                for b in 0..6 {
                    zs[i][b] += pz[i][b];
                    as_[i][b] += pa[i][b];
                }
            }
        }
        (s, zs, as_)
    }

    /// `r · P z` per column and the means `P` removes, where `P` projects the translations
    /// out of `z` (without writing `P z`: the update of the directions applies the means).
    fn projected_dot<const M: usize>(&self, r: &[f64], z: &[f64]) -> ([f64; M], DirSums) {
        let (mut rz, zs, rs) = self.sums::<M>(r, z);
        let mean = self.means(&zs);
        for i in 0..3 {
            for b in 0..M {
                rz[b] -= mean[i][b] * rs[i][b];
            }
        }
        (rz, mean)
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
    let iterations = match m {
        6 => block_cg_m::<6>(x, r, bnorm, tol, max_iter, apply, precond, null).to_vec(),
        3 => block_cg_m::<3>(x, r, bnorm, tol, max_iter, apply, precond, null).to_vec(),
        m => unreachable!("strain columns are 6 (3D) or 3 (2D), not {m}"),
    };
    CgOutcome { iterations }
}

/// [`block_cg`] with the column count known to the compiler, so that every pass over the
/// vectors runs over the columns as SIMD lanes (with the count a variable, the passes other
/// than the product took 40% of the solve at 128 000 spheres).
#[allow(clippy::too_many_arguments)]
fn block_cg_m<const M: usize>(
    x: &mut [f64],
    r: &mut [f64],
    bnorm: &[f64],
    tol: f64,
    max_iter: usize,
    apply: &dyn Fn(&[f64], &mut [f64]),
    precond: &dyn Fn(&[f64], &mut [f64]),
    null: &Translations,
) -> [usize; M] {
    let mut w = vec![0.0; x.len()];
    precond(r, &mut w);
    null.project(&mut w, M);
    let mut p = w.clone();
    let mut rz = dots_m::<M>(r, &w);
    let rr0 = dots_m::<M>(r, r);
    let mut active: [bool; M] =
        std::array::from_fn(|b| bnorm[b] > 0.0 && rr0[b] > (tol * bnorm[b]).powi(2));
    let mut iterations = [0; M];
    for _ in 0..max_iter {
        if !active.iter().any(|a| *a) {
            break;
        }
        apply(&p, &mut w);
        let pap = dots_m::<M>(&p, &w);
        let alpha: [f64; M] = std::array::from_fn(|b| {
            if active[b] && pap[b] > 0.0 {
                rz[b] / pap[b]
            } else {
                0.0
            }
        });
        for b in 0..M {
            if active[b] && pap[b] <= 0.0 {
                active[b] = false;
            }
        }
        let rr = axpy_pair::<M>(x, r, &p, &w, &alpha);
        for b in 0..M {
            if active[b] {
                iterations[b] += 1;
                if rr[b].sqrt() <= tol * bnorm[b] {
                    active[b] = false;
                }
            }
        }
        precond(r, &mut w);
        let (rz2, mean) = null.projected_dot::<M>(r, &w);
        let beta: [f64; M] = std::array::from_fn(|b| if active[b] { rz2[b] / rz[b] } else { 0.0 });
        rz = rz2;
        update_directions::<M>(&mut p, &w, &null.dir, &mean, &beta, &active);
    }
    iterations
}

/// `p = P z + β p` on the active columns, `P z = z` less the translation means on their rows.
fn update_directions<const M: usize>(
    p: &mut [f64],
    z: &[f64],
    dir: &[u8],
    mean: &DirSums,
    beta: &[f64; M],
    active: &[bool; M],
) {
    p.par_chunks_mut(ROWS * M)
        .zip(z.par_chunks(ROWS * M))
        .zip(dir.par_chunks(ROWS))
        .for_each(|((pc, zc), dc)| {
            for ((pr, zr), &k) in pc.chunks_exact_mut(M).zip(zc.chunks_exact(M)).zip(dc) {
                let shift = if k > 0 {
                    mean[k as usize - 1]
                } else {
                    [0.0; 6]
                };
                for b in 0..M {
                    if active[b] {
                        pr[b] = (zr[b] - shift[b]) + beta[b] * pr[b];
                    }
                }
            }
        });
}

/// `x += α p`, `r -= α w`, column by column; returns the new `Σ r²` per column (summed over the
/// same fixed chunks as [`dots`], so it has the same bits as `dots(r, r)`).
fn axpy_pair<const M: usize>(
    x: &mut [f64],
    r: &mut [f64],
    p: &[f64],
    w: &[f64],
    alpha: &[f64; M],
) -> [f64; M] {
    let parts: Vec<[f64; M]> = x
        .par_chunks_mut(ROWS * M)
        .zip(r.par_chunks_mut(ROWS * M))
        .zip(p.par_chunks(ROWS * M).zip(w.par_chunks(ROWS * M)))
        .map(|((xc, rc), (pc, wc))| {
            let mut s = [0.0; M];
            for ((xr, rr), (pr, wr)) in xc
                .chunks_exact_mut(M)
                .zip(rc.chunks_exact_mut(M))
                .zip(pc.chunks_exact(M).zip(wc.chunks_exact(M)))
            {
                for b in 0..M {
                    xr[b] += alpha[b] * pr[b];
                    rr[b] -= alpha[b] * wr[b];
                    s[b] += rr[b] * rr[b];
                }
            }
            s
        })
        .collect();
    sum_in_order(parts)
}
