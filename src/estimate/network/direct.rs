//! The direct solve: sparse Cholesky of `K_ff` (faer, fill-reducing ordering); when the network
//! has floppy modes, of `K_ff + μ diag(K)` with iterative refinement against `K_ff` itself.
//! When `K_ff` is not symmetric (tangential terms of the prestress) or not positive
//! semi-definite (the normal-force term under compression), faer's sparse LU with partial
//! pivoting, shifted and refined the same way: `K u = f` has its answer whether or not `K` is
//! definite, as long as the load does not excite a zero mode.

use super::Solved;
use super::assembly::Assembly;
use super::conditioning::condition_estimate;
use super::modes::UnstableModes;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, Lu};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, Par};

/// Solves `K_ff x = rhs` for every column: Cholesky when `symmetric` and it succeeds (possibly
/// shifted and refined), else LU; LU straight away when the search found negative modes
/// (`unstable`), which also shapes the error message when no solve converges.
pub(super) fn solve_direct(
    asm: &Assembly,
    m: usize,
    symmetric: bool,
    unstable: Option<&UnstableModes>,
) -> Result<Solved> {
    if !symmetric {
        return solve_lu(asm, m, "the stiffness is not symmetric", unstable);
    }
    if unstable.is_some() {
        // Negative modes were found: every shifted Cholesky of the ladder below would fail or
        // not refine (each costs a factorization), so go to the factor made for it.
        return solve_lu(asm, m, "the stiffness has negative modes", unstable);
    }
    match solve_cholesky(asm, m) {
        Ok(s) => Ok(s),
        Err(_) => solve_lu(
            asm,
            m,
            "Cholesky failed: the stiffness is not positive semi-definite",
            unstable,
        ),
    }
}

/// The shifts tried for the LU factor of `K + μ diag(K)` (0 first).
const LU_SHIFTS: [f64; 4] = [0.0, 1e-12, 1e-10, 1e-8];

/// LU of `K_ff + μ diag(K)` with refinement against `K_ff`, for the smallest shift of
/// [`LU_SHIFTS`] whose refinement converges.
fn solve_lu(
    asm: &Assembly,
    m: usize,
    why: &str,
    unstable: Option<&UnstableModes>,
) -> Result<Solved> {
    let mut last = f64::INFINITY;
    for mu in LU_SHIFTS {
        let Ok(lu) = lu_factor(asm, mu) else { continue };
        match refine_with(asm, m, |r| lu.solve(r)) {
            Ok((x, steps)) => {
                return Ok(Solved {
                    x,
                    iterations: vec![steps],
                    shift: mu,
                    solver: format!(
                        "direct (sparse LU with partial pivoting of K + {mu:e} diag(K), {steps} refinement steps against K: {why})"
                    ),
                    condition: None,
                });
            }
            Err(worst) => last = last.min(worst),
        }
    }
    Err(not_solvable(last, unstable))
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

/// The symmetric path: Cholesky, shifted and refined when the network has floppy modes.
fn solve_cholesky(asm: &Assembly, m: usize) -> Result<Solved> {
    let lower: Vec<Triplet<usize, usize, f64>> = asm
        .trip
        .iter()
        .filter(|t| t.row >= t.col)
        .copied()
        .collect();
    match factor(asm, &lower, 0.0) {
        Ok(llt) => Ok(Solved {
            x: llt.solve(&asm.rhs),
            iterations: vec![],
            shift: 0.0,
            solver: "direct (sparse Cholesky)".to_string(),
            condition: Some(condition_estimate(
                asm.nfree,
                |x| asm.apply_shifted(x, 0.0),
                |x| llt.solve(x),
            )),
        }),
        Err(_) => {
            // Floppy modes: factor K + μ D and refine against K itself. The right-hand side is
            // consistent (it lies in the range of K), so refinement converges to a solution of
            // K x = b; floppy components stay where they started. A shift too small for the
            // rounding of a badly conditioned matrix still meets a negative pivot: grow it
            // until the factorization succeeds (the refinement removes its effect).
            let mut mu = 1e-10;
            let llt = loop {
                match factor(asm, &lower, mu) {
                    Ok(l) => break l,
                    Err(e) if mu >= 1e-2 => return Err(e),
                    Err(_) => mu *= 100.0,
                }
            };
            let (x, steps) =
                refine_with(asm, m, |r| llt.solve(r)).map_err(|worst| not_solvable(worst, None))?;
            let condition =
                condition_estimate(asm.nfree, |x| asm.apply_shifted(x, mu), |x| llt.solve(x));
            Ok(Solved {
                x,
                iterations: vec![steps],
                shift: mu,
                solver: format!(
                    "direct (sparse Cholesky of K + {mu:e} diag(K): the network has floppy modes; {steps} refinement steps against K)"
                ),
                condition: Some(condition),
            })
        }
    }
}

/// The Cholesky factor of `K_ff + shift · diag(K)` from its lower triangle.
fn factor(
    asm: &Assembly,
    lower: &[Triplet<usize, usize, f64>],
    shift: f64,
) -> Result<Llt<usize, f64>> {
    let mut l2 = lower.to_vec();
    if shift > 0.0 {
        for g in 0..asm.map.len() {
            if asm.map[g] != usize::MAX {
                l2.push(Triplet::new(asm.map[g], asm.map[g], shift * asm.diag[g]));
            }
        }
    }
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(asm.nfree, asm.nfree, &l2)
        .map_err(|e| Error::Invalid(format!("network stiffness assembly failed: {e:?}")))?;
    a.sp_cholesky(faer::Side::Lower)
        .map_err(|e| Error::Invalid(format!("sparse Cholesky failed: {e:?}")))
}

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
        if worst < 1e-13 {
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
            "; the stiffness has {}{} negative modes, the most negative {:.3e} of the median contact stiffness, the worst carried 90% by {} particles ({})",
            u.count,
            if u.count == u.searched { " or more" } else { "" },
            u.lowest_relative,
            u.particles_90.len(),
            if u.rolling { "a rolling mode" } else { "not a rolling mode" }
        )
    });
    Error::Invalid(format!(
        "the network's quasi-static response does not exist for this load: no factorization of the stiffness (Cholesky, LU, shifted up to 1e-8 of its diagonal) gives a solution whose refinement converges (best relative residual {worst:.2e}): the imposed strain excites a mode with zero or negative stiffness{modes}"
    ))
}
