//! The coarse problem of the two-level preconditioner: `A_c = Pᵀ K P` assembled contact by
//! contact from the streamed elements (a contact between aggregates `a` and `b` adds to the
//! blocks `(a, a)`, `(a, b)`, `(b, a)`, `(b, b)`), factored once by sparse Cholesky.
//!
//! `A_c` is singular where `K` is: the translations of a periodic cell lie in the range of `P`.
//! The factor is of `A_c + δ diag(A_c)` with `δ` = 1e-10 (raised by factors of 100 if Cholesky
//! still fails, e.g. with a prestress that makes a coarse direction slightly negative): the
//! residuals CG hands to the preconditioner are free of the translations, and what the shift
//! adds along them, CG projects out of the preconditioned residual. The factorization and the
//! solves run sequentially, so the preconditioner has the same bits for any thread count.

use super::super::FrameView;
use super::aggregates::Aggregates;
use super::prolongator::Prolongator;
use super::stream::Elements;
use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Par, Side};
use std::collections::HashMap;
use std::sync::Mutex;

/// The first relative diagonal shift of the coarse matrix, and the last one tried.
const SHIFTS: (f64, f64) = (1e-10, 1e-4);

/// The factored coarse operator.
pub(super) struct Coarse {
    /// Compact coarse index of each aggregate's first column.
    offset: Vec<usize>,
    /// The coarse unknowns.
    pub n: usize,
    /// Nonzeros of the lower triangle of `A_c`.
    pub nonzeros: usize,
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    /// The relative shift the factor took.
    pub shift: f64,
    /// Scratch of one solve of `m` columns, allocated once.
    mem: Mutex<MemBuffer>,
}

/// `Pᵀ K P` as `k × k` blocks per pair of aggregates, in the order the pairs first appear.
fn blocks(elems: &Elements, p: &Prolongator) -> (Vec<(u32, u32)>, Vec<Vec<f64>>) {
    let (per, k) = (elems.lay.per, p.k);
    let nloc = elems.lay.nloc();
    let mut index: HashMap<(u32, u32), usize> = HashMap::new();
    let (mut keys, mut vals): (Vec<(u32, u32)>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
    let mut t = vec![0.0; per * k];
    elems.for_each(|c, e| {
        for s1 in 0..2 {
            let p1 = elems.end(c, s1);
            let Some(a1) = p.aggregate_of(p1) else {
                continue;
            };
            for s2 in 0..2 {
                let p2 = elems.end(c, s2);
                let Some(a2) = p.aggregate_of(p2) else {
                    continue;
                };
                // t = ke[s1, s2] P_{p2}, then the block gets P_{p1}ᵀ t.
                let r2 = p.rows(p2);
                t.fill(0.0);
                for q1 in 0..per {
                    for q2 in 0..per {
                        let w = e.ke[(s1 * per + q1) * nloc + s2 * per + q2];
                        if w != 0.0 {
                            for j in 0..k {
                                t[q1 * k + j] += w * r2[q2 * k + j];
                            }
                        }
                    }
                }
                let key = (a1 as u32, a2 as u32);
                let slot = *index.entry(key).or_insert_with(|| {
                    keys.push(key);
                    vals.push(vec![0.0; k * k]);
                    keys.len() - 1
                });
                let (r1, blk) = (p.rows(p1), &mut vals[slot]);
                for q1 in 0..per {
                    for i in 0..k {
                        let w = r1[q1 * k + i];
                        if w != 0.0 {
                            for j in 0..k {
                                blk[i * k + j] += w * t[q1 * k + j];
                            }
                        }
                    }
                }
            }
        }
    });
    (keys, vals)
}

impl Coarse {
    /// Assembles and factors `Pᵀ K P`.
    pub fn new(elems: &Elements, p: &Prolongator, m: usize) -> Result<Coarse> {
        let k = p.k;
        let mut offset = Vec::with_capacity(p.aggregates() + 1);
        let mut n = 0;
        for &c in &p.ncol {
            offset.push(n);
            n += c as usize;
        }
        offset.push(n);
        let (keys, vals) = blocks(elems, p);
        let mut diag = vec![0.0; n];
        let mut trip = Vec::new();
        for (&(a, b), blk) in keys.iter().zip(&vals) {
            let (a, b) = (a as usize, b as usize);
            for i in 0..p.ncol[a] as usize {
                for j in 0..p.ncol[b] as usize {
                    let (gi, gj) = (offset[a] + i, offset[b] + j);
                    if gi > gj {
                        trip.push(Triplet::new(gi, gj, blk[i * k + j]));
                    } else if gi == gj {
                        diag[gi] = blk[i * k + j];
                    }
                }
            }
        }
        let top = diag.iter().copied().fold(0.0, f64::max);
        // A coarse direction without stiffness (a zero row of a positive semi-definite
        // matrix) gets a unit-scale pivot and so no correction.
        for d in diag.iter_mut() {
            if *d <= 1e-14 * top {
                *d = top.max(1.0);
            }
        }
        let nonzeros = trip.len() + n;
        let mut shift = SHIFTS.0;
        loop {
            let mut t = trip.clone();
            t.extend((0..n).map(|i| Triplet::new(i, i, diag[i] * (1.0 + shift))));
            let lower = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t)
                .map_err(|e| Error::Invalid(format!("coarse matrix: {e:?}")))?;
            if let Some((symbolic, values)) = cholesky(&lower)? {
                let req = symbolic.solve_in_place_scratch::<f64>(m, Par::Seq);
                let mem = Mutex::new(MemBuffer::try_new(req).map_err(|_| {
                    Error::Invalid("out of memory for the coarse solve's scratch".into())
                })?);
                return Ok(Coarse {
                    mem,
                    offset,
                    n,
                    nonzeros,
                    symbolic,
                    values,
                    shift,
                });
            }
            if shift >= SHIFTS.1 {
                return Err(Error::Invalid(format!(
                    "the two-level preconditioner's coarse matrix ({n} unknowns) is not positive definite even with a relative shift of {shift:e}: use the block-Jacobi preconditioner"
                )));
            }
            shift *= 100.0;
        }
    }

    /// `e = A_c⁻¹ r` for `m` columns, both laid out `k` unknowns an aggregate (as
    /// [`Prolongator::restrict`] writes them); unused columns of `e` are zero.
    pub fn solve(&self, r: &[f64], e: &mut [f64], k: usize, m: usize) {
        let na = self.offset.len() - 1;
        let mut x = faer::Mat::<f64>::zeros(self.n, m);
        for a in 0..na {
            for j in 0..self.offset[a + 1] - self.offset[a] {
                for b in 0..m {
                    x[(self.offset[a] + j, b)] = r[(a * k + j) * m + b];
                }
            }
        }
        let mut mem = self.mem.lock().unwrap_or_else(|e| e.into_inner());
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            x.as_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
        );
        drop(mem);
        e.fill(0.0);
        for a in 0..na {
            for j in 0..self.offset[a + 1] - self.offset[a] {
                for b in 0..m {
                    e[(a * k + j) * m + b] = x[(self.offset[a] + j, b)];
                }
            }
        }
    }
}

/// The symbolic Cholesky analysis (AMD ordering) of a coarse lower triangle.
fn symbolic_amd(lower: &SparseColMat<usize, f64>) -> Result<SymbolicCholesky<usize>> {
    factorize_symbolic_cholesky(
        lower.symbolic(),
        Side::Lower,
        SymmetricOrdering::Amd,
        Default::default(),
    )
    .map_err(|e| Error::Invalid(format!("coarse symbolic factorization failed: {e:?}")))
}

/// The symbolic and numeric Cholesky factor of `lower`, sequential; `None` if the matrix is not
/// positive definite.
fn cholesky(
    lower: &SparseColMat<usize, f64>,
) -> Result<Option<(SymbolicCholesky<usize>, Vec<f64>)>> {
    let symbolic = symbolic_amd(lower)?;
    let mut values = vec![0.0; symbolic.len_val()];
    let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
    let mut mem = MemBuffer::try_new(req)
        .map_err(|_| Error::Invalid("out of memory for the coarse factorization".into()))?;
    let ok = symbolic
        .factorize_numeric_llt(
            &mut values,
            lower.as_ref(),
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .is_ok();
    Ok(ok.then_some((symbolic, values)))
}

/// The size (in numbers) the Cholesky factor of the coarse matrix of `agg` would take, from the
/// symbolic factorization of its aggregate graph with `k × k` dense blocks: what decides
/// whether the aggregates are coarse enough, before any element is streamed.
pub(super) fn factor_size(net: &FrameView, agg: &Aggregates, k: usize) -> Result<usize> {
    let na = agg.len();
    let mut trip: Vec<Triplet<usize, usize, f64>> =
        (0..na).map(|a| Triplet::new(a, a, 1.0)).collect();
    let mut seen = std::collections::HashSet::new();
    for c in net.contacts {
        let (a, b) = (agg.of[c.a()], agg.of[c.b()]);
        if a != super::aggregates::NONE && b != super::aggregates::NONE && a != b {
            let (hi, lo) = (a.max(b) as usize, a.min(b) as usize);
            if seen.insert((hi, lo)) {
                trip.push(Triplet::new(hi, lo, 0.0));
            }
        }
    }
    let lower = SparseColMat::<usize, f64>::try_new_from_triplets(na, na, &trip)
        .map_err(|e| Error::Invalid(format!("coarse pattern: {e:?}")))?;
    let symbolic = symbolic_amd(&lower)?;
    Ok(symbolic.len_val() * k * k)
}
