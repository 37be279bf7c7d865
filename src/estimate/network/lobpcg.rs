//! The lowest eigenpairs of the pencil `K_s x = λ M x` by LOBPCG (Knyazev, SIAM J. Sci.
//! Comput. 23, 517, 2001) with a shifted inverse `(K_s + σ M)⁻¹` as the preconditioner.
//!
//! Each iteration searches the span of the current Ritz vectors `W`, their preconditioned
//! residuals `T (K_s W - M W Λ)` and the previous step `P`, by Rayleigh–Ritz on `K_s`. With the
//! shifted inverse as `T`, the residuals span what `(K_s + σ M)⁻¹ M W` spans next to `W`, so one
//! block solve per iteration is what subspace inverse iteration costs, while the three-term
//! space converges like a Krylov method. The residual is preconditioned rather than `M W`
//! because it is what shrinks: its solve carries no part along `W` to cancel.
//!
//! The new directions are made `M`-orthonormal to `W` by block Gram–Schmidt and among
//! themselves by SVQB (Stathopoulos & Wu, SIAM J. Sci. Comput. 23, 2165, 2002), each twice, in
//! dense products: a few passes over the vectors an iteration, beside the block solve's pass
//! over the factor.

use faer::sparse::SparseColMat;
use faer::{Accum, Mat, Par};

/// Eigenvectors iterated at once.
pub const BLOCK: usize = 6;
/// Iterations at most with the shifted inverse.
pub const ITERATIONS: usize = 30;
/// The lowest Ritz value's relative change between two iterations below which the search
/// stops: the eigenvalue's error is the square of the vector's, so its mode is then settled
/// to about `1e-5`, far below what the participation and the field show.
pub const SETTLED: f64 = 1e-10;

/// What a search found.
pub(super) struct Eigenpairs {
    /// The lowest Ritz values, ascending.
    pub values: Vec<f64>,
    /// Their `M`-orthonormal Ritz vectors.
    pub vectors: Mat<f64>,
    /// Block solves (one an iteration).
    pub iterations: usize,
    /// `‖K_s w₀ - λ₀ M w₀‖ / |λ₀|` at the end: how far the worst mode is from an eigenvector.
    pub residual: f64,
}

/// The metric `M` the eigenvectors are orthonormal in.
pub(super) trait Metric {
    /// `M w`.
    fn apply(&self, w: &Mat<f64>) -> Mat<f64>;
}

/// The lowest [`BLOCK`] eigenpairs of `K_s x = λ M x` from the columns of `start`, in at most
/// [`ITERATIONS`] iterations; `inverse` applies `(K_s + σ M)⁻¹` or an approximation of it (any
/// positive definite one converges, the better the faster). `None` when a Rayleigh–Ritz step
/// fails.
pub(super) fn lowest_eigenpairs(
    ks_lower: &SparseColMat<usize, f64>,
    inverse: impl Fn(&Mat<f64>) -> Mat<f64>,
    metric: &impl Metric,
    start: &Mat<f64>,
) -> Option<Eigenpairs> {
    let b = BLOCK.min(start.nrows());
    let start = svqb(start.subcols(0, b.min(start.ncols())).to_owned(), metric);
    let ritz = rayleigh_ritz(ks_lower, &start)?;
    let mut lambda = ritz.values;
    let mut w = &start * ritz.coef.subcols(0, start.ncols().min(b));
    let mut kw = &ritz.kv * ritz.coef.subcols(0, w.ncols());
    let mut step: Option<Mat<f64>> = None;
    let mut iterations = 0;
    while iterations < ITERATIONS {
        iterations += 1;
        let mw = metric.apply(&w);
        let r = Mat::from_fn(w.nrows(), w.ncols(), |i, j| {
            kw[(i, j)] - mw[(i, j)] * lambda[j]
        });
        let z = inverse(&r);
        let fresh = match &step {
            Some(p) => concat(&z, p),
            None => z,
        };
        let basis = concat(&w, &orthonormal_to(&w, fresh, metric));
        let previous = lambda[0];
        let ritz = rayleigh_ritz(ks_lower, &basis)?;
        let kept = b.min(basis.ncols());
        let c = ritz.coef.subcols(0, kept);
        // The first `w.ncols()` basis columns are the old `W`, so the rest of each new vector
        // is the step taken from it.
        let old = w.ncols();
        step = Some(basis.subcols(old, basis.ncols() - old) * c.subrows(old, c.nrows() - old));
        w = &basis * c;
        kw = &ritz.kv * c;
        lambda = ritz.values;
        lambda.truncate(kept);
        if (lambda[0] - previous).abs() <= SETTLED * lambda[0].abs() {
            break;
        }
    }
    let residual = residual_of_first(&kw, &w, &lambda, metric);
    Some(Eigenpairs {
        values: lambda,
        vectors: w,
        iterations,
        residual,
    })
}

/// `‖K_s w₀ - λ₀ M w₀‖ / |λ₀|` (infinite for `λ₀ = 0`).
fn residual_of_first(kw: &Mat<f64>, w: &Mat<f64>, lambda: &[f64], metric: &impl Metric) -> f64 {
    let w0 = w.subcols(0, 1).to_owned();
    let mw0 = metric.apply(&w0);
    let r: f64 = (0..w.nrows())
        .map(|i| (kw[(i, 0)] - lambda[0] * mw0[(i, 0)]).powi(2))
        .sum::<f64>()
        .sqrt();
    r / lambda[0].abs()
}

/// The columns of `a` then those of `b`.
fn concat(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    let (ca, cb) = (a.ncols(), b.ncols());
    Mat::from_fn(a.nrows(), ca + cb, |i, j| {
        if j < ca { a[(i, j)] } else { b[(i, j - ca)] }
    })
}

/// The columns of `y` made `M`-orthogonal to the `M`-orthonormal `w` and `M`-orthonormal
/// among themselves, dependent ones dropped: block Gram–Schmidt against `w`, then SVQB, twice,
/// since each pass leaves rounding errors of the order of `ε` over the conditioning it met,
/// which the second pass, meeting a nearly orthonormal block, removes. A column left with less
/// than [`LOST`] of its length by the first projection lies in the span of `w` and is dropped
/// before SVQB's column scaling could blow its rounding up to a direction.
fn orthonormal_to(w: &Mat<f64>, mut y: Mat<f64>, metric: &impl Metric) -> Mat<f64> {
    let before = m_norms(&y, metric);
    for pass in 0..2 {
        let c = w.transpose() * metric.apply(&y);
        y -= w * c;
        if pass == 0 {
            let after = m_norms(&y, metric);
            let kept: Vec<usize> = (0..y.ncols())
                .filter(|&j| after[j] > LOST * before[j])
                .collect();
            y = Mat::from_fn(y.nrows(), kept.len(), |i, k| y[(i, kept[k])]);
        }
        y = svqb_pass(y, metric);
    }
    y
}

/// The share of a column's length below which its projection counts as lost (as in
/// modified Gram–Schmidt's usual test).
const LOST: f64 = 1e-10;

/// The `M`-norm of every column.
fn m_norms(y: &Mat<f64>, metric: &impl Metric) -> Vec<f64> {
    let my = metric.apply(y);
    (0..y.ncols())
        .map(|j| {
            (0..y.nrows())
                .map(|i| y[(i, j)] * my[(i, j)])
                .sum::<f64>()
                .max(0.0)
                .sqrt()
        })
        .collect()
}

/// A squared singular value of the column-scaled block, relative to the largest, at or below
/// which its direction counts as dependent and is dropped (a singular value of `1e-6`: the
/// rounding it amplifies stays near `1e-10`, which the second pass removes).
const DEPENDENT: f64 = 1e-12;

/// An `M`-orthonormal basis of the span of `y`'s columns: SVQB twice.
fn svqb(y: Mat<f64>, metric: &impl Metric) -> Mat<f64> {
    svqb_pass(svqb_pass(y, metric), metric)
}

/// One SVQB pass: with `D` the inverse column norms and `D Yᵀ M Y D = Q Θ Qᵀ`,
/// `Y D Q Θ^{-1/2}` over the `Θ` above [`DEPENDENT`].
fn svqb_pass(y: Mat<f64>, metric: &impl Metric) -> Mat<f64> {
    if y.ncols() == 0 {
        return y;
    }
    let gram = y.transpose() * metric.apply(&y);
    let d: Vec<f64> = (0..y.ncols())
        .map(|j| {
            let g = gram[(j, j)];
            if g > 0.0 { 1.0 / g.sqrt() } else { 0.0 }
        })
        .collect();
    let scaled = Mat::from_fn(y.ncols(), y.ncols(), |i, j| d[i] * gram[(i, j)] * d[j]);
    let Ok(eig) = scaled.self_adjoint_eigen(faer::Side::Lower) else {
        return Mat::zeros(y.nrows(), 0);
    };
    let theta = eig.S();
    let largest = (0..y.ncols()).map(|i| theta[i]).fold(0.0, f64::max);
    let kept: Vec<usize> = (0..y.ncols())
        .filter(|&i| theta[i] > DEPENDENT * largest && theta[i] > 0.0)
        .collect();
    let u = eig.U();
    let map = Mat::from_fn(y.ncols(), kept.len(), |i, k| {
        d[i] * u[(i, kept[k])] / theta[kept[k]].sqrt()
    });
    &y * map
}

/// `K_s x` from its lower triangle: `L x + Lᵀ x - diag x`.
pub(super) fn apply_symmetric(ks_lower: &SparseColMat<usize, f64>, x: &Mat<f64>) -> Mat<f64> {
    let n = x.nrows();
    let mut y = Mat::<f64>::zeros(n, x.ncols());
    let a = ks_lower.as_ref();
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        y.as_mut(),
        Accum::Replace,
        a,
        x.as_ref(),
        1.0,
        Par::Seq,
    );
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        y.as_mut(),
        Accum::Add,
        a.transpose(),
        x.as_ref(),
        1.0,
        Par::Seq,
    );
    for j in 0..n {
        let rows = a.row_idx_of_col_raw(j);
        let vals = a.val_of_col(j);
        for (r, v) in rows.iter().zip(vals) {
            if *r == j {
                for c in 0..x.ncols() {
                    y[(j, c)] -= v * x[(j, c)];
                }
            }
        }
    }
    y
}

/// A Rayleigh–Ritz step: the Ritz values, their vectors' coefficients and `K_s` on the basis.
struct Ritz {
    /// The Ritz values, ascending.
    values: Vec<f64>,
    /// The coefficients of their vectors in the basis (column `k` for value `k`).
    coef: Mat<f64>,
    /// `K_s V`, from which `K_s` on any Ritz vector follows without another product.
    kv: Mat<f64>,
}

/// The Ritz values of `K_s` on the `M`-orthonormal basis `v`.
fn rayleigh_ritz(ks_lower: &SparseColMat<usize, f64>, v: &Mat<f64>) -> Option<Ritz> {
    let b = v.ncols();
    if b == 0 {
        return None;
    }
    let kv = apply_symmetric(ks_lower, v);
    // Only the lower triangle is read.
    let small = v.transpose() * &kv;
    let eig = small.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let mut order: Vec<usize> = (0..b).collect();
    order.sort_by(|&i, &j| eig.S()[i].total_cmp(&eig.S()[j]));
    let values: Vec<f64> = order.iter().map(|&i| eig.S()[i]).collect();
    let u = eig.U();
    let coef = Mat::from_fn(b, b, |r, c| u[(r, order[c])]);
    Some(Ritz { values, coef, kv })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::sparse::Triplet;

    struct Plain;
    impl Metric for Plain {
        fn apply(&self, w: &Mat<f64>) -> Mat<f64> {
            w.clone()
        }
    }

    /// A banded symmetric matrix with a cluster of negative diagonal entries, its lower
    /// triangle, and its spectrum ascending from faer's dense symmetric eigensolver (the
    /// reference).
    fn banded() -> (Mat<f64>, SparseColMat<usize, f64>, Vec<f64>) {
        let n = 120;
        let k = Mat::from_fn(n, n, |i, j| {
            let d = i.abs_diff(j);
            match d {
                0 if i % 17 == 3 => -2.0 - (i % 5) as f64,
                0 => 50.0 + (i % 7) as f64,
                1 => -1.5,
                3 => 0.25 * (((i + j) % 3) as f64 - 1.0),
                _ => 0.0,
            }
        });
        let eig = k.self_adjoint_eigen(faer::Side::Lower).unwrap();
        let mut lam: Vec<f64> = (0..n).map(|i| eig.S()[i]).collect();
        lam.sort_by(f64::total_cmp);
        assert!(lam[5] < 0.0, "{lam:?}");
        let mut trip = Vec::new();
        for j in 0..n {
            for i in j..n {
                if k[(i, j)] != 0.0 {
                    trip.push(Triplet::new(i, j, k[(i, j)]));
                }
            }
        }
        let lower = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip).unwrap();
        (k, lower, lam)
    }

    /// A smooth start with no special relation to the eigenvectors.
    fn smooth_start(n: usize) -> Mat<f64> {
        Mat::from_fn(n, BLOCK, |i, j| {
            1.0 + (((i + 1) * (7919 + 104_729 * j)) % 997) as f64 / 997.0
        })
    }

    /// The found pairs against the dense spectrum: the lowest to `tol`, the others Ritz values
    /// never below the eigenvalue of their rank, and the lowest vector an eigenvector.
    fn check(k: &Mat<f64>, lam: &[f64], found: &Eigenpairs, tol: f64) {
        let v = &found.values;
        assert!(
            (v[0] - lam[0]).abs() <= tol * lam[0].abs(),
            "{v:?} vs {lam:?}"
        );
        for (r, (f, l)) in v.iter().zip(lam).enumerate() {
            assert!(*f >= l - 1e-12 * lam[0].abs(), "{r}: {v:?}");
        }
        let x = found.vectors.col(0).to_owned();
        let r = k * &x - &x * faer::Scale(v[0]);
        assert!(r.norm_l2() < 1e-4 * lam[0].abs(), "{}", r.norm_l2());
        let gram = found.vectors.transpose() * &found.vectors;
        let off = (&gram - Mat::<f64>::identity(v.len(), v.len())).norm_max();
        assert!(off < 1e-12, "orthonormality {off}");
    }

    #[test]
    fn the_lowest_eigenpairs_of_an_indefinite_banded_matrix() {
        // The preconditioner is the exact inverse of K + σ I with σ above the most negative
        // eigenvalue's magnitude.
        let (k, lower, lam) = banded();
        let n = k.nrows();
        let sigma = 1.25 * lam[0].abs();
        let shifted = &k + Mat::<f64>::identity(n, n) * faer::Scale(sigma);
        let llt = shifted.llt(faer::Side::Lower).unwrap();
        let found = lowest_eigenpairs(&lower, |r| llt.solve(r), &Plain, &smooth_start(n)).unwrap();
        assert!(found.iterations < ITERATIONS, "{}", found.iterations);
        check(&k, &lam, &found, 1e-10);
        // Where the spectrum is not degenerate the other Ritz values are close to theirs too
        // (the sixth and seventh eigenvalues differ by 4e-4).
        for r in 1..5 {
            assert!(found.values[r] - lam[r] <= 1e-6 * lam[0].abs(), "{r}");
        }
        // The reported residual is the lowest pair's, recomputed from the dense matrix.
        let x = found.vectors.col(0).to_owned();
        let r = (&k * &x - &x * faer::Scale(found.values[0])).norm_l2() / lam[0].abs();
        assert!(
            (found.residual - r).abs() <= 1e-6 * r + 1e-14,
            "{} vs {r}",
            found.residual
        );
    }
}
