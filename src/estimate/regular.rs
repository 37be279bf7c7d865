//! Clearly regular local fabrics inverted in closed form, without their eigenvectors: the
//! closed-form eigenvalues give the condition number, and the inverse is the adjugate one.
//! One fabric at a time ([`invert_regular`]) or a batch at a time ([`FabricBatch`]): the
//! batch holds its fabrics entry by entry (structure of arrays) and computes every outcome
//! of every test before selecting one, so that its loop over the fabrics has no branches and
//! the compiler runs it on vector registers. One fabric at a time, the chain of square roots
//! and divisions of each fabric waited on itself: a third of piece-wise's time at 10^6
//! particles. Both forms run the same inlined arithmetic, so they agree bit for bit.

use super::fabric::{Fabric, LocalPolicy, LocalStatus, Mat3, penrose_residual};
use super::sym3::{adjugate_inverse3, eigenvalues, eigenvalues3, inverse, mul};
use crate::cell::Dim;

/// Fabrics whose closed-form condition number is below this are inverted by the adjugate;
/// the rest take the full eigendecomposition ([`super::fabric::invert`]). Far below
/// [`LocalPolicy::condition_limit`], so that the closed form's rounding (a few ulps of the
/// largest eigenvalue, 1e-12 of the smallest here) cannot move a fabric across the limit.
const CLOSED_FORM_LIMIT: f64 = 1e4;

/// The closed form of one fabric, computed whether or not the fabric is clearly regular
/// (`regular` says which), so that computing it takes no branch.
#[derive(Clone, Copy)]
struct Closed {
    a: Mat3,
    eigenvalues: [f64; 3],
    condition: f64,
    residual: f64,
    regular: bool,
}

impl Closed {
    fn fabric(&self, f: Mat3) -> Fabric {
        Fabric {
            f,
            a: self.a,
            eigenvalues: self.eigenvalues,
            condition: self.condition,
            status: LocalStatus::Regular,
            residual: self.residual,
        }
    }
}

/// The closed form of a 3D fabric.
#[inline(always)]
fn closed3(f: &Mat3, filtered: bool) -> Closed {
    let ev = eigenvalues3(f);
    let (f_inv, det) = adjugate_inverse3(f);
    finish(3, f, ev, f_inv, det != 0.0 && det.is_finite(), filtered)
}

/// The closed form of a 2D fabric (the leading 2 × 2 block).
#[inline(always)]
fn closed2(f: &Mat3, filtered: bool) -> Closed {
    let (f_inv, invertible) = inverse(Dim::Two, f).map_or(([[0.0; 3]; 3], false), |a| (a, true));
    finish(2, f, eigenvalues(Dim::Two, f), f_inv, invertible, filtered)
}

/// The inverse `A` from the adjugate one and the residual, for the eigenvalues `ev` of the
/// leading `d × d` block (ascending). Under [`LocalPolicy::PseudoInverse`] (`filtered`) each
/// direction's weight `λ / (λ² + μ²)` is `1 / (λ + μ²/λ)`, so `A = (F + μ² F⁻¹)⁻¹` (summed to
/// first order in `μ²`, which is exact to rounding for these fabrics); the other policies
/// leave regular fabrics as they are, `A = F⁻¹`.
///
/// The residual is the same Penrose-type check as the eigen path's, `A F A` against what the
/// weights make of it: `A - μ² A² F⁻¹` (the weights' `w - w²λ = μ² w² / λ`), which is `A` for
/// the other policies.
#[inline(always)]
fn finish(
    d: usize,
    f: &Mat3,
    ev: [f64; 3],
    f_inv: Mat3,
    invertible: bool,
    filtered: bool,
) -> Closed {
    let (low, top) = (ev[0], ev[d - 1]);
    let mu = top / LocalPolicy::condition_limit();
    let mu2 = mu * mu;
    let (a, expected) = if filtered {
        // `(F + μ² F⁻¹)⁻¹ = F⁻¹ - μ² F⁻³ + O(ε²)` relative to each direction's weight, with
        // `ε = (μ/λ)² ≤ (CLOSED_FORM_LIMIT / condition_limit)² = 1e-8`: the first-order term
        // is exact to rounding here, and costs two products where the second adjugate
        // inverse cost more. The Penrose target `A - μ² A² F⁻¹` is `F⁻¹ - 2 μ² F⁻³` to the
        // same order.
        let f_inv3 = mul(&mul(&f_inv, &f_inv), &f_inv);
        let (mut a, mut e) = (f_inv, f_inv);
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] -= mu2 * f_inv3[i][j];
                e[i][j] -= 2.0 * mu2 * f_inv3[i][j];
            }
        }
        (a, e)
    } else {
        (f_inv, f_inv)
    };
    Closed {
        a,
        eigenvalues: ev,
        condition: top / low,
        residual: penrose_residual(d, f, &a, &expected),
        regular: low > 0.0 && top <= CLOSED_FORM_LIMIT * low && invertible,
    }
}

/// The inverse of a clearly regular fabric (see the module doc); `None` when the fabric is
/// not clearly regular.
pub(super) fn invert_regular(dim: Dim, f: Mat3, policy: LocalPolicy) -> Option<Fabric> {
    let filtered = policy == LocalPolicy::PseudoInverse;
    let c = match dim {
        Dim::Three => closed3(&f, filtered),
        Dim::Two => closed2(&f, filtered),
    };
    c.regular.then(|| c.fabric(f))
}

/// Fabrics in a [`FabricBatch`].
pub(super) const LANES: usize = 32;

/// The symmetric entries `(i, j)` a batch holds, in the order of its rows.
const ENTRIES: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// Up to [`LANES`] fabrics and their closed forms, entry by entry. Symmetric fabrics (as
/// [`super::fabric::outer_sum`] builds them, `f[i][j]` and `f[j][i]` the same float) are
/// held by their 6 distinct entries.
pub(super) struct FabricBatch {
    f: [[f64; LANES]; 6],
    a: [[f64; LANES]; 9],
    eigenvalues: [[f64; LANES]; 3],
    condition: [f64; LANES],
    residual: [f64; LANES],
    regular: [bool; LANES],
}

impl FabricBatch {
    /// An empty batch (every lane a zero fabric, which is not regular).
    pub(super) fn new() -> FabricBatch {
        FabricBatch {
            f: [[0.0; LANES]; 6],
            a: [[0.0; LANES]; 9],
            eigenvalues: [[0.0; LANES]; 3],
            condition: [0.0; LANES],
            residual: [0.0; LANES],
            regular: [false; LANES],
        }
    }

    /// Put the symmetric fabric `f` in lane `lane`.
    #[inline]
    pub(super) fn set(&mut self, lane: usize, f: &Mat3) {
        for (row, &(i, j)) in self.f.iter_mut().zip(&ENTRIES) {
            row[lane] = f[i][j];
        }
    }

    /// The fabric in lane `lane`.
    #[inline(always)]
    pub(super) fn fabric(&self, lane: usize) -> Mat3 {
        let mut f = [[0.0; 3]; 3];
        for (row, &(i, j)) in self.f.iter().zip(&ENTRIES) {
            f[i][j] = row[lane];
            f[j][i] = row[lane];
        }
        f
    }

    /// Compute the closed form of every lane under `policy`.
    pub(super) fn invert(&mut self, dim: Dim, policy: LocalPolicy) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, checked just above.
            unsafe { self.invert_avx2(dim, policy) };
            return;
        }
        self.invert_lanes(dim, policy);
    }

    /// [`Self::invert_lanes`] on 4-wide vector registers. The arithmetic is the same
    /// operation for operation (no fused multiply-add, which would round differently), so
    /// the result is the same bit for bit on every processor.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn invert_avx2(&mut self, dim: Dim, policy: LocalPolicy) {
        self.invert_lanes(dim, policy);
    }

    #[inline(always)]
    fn invert_lanes(&mut self, dim: Dim, policy: LocalPolicy) {
        let filtered = policy == LocalPolicy::PseudoInverse;
        // One loop per dimension, so that the 3D one is straight-line code.
        match dim {
            Dim::Three => {
                for lane in 0..LANES {
                    let c = closed3(&self.fabric(lane), filtered);
                    self.store(lane, &c);
                }
            }
            Dim::Two => {
                for lane in 0..LANES {
                    let c = closed2(&self.fabric(lane), filtered);
                    self.store(lane, &c);
                }
            }
        }
    }

    #[inline(always)]
    fn store(&mut self, lane: usize, c: &Closed) {
        for (k, row) in self.a.iter_mut().enumerate() {
            row[lane] = c.a[k / 3][k % 3];
        }
        for (k, row) in self.eigenvalues.iter_mut().enumerate() {
            row[lane] = c.eigenvalues[k];
        }
        self.condition[lane] = c.condition;
        self.residual[lane] = c.residual;
        self.regular[lane] = c.regular;
    }

    /// The inverted fabric in lane `lane`, if it is clearly regular (after [`Self::invert`]).
    #[inline]
    pub(super) fn regular(&self, lane: usize) -> Option<Fabric> {
        self.regular[lane].then(|| self.closed(lane).fabric(self.fabric(lane)))
    }

    /// What [`Self::store`] put in lane `lane`.
    #[inline(always)]
    fn closed(&self, lane: usize) -> Closed {
        let mut a = [[0.0; 3]; 3];
        for (k, row) in self.a.iter().enumerate() {
            a[k / 3][k % 3] = row[lane];
        }
        Closed {
            a,
            eigenvalues: std::array::from_fn(|k| self.eigenvalues[k][lane]),
            condition: self.condition[lane],
            residual: self.residual[lane],
            regular: self.regular[lane],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fabric `Σ l⊗l` of `k` random branch vectors in `d` dimensions, the last axis
    /// squeezed by `flat` (down to ill-conditioned and singular), scaled by `scale`.
    fn fabric(rng: &mut crate::test_rng::Lcg, d: usize, k: usize, flat: f64, scale: f64) -> Mat3 {
        let mut f = [[0.0; 3]; 3];
        for _ in 0..k {
            let mut l = [0.0; 3];
            for x in l.iter_mut().take(d) {
                *x = rng.unit() - 0.5;
            }
            l[d - 1] *= flat;
            for i in 0..3 {
                for j in 0..3 {
                    f[i][j] += l[i] * l[j] * scale;
                }
            }
        }
        f
    }

    fn bits(f: &Option<Fabric>) -> Option<Vec<u64>> {
        f.map(|f| {
            let mut b: Vec<u64> = f.a.iter().flatten().map(|x| x.to_bits()).collect();
            b.extend(f.eigenvalues.iter().map(|x| x.to_bits()));
            b.extend([f.condition.to_bits(), f.residual.to_bits()]);
            b
        })
    }

    /// Every lane of a batch, inverted on vector registers (with and without AVX2 where the
    /// processor has it), is the one-at-a-time closed form bit for bit, and clearly regular
    /// in the same lanes: random fabrics from well conditioned to singular over 24 decades of
    /// scale, a zero fabric, multiples of the identity and non-finite entries, in 2D and 3D,
    /// under every policy.
    #[test]
    fn a_batch_is_the_one_at_a_time_closed_form_bit_for_bit() {
        let mut rng = crate::test_rng::Lcg::new(17);
        let policies = [
            LocalPolicy::PseudoInverse,
            LocalPolicy::Exclude,
            LocalPolicy::Regularize(0.1),
        ];
        let mut regular = 0;
        for dim in [Dim::Two, Dim::Three] {
            let d = dim.n();
            for round in 0..40 {
                let mut fabrics: Vec<Mat3> = (0..LANES)
                    .map(|lane| {
                        let flat = [1.0, 0.3, 1e-2, 1e-3, 1e-5, 0.0][lane % 6];
                        let scale = 10f64.powf(24.0 * rng.unit() - 12.0);
                        let k = 1 + rng.index() % 7;
                        fabric(&mut rng, d, k, flat, scale)
                    })
                    .collect();
                if round == 0 {
                    let eye: Mat3 = std::array::from_fn(|i| {
                        std::array::from_fn(|j| if i == j && i < d { 2.5 } else { 0.0 })
                    });
                    fabrics[0] = [[0.0; 3]; 3];
                    fabrics[1] = eye;
                    fabrics[2][0][0] = f64::NAN;
                    fabrics[3][1][1] = f64::INFINITY;
                }
                for policy in policies {
                    let mut batch = FabricBatch::new();
                    for (lane, f) in fabrics.iter().enumerate() {
                        batch.set(lane, f);
                    }
                    batch.invert(dim, policy);
                    let mut plain = FabricBatch::new();
                    for (lane, f) in fabrics.iter().enumerate() {
                        plain.set(lane, f);
                    }
                    plain.invert_lanes(dim, policy);
                    for (lane, f) in fabrics.iter().enumerate() {
                        let one = invert_regular(dim, *f, policy);
                        regular += usize::from(one.is_some());
                        assert_eq!(bits(&batch.regular(lane)), bits(&one), "{dim:?} {lane}");
                        assert_eq!(bits(&plain.regular(lane)), bits(&one), "{dim:?} {lane}");
                    }
                }
            }
        }
        // The cases reach both outcomes.
        assert!(
            regular > 500 && regular < 2 * 40 * LANES * 3 - 500,
            "{regular}"
        );
    }
}
