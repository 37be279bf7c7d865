//! Preconditioned conjugate gradients on `K_ff`, one right-hand side per strain column, with a
//! block-Jacobi preconditioner (the diagonal block of each particle, pseudo-inverted).

use faer::sparse::SparseColMat;
use faer::{Accum, Mat, Par};
use rayon::prelude::*;

/// The inverted diagonal block of each particle: its solved indices and the (pseudo-)inverse.
type Blocks = Vec<(Vec<usize>, Mat<f64>)>;

/// Preconditioned conjugate gradients for every column of `b`, in parallel over columns.
pub(super) fn cg(
    k: &SparseColMat<usize, f64>,
    b: &Mat<f64>,
    map: &[usize],
    per: usize,
    tol: f64,
    max_iter: usize,
) -> (Mat<f64>, Vec<usize>) {
    let n = b.nrows();
    let blocks = block_jacobi(k, map, per);
    let precond = |r: &[f64]| -> Vec<f64> {
        let mut z = vec![0.0; n];
        for (idx, inv) in &blocks {
            for (a, &ga) in idx.iter().enumerate() {
                z[ga] = idx
                    .iter()
                    .enumerate()
                    .map(|(c, &gc)| inv[(a, c)] * r[gc])
                    .sum();
            }
        }
        z
    };
    let matvec = |x: &[f64]| -> Vec<f64> {
        let xm = faer::MatRef::from_column_major_slice(x, n, 1);
        let mut y = Mat::<f64>::zeros(n, 1);
        faer::sparse::linalg::matmul::sparse_dense_matmul(
            y.as_mut(),
            Accum::Replace,
            k.as_ref(),
            xm,
            1.0,
            Par::Seq,
        );
        (0..n).map(|i| y[(i, 0)]).collect()
    };
    let cols: Vec<(Vec<f64>, usize)> = (0..b.ncols())
        .into_par_iter()
        .map(|col| {
            let rhs: Vec<f64> = (0..n).map(|i| b[(i, col)]).collect();
            pcg(&rhs, &matvec, &precond, tol, max_iter)
        })
        .collect();
    let mut x = Mat::<f64>::zeros(n, b.ncols());
    let mut its = Vec::new();
    for (c, (v, it)) in cols.into_iter().enumerate() {
        for i in 0..n {
            x[(i, c)] = v[i];
        }
        its.push(it);
    }
    (x, its)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>()
}

/// One preconditioned CG solve from zero: the solution and the iterations taken.
fn pcg(
    rhs: &[f64],
    matvec: &impl Fn(&[f64]) -> Vec<f64>,
    precond: &impl Fn(&[f64]) -> Vec<f64>,
    tol: f64,
    max_iter: usize,
) -> (Vec<f64>, usize) {
    let n = rhs.len();
    let bn = dot(rhs, rhs).sqrt();
    let mut x = vec![0.0; n];
    if bn == 0.0 {
        return (x, 0);
    }
    let mut r = rhs.to_vec();
    let mut z = precond(&r);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut it = 0;
    while it < max_iter {
        let ap = matvec(&p);
        let pap = dot(&p, &ap);
        if pap <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        it += 1;
        if dot(&r, &r).sqrt() <= tol * bn {
            break;
        }
        z = precond(&r);
        let rz2 = dot(&r, &z);
        let beta = rz2 / rz;
        rz = rz2;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    (x, it)
}

/// Block Jacobi: the diagonal block of each particle, inverted (pseudo-inverse by eigen).
fn block_jacobi(k: &SparseColMat<usize, f64>, map: &[usize], per: usize) -> Blocks {
    let mut blocks: Blocks = Vec::new();
    let nparticles = map.len() / per.max(1);
    let dense_k = |i: usize, j: usize| -> f64 {
        // Column j of a CSC matrix: find row i.
        let col = k.as_ref();
        let rows = col.row_idx_of_col_raw(j);
        let vals = col.val_of_col(j);
        rows.iter().position(|r| *r == i).map_or(0.0, |p| vals[p])
    };
    for p in 0..nparticles {
        let idx: Vec<usize> = (0..per)
            .map(|q| map[p * per + q])
            .filter(|g| *g != usize::MAX)
            .collect();
        if idx.is_empty() {
            continue;
        }
        let blk = Mat::from_fn(idx.len(), idx.len(), |a, c| dense_k(idx[a], idx[c]));
        let inv = match blk.self_adjoint_eigen(faer::Side::Lower) {
            Ok(e) => {
                let s = e.S();
                let u = e.U();
                let top = (0..idx.len()).map(|i| s[i].abs()).fold(0.0, f64::max);
                Mat::from_fn(idx.len(), idx.len(), |a, c| {
                    (0..idx.len())
                        .filter(|&t| s[t] > 1e-12 * top)
                        .map(|t| u[(a, t)] * u[(c, t)] / s[t])
                        .sum()
                })
            }
            Err(_) => Mat::identity(idx.len(), idx.len()),
        };
        blocks.push((idx, inv));
    }
    blocks
}
