//! Closed forms for small symmetric matrices (the leading `d × d` block of a 3 × 3 array,
//! `d` = 2 or 3): eigenvalues from the characteristic cubic in the normal form of Smith
//! (1961), its one well-separated root by Newton's method and the other two from the
//! quadratic that remains, and the inverse by the adjugate. They cost tens of nanoseconds
//! where an iterative eigendecomposition costs a microsecond. Separated eigenvalues come out
//! to a few ulps of the largest; a pair that (nearly) coincides only to about 1e-8 of it (a
//! double root of the cubic moves by the square root of the rounding). That is ample to tell
//! a well-conditioned fabric, whose adjugate inverse is exact to `condition × 1e-16`, from one
//! that needs the full decomposition, but not for reporting eigenvalues.

use super::fabric::Mat3;
use crate::cell::Dim;

/// The eigenvalues of the leading `d × d` block of the symmetric `m`, ascending (the unused
/// third entry is zero in 2D). Absolute errors are a few ulps of the largest magnitude for
/// separated eigenvalues, up to about 1e-8 of it for (nearly) equal ones in 3D.
pub fn eigenvalues(dim: Dim, m: &Mat3) -> [f64; 3] {
    match dim {
        Dim::Two => {
            let mean = 0.5 * (m[0][0] + m[1][1]);
            let half = 0.5 * (m[0][0] - m[1][1]);
            let r = half.hypot(m[0][1]);
            [mean - r, mean + r, 0.0]
        }
        Dim::Three => eigenvalues3(m),
    }
}

/// The 3D eigenvalues, ascending. Branch-free (both outcomes of each test are computed and
/// one is selected), so that a loop over many fabrics vectorises
/// ([`super::regular::FabricBatch`]).
#[inline(always)]
pub(crate) fn eigenvalues3(m: &Mat3) -> [f64; 3] {
    let off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let d = [m[0][0] - q, m[1][1] - q, m[2][2] - q];
    let p2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 2.0 * off;
    let p = (p2 / 6.0).sqrt();
    // det((M - qI) / p) / 2, in [-1, 1] up to rounding. Scaled by a reciprocal (a division
    // per entry had been a third of this function's time at 10^6 fabrics), before the
    // products, so that no scale of the fabric over- or underflows.
    let s = 1.0 / p;
    let b = |i: usize, j: usize| if i == j { d[i] * s } else { m[i][j] * s };
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(1, 2))
        - b(0, 1) * (b(0, 1) * b(2, 2) - b(1, 2) * b(0, 2))
        + b(0, 2) * (b(0, 1) * b(1, 2) - b(1, 1) * b(0, 2));
    let r = (0.5 * det).clamp(-1.0, 1.0);
    // The eigenvalues of (M - qI)/p are the roots of x³ - 3x - 2r, `2 cos((acos r - 2πk)/3)`;
    // with `x → -x` the polynomial of `-r`, so the root farthest from the other two (the
    // largest for r ≥ 0) is `far_root(|r|)` up to sign. It is a simple root for every r (at
    // least √3 from the others), and the other two are those of the quadratic left by
    // dividing it out: `(-y ± √(12 - 3y²))/2`.
    let y = far_root(r.abs());
    // `12 - 3y²` factored: `2 - y` is exact, so the small difference where the other two
    // nearly coincide (y near 2) is not the rounding of `3y²`.
    let rest = (3.0 * (2.0 - y) * (2.0 + y)).max(0.0).sqrt();
    let up = r >= 0.0;
    let x_top = if up { y } else { 0.5 * (y + rest) };
    let x_low = if up { -0.5 * (y + rest) } else { -y };
    let top = q + p * x_top;
    let low = q + p * x_low;
    let mid = 3.0 * q - top - low;
    // Rounding can swap the middle one with a neighbour when two are close: sorted by a
    // network of min and max (the same as a sort for numbers).
    let (lo, hi) = (low.min(mid), low.max(mid));
    let sorted = [lo.min(top), hi.min(top).max(lo), hi.max(top)];
    // A multiple of the identity has `p2 = 0` (and a fabric that is not finite may have `p2`
    // not a number: the caller checks).
    if p2 > 0.0 {
        sorted
    } else {
        [m[0][0], m[1][1], m[2][2]]
    }
}

/// The largest root of `y³ - 3y - 2s` for `s` in `[0, 1]`, `2 cos(acos(s) / 3)`, in
/// `[√3, 2]`: a least-squares cubic in `s` (within 1.4e-4 of it) and two Newton steps, which
/// leave it within an ulp or two (the error squares each step, and `3y² - 3 ≥ 6` there).
/// `acos` and two `cos` had cost a fifth of piece-wise's time at 10^6 fabrics.
#[inline(always)]
fn far_root(s: f64) -> f64 {
    let mut y = ((0.018_748_87 * s - 0.081_260_7) * s + 0.330_429_21) * s + 1.732_185_08;
    for _ in 0..2 {
        y -= (y * (y * y - 3.0) - 2.0 * s) / (3.0 * (y * y - 1.0));
    }
    y
}

/// The product `x y` of two 3 × 3 arrays. On zero-padded `d × d` blocks it is the product of
/// the blocks, zero-padded: the padding adds exact zeros. Written out for the fixed size
/// instead of loops over a run-time `d`.
#[inline(always)]
pub fn mul(x: &Mat3, y: &Mat3) -> Mat3 {
    // Plain loops: `array::from_fn` closures were left as calls (profiled at 10^6 spheres).
    let mut z = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            z[i][j] = x[i][0] * y[0][j] + x[i][1] * y[1][j] + x[i][2] * y[2][j];
        }
    }
    z
}

/// The adjugate inverse of a 3 × 3 array and the determinant it divides by; not a number
/// where the determinant is zero or not finite (the caller checks `det`). Branch-free, for
/// the vectorised loop of [`super::regular::FabricBatch`].
#[inline(always)]
pub(crate) fn adjugate_inverse3(m: &Mat3) -> (Mat3, f64) {
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let mut cof = [[0.0; 3]; 3];
    for (i, row) in cof.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = c(i, j);
        }
    }
    let det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
    // One division, not nine (they were most of this function's time at 10^6 fabrics); the
    // reciprocal adds at most an ulp to each entry.
    let r = 1.0 / det;
    let mut a = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            // The adjugate is the transposed cofactor matrix.
            a[i][j] = cof[j][i] * r;
        }
    }
    (a, det)
}

/// The inverse of the leading `d × d` block of the symmetric `m` by the adjugate (zero-padded
/// in 2D), or `None` when its determinant is zero or not finite. The relative error is about
/// the condition number times 1e-16.
pub fn inverse(dim: Dim, m: &Mat3) -> Option<Mat3> {
    let mut a = [[0.0; 3]; 3];
    match dim {
        Dim::Two => {
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            a[0][0] = m[1][1] / det;
            a[1][1] = m[0][0] / det;
            a[0][1] = -m[0][1] / det;
            a[1][0] = -m[1][0] / det;
        }
        Dim::Three => {
            let (inv, det) = adjugate_inverse3(m);
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            a = inv;
        }
    }
    Some(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, SymmetricEigen};

    fn rotation(a: f64, b: f64, c: f64) -> Matrix3<f64> {
        let r = nalgebra::Rotation3::from_euler_angles(a, b, c);
        *r.matrix()
    }

    /// `R diag(λ) Rᵀ` has the eigenvalues `λ`: checked for spreads up to 1e6, repeated
    /// eigenvalues and negative ones, against the construction and against nalgebra; to
    /// 1e-14 of the largest where they are separated, 1e-7 where two (nearly) coincide.
    #[test]
    fn eigenvalues_of_constructed_matrices() {
        let sets = [
            ([1.0, 2.0, 3.0], 1e-14),
            ([1.0, 1.0, 5.0], 1e-7),
            ([2.0, 2.0, 2.0], 1e-14),
            ([1e-6, 0.5, 1.0], 1e-14),
            ([-3.0, 0.25, 7.0], 1e-14),
            ([4.0, 4.0 + 1e-9, 9.0], 1e-7),
        ];
        for (k, (lam, tol)) in sets.iter().enumerate() {
            let r = rotation(0.3 + k as f64, -1.1 * k as f64, 0.7);
            let m = r * Matrix3::from_diagonal(&(*lam).into()) * r.transpose();
            let arr: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
            let got = eigenvalues(Dim::Three, &arr);
            let scale = lam.iter().map(|x: &f64| x.abs()).fold(0.0, f64::max);
            let mut nal: Vec<f64> = SymmetricEigen::new(m).eigenvalues.iter().copied().collect();
            nal.sort_by(f64::total_cmp);
            for i in 0..3 {
                assert!((got[i] - lam[i]).abs() <= tol * scale, "{lam:?}: {got:?}");
                assert!((got[i] - nal[i]).abs() <= tol * scale, "{nal:?}: {got:?}");
            }
        }
        let m2 = [[3.0, 1.0, 0.0], [1.0, 3.0, 0.0], [0.0; 3]];
        assert_eq!(eigenvalues(Dim::Two, &m2), [2.0, 4.0, 0.0]);
    }

    /// The far root against its trigonometric form `2 cos(acos(s)/3)`, over `[0, 1]` and at
    /// both ends, to 4 ulps of 2.
    #[test]
    fn the_far_root_is_the_trigonometric_one() {
        for i in 0..=100_000 {
            let s = f64::from(i) / 100_000.0;
            let want = 2.0 * (s.acos() / 3.0).cos();
            let got = far_root(s);
            assert!(
                (got - want).abs() <= 4.0 * 2.0 * f64::EPSILON,
                "{s}: {got} {want}"
            );
        }
    }

    /// Random rotations of random spectra (spreads up to 1e8, signs mixed, pairs that nearly
    /// coincide) against nalgebra: where every gap is above 1e-3 of the largest magnitude, to
    /// `2e-15 (1 + largest / gap)` of it (the closest pair's sensitivity to the rounding of the
    /// cubic's coefficients); to 1e-7 where two nearly coincide. (The trigonometric form this
    /// replaced met the same bounds: worst 0.85 of the first in both, 1.5e-8 against 1.3e-8
    /// now for the second.)
    #[test]
    fn eigenvalues_of_random_matrices_meet_nalgebra_s() {
        let mut rng = crate::test_rng::Lcg::new(99);
        let mut unit = || rng.unit();
        for k in 0..20_000 {
            let spread = 10f64.powf(8.0 * unit());
            let mut lam = [unit(), unit() * spread, unit() * spread];
            if k % 3 == 0 {
                lam[1] = lam[2] * (1.0 + 1e-9 * unit());
            }
            if k % 5 == 0 {
                lam[0] = -lam[0] * spread;
            }
            lam.sort_by(f64::total_cmp);
            let r = rotation(6.0 * unit(), 6.0 * unit(), 6.0 * unit());
            let m = r * Matrix3::from_diagonal(&lam.into()) * r.transpose();
            let arr: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
            let got = eigenvalues(Dim::Three, &arr);
            let mut nal: Vec<f64> = SymmetricEigen::new(m).eigenvalues.iter().copied().collect();
            nal.sort_by(f64::total_cmp);
            let scale = nal.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let gap = (nal[1] - nal[0]).min(nal[2] - nal[1]);
            let tol = if gap > 1e-3 * scale {
                2e-15 * (1.0 + scale / gap)
            } else {
                1e-7
            };
            for i in 0..3 {
                assert!(
                    (got[i] - nal[i]).abs() <= tol * scale,
                    "{k}: {nal:?} against {got:?}"
                );
            }
        }
    }

    /// `M · M⁻¹ = I` to rounding, and singular blocks are refused.
    #[test]
    fn adjugate_inverse() {
        let r = rotation(0.4, 1.3, -0.2);
        let m = r * Matrix3::from_diagonal(&[0.01, 1.0, 30.0].into()) * r.transpose();
        let arr: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
        let inv = inverse(Dim::Three, &arr).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let p: f64 = (0..3).map(|k| arr[i][k] * inv[k][j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((p - want).abs() < 1e-12, "{i}{j}: {p}");
            }
        }
        let m2 = [[2.0, 1.0, 0.0], [1.0, 3.0, 0.0], [0.0; 3]];
        let inv2 = inverse(Dim::Two, &m2).unwrap();
        assert_eq!(inv2[0], [0.6, -0.2, 0.0]);
        assert_eq!(
            inverse(
                Dim::Three,
                &[[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]]
            ),
            None
        );
    }
}
