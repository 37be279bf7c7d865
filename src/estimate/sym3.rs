//! Closed forms for small symmetric matrices (the leading `d × d` block of a 3 × 3 array,
//! `d` = 2 or 3): eigenvalues by the trigonometric solution of the characteristic cubic
//! (Smith 1961) and the inverse by the adjugate. They cost tens of nanoseconds where an
//! iterative eigendecomposition costs a microsecond. Separated eigenvalues come out to a few
//! ulps of the largest; a pair that (nearly) coincides only to about 1e-8 of it (a double root
//! of the cubic moves by the square root of the rounding). That is ample to tell a
//! well-conditioned fabric, whose adjugate inverse is exact to `condition × 1e-16`, from one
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

fn eigenvalues3(m: &Mat3) -> [f64; 3] {
    let off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let d = [m[0][0] - q, m[1][1] - q, m[2][2] - q];
    let p2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 2.0 * off;
    if !(p2 > 0.0) {
        // A multiple of the identity (or not finite: the caller checks).
        return [m[0][0], m[1][1], m[2][2]];
    }
    let p = (p2 / 6.0).sqrt();
    // det((M - qI) / p) / 2, in [-1, 1] up to rounding. Scaled by a reciprocal (a division
    // per entry had been a third of this function's time at 10^6 fabrics), before the
    // products, so that no scale of the fabric over- or underflows.
    let s = 1.0 / p;
    let b = |i: usize, j: usize| if i == j { d[i] * s } else { m[i][j] * s };
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(1, 2))
        - b(0, 1) * (b(0, 1) * b(2, 2) - b(1, 2) * b(0, 2))
        + b(0, 2) * (b(0, 1) * b(1, 2) - b(1, 1) * b(0, 2));
    let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
    let top = q + 2.0 * p * phi.cos();
    let low = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    let mid = 3.0 * q - top - low;
    // Rounding can swap the middle one with a neighbour when two are close.
    let mut e = [low, mid, top];
    e.sort_by(f64::total_cmp);
    e
}

/// The product `x y` of two 3 × 3 arrays. On zero-padded `d × d` blocks it is the product of
/// the blocks, zero-padded: the padding adds exact zeros. Written out for the fixed size
/// instead of loops over a run-time `d`.
#[inline]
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
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            // One division, not nine (they were most of this function's time at 10^6
            // fabrics); the reciprocal adds at most an ulp to each entry.
            let r = 1.0 / det;
            for i in 0..3 {
                for j in 0..3 {
                    // The adjugate is the transposed cofactor matrix.
                    a[i][j] = cof[j][i] * r;
                }
            }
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
