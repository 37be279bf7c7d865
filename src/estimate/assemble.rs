//! The one assembly loop behind every estimate: a sum over contacts of rank-one terms
//! `w · (p ⊗ q) ⊗ (p ⊗ q)` and of frame terms (the same summed over an orthonormal frame in
//! one slot), accumulated in fixed-size arrays over fixed chunks of contacts in parallel and
//! added up in chunk order, so the result is the same bit for bit whatever the thread count.
//!
//! Why frame terms: a contact's tangential part `ks (I - n⊗n)` is a sum over the tangent
//! frame, and `Σ_t t⊗t = I - n⊗n`. Writing it as `ks I - ks n⊗n` turns three rank-one terms
//! per contact into one, plus a `d × d` sum `G = Σ w x⊗x` that is expanded once at the end;
//! no tangent vectors are computed. The split costs accuracy when the normal and tangential
//! parts differ by orders of magnitude ([`split_ok`]); such contacts keep three terms. The sums were bounded by filling the factor matrices, not by
//! the products (profiled at 10^6 spheres), so they are accumulated directly here.
//!
//! The result has two parts: the raw `d² × d²` tensor as the paper writes it, and the
//! symmetric part in the volumetric-deviatoric basis (see [`crate::tensor`]). Common terms
//! ([`Acc::outer`]) are summed once, as `Σ w vec(p⊗q) vec(p⊗q)ᵀ`, and both parts are fixed
//! linear maps of that sum (at 10^6 spheres the per-term symmetric part was a third of the
//! sums' time); terms that need an exact volumetric part ([`Acc::rank_one`]) go to both
//! accumulators as they come.

use crate::cell::Dim;
use crate::tensor::{SymTensor4, Tensor4, sym_dim, vd_coords};
use faer::Mat;
use rayon::prelude::*;

/// How the raw tensor pairs the vectors of a term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Stiffness sums `C_ijkl += w p_i q_j q_k p_l` (eqn 26 with `p = l`, `q = n` or `t`);
    /// a frame term sums over `q`.
    Stiffness,
    /// Flexibility sums `H_ijkl += w p_i q_j p_k q_l` (eqn 30 with `p = n` or `t`, `q = A l`);
    /// a frame term sums over `p`.
    Flexibility,
}

/// The sums: raw tensor, symmetric part, symmetric infinite part, count of infinite items.
pub struct Sums {
    /// Raw tensor (finite terms).
    pub raw: Tensor4,
    /// Symmetric part (finite terms).
    pub sym: SymTensor4,
    /// Symmetric part of the infinite terms, each a unit direction (see
    /// [`Acc::rank_one_infinite`]).
    pub infinite: SymTensor4,
    /// Items that produced at least one infinite term.
    pub n_infinite: usize,
}

/// Every entry's bits, row by row, for tests that two ways of computing a matrix agree
/// exactly.
#[cfg(test)]
pub(crate) fn mat_bits(m: &Mat<f64>) -> Vec<u64> {
    (0..m.nrows())
        .flat_map(|r| (0..m.ncols()).map(move |c| m[(r, c)].to_bits()))
        .collect()
}

impl Sums {
    /// Every entry's bits and the infinite count, for tests that two ways of summing agree
    /// exactly.
    #[cfg(test)]
    pub(crate) fn bits(&self) -> Vec<u64> {
        let mut all = mat_bits(&self.raw.m);
        all.extend(mat_bits(&self.sym.vd));
        all.extend(mat_bits(&self.infinite.vd));
        all.push(self.n_infinite as u64);
        all
    }

    /// The sums with the finite parts (`raw`, `sym`) scaled by `s`; the infinite part keeps
    /// its unit weights.
    pub fn scaled(self, s: f64) -> Sums {
        Sums {
            raw: Tensor4 {
                dim: self.raw.dim,
                m: &self.raw.m * faer::Scale(s),
            },
            sym: self.sym.scaled(s),
            ..self
        }
    }
}

/// Where an item's terms go: the running sums of one chunk of items. Every vector is in 3D
/// layout (a 2D term has zero `z` components), so the loops have fixed lengths.
pub struct Acc {
    dim: Dim,
    /// Raw tensor, row `3i + j`, column `3k + l`.
    raw: [[f64; 9]; 9],
    /// `M = Σ w vec(p⊗q) vec(p⊗q)ᵀ` of the [`Acc::outer`] terms (row `3i + j`, column
    /// `3k + l`), held as its distinct entries: `M[3i+j][3k+l] = Σ (w p_i p_k)(q_j q_l)`
    /// depends only on the unordered pairs `{i, k}` and `{j, l}`, so it is the 6 × 6 sum
    /// `pairs[PAIR[i][k]][PAIR[j][l]]`. Both the raw tensor and the symmetric part are fixed
    /// linear maps of it, applied once at the end (see [`Acc::fold_outer`]).
    pairs: [[f64; 6]; 6],
    /// Symmetric part, volumetric-deviatoric coordinates (the first 3 in 2D).
    sym: [[f64; 6]; 6],
    /// Symmetric part of the infinite terms.
    inf: [[f64; 6]; 6],
    /// `Σ w x⊗x` of the finite frame terms.
    frame: [[f64; 3]; 3],
    /// Whether the current item produced an infinite term.
    item_infinite: bool,
    n_infinite: usize,
}

impl Acc {
    fn new(dim: Dim) -> Acc {
        Acc {
            dim,
            raw: [[0.0; 9]; 9],
            pairs: [[0.0; 6]; 6],
            sym: [[0.0; 6]; 6],
            inf: [[0.0; 6]; 6],
            frame: [[0.0; 3]; 3],
            item_infinite: false,
            n_infinite: 0,
        }
    }

    /// Add the terms of one item (`terms(self)`), counting it among the items with an
    /// infinite term if it added one.
    #[inline(always)]
    pub fn item(&mut self, terms: impl FnOnce(&mut Acc)) {
        self.item_infinite = false;
        terms(self);
        self.n_infinite += usize::from(self.item_infinite);
    }

    /// Add `w (p⊗q)⊗(p⊗q)` in the pairing of `layout`.
    #[inline]
    pub fn rank_one(&mut self, layout: Layout, w: f64, p: [f64; 3], q: [f64; 3]) {
        let mut left = [0.0; 9];
        let mut right = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                left[3 * i + j] = w * p[i] * q[j];
                right[3 * i + j] = match layout {
                    Layout::Stiffness => q[i] * p[j],
                    Layout::Flexibility => p[i] * q[j],
                };
            }
        }
        for (row, l) in self.raw.iter_mut().zip(left) {
            for (x, r) in row.iter_mut().zip(right) {
                *x += l * r;
            }
        }
        let mut u = [0.0; 6];
        vd_coords(self.dim, p, q, &mut u);
        add_outer(&mut self.sym, w, &u);
    }

    /// Add `w (p⊗q)⊗(p⊗q)` in the pairing of the sum's layout, as [`Acc::rank_one`] does,
    /// without its symmetric part: the term is `w u uᵀ` with `u = vec(p⊗q)`, and both the raw
    /// tensor and the symmetric part are fixed linear maps of the sum of those, applied once
    /// at the end. Its entry `(w p_i p_k)(q_j q_l)` depends only on the pairs `{i, k}` and
    /// `{j, l}`, so a term is one 6 × 6 rank-one update `(w p⊗p) ⊗ (q⊗q)` (36 products, where
    /// the upper triangle of `w u uᵀ` took 45 and the full one 81: these sums were the
    /// largest single cost of the estimates at 10^6 spheres). Entries of `M` that are equal
    /// in exact arithmetic (`M` and its transpose, and the raw flexibility's major
    /// symmetry) are then the same float. The symmetric part is no longer summed term by
    /// term, and its volumetric coordinate is then a sum of products rather than the dot
    /// product `p·q`, not exactly small when `p ⟂ q`: terms whose vectors are orthogonal by
    /// construction (the tangential terms of a stiffness) take [`Acc::rank_one`].
    #[inline(always)]
    pub fn outer(&mut self, w: f64, p: [f64; 3], q: [f64; 3]) {
        let wp = [w * p[0], w * p[1], w * p[2]];
        let mut pp = [0.0; 6];
        let mut qq = [0.0; 6];
        for (s, &(i, k)) in PAIRS.iter().enumerate() {
            pp[s] = wp[i] * p[k];
            qq[s] = q[i] * q[k];
        }
        for (row, a) in self.pairs.iter_mut().zip(pp) {
            for (x, b) in row.iter_mut().zip(qq) {
                *x += a * b;
            }
        }
    }

    /// The full 9 × 9 `M` from its distinct entries.
    fn outer_full(&self) -> [[f64; 9]; 9] {
        let mut full = [[0.0; 9]; 9];
        for (r, row) in full.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                let (i, j, k, l) = (r / 3, r % 3, c / 3, c % 3);
                *x = self.pairs[PAIR[i][k]][PAIR[j][l]];
            }
        }
        full
    }

    /// Add the [`Acc::outer`] sums to the raw tensor and the symmetric part: the raw
    /// stiffness pairs `C_ijkl = Σ w p_i q_j q_k p_l = M[3i+j][3l+k]`, the raw flexibility
    /// `H_ijkl = M[3i+j][3k+l]`, and the symmetric part is `P M Pᵀ` with `P u = vd_coords`.
    fn fold_outer(&mut self, layout: Layout) {
        let full = self.outer_full();
        for (r, row) in full.iter().enumerate() {
            for c in 0..9 {
                let col = match layout {
                    Layout::Stiffness => 3 * (c % 3) + c / 3,
                    Layout::Flexibility => c,
                };
                self.raw[r][c] += row[col];
            }
        }
        // P: column `3i + j` of P is vd_coords(e_i, e_j).
        let mut p = [[0.0; 9]; 6];
        for i in 0..3 {
            for j in 0..3 {
                let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
                a[i] = 1.0;
                b[j] = 1.0;
                let mut col = [0.0; 6];
                vd_coords(self.dim, a, b, &mut col);
                for (r, v) in col.iter().enumerate() {
                    p[r][3 * i + j] = *v;
                }
            }
        }
        for r in 0..6 {
            for s in 0..6 {
                let mut v = 0.0;
                for (a, pa) in p[r].iter().enumerate() {
                    if *pa == 0.0 {
                        continue;
                    }
                    for (b, pb) in p[s].iter().enumerate() {
                        v += pa * full[a][b] * pb;
                    }
                }
                self.sym[r][s] += v;
            }
        }
    }

    /// Add an infinite rank-one term: it enters only the infinite part, as the unit vector
    /// along `sym(p ⊗ q)`. Only the span of these directions matters (the limit stiffness
    /// lives on their orthogonal complement), and normalised terms let that span be decided
    /// with a scale-free threshold: the unnormalised `q = A^a l` of piece-wise terms varies
    /// by many decades between particles.
    #[inline]
    pub fn rank_one_infinite(&mut self, p: [f64; 3], q: [f64; 3]) {
        let mut u = [0.0; 6];
        vd_coords(self.dim, p, q, &mut u);
        let len = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        if len > 0.0 && len.is_finite() {
            u.iter_mut().for_each(|x| *x /= len);
            add_outer(&mut self.inf, 1.0, &u);
        }
        self.item_infinite = true;
    }

    /// Add `w Σ_t (x⊗t)⊗(x⊗t)` (stiffness) or `w Σ_t (t⊗x)⊗(t⊗x)` (flexibility) over an
    /// orthonormal frame `t` of the `d`-dimensional space.
    #[inline]
    pub fn frame(&mut self, w: f64, x: [f64; 3]) {
        for i in 0..3 {
            for j in 0..3 {
                self.frame[i][j] += w * x[i] * x[j];
            }
        }
    }

    fn add(&mut self, o: &Acc) {
        for (a, b) in self.raw.iter_mut().zip(&o.raw) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        for (s, t) in [
            (&mut self.pairs, &o.pairs),
            (&mut self.sym, &o.sym),
            (&mut self.inf, &o.inf),
        ] {
            for (a, b) in s.iter_mut().zip(t) {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
            }
        }
        for (a, b) in self.frame.iter_mut().zip(&o.frame) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        self.n_infinite += o.n_infinite;
    }
}

fn add_outer(m: &mut [[f64; 6]; 6], w: f64, u: &[f64; 6]) {
    for (row, a) in m.iter_mut().zip(u) {
        let wa = w * a;
        for (x, b) in row.iter_mut().zip(u) {
            *x += wa * b;
        }
    }
}

/// The symmetric part of a frame sum `Σ_t sym(x⊗t)⊗sym(x⊗t)` with `G = Σ w x⊗x`: since
/// `sym(x⊗t)` is linear in both vectors and `Σ_t t⊗t = I`, it is
/// `Σ_ab G_ab Σ_j u(e_a, e_j) u(e_b, e_j)ᵀ` (the same for either slot, `sym` being symmetric).
fn expand_frame_sym(dim: Dim, g: &[[f64; 3]; 3], out: &mut [[f64; 6]; 6]) {
    let d = dim.n();
    let e = |k: usize| {
        let mut v = [0.0; 3];
        v[k] = 1.0;
        v
    };
    for a in 0..d {
        for b in 0..d {
            if g[a][b] == 0.0 {
                continue;
            }
            for j in 0..d {
                let (mut ua, mut ub) = ([0.0; 6], [0.0; 6]);
                vd_coords(dim, e(a), e(j), &mut ua);
                vd_coords(dim, e(b), e(j), &mut ub);
                for r in 0..6 {
                    for s in 0..6 {
                        out[r][s] += g[a][b] * ua[r] * ub[s];
                    }
                }
            }
        }
    }
}

const CHUNK: usize = 1024;

/// The unordered index pairs `{i, k}` of [`Acc::outer`]'s sums, in the order of their rows.
const PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// The row of [`PAIRS`] that holds `{i, k}`.
const PAIR: [[usize; 3]; 3] = [[0, 3, 4], [3, 1, 5], [4, 5, 2]];

/// A contact's stiffness (or flexibility) split as `(a - b) n⊗n + b I` loses the smaller part
/// `a` to rounding in proportion to `b / a`: the split is used only while the two parts are
/// within this factor of each other (a rounding loss of 4 bits at most); otherwise the caller
/// writes the tangential terms out.
pub const SPLIT_RATIO: f64 = 16.0;

/// Whether `a` and `b` are positive and within [`SPLIT_RATIO`] of each other.
pub fn split_ok(a: f64, b: f64) -> bool {
    a > 0.0 && b > 0.0 && a <= SPLIT_RATIO * b && b <= SPLIT_RATIO * a
}

/// Sum the terms that `terms(item, acc)` adds for each item in `0..n_items`, and scale the
/// finite parts by `scale`.
pub fn assemble<F>(dim: Dim, layout: Layout, n_items: usize, scale: f64, terms: F) -> Sums
where
    F: Fn(usize, &mut Acc) + Sync,
{
    assemble_chunks(dim, layout, n_items, scale, |items, acc| {
        for item in items {
            acc.item(|acc| terms(item, acc));
        }
    })
}

/// [`assemble`] with the terms of a chunk of items at a time: `terms(items, acc)` adds those
/// of the items in the range `items`, each inside [`Acc::item`], in order. For estimates that
/// prepare their items in batches; the chunks are those of [`assemble`], so the sums are the
/// same bit for bit.
pub fn assemble_chunks<F>(dim: Dim, layout: Layout, n_items: usize, scale: f64, terms: F) -> Sums
where
    F: Fn(std::ops::Range<usize>, &mut Acc) + Sync,
{
    let chunks: Vec<Acc> = (0..n_items.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut acc = Acc::new(dim);
            terms(c * CHUNK..((c + 1) * CHUNK).min(n_items), &mut acc);
            acc
        })
        .collect();
    let mut total = Acc::new(dim);
    for c in &chunks {
        total.add(c);
    }
    total.fold_outer(layout);
    // The frame sums: raw `δ_jk G_il` (stiffness, frame over q) or `δ_ik G_jl` (flexibility,
    // frame over p); the symmetric parts as in `expand_frame_sym`.
    let d = dim.n();
    for i in 0..d {
        for j in 0..d {
            for k in 0..d {
                for l in 0..d {
                    let v = match layout {
                        Layout::Stiffness if j == k => total.frame[i][l],
                        Layout::Flexibility if i == k => total.frame[j][l],
                        _ => 0.0,
                    };
                    total.raw[3 * i + j][3 * k + l] += v;
                }
            }
        }
    }
    let frame = total.frame;
    expand_frame_sym(dim, &frame, &mut total.sym);
    let dd = d * d;
    let m = sym_dim(dim);
    let raw = Mat::<f64>::from_fn(dd, dd, |r, c| {
        let (i, j, k, l) = (r / d, r % d, c / d, c % d);
        scale * total.raw[3 * i + j][3 * k + l]
    });
    let sym = Mat::<f64>::from_fn(m, m, |r, c| scale * total.sym[r][c]);
    let inf = Mat::<f64>::from_fn(m, m, |r, c| total.inf[r][c]);
    Sums {
        raw: Tensor4 { dim, m: raw },
        sym: SymTensor4::new(dim, sym),
        infinite: SymTensor4::new(dim, inf),
        n_infinite: total.n_infinite,
    }
}
