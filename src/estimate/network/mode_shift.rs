//! The shifts `σ` at which the mode search tries to factor `K_s + σ I` by Cholesky: the first
//! that succeeds lies above the most negative eigenvalue's magnitude, and the closer it lies
//! to it, the better its inverse preconditions the search. Every attempt below `|λ_min|` is
//! a wasted (if partial) factorization, so the sequence starts where the matrix itself says
//! `λ_min` cannot be above: the lowest eigenvalue of any particle's diagonal block of `K_s`.
//!
//! By Cauchy's interlacing theorem a principal submatrix's lowest eigenvalue is not below the
//! matrix's, so that block value `β` bounds `λ_min ≤ β` (and the gauge metric `M ≤ I` only
//! makes a negative Rayleigh quotient more negative). Where the worst mode is one particle
//! rolling, as on the engines' packings, `β` is close to `λ_min` and the first shift
//! `1.25 |β|` factors; where it is collective, the shifts grow by 4 until one does.

/// The first shift over `|β|`.
pub(super) const MARGIN: f64 = 1.25;
/// The growth of the shift after a failed factorization.
const GROWTH: f64 = 4.0;
/// The largest shift tried, relative to the median diagonal entry `s`.
const LARGEST: f64 = 1e-2;
/// Without a negative block, the relative shifts tried (the negative modes are collective).
const LADDER: [f64; 8] = [1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2];

/// The shifts to try, ascending, for `K_s` of median diagonal entry `s` and block bound
/// `beta` ([`ParticleBlocks::lowest_eigenvalue`](super::particle_blocks::ParticleBlocks::lowest_eigenvalue)).
pub(super) fn shifts(beta: f64, s: f64) -> Vec<f64> {
    if beta >= 0.0 || !beta.is_finite() {
        return LADDER.iter().map(|mu| mu * s).collect();
    }
    let first = MARGIN * beta.abs();
    let mut out: Vec<f64> = std::iter::successors(Some(first), |sigma| Some(sigma * GROWTH))
        .take_while(|&sigma| sigma < LARGEST * s)
        .collect();
    // The largest shift closes the sequence (or is the only one, when `first` is beyond it).
    out.push(first.max(LARGEST * s));
    out
}

#[cfg(test)]
mod tests {
    use super::super::element::Layout;
    use super::super::particle_blocks::ParticleBlocks;
    use super::super::symmetric_part::SymmetricPart;
    use super::*;
    use crate::cell::Dim;
    use faer::Mat;

    #[test]
    fn the_block_bound_lies_above_the_lowest_eigenvalue_and_below_every_block_value() {
        // Two particles with six unknowns each and a coupling: β is the lower of the two
        // blocks' lowest eigenvalues (dense reference), and not below the matrix's lowest
        // (interlacing), for a few couplings.
        for c in [0.0, 3.0, 30.0] {
            let n = 12;
            let k = Mat::from_fn(n, n, |i, j| match (i == j, i / 6 == j / 6) {
                (true, _) if i == 4 => -20.0,
                (true, _) => 100.0 + i as f64,
                (false, true) => ((i * 3 + j * 3) % 5) as f64 - 2.0,
                (false, false) => c * (((i + 2 * j) % 3) as f64 - 1.0) * 0.1,
            });
            let k = (&k + k.transpose()) * faer::Scale(0.5);
            let asm = super::super::modes::tests::assembly(&k);
            let ks = SymmetricPart::new(&asm).unwrap();
            let lay = Layout::new(Dim::Three, true);
            let beta = ParticleBlocks::new(&asm, &ks, &lay).lowest_eigenvalue();
            let lowest = |a: Mat<f64>| {
                a.self_adjoint_eigenvalues(faer::Side::Lower)
                    .unwrap()
                    .into_iter()
                    .fold(f64::INFINITY, f64::min)
            };
            let blocks = (0..2)
                .map(|p| lowest(k.submatrix(6 * p, 6 * p, 6, 6).to_owned()))
                .fold(f64::INFINITY, f64::min);
            assert!(
                (beta - blocks).abs() < 1e-12 * blocks.abs(),
                "{beta} vs {blocks}"
            );
            assert!(beta >= lowest(k.clone()) - 1e-12, "coupling {c}");
            // The first shift is above |β| and the shifts ascend.
            let s = shifts(beta, 100.0);
            assert!(
                s[0] > beta.abs() && s.windows(2).all(|w| w[0] < w[1]),
                "{s:?}"
            );
        }
    }
}
