//! The direct solve: sparse Cholesky of `K_ff` (faer, fill-reducing ordering); when the network
//! has floppy modes, of `K_ff + μ diag(K)` with iterative refinement against `K_ff` itself.

use super::Solved;
use super::assembly::Assembly;
use super::conditioning::condition_estimate;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, Par};

/// Solves `K_ff x = rhs` for every column. `prestress` only shapes the error message when the
/// matrix turns out not to be positive semi-definite.
pub(super) fn solve_direct(asm: &Assembly, m: usize, prestress: bool) -> Result<Solved> {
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
            let (x, steps) = refine(asm, &llt, m, prestress)?;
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

/// Iterative refinement of the shifted factor's solution against `K_ff`: the solution and the
/// number of steps.
fn refine(
    asm: &Assembly,
    llt: &Llt<usize, f64>,
    m: usize,
    prestress: bool,
) -> Result<(Mat<f64>, usize)> {
    let rhs = &asm.rhs;
    let mut x = llt.solve(rhs);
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
        let worst = (0..m)
            .map(|b| {
                let bn = rhs.col(b).norm_l2();
                if bn > 0.0 {
                    res.col(b).norm_l2() / bn
                } else {
                    0.0
                }
            })
            .fold(0.0, f64::max);
        if worst < 1e-13 {
            break;
        }
        if !worst.is_finite() || worst > 1e3 * previous.min(1.0) {
            // Refinement diverges only if K is not positive semi-definite: an unstable
            // equilibrium, not a numerical accident.
            return Err(not_semi_definite(worst, prestress));
        }
        previous = previous.min(worst);
        x += llt.solve(&res);
        steps += 1;
    }
    Ok((x, steps))
}

fn not_semi_definite(worst: f64, prestress: bool) -> Error {
    Error::Invalid(format!(
        "the network stiffness is not positive semi-definite: some mechanism of the network has negative stiffness (the refinement of the solve diverged at relative residual {worst:.2e}){}",
        if prestress {
            "; with the geometric stiffness of the prestress, rolling or hinge mechanisms that friction alone holds become unstable under compression: run without --prestress"
        } else {
            ""
        }
    ))
}
