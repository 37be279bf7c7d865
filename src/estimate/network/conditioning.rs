//! The condition number estimate the direct solver reports: power and inverse iterations on the
//! matrix it factored.

use faer::Mat;

/// Power and inverse iterations behind [`super::NetworkReport::condition`].
pub const CONDITION_ITERATIONS: usize = 20;

/// `λ_max / λ_min` of the symmetric positive definite `M` (see
/// [`super::NetworkReport::condition`]), given `M x` and `M⁻¹ x`.
pub(super) fn condition_estimate(
    n: usize,
    apply: impl Fn(&Mat<f64>) -> Mat<f64>,
    solve: impl Fn(&Mat<f64>) -> Mat<f64>,
) -> f64 {
    if n == 0 {
        return 1.0;
    }
    // A fixed start with a component along every eigenvector of practical interest.
    let start = Mat::from_fn(n, 1, |i, _| 1.0 + ((i * 7919) % 97) as f64 / 97.0);
    let rayleigh = |x: &Mat<f64>, mx: &Mat<f64>| {
        (0..n).map(|i| x[(i, 0)] * mx[(i, 0)]).sum::<f64>()
            / (0..n).map(|i| x[(i, 0)] * x[(i, 0)]).sum::<f64>()
    };
    let normalized = |x: Mat<f64>| {
        let s = x.norm_l2();
        if s > 0.0 && s.is_finite() {
            x * faer::Scale(1.0 / s)
        } else {
            x
        }
    };
    let mut x = normalized(start.clone());
    let mut top = 0.0;
    for _ in 0..CONDITION_ITERATIONS {
        let mx = apply(&x);
        top = rayleigh(&x, &mx);
        x = normalized(mx);
    }
    let mut y = normalized(start);
    let mut low = f64::INFINITY;
    for _ in 0..CONDITION_ITERATIONS {
        let z = solve(&y);
        // y·M⁻¹y / y·y bounds 1/λ_min from below.
        low = 1.0 / rayleigh(&y, &z);
        y = normalized(z);
    }
    if low > 0.0 && low.is_finite() {
        top / low
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn condition_estimate_of_a_known_spectrum() {
        // M = Q diag(λ) Qᵀ with a Householder Q, λ from 1e-3 to 1e5 with gaps at both ends
        // (0.5 below the top, 3× above the bottom): κ = 1e8, which 20 power and inverse
        // iterations resolve to well under a percent, and never overestimate.
        let n = 40;
        let lam: Vec<f64> = (0..n)
            .map(|i| match i {
                0 => 1e-3,
                i if i == n - 1 => 1e5,
                i => 3e-3 + (5e4 - 3e-3) * i as f64 / n as f64,
            })
            .collect();
        let v = Mat::from_fn(n, 1, |i, _| ((i * 37) % 11) as f64 - 5.0);
        let vv = v.norm_l2().powi(2);
        let q = Mat::from_fn(n, n, |i, j| {
            (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[(i, 0)] * v[(j, 0)] / vv
        });
        let m = &q * Mat::from_fn(n, n, |i, j| if i == j { lam[i] } else { 0.0 }) * q.transpose();
        let minv =
            &q * Mat::from_fn(n, n, |i, j| if i == j { 1.0 / lam[i] } else { 0.0 }) * q.transpose();
        let k = condition_estimate(n, |x| &m * x, |x| &minv * x);
        assert!(k <= 1e8 * (1.0 + 1e-9), "{k:e} overestimates");
        assert!(k > 0.99e8, "{k:e}");
    }
}
