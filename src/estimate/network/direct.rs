//! The direct solve. One symbolic analysis of the symmetric part `K_s = (K + Kᵀ)/2` serves
//! every factorization ([`SymmetricPart`]). A positive definite symmetric stiffness is answered
//! by its sparse Cholesky factor. An indefinite one (the normal-force term under compression)
//! is factored as `L D Lᵀ` without pivoting where a probe of its backward error passes, else as
//! `L B Lᵀ` with Bunch–Kaufman pivoting within supernodes (`symmetric_factor`), and refined
//! against `K`; a non-symmetric one (the tangential terms) is solved by
//! GMRES on `K` itself preconditioned by the factor of its symmetric part, since the
//! non-symmetric part is of the order of the contact forces over the distances, small beside
//! `K_s`. When the network has floppy modes the factors are of `K_s + μ diag(K)`. Sparse LU
//! with partial pivoting is the last resort for a non-symmetric stiffness that GMRES on its
//! symmetric part's factor does not solve.
//! `K u = f` has its answer whether or not `K` is definite, as long as the load does not excite
//! a zero mode.

use super::Solved;
use super::assembly::Assembly;
use super::conditioning::condition_estimate;
use super::gmres::gmres;
use super::modes::UnstableModes;
use super::symmetric_factor::{Expect, SymmetricFactor};
use super::symmetric_part::SymmetricPart;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Lu;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, Par};

/// Solves `K_ff x = rhs` for every column. `f0` is the factor of the unshifted symmetric part
/// `K_s` ([`SymmetricPart::factor`]; `None` when the stiffness is positive semi-definite by
/// construction and its Cholesky failed): a positive definite symmetric stiffness is answered
/// by it; an indefinite or non-symmetric one is iterated against `K` with it (see
/// [`iterate`]), then with factors of `K_s + μ diag(K)`; a network with floppy modes with the
/// shifted Cholesky factors; a non-symmetric stiffness that none of these solves falls back to
/// sparse LU.
pub(super) fn solve_direct(
    asm: &Assembly,
    ks: &SymmetricPart,
    f0: Option<&SymmetricFactor>,
    m: usize,
    symmetric: bool,
    unstable: Option<&UnstableModes>,
) -> Result<Solved> {
    if let (true, Some(f)) = (symmetric, f0.filter(|f| f.is_cholesky())) {
        return Ok(Solved {
            x: f.solve(&asm.rhs),
            iterations: vec![],
            shift: 0.0,
            solver: "direct (sparse Cholesky)".to_string(),
            condition: Some(condition_estimate(
                asm.nfree,
                |x| asm.apply_shifted(x, 0.0),
                |x| f.solve(x),
            )),
        });
    }
    let indefinite = f0.is_some_and(|f| f.inertia().negative > 0);
    let mut worst = f64::INFINITY;
    if let Some(f) = f0.filter(|_| indefinite || !symmetric) {
        match iterate(asm, m, f, symmetric) {
            Ok((x, steps)) => return Ok(refined(x, steps, 0.0, f, symmetric)),
            Err(w) => worst = w,
        }
    }
    match solve_shifted(asm, ks, m, symmetric, indefinite) {
        Ok(s) => return Ok(s),
        Err(w) => worst = worst.min(w),
    }
    if !symmetric {
        return solve_lu(asm, m, worst, unstable);
    }
    Err(not_solvable(worst, unstable))
}

/// [`solve_direct`] for a caller that names no unstable modes: the symmetric part and its
/// unshifted factor made here (an indefinite factor where Cholesky fails only when
/// `indefinite` says the stiffness can have negative modes, i.e. with prestress).
pub(super) fn solve_assembly(
    asm: &Assembly,
    m: usize,
    symmetric: bool,
    indefinite: bool,
) -> Result<Solved> {
    let ks = SymmetricPart::new(asm)?;
    let f0 = ks.factor(&ks.lower, Expect::may_be_indefinite(indefinite))?;
    solve_direct(asm, &ks, f0.as_ref(), m, symmetric, None)
}

/// The shifts `μ` of `K_s + μ diag(K)` tried after the unshifted factor.
const SHIFTS: [f64; 5] = [1e-10, 1e-8, 1e-6, 1e-4, 1e-2];

/// Refinement against `K` with the factors of `K_s + μ diag(K)`, for the smallest shift of
/// [`SHIFTS`] whose refinement converges. Where `K_s` is positive semi-definite (floppy modes,
/// no negative ones) only Cholesky factors are tried, and a larger shift only when the smaller
/// one's factorization failed (rounding in a badly conditioned matrix); the refinement removes
/// the shift's effect. Else the worst residual reached.
fn solve_shifted(
    asm: &Assembly,
    ks: &SymmetricPart,
    m: usize,
    symmetric: bool,
    indefinite: bool,
) -> std::result::Result<Solved, f64> {
    let mut worst = f64::INFINITY;
    for mu in SHIFTS {
        let a = ks.shifted(|i| mu * ks.row_diag[i]);
        let Some(f) = ks
            .factor(&a, Expect::may_be_indefinite(indefinite))
            .ok()
            .flatten()
        else {
            continue;
        };
        match iterate(asm, m, &f, symmetric) {
            Ok((x, steps)) => {
                let mut solved = refined(x, steps, mu, &f, symmetric);
                if f.is_cholesky() && symmetric {
                    // The factored matrix is K + μ diag(K), positive definite: its condition
                    // says how much the refinement had to recover.
                    solved.condition = Some(condition_estimate(
                        asm.nfree,
                        |x| asm.apply_shifted(x, mu),
                        |x| f.solve(x),
                    ));
                }
                return Ok(solved);
            }
            Err(w) if indefinite => worst = worst.min(w),
            Err(w) => return Err(worst.min(w)),
        }
    }
    Err(worst)
}

/// `K x = b` with a factor of the symmetric part: refinement against `K` when `K` is that
/// symmetric matrix, GMRES preconditioned by the factor when it is not (see `gmres.rs`).
fn iterate(
    asm: &Assembly,
    m: usize,
    f: &SymmetricFactor,
    symmetric: bool,
) -> std::result::Result<(Mat<f64>, usize), f64> {
    if symmetric {
        return refine_with(asm, m, |r| f.solve(r));
    }
    let x0 = Mat::<f64>::zeros(asm.nfree, m);
    gmres(&asm.rhs, x0, REFINED, |y| asm.product(y), |r| f.solve(r))
}

/// The answer of a refined solve, named by the factor it used.
fn refined(x: Mat<f64>, steps: usize, mu: f64, f: &SymmetricFactor, symmetric: bool) -> Solved {
    let factor = if f.is_cholesky() {
        f.kind().name().to_string()
    } else {
        format!(
            "{}, {} negative pivots",
            f.kind().name(),
            f.inertia().negative
        )
    };
    let how = if symmetric {
        "refinement steps"
    } else {
        "GMRES iterations preconditioned by it"
    };
    let of = match (symmetric, mu > 0.0) {
        (true, false) => "K".to_string(),
        (true, true) => format!("K + {mu:e} diag(K)"),
        (false, false) => "the symmetric part of K".to_string(),
        (false, true) => format!("the symmetric part of K + {mu:e} diag(K)"),
    };
    Solved {
        x,
        iterations: vec![steps],
        shift: mu,
        solver: format!("direct ({factor} of {of}, {steps} {how} against K)"),
        condition: None,
    }
}

/// The shifts tried for the LU factor of `K + μ diag(K)` (0 first).
const LU_SHIFTS: [f64; 4] = [0.0, 1e-12, 1e-10, 1e-8];

/// LU of `K_ff + μ diag(K)` with refinement against `K_ff`, for the smallest shift of
/// [`LU_SHIFTS`] whose refinement converges: the last resort for a non-symmetric stiffness
/// that its symmetric part does not refine (`worst`: the best residual reached so far).
fn solve_lu(
    asm: &Assembly,
    m: usize,
    mut worst: f64,
    unstable: Option<&UnstableModes>,
) -> Result<Solved> {
    for mu in LU_SHIFTS {
        let Ok(lu) = lu_factor(asm, mu) else { continue };
        match refine_with(asm, m, |r| lu.solve(r)) {
            Ok((x, steps)) => {
                return Ok(Solved {
                    x,
                    iterations: vec![steps],
                    shift: mu,
                    solver: format!(
                        "direct (sparse LU with partial pivoting of K + {mu:e} diag(K), {steps} refinement steps against K: the stiffness is not symmetric and its symmetric part did not refine it)"
                    ),
                    condition: None,
                });
            }
            Err(w) => worst = worst.min(w),
        }
    }
    Err(not_solvable(worst, unstable))
}

/// The LU factor of `K_ff + shift · diag(K)` from both triangles.
fn lu_factor(asm: &Assembly, shift: f64) -> Result<Lu<usize, f64>> {
    let mut t = asm.trip.clone();
    if shift > 0.0 {
        for g in 0..asm.map.len() {
            if asm.map[g] != usize::MAX {
                t.push(Triplet::new(asm.map[g], asm.map[g], shift * asm.diag[g]));
            }
        }
    }
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(asm.nfree, asm.nfree, &t)
        .map_err(|e| Error::Invalid(format!("network stiffness assembly failed: {e:?}")))?;
    a.sp_lu()
        .map_err(|e| Error::Invalid(format!("sparse LU failed: {e:?}")))
}

/// The relative residual of every column at which a refined or iterated solve is done.
const REFINED: f64 = 1e-13;

/// Iterative refinement of a shifted factor's solution against `K_ff`: the solution and the
/// number of steps, or the worst relative residual reached when it does not converge.
fn refine_with(
    asm: &Assembly,
    m: usize,
    solve: impl Fn(&Mat<f64>) -> Mat<f64>,
) -> std::result::Result<(Mat<f64>, usize), f64> {
    let rhs = &asm.rhs;
    let mut x = solve(rhs);
    let mut steps = 0;
    let mut previous = f64::INFINITY;
    for _ in 0..200 {
        let mut res = rhs.clone();
        faer::sparse::linalg::matmul::sparse_dense_matmul(
            res.as_mut(),
            Accum::Add,
            asm.kff.as_ref(),
            x.as_ref(),
            -1.0,
            Par::Seq,
        );
        // NaN (a singular factor) must count as the worst residual, not vanish in a max.
        let worst = (0..m)
            .map(|b| {
                let bn = rhs.col(b).norm_l2();
                let r = res.col(b).norm_l2();
                if r.is_nan() {
                    f64::INFINITY
                } else if bn > 0.0 {
                    r / bn
                } else {
                    0.0
                }
            })
            .fold(0.0, f64::max);
        if worst < REFINED {
            return Ok((x, steps));
        }
        if !worst.is_finite() || worst > 1e3 * previous.min(1.0) {
            return Err(previous.min(worst));
        }
        previous = previous.min(worst);
        x += solve(&res);
        steps += 1;
    }
    Ok((x, steps))
}

/// The error when no factorization's refinement converges: the load excites a zero or
/// negative mode of the stiffness (named when known).
fn not_solvable(worst: f64, unstable: Option<&UnstableModes>) -> Error {
    let modes = unstable.map_or(String::new(), |u| {
        format!(
            "; the stiffness has {} negative modes, the most negative {:.3e} of the median contact stiffness, the worst carried 90% by {} particles ({})",
            u.count,
            u.lowest_relative,
            u.particles_90.len(),
            if u.rolling { "a rolling mode" } else { "not a rolling mode" }
        )
    });
    Error::Invalid(format!(
        "the network's quasi-static response does not exist for this load: no factorization of the stiffness (Cholesky, LU, shifted up to 1e-8 of its diagonal) gives a solution whose refinement converges (best relative residual {worst:.2e}): the imposed strain excites a mode with zero or negative stiffness{modes}"
    ))
}
