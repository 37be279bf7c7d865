//! The tentative prolongator of the two-level preconditioner: per aggregate, its rigid-body
//! motions (the `d` translations and the rotations about its centroid, the spins as arc lengths
//! `r θ` like every rotational unknown of the solve) on the solved rows of its members,
//! orthonormalised within the aggregate (a direction a small or degenerate aggregate cannot
//! carry, e.g. the rotation of a single sphere without spins, is dropped).
//!
//! The members' positions relative to each other come from the contacts' branch vectors (a walk
//! over the contacts inside the aggregate from its first member), so an aggregate across a
//! periodic boundary is one rigid piece.

use super::super::FrameView;
use super::aggregates::{Aggregates, NONE};
use super::element::Layout;
use rayon::prelude::*;

/// Relative norm below which an orthogonalised rigid-body direction is dropped.
const DROP: f64 = 1e-8;

/// `P`: fine unknowns (particle rows, `per` a particle) from coarse ones (`k` a aggregate, the
/// first `ncol[a]` of them used).
pub(super) struct Prolongator {
    per: usize,
    /// Coarse unknowns per aggregate at most (6 in 3D, 3 in 2D).
    pub k: usize,
    /// The aggregate of each particle, or [`NONE`].
    of: Vec<u32>,
    /// The columns kept per aggregate.
    pub ncol: Vec<u8>,
    /// Per particle, `per × k` row-major: row `q` is unknown `q`, column `j` coarse unknown `j`
    /// of its aggregate.
    vals: Vec<f64>,
    /// The aggregates' members.
    agg: Aggregates,
}

/// The rigid-body motions per aggregate: `d + 3` (3D) or `d + 1` (2D) columns.
fn rigid_count(d: usize) -> usize {
    if d == 3 { 6 } else { 3 }
}

/// Positions of every aggregated particle relative to its aggregate's first member, walking
/// the contacts inside each aggregate.
fn relative_positions(net: &FrameView, agg: &Aggregates) -> Vec<[f64; 3]> {
    let n = net.n_particles;
    let mut start = vec![0usize; n + 1];
    for k in net.contacts {
        start[k.a() + 1] += 1;
        start[k.b() + 1] += 1;
    }
    for p in 0..n {
        start[p + 1] += start[p];
    }
    let mut fill = start.clone();
    let mut inc = vec![0u32; start[n]];
    for (c, k) in net.contacts.iter().enumerate() {
        inc[fill[k.a()]] = c as u32;
        fill[k.a()] += 1;
        inc[fill[k.b()]] = c as u32;
        fill[k.b()] += 1;
    }
    let mut pos = vec![[0.0; 3]; n];
    let mut seen = vec![false; n];
    let mut queue = Vec::new();
    for a in 0..agg.len() {
        let root = agg.members(a)[0] as usize;
        seen[root] = true;
        queue.clear();
        queue.push(root);
        let mut head = 0;
        while head < queue.len() {
            let u = queue[head];
            head += 1;
            for &c in &inc[start[u]..start[u + 1]] {
                let k = &net.contacts[c as usize];
                let (v, s) = if k.a() == u {
                    (k.b(), 1.0)
                } else {
                    (k.a(), -1.0)
                };
                if v == u || seen[v] || agg.of[v] != a as u32 {
                    continue;
                }
                seen[v] = true;
                pos[v] = std::array::from_fn(|i| pos[u][i] + s * k.l[i]);
                queue.push(v);
            }
        }
    }
    pos
}

/// Orthonormalises the columns of `v` (`rows × k`, row-major) by modified Gram–Schmidt, twice;
/// returns the columns kept, moved to the front (the rest zeroed).
fn orthonormalise(v: &mut [f64], rows: usize, k: usize) -> usize {
    let col_dot =
        |v: &[f64], i: usize, j: usize| (0..rows).map(|r| v[r * k + i] * v[r * k + j]).sum::<f64>();
    let mut kept = 0;
    for j in 0..k {
        let before = col_dot(v, j, j).sqrt();
        for _ in 0..2 {
            for i in 0..kept {
                let h = col_dot(v, i, j);
                for r in 0..rows {
                    v[r * k + j] -= h * v[r * k + i];
                }
            }
        }
        let after = col_dot(v, j, j).sqrt();
        if before > 0.0 && after > DROP * before {
            for r in 0..rows {
                let x = v[r * k + j] / after;
                v[r * k + j] = 0.0;
                v[r * k + kept] = x;
            }
            kept += 1;
        } else {
            for r in 0..rows {
                v[r * k + j] = 0.0;
            }
        }
    }
    kept
}

impl Prolongator {
    /// The rigid-body prolongator of `agg` on the rows where `free` holds.
    pub fn new(
        net: &FrameView,
        radii: &[f64],
        lay: &Layout,
        free: &[bool],
        agg: Aggregates,
    ) -> Prolongator {
        let (d, per) = (lay.d, lay.per);
        let k = rigid_count(d);
        let pos = relative_positions(net, &agg);
        let blocks: Vec<(Vec<f64>, usize)> = (0..agg.len())
            .into_par_iter()
            .map(|a| {
                let mem = agg.members(a);
                let mut c = [0.0; 3];
                for &p in mem {
                    for i in 0..3 {
                        c[i] += pos[p as usize][i] / mem.len() as f64;
                    }
                }
                let mut v = vec![0.0; mem.len() * per * k];
                for (t, &p) in mem.iter().enumerate() {
                    let p = p as usize;
                    let x: [f64; 3] = std::array::from_fn(|i| pos[p][i] - c[i]);
                    let rows = &mut v[t * per * k..(t + 1) * per * k];
                    rigid_rows(rows, x, radii[p], lay, k);
                    for q in 0..per {
                        if !free[p * per + q] {
                            rows[q * k..(q + 1) * k].fill(0.0);
                        }
                    }
                }
                let kept = orthonormalise(&mut v, mem.len() * per, k);
                (v, kept)
            })
            .collect();
        let mut vals = vec![0.0; net.n_particles * per * k];
        let mut ncol = Vec::with_capacity(agg.len());
        for (a, (v, kept)) in blocks.into_iter().enumerate() {
            ncol.push(kept as u8);
            for (t, &p) in agg.members(a).iter().enumerate() {
                let p = p as usize;
                vals[p * per * k..(p + 1) * per * k]
                    .copy_from_slice(&v[t * per * k..(t + 1) * per * k]);
            }
        }
        Prolongator {
            per,
            k,
            of: agg.of.clone(),
            ncol,
            vals,
            agg,
        }
    }

    /// The number of aggregates.
    pub fn aggregates(&self) -> usize {
        self.ncol.len()
    }

    /// The aggregate of particle `p`, if any.
    pub fn aggregate_of(&self, p: usize) -> Option<usize> {
        (self.of[p] != NONE).then_some(self.of[p] as usize)
    }

    /// Particle `p`'s rows of `P`, `per × k` row-major.
    pub fn rows(&self, p: usize) -> &[f64] {
        &self.vals[p * self.per * self.k..(p + 1) * self.per * self.k]
    }

    /// `Pᵀ v` for `m` columns: coarse vector laid out `k` unknowns an aggregate, then column.
    pub fn restrict(&self, v: &[f64], out: &mut [f64], m: usize) {
        let (per, k) = (self.per, self.k);
        out.par_chunks_mut(k * m)
            .enumerate()
            .with_min_len(16)
            .for_each(|(a, oc)| {
                oc.fill(0.0);
                for &p in self.agg.members(a) {
                    let p = p as usize;
                    let rows = self.rows(p);
                    let vp = &v[p * per * m..(p + 1) * per * m];
                    for q in 0..per {
                        for j in 0..self.ncol[a] as usize {
                            let w = rows[q * k + j];
                            for b in 0..m {
                                oc[j * m + b] += w * vp[q * m + b];
                            }
                        }
                    }
                }
            });
    }

    /// `z += P e` for `m` columns (`e` laid out as [`Self::restrict`] writes it).
    pub fn prolong_add(&self, e: &[f64], z: &mut [f64], m: usize) {
        let (per, k) = (self.per, self.k);
        z.par_chunks_mut(per * m)
            .enumerate()
            .with_min_len(256)
            .for_each(|(p, zp)| {
                let Some(a) = self.aggregate_of(p) else {
                    return;
                };
                let rows = self.rows(p);
                let ea = &e[a * k * m..(a + 1) * k * m];
                for q in 0..per {
                    for j in 0..self.ncol[a] as usize {
                        let w = rows[q * k + j];
                        for b in 0..m {
                            zp[q * m + b] += w * ea[j * m + b];
                        }
                    }
                }
            });
    }
}

/// One particle's rows of its aggregate's rigid-body motions, at `x` from the centroid:
/// translations, then rotations (`u = ω × x`, spins `r ω` as arc lengths; in 2D `ω` is about
/// the normal of the plane).
fn rigid_rows(rows: &mut [f64], x: [f64; 3], radius: f64, lay: &Layout, k: usize) {
    let (d, r) = (lay.d, lay.r);
    for i in 0..d {
        rows[i * k + i] = 1.0;
    }
    if d == 3 {
        for w in 0..3 {
            // e_w × x
            let (w1, w2) = ((w + 1) % 3, (w + 2) % 3);
            rows[w2 * k + 3 + w] = x[w1];
            rows[w1 * k + 3 + w] = -x[w2];
            if r == 3 {
                rows[(3 + w) * k + 3 + w] = radius;
            }
        }
    } else {
        rows[2] = -x[1];
        rows[k + 2] = x[0];
        if r == 1 {
            rows[2 * k + 2] = radius;
        }
    }
}
