//! The closed-form inversion of local fabrics (`fabric::invert_fast`, used by the streamed
//! piece-wise sum) against the eigendecomposition (`fabric::invert`), on random fabrics from
//! well conditioned to singular, in 2D and 3D, under every policy: the same class, the same
//! inverse to rounding, the same condition number, and a Penrose residual at rounding level
//! (the condition number times 1e-13).

use granmod::cell::Dim;
use granmod::estimate::fabric::{LocalPolicy, LocalStatus, Mat3, invert, invert_fast};

/// A fabric `Σ l⊗l` of `k` branch vectors with components drawn by `rnd`; `flat` squeezes the
/// last axis, making the fabric ill-conditioned (or singular at zero).
fn fabric(dim: Dim, k: usize, flat: f64, rnd: &mut impl FnMut() -> f64) -> Mat3 {
    let d = dim.n();
    let mut f = [[0.0; 3]; 3];
    for _ in 0..k {
        let mut l = [0.0; 3];
        for x in l.iter_mut().take(d) {
            *x = rnd() - 0.5;
        }
        l[d - 1] *= flat;
        for i in 0..d {
            for j in 0..d {
                f[i][j] += l[i] * l[j];
            }
        }
    }
    f
}

fn max_abs(m: &Mat3) -> f64 {
    m.iter().flatten().fold(0.0, |a, x| a.max(x.abs()))
}

#[test]
fn closed_form_inverse_equals_the_eigendecomposition() {
    let mut seed = 7u64;
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let policies = [
        LocalPolicy::PseudoInverse,
        LocalPolicy::Exclude,
        LocalPolicy::Regularize(0.1),
    ];
    let mut fast_regular = 0;
    for dim in [Dim::Two, Dim::Three] {
        for flat in [1.0, 0.1, 1e-2, 1e-3, 1e-5, 0.0] {
            for k in 1..8 {
                let f = fabric(dim, k, flat, &mut rnd);
                for policy in policies {
                    let slow = invert(dim, f, policy);
                    let fast = invert_fast(dim, f, policy);
                    assert_eq!(fast.status, slow.status, "{dim:?} k {k} flat {flat}");
                    let scale = max_abs(&slow.a).max(f64::MIN_POSITIVE);
                    for i in 0..3 {
                        for j in 0..3 {
                            let e = (fast.a[i][j] - slow.a[i][j]).abs() / scale;
                            assert!(e < 1e-10, "{dim:?} k {k} flat {flat} {policy}: {e}");
                        }
                    }
                    if slow.status == LocalStatus::Regular {
                        let c = (fast.condition - slow.condition).abs() / slow.condition;
                        assert!(
                            c < 1e-6,
                            "condition {} vs {}",
                            fast.condition,
                            slow.condition
                        );
                        // Rounding level: the condition number times a few hundred ulps.
                        let bound = 1e-13 * (1.0 + slow.condition);
                        assert!(
                            fast.residual < bound,
                            "residual {} (eigendecomposition {}), condition {}",
                            fast.residual,
                            slow.residual,
                            slow.condition
                        );
                        fast_regular += usize::from(fast.condition < 1e4);
                    }
                }
            }
        }
    }
    // The closed form did run (clearly regular fabrics take it).
    assert!(
        fast_regular > 20,
        "{fast_regular} fabrics took the closed form"
    );
}

/// Near the closed form's limit (condition 9 000) the pseudo-inverse filter moves the weight
/// of the weakest direction by `(μ/λ)² = 8.1e-9` of itself, far above the rounding of the
/// adjugate there (about 1e-12): the closed form must carry that shift, and the same one as
/// the eigendecomposition's `λ / (λ² + μ²)`, not just invert `F`.
#[test]
fn the_closed_form_carries_the_pseudo_inverse_filter() {
    let lam = [1.0 / 9000.0, 0.4, 1.0];
    // A generic rotation (built as the closed forms' own tests build theirs), so that no
    // entry is trivially zero.
    let rot = nalgebra::Rotation3::from_euler_angles(0.4, -0.9, 1.3);
    let r: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| rot.matrix()[(i, j)]));
    let mut f: Mat3 = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            f[i][j] = (0..3).map(|k| r[i][k] * lam[k] * r[j][k]).sum();
        }
    }
    let fast = invert_fast(Dim::Three, f, LocalPolicy::PseudoInverse);
    let slow = invert(Dim::Three, f, LocalPolicy::PseudoInverse);
    let plain = invert_fast(Dim::Three, f, LocalPolicy::Exclude);
    assert_eq!(fast.status, LocalStatus::Regular);
    assert!(
        (fast.condition / 9000.0 - 1.0).abs() < 1e-9,
        "{}",
        fast.condition
    );
    // The filter's weights from the construction, against which both are measured.
    let mu = 1.0 / LocalPolicy::condition_limit();
    let mut want = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            want[i][j] = (0..3)
                .map(|k| r[i][k] * (lam[k] / (lam[k] * lam[k] + mu * mu)) * r[j][k])
                .sum();
        }
    }
    let scale = max_abs(&want);
    let gap = |a: &Mat3| {
        (0..9)
            .map(|t| (a[t / 3][t % 3] - want[t / 3][t % 3]).abs())
            .fold(0.0, f64::max)
            / scale
    };
    // The shift itself: 8.1e-9 of the largest weight (9000).
    assert!(gap(&plain.a) > 5e-9, "{}", gap(&plain.a));
    assert!(gap(&fast.a) < 1e-11, "closed form {}", gap(&fast.a));
    assert!(gap(&slow.a) < 1e-11, "eigendecomposition {}", gap(&slow.a));
    assert!(fast.residual < 1e-11, "{}", fast.residual);
}
