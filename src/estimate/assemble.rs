//! The one assembly loop behind every estimate: a sum over contacts of rank-one terms
//! `w · (p ⊗ q) ⊗ (p ⊗ q)`, accumulated with faer matrix products over fixed chunks of
//! contacts in parallel and added up in chunk order, so the result is the same bit for bit
//! whatever the thread count.
//!
//! Each term goes into two accumulators: the raw `d² × d²` tensor as the paper writes it, and
//! the symmetric part in the volumetric-deviatoric basis (see [`crate::tensor`]).

use crate::cell::Dim;
use crate::tensor::{SymTensor4, Tensor4, sym_dim, vd_coords};
use faer::{Accum, Mat, Par};
use rayon::prelude::*;

/// How the raw tensor pairs the vectors of a term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Stiffness sums `C_ijkl += w p_i q_j q_k p_l` (eqn 26 with `p = l`, `q = n` or `t`).
    Stiffness,
    /// Flexibility sums `H_ijkl += w p_i q_j p_k q_l` (eqn 30 with `p = n` or `t`, `q = A l`).
    Flexibility,
}

/// One rank-one term.
#[derive(Debug, Clone, Copy)]
pub struct Term {
    /// Weight.
    pub w: f64,
    /// First vector.
    pub p: [f64; 3],
    /// Second vector.
    pub q: [f64; 3],
    /// For flexibilities: a term of infinite weight (`ks = 0`); `w` is then ignored.
    pub infinite: bool,
}

/// The sums: raw tensor, symmetric part, symmetric infinite part, count of infinite items.
pub struct Sums {
    /// Raw tensor (finite terms).
    pub raw: Tensor4,
    /// Symmetric part (finite terms).
    pub sym: SymTensor4,
    /// Symmetric part of the infinite terms, with unit weights.
    pub infinite: SymTensor4,
    /// Items that produced at least one infinite term.
    pub n_infinite: usize,
}

const CHUNK: usize = 1024;

/// Sum the terms that `terms(item, push)` pushes for each item in `0..n_items`, and scale by
/// `scale`.
pub fn assemble<F>(dim: Dim, layout: Layout, n_items: usize, scale: f64, terms: F) -> Sums
where
    F: Fn(usize, &mut Vec<Term>) + Sync,
{
    let d = dim.n();
    let dd = d * d;
    let m = sym_dim(dim);
    // Per chunk: raw, symmetric, infinite parts and the count of infinite items.
    type Partial = (Mat<f64>, Mat<f64>, Mat<f64>, usize);
    let chunks: Vec<Partial> = (0..n_items.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut buf = Vec::with_capacity(CHUNK * 3);
            let mut n_inf = 0;
            for item in c * CHUNK..((c + 1) * CHUNK).min(n_items) {
                let before = buf.len();
                terms(item, &mut buf);
                if buf[before..].iter().any(|t| t.infinite) {
                    n_inf += 1;
                }
            }
            let nf = buf.iter().filter(|t| !t.infinite).count();
            let ni = buf.len() - nf;
            // Left factors carry the weights; right factors are plain.
            let mut left = Mat::<f64>::zeros(dd, nf);
            let mut right = Mat::<f64>::zeros(nf, dd);
            let mut sl = Mat::<f64>::zeros(m, nf);
            let mut sr = Mat::<f64>::zeros(nf, m);
            let mut il = Mat::<f64>::zeros(m, ni);
            let mut u = [0.0; 6];
            let (mut kf, mut ki) = (0, 0);
            for t in &buf {
                vd_coords(dim, t.p, t.q, &mut u);
                if t.infinite {
                    for r in 0..m {
                        il[(r, ki)] = u[r];
                    }
                    ki += 1;
                    continue;
                }
                for i in 0..d {
                    for j in 0..d {
                        left[(d * i + j, kf)] = t.w * t.p[i] * t.q[j];
                        right[(kf, d * i + j)] = match layout {
                            Layout::Stiffness => t.q[i] * t.p[j],
                            Layout::Flexibility => t.p[i] * t.q[j],
                        };
                    }
                }
                for r in 0..m {
                    sl[(r, kf)] = t.w * u[r];
                    sr[(kf, r)] = u[r];
                }
                kf += 1;
            }
            let mut raw = Mat::<f64>::zeros(dd, dd);
            let mut sym = Mat::<f64>::zeros(m, m);
            let mut inf = Mat::<f64>::zeros(m, m);
            if nf > 0 {
                faer::linalg::matmul::matmul(
                    &mut raw,
                    Accum::Replace,
                    &left,
                    &right,
                    1.0,
                    Par::Seq,
                );
                faer::linalg::matmul::matmul(&mut sym, Accum::Replace, &sl, &sr, 1.0, Par::Seq);
            }
            if ni > 0 {
                faer::linalg::matmul::matmul(
                    &mut inf,
                    Accum::Replace,
                    &il,
                    il.transpose(),
                    1.0,
                    Par::Seq,
                );
            }
            (raw, sym, inf, n_inf)
        })
        .collect();
    let mut raw = Mat::<f64>::zeros(dd, dd);
    let mut sym = Mat::<f64>::zeros(m, m);
    let mut inf = Mat::<f64>::zeros(m, m);
    let mut n_infinite = 0;
    for (r, s, i, n) in chunks {
        raw += &r;
        sym += &s;
        inf += &i;
        n_infinite += n;
    }
    raw *= faer::Scale(scale);
    sym *= faer::Scale(scale);
    Sums {
        raw: Tensor4 { dim, m: raw },
        sym: SymTensor4::new(dim, sym),
        infinite: SymTensor4::new(dim, inf),
        n_infinite,
    }
}
