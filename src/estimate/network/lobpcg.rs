//! The lowest eigenpairs of the pencil `K_s x = λ M x` by LOBPCG (Knyazev, SIAM J. Sci.
//! Comput. 23, 517, 2001) with a shifted inverse `(K_s + σ M)⁻¹` as the preconditioner.
//!
//! Each iteration searches the span of the current Ritz vectors `W`, their preconditioned
//! residuals and the previous step `P`, by Rayleigh–Ritz on `K_s`. With the shifted inverse
//! as preconditioner, `T (K_s W - M W Λ)` spans the same space as `(K_s + σ M)⁻¹ M W` next to
//! `W`, so one block solve per iteration is what subspace inverse iteration costs, while the
//! three-term space converges like a Krylov method: about half the block solves, at the
//! 2000-sphere Hertz fixture's shift, for the same settled eigenvalue (docs/
//! incremental_stiffness.md, "What the terms cost").

use faer::sparse::SparseColMat;
use faer::{Accum, Mat, Par};

/// Eigenvectors iterated at once.
pub const BLOCK: usize = 6;
/// Iterations at most.
pub const ITERATIONS: usize = 30;
/// The lowest Ritz value's relative change between two iterations below which the search
/// stops: the eigenvalue's error is the square of the vector's, so its mode is then settled
/// to about `1e-5`, far below what the participation and the field show.
pub const SETTLED: f64 = 1e-10;

/// The inner product the eigenvectors are orthonormal in, `aᵀ M b`, and `M` itself.
pub(super) trait Metric {
    /// `aᵀ M b`.
    fn dot(&self, a: faer::ColRef<'_, f64>, b: faer::ColRef<'_, f64>) -> f64;
    /// `M w`.
    fn apply(&self, w: &Mat<f64>) -> Mat<f64>;
}

/// The lowest [`BLOCK`] eigenvalues of `K_s x = λ M x` (ascending) and their `M`-orthonormal
/// Ritz vectors, with the number of block solves taken; `inverse` applies `(K_s + σ M)⁻¹`.
/// `None` when a Rayleigh–Ritz step fails.
pub(super) fn lowest_eigenpairs(
    ks_lower: &SparseColMat<usize, f64>,
    inverse: impl Fn(&Mat<f64>) -> Mat<f64>,
    metric: &impl Metric,
    n: usize,
) -> Option<(Vec<f64>, Mat<f64>, usize)> {
    let b = BLOCK.min(n);
    let mut start = Mat::from_fn(n, b, |i, j| {
        1.0 + (((i + 1) * (7919 + 104_729 * j)) % 997) as f64 / 997.0
    });
    start = orthonormal_basis(&[&start], metric);
    let (mut lambda, mut coef) = rayleigh_ritz(ks_lower, &start)?;
    let mut w = &start * coef.subcols(0, start.ncols().min(b));
    let mut step: Option<Mat<f64>> = None;
    let mut solves = 0;
    while solves < ITERATIONS {
        solves += 1;
        let z = inverse(&metric.apply(&w));
        let basis = match &step {
            Some(p) => orthonormal_basis(&[&w, &z, p], metric),
            None => orthonormal_basis(&[&w, &z], metric),
        };
        let previous = lambda[0];
        (lambda, coef) = rayleigh_ritz(ks_lower, &basis)?;
        let kept = b.min(basis.ncols());
        let c = coef.subcols(0, kept);
        // The first `w.ncols()` basis columns span the old `W` (it is M-orthonormal and comes
        // first), so the rest of each new vector is the step taken from it.
        let old = w.ncols();
        step = Some(basis.subcols(old, basis.ncols() - old) * c.subrows(old, c.nrows() - old));
        w = &basis * c;
        lambda.truncate(kept);
        if (lambda[0] - previous).abs() <= SETTLED * lambda[0].abs() {
            break;
        }
    }
    Some((lambda, w, solves))
}

/// An `M`-orthonormal basis of the columns of `blocks` in order (modified Gram–Schmidt, twice,
/// since the preconditioned directions become nearly parallel to `W` as it converges); a
/// column left with less than `1e-10` of its length is dropped as dependent.
fn orthonormal_basis(blocks: &[&Mat<f64>], metric: &impl Metric) -> Mat<f64> {
    let n = blocks.first().map_or(0, |b| b.nrows());
    let norm = |v: &[f64]| {
        let c = faer::ColRef::from_slice(v);
        metric.dot(c, c).max(0.0).sqrt()
    };
    let mut kept: Vec<Vec<f64>> = Vec::new();
    for block in blocks {
        for j in 0..block.ncols() {
            let mut v: Vec<f64> = block.col(j).iter().copied().collect();
            let before = norm(&v);
            for _ in 0..2 {
                for q in &kept {
                    let d = metric.dot(faer::ColRef::from_slice(q), faer::ColRef::from_slice(&v));
                    v.iter_mut().zip(q).for_each(|(x, y)| *x -= d * y);
                }
            }
            let after = norm(&v);
            if after > 1e-10 * before && after > 0.0 {
                v.iter_mut().for_each(|x| *x /= after);
                kept.push(v);
            }
        }
    }
    Mat::from_fn(n, kept.len(), |i, j| kept[j][i])
}

/// `K_s x` from its lower triangle: `L x + Lᵀ x - diag x`.
fn apply_symmetric(ks_lower: &SparseColMat<usize, f64>, x: &Mat<f64>) -> Mat<f64> {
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

/// The Ritz values (ascending) of `K_s` on the `M`-orthonormal basis `v` and the coefficients
/// of their vectors in it (column `k` for value `k`).
fn rayleigh_ritz(
    ks_lower: &SparseColMat<usize, f64>,
    v: &Mat<f64>,
) -> Option<(Vec<f64>, Mat<f64>)> {
    let (n, b) = (v.nrows(), v.ncols());
    if b == 0 {
        return None;
    }
    let kv = apply_symmetric(ks_lower, v);
    // Only the lower triangle is read.
    let small = Mat::from_fn(b, b, |i, j| {
        if i < j {
            return 0.0;
        }
        (0..n).map(|r| v[(r, i)] * kv[(r, j)]).sum::<f64>()
    });
    let eig = small.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let mut order: Vec<usize> = (0..b).collect();
    order.sort_by(|&i, &j| eig.S()[i].total_cmp(&eig.S()[j]));
    let lambda: Vec<f64> = order.iter().map(|&i| eig.S()[i]).collect();
    let u = eig.U();
    Some((lambda, Mat::from_fn(b, b, |r, c| u[(r, order[c])])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;

    struct Plain;
    impl Metric for Plain {
        fn dot(&self, a: faer::ColRef<'_, f64>, b: faer::ColRef<'_, f64>) -> f64 {
            (0..a.nrows()).map(|r| a[r] * b[r]).sum()
        }
        fn apply(&self, w: &Mat<f64>) -> Mat<f64> {
            w.clone()
        }
    }

    #[test]
    fn the_lowest_eigenpairs_of_an_indefinite_banded_matrix() {
        // A banded symmetric matrix with a cluster of negative diagonal entries: reference
        // spectrum from faer's dense symmetric eigensolver; the preconditioner is the exact
        // inverse of K + σ I with σ above the most negative eigenvalue's magnitude.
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
        let sigma = 1.25 * lam[0].abs();
        let shifted = &k + Mat::<f64>::identity(n, n) * faer::Scale(sigma);
        let llt = shifted.llt(faer::Side::Lower).unwrap();
        use faer::linalg::solvers::Solve;
        let (found, vecs, solves) = lowest_eigenpairs(&lower, |w| llt.solve(w), &Plain, n).unwrap();
        assert!(solves < ITERATIONS, "{solves}");
        // The lowest is what the search settles; the others are Ritz values, never below the
        // eigenvalue of their rank, and close to it where the spectrum is not degenerate
        // (the sixth and seventh here differ by 4e-4).
        assert!(
            (found[0] - lam[0]).abs() <= 1e-10 * lam[0].abs(),
            "{found:?}"
        );
        for (k, (f, l)) in found.iter().zip(&lam).enumerate() {
            assert!(*f >= l - 1e-12 * lam[0].abs(), "{k}: {found:?}");
            if k < 5 {
                assert!(f - l <= 1e-6 * lam[0].abs(), "{k}: {found:?}");
            }
        }
        // The lowest Ritz vector is an eigenvector: K v = λ v to the eigenvalue's accuracy.
        let v = vecs.col(0).to_owned();
        let r = &k * &v - &v * faer::Scale(found[0]);
        assert!(r.norm_l2() < 1e-4 * lam[0].abs(), "{}", r.norm_l2());
    }
}
