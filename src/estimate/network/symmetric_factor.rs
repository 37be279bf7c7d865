//! One sparse factorization of a symmetric matrix that does not assume it is definite: the
//! fill-reducing ordering and the supernodal structure are computed once ([`Symbolic`]) and
//! shared by every numeric factorization of the same pattern (each shift of the diagonal, the
//! solve and the mode search), and each numeric factorization is Cholesky `L Lᵀ` where that
//! succeeds, else an indefinite factor: `L D Lᵀ` without pivoting, or faer's supernodal
//! `L B Lᵀ` with Bunch–Kaufman pivoting inside each supernode (`B` block diagonal with 1×1 and
//! 2×2 blocks).
//!
//! An indefinite matrix is first factored as `L D Lᵀ` without pivoting, which is Cholesky's
//! code with a signed diagonal; at 16 000 spheres the pivoted `L B Lᵀ` took 1.7 times as long
//! as Cholesky on the same structure (25.6 s against 15.1 s, one timed run of each, the
//! LIGGGHTS Hertz fixture tiled 2³; in faer 0.24 its supernodal update goes through a copy of
//! the panel scaled by `B`, and each column is searched for its pivot). Without pivoting
//! nothing bounds the growth of `L`, so the unpivoted factor is kept only when a probe of its
//! backward error passes ([`PROBE_BACKWARD_ERROR`]); otherwise (or at an exactly zero pivot)
//! the pivoted `L B Lᵀ` is made. The stiffnesses of prestressed packings are springs minus a
//! small geometric term, so their pivots stay far from zero: the probe passed on the three
//! frictional LAMMPS fixtures and the LIGGGHTS Hertz one.
//!
//! Either factor gives the inertia for free: by Sylvester's law `D` (or `B`) and the matrix
//! have the same number of negative eigenvalues, so the factor counts the unstable modes
//! exactly (up to the eigenvalues within the backward error of zero).

use super::lobpcg::apply_symmetric;
use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::perm::PermRef;
use faer::sparse::SparseColMat;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, IntranodeLbltRef, LdltRef, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky, supernodal,
};
use faer::{Conj, Mat, Par, Side};

/// The ordering and supernodal structure of a symmetric pattern (lower triangle).
pub(super) struct Symbolic {
    inner: SymbolicCholesky<usize>,
}

impl Symbolic {
    /// The analysis of `lower`'s pattern (AMD ordering, supernodal structure).
    pub(super) fn new(lower: &SparseColMat<usize, f64>) -> Result<Symbolic> {
        let inner = factorize_symbolic_cholesky(
            lower.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams {
                // The intranode pivoting of `L B Lᵀ` exists only in the supernodal code; the
                // simplicial one would factor an indefinite matrix without any pivoting.
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(|e| Error::Invalid(format!("sparse symbolic factorization failed: {e:?}")))?;
        Ok(Symbolic { inner })
    }
}

/// What is known of a symmetric matrix's definiteness before it is factored, which decides the
/// factorizations tried.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Expect {
    /// Positive semi-definite by construction: Cholesky alone; where it fails the matrix has
    /// floppy modes, not negative ones, and needs no `L B Lᵀ` to say so.
    Semidefinite,
    /// Perhaps indefinite: Cholesky, else `L D Lᵀ`, else `L B Lᵀ`.
    Unknown,
    /// Certainly indefinite (a principal submatrix has a negative eigenvalue): `L D Lᵀ`, else
    /// `L B Lᵀ`, at once, since a Cholesky attempt could only fail, after up to a whole
    /// factorization's work.
    Indefinite,
}

impl Expect {
    /// [`Expect::Unknown`] when the matrix may have negative modes, else semi-definite.
    pub(super) fn may_be_indefinite(indefinite: bool) -> Expect {
        if indefinite {
            Expect::Unknown
        } else {
            Expect::Semidefinite
        }
    }
}

/// The numbers of negative, zero and positive eigenvalues of a factored matrix, from the
/// eigenvalues of its `B` (a pivot within the tolerance of zero counts as zero: a floppy mode
/// factors to a rounding-sized pivot of either sign).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct Inertia {
    /// Negative eigenvalues.
    pub negative: usize,
    /// Eigenvalues within the tolerance of zero.
    pub zero: usize,
    /// Positive eigenvalues.
    pub positive: usize,
}

/// Which factorization a [`SymmetricFactor`] holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum FactorKind {
    /// `L Lᵀ`: the matrix is positive definite.
    Cholesky,
    /// `L D Lᵀ` without pivoting, its backward error probed.
    Ldlt,
    /// `L B Lᵀ`, Bunch–Kaufman pivoting within supernodes.
    Lblt,
}

impl FactorKind {
    /// What the solver's description calls it.
    pub(super) fn name(self) -> &'static str {
        match self {
            FactorKind::Cholesky => "sparse Cholesky",
            FactorKind::Ldlt => "sparse L D Lᵀ (no pivoting; backward error probed)",
            FactorKind::Lblt => "sparse L B Lᵀ (Bunch-Kaufman pivoting within supernodes)",
        }
    }
}

/// An unpivoted `L D Lᵀ` is kept when the probe's normwise backward error
/// `‖K x̃ - b‖ / (‖K‖ ‖x̃‖ + ‖b‖)` (infinity norms) is at most this. Bunch–Kaufman's is of the
/// order of 1e-15 on the same matrices; the refinement against `K` that follows every indefinite
/// solve recovers a factor this far off in a few steps, while a factor spoiled by growth
/// misses by many orders more.
const PROBE_BACKWARD_ERROR: f64 = 1e-10;

/// How the numeric factor is held.
enum Factor {
    /// `L Lᵀ`: the matrix is positive definite.
    Llt,
    /// `L D Lᵀ`, and the inertia its `D` gives.
    Ldlt { inertia: Inertia },
    /// `L B Lᵀ` with the intranode pivoting permutation, and the inertia its `B` gives.
    Lblt {
        subdiag: Vec<f64>,
        fwd: Vec<usize>,
        inv: Vec<usize>,
        inertia: Inertia,
    },
}

/// A numeric factorization of one symmetric matrix on a [`Symbolic`] structure.
pub(super) struct SymmetricFactor<'s> {
    symbolic: &'s Symbolic,
    values: Vec<f64>,
    factor: Factor,
    par: Par,
}

impl<'s> SymmetricFactor<'s> {
    /// Cholesky of `lower` (the lower triangle of a symmetric matrix with `symbolic`'s
    /// pattern), or `None` when the matrix is not positive definite.
    pub(super) fn cholesky(
        symbolic: &'s Symbolic,
        lower: &SparseColMat<usize, f64>,
    ) -> Result<Option<SymmetricFactor<'s>>> {
        let s = &symbolic.inner;
        let par = faer::get_global_parallelism();
        let mut values = vec![0.0; s.len_val()];
        let mut mem = scratch(s.factorize_numeric_llt_scratch::<f64>(par, Default::default()))?;
        let ok = s
            .factorize_numeric_llt(
                &mut values,
                lower.as_ref(),
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .is_ok();
        Ok(ok.then_some(SymmetricFactor {
            symbolic,
            values,
            factor: Factor::Llt,
            par,
        }))
    }

    /// `L B Lᵀ` of `lower`, whatever its inertia, which is counted with pivots of magnitude
    /// up to `zero_pivot` as zero.
    pub(super) fn lblt(
        symbolic: &'s Symbolic,
        lower: &SparseColMat<usize, f64>,
        zero_pivot: f64,
    ) -> Result<SymmetricFactor<'s>> {
        let s = &symbolic.inner;
        let n = s.nrows();
        let par = faer::get_global_parallelism();
        let mut values = vec![0.0; s.len_val()];
        let (mut subdiag, mut fwd, mut inv) = (vec![0.0; n], vec![0usize; n], vec![0usize; n]);
        let mut mem =
            scratch(s.factorize_numeric_intranode_lblt_scratch::<f64>(par, Default::default()))?;
        s.factorize_numeric_intranode_lblt(
            &mut values,
            &mut subdiag,
            &mut fwd,
            &mut inv,
            lower.as_ref(),
            Side::Lower,
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        let inertia = count_inertia(s, &values, &subdiag, (&fwd, &inv), zero_pivot)?;
        Ok(SymmetricFactor {
            symbolic,
            values,
            factor: Factor::Lblt {
                subdiag,
                fwd,
                inv,
                inertia,
            },
            par,
        })
    }

    /// `L D Lᵀ` of `lower` without pivoting, or `None` at an exactly zero pivot or when the
    /// probe of its backward error fails ([`PROBE_BACKWARD_ERROR`]); the inertia is counted as
    /// in [`Self::lblt`].
    pub(super) fn ldlt(
        symbolic: &'s Symbolic,
        lower: &SparseColMat<usize, f64>,
        zero_pivot: f64,
    ) -> Result<Option<SymmetricFactor<'s>>> {
        let s = &symbolic.inner;
        let par = faer::get_global_parallelism();
        let mut values = vec![0.0; s.len_val()];
        let mut mem = scratch(s.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()))?;
        let factored = s.factorize_numeric_ldlt(
            &mut values,
            lower.as_ref(),
            Side::Lower,
            LdltRegularization::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if factored.is_err() {
            return Ok(None);
        }
        let inertia = count_ldlt_inertia(s, &values, zero_pivot)?;
        let f = SymmetricFactor {
            symbolic,
            values,
            factor: Factor::Ldlt { inertia },
            par,
        };
        Ok((probe_backward_error(&f, lower) <= PROBE_BACKWARD_ERROR).then_some(f))
    }

    /// An indefinite factor: `L D Lᵀ` where its probe passes, else `L B Lᵀ`.
    fn indefinite(
        symbolic: &'s Symbolic,
        lower: &SparseColMat<usize, f64>,
        zero_pivot: f64,
    ) -> Result<SymmetricFactor<'s>> {
        match Self::ldlt(symbolic, lower, zero_pivot)? {
            Some(f) => Ok(f),
            None => Self::lblt(symbolic, lower, zero_pivot),
        }
    }

    /// Cholesky where it succeeds, else an indefinite factor (`L D Lᵀ`, else `L B Lᵀ`; see
    /// [`Self::lblt`] for `zero_pivot`).
    pub(super) fn any(
        symbolic: &'s Symbolic,
        lower: &SparseColMat<usize, f64>,
        zero_pivot: f64,
    ) -> Result<SymmetricFactor<'s>> {
        match Self::cholesky(symbolic, lower)? {
            Some(f) => Ok(f),
            None => Self::indefinite(symbolic, lower, zero_pivot),
        }
    }

    /// The factorizations that `expect` calls for (`None` when a semi-definite matrix's
    /// Cholesky fails).
    pub(super) fn of(
        symbolic: &'s Symbolic,
        lower: &SparseColMat<usize, f64>,
        zero_pivot: f64,
        expect: Expect,
    ) -> Result<Option<SymmetricFactor<'s>>> {
        match expect {
            Expect::Semidefinite => Self::cholesky(symbolic, lower),
            Expect::Unknown => Self::any(symbolic, lower, zero_pivot).map(Some),
            Expect::Indefinite => Self::indefinite(symbolic, lower, zero_pivot).map(Some),
        }
    }

    /// Whether this is a Cholesky factor (the matrix is positive definite).
    pub(super) fn is_cholesky(&self) -> bool {
        matches!(self.factor, Factor::Llt)
    }

    /// Which factorization this is.
    pub(super) fn kind(&self) -> FactorKind {
        match self.factor {
            Factor::Llt => FactorKind::Cholesky,
            Factor::Ldlt { .. } => FactorKind::Ldlt,
            Factor::Lblt { .. } => FactorKind::Lblt,
        }
    }

    /// `A⁻¹ b` for every column of `b`.
    pub(super) fn solve(&self, b: &Mat<f64>) -> Mat<f64> {
        let s = &self.symbolic.inner;
        let mut x = b.clone();
        let Ok(mut mem) = scratch(s.solve_in_place_scratch::<f64>(b.ncols(), self.par)) else {
            // Out of memory for the scratch of one solve: a NaN answer, which every caller's
            // refinement or residual check rejects.
            return Mat::from_fn(b.nrows(), b.ncols(), |_, _| f64::NAN);
        };
        let stack = MemStack::new(&mut mem);
        match &self.factor {
            Factor::Llt => LltRef::new(s, &self.values).solve_in_place_with_conj(
                Conj::No,
                x.as_mut(),
                self.par,
                stack,
            ),
            Factor::Ldlt { .. } => LdltRef::new(s, &self.values).solve_in_place_with_conj(
                Conj::No,
                x.as_mut(),
                self.par,
                stack,
            ),
            Factor::Lblt {
                subdiag, fwd, inv, ..
            } => IntranodeLbltRef::new(
                s,
                &self.values,
                subdiag,
                PermRef::new_checked(fwd, inv, fwd.len()),
            )
            .solve_in_place_with_conj(Conj::No, x.as_mut(), self.par, stack),
        }
        x
    }

    /// The inertia of the factored matrix: all positive for Cholesky, from `B` otherwise.
    pub(super) fn inertia(&self) -> Inertia {
        match &self.factor {
            Factor::Llt => Inertia {
                negative: 0,
                zero: 0,
                positive: self.symbolic.inner.nrows(),
            },
            Factor::Ldlt { inertia } | Factor::Lblt { inertia, .. } => *inertia,
        }
    }
}

/// The normwise backward error `‖A x̃ - b‖∞ / (‖A‖∞ ‖x̃‖∞ + ‖b‖∞)` of one solve with `f`, `A`
/// given by its lower triangle, for a right-hand side with entries of both signs and varied
/// size (so that no structure of the matrix can hide a spoiled factor). Non-finite answers
/// give infinity.
fn probe_backward_error(f: &SymmetricFactor, lower: &SparseColMat<usize, f64>) -> f64 {
    let n = lower.nrows();
    let b = Mat::from_fn(n, 1, |i, _| {
        let h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
        (h as f64 / (1u64 << 24) as f64) - 0.5
    });
    let x = f.solve(&b);
    if !x.col(0).iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let residual = (apply_symmetric(lower, &x) - &b).norm_max();
    let err = residual / (symmetric_inf_norm(lower) * x.norm_max() + b.norm_max());
    if err.is_finite() { err } else { f64::INFINITY }
}

/// `‖A‖∞`, the largest absolute row sum, of a symmetric matrix given by its lower triangle.
fn symmetric_inf_norm(lower: &SparseColMat<usize, f64>) -> f64 {
    let mut row_sum = vec![0.0_f64; lower.nrows()];
    for j in 0..lower.ncols() {
        for (&i, a) in lower.row_idx_of_col_raw(j).iter().zip(lower.val_of_col(j)) {
            row_sum[i] += a.abs();
            if i != j {
                row_sum[j] += a.abs();
            }
        }
    }
    row_sum.into_iter().fold(0.0, f64::max)
}

/// The supernodal structure of a factor whose pivots are to be read (`what` names it in the
/// error): the symbolic analysis forces it, so the error is only a guard.
fn supernodal_of<'a>(
    s: &'a SymbolicCholesky<usize>,
    what: &str,
) -> Result<&'a supernodal::SymbolicSupernodalCholesky<usize>> {
    match s.raw() {
        SymbolicCholeskyRaw::Supernodal(sym) => Ok(sym),
        SymbolicCholeskyRaw::Simplicial(_) => Err(Error::Invalid(format!(
            "the {what} factor is not supernodal: its inertia cannot be read"
        ))),
    }
}

/// The inertia of an `L D Lᵀ` factor from the diagonal of each supernode's block, pivots of
/// magnitude up to `tol` counted as zero.
fn count_ldlt_inertia(s: &SymbolicCholesky<usize>, values: &[f64], tol: f64) -> Result<Inertia> {
    let sym = supernodal_of(s, "L D Lᵀ")?;
    let ldlt = supernodal::SupernodalLdltRef::new(sym, values);
    let mut count = Inertia::default();
    for sn in 0..sym.n_supernodes() {
        let d = ldlt.supernode(sn).val();
        for i in 0..d.ncols() {
            count.add(d[(i, i)], tol);
        }
    }
    Ok(count)
}

/// The inertia of an `L B Lᵀ` factor from the eigenvalues of its 1×1 and 2×2 blocks, pivots
/// of magnitude up to `tol` counted as zero.
fn count_inertia(
    s: &SymbolicCholesky<usize>,
    values: &[f64],
    subdiag: &[f64],
    (fwd, inv): (&[usize], &[usize]),
    tol: f64,
) -> Result<Inertia> {
    let sym = supernodal_of(s, "L B Lᵀ")?;
    let lblt = supernodal::SupernodalIntranodeLbltRef::new(
        sym,
        values,
        subdiag,
        PermRef::new_checked(fwd, inv, fwd.len()),
    );
    let mut count = Inertia::default();
    for sn in 0..sym.n_supernodes() {
        let node = lblt.supernode(sn);
        let b = node.val();
        let start = node.start();
        let mut i = 0;
        while i < b.ncols() {
            let off = subdiag[start + i];
            if off == 0.0 {
                count.add(b[(i, i)], tol);
                i += 1;
            } else {
                // A 2×2 block [a off; off c]: its two eigenvalues.
                let (a, c) = (b[(i, i)], b[(i + 1, i + 1)]);
                let (mid, half) = (0.5 * (a + c), (0.25 * (a - c) * (a - c) + off * off).sqrt());
                count.add(mid - half, tol);
                count.add(mid + half, tol);
                i += 2;
            }
        }
    }
    Ok(count)
}

impl Inertia {
    fn add(&mut self, pivot: f64, tol: f64) {
        if pivot < -tol {
            self.negative += 1;
        } else if pivot > tol {
            self.positive += 1;
        } else {
            self.zero += 1;
        }
    }
}

/// The scratch memory a factorization or solve asks for, or an error when it cannot be had.
fn scratch(req: faer::dyn_stack::StackReq) -> Result<MemBuffer> {
    MemBuffer::try_new(req).map_err(|_| {
        Error::Invalid(format!(
            "out of memory: the sparse factorization needs {} bytes of scratch",
            req.size_bytes()
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;

    /// The lower triangle of a dense symmetric matrix.
    fn lower(a: &Mat<f64>) -> SparseColMat<usize, f64> {
        let mut t = Vec::new();
        for j in 0..a.ncols() {
            for i in j..a.nrows() {
                if a[(i, j)] != 0.0 {
                    t.push(Triplet::new(i, j, a[(i, j)]));
                }
            }
        }
        SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &t).unwrap()
    }

    /// A symmetric banded matrix with a chosen number of negative diagonal entries and
    /// couplings strong enough that pivots must be chosen with care (zero diagonal entries).
    fn indefinite(n: usize, negatives: usize) -> Mat<f64> {
        Mat::from_fn(n, n, |i, j| {
            let (a, b) = (i.min(j), i.max(j));
            match b - a {
                0 if a % 5 == 3 => 0.0,
                0 if a < negatives => -3.0 - a as f64,
                0 => 4.0 + (a % 7) as f64,
                1 => 1.0 + (a % 3) as f64 * 0.5,
                3 => -0.7,
                _ => 0.0,
            }
        })
    }

    #[test]
    fn the_inertia_is_that_of_the_dense_eigenvalues_and_the_solve_is_exact() {
        for (n, neg) in [(40, 0), (40, 3), (61, 9), (12, 12)] {
            let a = indefinite(n, neg);
            let expect = dense_negative(&a);
            let sym = Symbolic::new(&lower(&a)).unwrap();
            let f = SymmetricFactor::any(&sym, &lower(&a), 1e-12).unwrap();
            assert_eq!(f.is_cholesky(), expect == 0);
            assert_inertia_and_solve(&f, &a, expect);
        }
    }

    /// The count of negative eigenvalues and an exact solve (residual at rounding level).
    fn assert_inertia_and_solve(f: &SymmetricFactor, a: &Mat<f64>, negative: usize) {
        let n = a.nrows();
        let i = f.inertia();
        assert_eq!(i.negative, negative, "n {n}, {:?}", f.kind());
        assert_eq!(i.negative + i.positive, n);
        let b = Mat::from_fn(n, 3, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        let x = f.solve(&b);
        let r = a * &x - &b;
        assert!(
            r.norm_max() < 1e-10 * b.norm_max(),
            "n {n}, {:?}: {}",
            f.kind(),
            r.norm_max()
        );
    }

    /// The dense eigenvalue count of `a`'s negative eigenvalues.
    fn dense_negative(a: &Mat<f64>) -> usize {
        let eig = a.self_adjoint_eigen(Side::Lower).unwrap();
        let s = eig.S();
        (0..a.nrows()).filter(|&i| s[i] < 0.0).count()
    }

    /// A matrix whose pivots need no exchange (each diagonal entry outweighs its row's
    /// couplings, so Gershgorin fixes the count; some of them negative) is factored as `L D Lᵀ`, with the dense count.
    #[test]
    fn a_diagonally_dominant_indefinite_matrix_takes_the_unpivoted_factor() {
        for (n, neg) in [(40, 3), (61, 20)] {
            let a = Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
                0 if i < neg => -8.0 - (i % 3) as f64,
                0 => 8.0 + (i % 7) as f64,
                1 => 1.0 + (i.min(j) % 3) as f64 * 0.5,
                3 => -0.7,
                _ => 0.0,
            });
            let expect = dense_negative(&a);
            assert_eq!(expect, neg, "the construction's count");
            let sym = Symbolic::new(&lower(&a)).unwrap();
            let f = SymmetricFactor::of(&sym, &lower(&a), 1e-12, Expect::Indefinite)
                .unwrap()
                .unwrap();
            assert_eq!(f.kind(), FactorKind::Ldlt);
            assert_inertia_and_solve(&f, &a, expect);
        }
    }

    /// Without pivoting, `[ε 1; 1 ε]` grows `L` by `1/ε` (backward error about `u/ε`) and
    /// `[0 1; 1 0]` stops at a zero pivot: both must fall back to `L B Lᵀ`, with the right
    /// inertia (one negative eigenvalue per block) and an exact solve.
    #[test]
    fn growth_or_a_zero_pivot_falls_back_to_bunch_kaufman() {
        for eps in [1e-14, 0.0] {
            let n = 20;
            let a = Mat::from_fn(n, n, |i, j| match (i == j, i / 2 == j / 2) {
                (true, _) => eps,
                (false, true) => 1.0,
                _ => 0.0,
            });
            let sym = Symbolic::new(&lower(&a)).unwrap();
            assert!(
                SymmetricFactor::ldlt(&sym, &lower(&a), 1e-12)
                    .unwrap()
                    .is_none(),
                "eps {eps}: the unpivoted factor must be refused"
            );
            let f = SymmetricFactor::of(&sym, &lower(&a), 1e-12, Expect::Indefinite)
                .unwrap()
                .unwrap();
            assert_eq!(f.kind(), FactorKind::Lblt);
            assert_inertia_and_solve(&f, &a, n / 2);
        }
    }
}
