//! Verlet neighbour lists for the generator, built from a cell list in a periodic cubic
//! (square) cell, and the test for when they must be rebuilt.
//!
//! A list holds, for every particle, every other particle within `r_i + r_j + skin` (both
//! directions, so forces are summed per particle without write conflicts and in a fixed
//! order), stored flat (CSR) with the periodic image of every entry. It stays valid while no
//! pair outside it can have come into contact: the particles' non-affine moves since the build
//! and the affine shrinking of the cell together must not use up the skin.

use crate::error::{Error, Result};
use rayon::prelude::*;

/// Particles per parallel work item of a build and of the drift test (fixed, so that the
/// lists come out the same for any thread count).
const CHUNK: usize = 1024;

/// Neighbour lists of one build.
#[derive(Debug, Clone)]
pub(crate) struct Neighbours {
    start: Vec<usize>,
    list: Vec<u32>,
    /// Per entry of `list`, the image shift `n` of the neighbour as [`image_code`], with
    /// `l = x_j - x_i + L n`. Positions are not folded between builds and no pair can move
    /// by half a cell before the next one, so `n` stays valid and the force loop needs no
    /// rounding (`f64::round` is a libm call on the baseline x86-64 target: it took 19% of a
    /// step when the minimum image was taken per pair).
    image: Vec<u8>,
    x_ref: Vec<[f64; 3]>,
    edge_ref: f64,
    skin: f64,
    sigma_max: f64,
}

/// `d - L round(d / L)` on the first `dim` axes.
#[inline]
pub(crate) fn minimum_image(mut d: [f64; 3], edge: f64, dim: usize) -> [f64; 3] {
    for v in d.iter_mut().take(dim) {
        *v -= edge * (*v / edge).round();
    }
    d
}

/// The code `(n0 + 1) + 3 (n1 + 1) + 9 (n2 + 1)` of an image shift `n ∈ {-1, 0, 1}³`.
#[inline]
fn image_code(n: [i32; 3]) -> u8 {
    ((n[0] + 1) + 3 * (n[1] + 1) + 9 * (n[2] + 1)) as u8
}

/// The 27 shifts `L n` by image code.
pub(crate) fn image_offsets(edge: f64) -> [[f64; 3]; 27] {
    let mut out = [[0.0; 3]; 27];
    for (c, o) in out.iter_mut().enumerate() {
        let n = [
            (c % 3) as f64 - 1.0,
            ((c / 3) % 3) as f64 - 1.0,
            (c / 9) as f64 - 1.0,
        ];
        *o = [edge * n[0], edge * n[1], edge * n[2]];
    }
    out
}

/// One particle's entries: neighbour index and image code.
type Entries = Vec<(u32, u8)>;

impl Neighbours {
    /// Build the lists for positions `x` (folded into `[0, edge)`), radii and skin.
    pub(crate) fn build(
        x: &[[f64; 3]],
        radii: &[f64],
        edge: f64,
        dim: usize,
        skin: f64,
    ) -> Result<Neighbours> {
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let sigma_max = 2.0 * r_max;
        if edge < 2.0 * (sigma_max + skin) {
            return Err(Error::Invalid(format!(
                "cell edge {edge:.4} is below twice the largest diameter plus skin ({:.4}): use more particles",
                2.0 * (sigma_max + skin)
            )));
        }
        let m = (edge / (sigma_max + skin)).floor() as usize;
        let grid = (m >= 3).then(|| CellGrid::new(x, edge, dim, m));
        let search = Search {
            x,
            radii,
            edge,
            dim,
            skin,
        };
        let chunks: Vec<(Vec<usize>, Entries)> = (0..x.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let (mut counts, mut entries) = (Vec::with_capacity(CHUNK), Vec::new());
                let mut mine = Vec::with_capacity(32);
                for i in c * CHUNK..((c + 1) * CHUNK).min(x.len()) {
                    mine.clear();
                    match &grid {
                        Some(g) => g.around(&search, i, &mut mine),
                        None => search.all_pairs(i, &mut mine),
                    }
                    mine.sort_unstable();
                    counts.push(mine.len());
                    entries.extend_from_slice(&mine);
                }
                (counts, entries)
            })
            .collect();
        let total = chunks.iter().map(|c| c.1.len()).sum();
        let mut start = Vec::with_capacity(x.len() + 1);
        start.push(0);
        let (mut list, mut image) = (Vec::with_capacity(total), Vec::with_capacity(total));
        for (counts, entries) in chunks {
            for n in counts {
                start.push(start[start.len() - 1] + n);
            }
            for (j, code) in entries {
                list.push(j);
                image.push(code);
            }
        }
        Ok(Neighbours {
            start,
            list,
            image,
            x_ref: x.to_vec(),
            edge_ref: edge,
            skin,
            sigma_max,
        })
    }

    /// The neighbours of particle `i` and their image codes (see [`image_offsets`]).
    #[inline]
    pub(crate) fn of(&self, i: usize) -> (&[u32], &[u8]) {
        let r = self.start[i]..self.start[i + 1];
        (&self.list[r.clone()], &self.image[r])
    }

    /// Number of pairs in the lists.
    pub(crate) fn pairs(&self) -> usize {
        self.list.len() / 2
    }

    /// Largest squared non-affine displacement since the build, for positions `x` in a cell
    /// of `edge` (positions are continuous between builds, so no minimum image is needed).
    pub(crate) fn drift2(&self, x: &[[f64; 3]], edge: f64) -> f64 {
        let s = edge / self.edge_ref;
        x.par_chunks(CHUNK)
            .zip(self.x_ref.par_chunks(CHUNK))
            .map(|(a, b)| {
                a.iter()
                    .zip(b)
                    .map(|(a, b)| norm2([a[0] - s * b[0], a[1] - s * b[1], a[2] - s * b[2]]))
                    .fold(0.0, f64::max)
            })
            .reduce(|| 0.0, f64::max)
    }

    /// The reference positions of the build, scaled by `s` (the cell's change since then):
    /// what [`Neighbours::drift2`] measures displacements from.
    #[inline]
    pub(crate) fn reference(&self) -> (&[[f64; 3]], f64) {
        (&self.x_ref, self.edge_ref)
    }

    /// Whether a pair outside the lists may now overlap, in a cell of `edge`, given the
    /// largest squared displacement `drift2` since the build.
    pub(crate) fn stale_after(&self, drift2: f64, edge: f64) -> bool {
        let s = edge / self.edge_ref;
        2.0 * drift2.sqrt() >= s * self.skin - (1.0 - s).max(0.0) * self.sigma_max
    }

    /// Whether a pair outside the lists may now overlap, for positions `x` in a cell of `edge`.
    pub(crate) fn stale(&self, x: &[[f64; 3]], edge: f64) -> bool {
        self.stale_after(self.drift2(x, edge), edge)
    }
}

#[inline]
pub(crate) fn norm2(d: [f64; 3]) -> f64 {
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// What a build searches in.
struct Search<'a> {
    x: &'a [[f64; 3]],
    radii: &'a [f64],
    edge: f64,
    dim: usize,
    skin: f64,
}

impl Search<'_> {
    /// Whether `j` shifted by `n` cells is within the cut-off of `i`.
    #[inline]
    fn within(&self, i: usize, j: usize, n: [i32; 3]) -> bool {
        let (a, b, e) = (self.x[i], self.x[j], self.edge);
        let d = [
            b[0] + e * n[0] as f64 - a[0],
            b[1] + e * n[1] as f64 - a[1],
            b[2] + e * n[2] as f64 - a[2],
        ];
        let cut = self.radii[i] + self.radii[j] + self.skin;
        norm2(d) <= cut * cut
    }

    /// All pairs with the minimum image, for cells too small for a 3-wide cell grid (a few
    /// hundred particles at most); the cut-off is below half the cell, so the image is unique.
    fn all_pairs(&self, i: usize, out: &mut Entries) {
        for j in 0..self.x.len() {
            if j == i {
                continue;
            }
            let mut n = [0i32; 3];
            for (k, v) in n.iter_mut().enumerate().take(self.dim) {
                *v = -((self.x[j][k] - self.x[i][k]) / self.edge).round() as i32;
            }
            if self.within(i, j, n) {
                out.push((j as u32, image_code(n)));
            }
        }
    }
}

/// Particles binned into `m^dim` cells (`m ≥ 3`) of edge at least the largest cut-off.
struct CellGrid {
    m: usize,
    dim: usize,
    cell_of: Vec<usize>,
    start: Vec<usize>,
    members: Vec<u32>,
}

impl CellGrid {
    fn new(x: &[[f64; 3]], edge: f64, dim: usize, m: usize) -> CellGrid {
        let n_cells = m.pow(dim as u32);
        let cell_of: Vec<usize> = x
            .iter()
            .map(|p| {
                let mut c = 0;
                for k in (0..dim).rev() {
                    let f = (p[k] / edge).rem_euclid(1.0);
                    c = c * m + ((f * m as f64) as usize).min(m - 1);
                }
                c
            })
            .collect();
        // Counting sort: members of cell c are members[start[c]..start[c + 1]], by index.
        let mut start = vec![0usize; n_cells + 1];
        for &c in &cell_of {
            start[c + 1] += 1;
        }
        for c in 0..n_cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; x.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            members[fill[c]] = i as u32;
            fill[c] += 1;
        }
        CellGrid {
            m,
            dim,
            cell_of,
            start,
            members,
        }
    }

    /// The neighbours of `i` in the cells around its own (itself included, each once as
    /// `m ≥ 3`), with the image shift that a wrap across the cell's faces implies.
    fn around(&self, s: &Search, i: usize, out: &mut Entries) {
        let m = self.m as isize;
        let mut coord = [0isize; 3];
        let mut rest = self.cell_of[i];
        for v in coord.iter_mut().take(self.dim) {
            *v = (rest % self.m) as isize;
            rest /= self.m;
        }
        let span = |k: usize| if k < self.dim { -1..=1 } else { 0..=0 };
        for dz in span(2) {
            for dy in span(1) {
                for dx in span(0) {
                    let q = [coord[0] + dx, coord[1] + dy, coord[2] + dz];
                    let mut id = 0;
                    let mut n = [0i32; 3];
                    for k in (0..self.dim).rev() {
                        n[k] = q[k].div_euclid(m) as i32;
                        id = id * self.m + q[k].rem_euclid(m) as usize;
                    }
                    for &j in &self.members[self.start[id]..self.start[id + 1]] {
                        let j = j as usize;
                        if j != i && s.within(i, j, n) {
                            out.push((j as u32, image_code(n)));
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The cell list finds exactly the pairs and images an all-pairs minimum-image search
    /// finds, and every image gives the minimum-image branch vector.
    #[test]
    fn cell_list_matches_all_pairs() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for dim in [2usize, 3] {
            let edge = 9.0;
            let n = if dim == 3 { 600 } else { 120 };
            let x: Vec<[f64; 3]> = (0..n)
                .map(|_| {
                    let mut p = [0.0; 3];
                    for v in p.iter_mut().take(dim) {
                        *v = rng.random::<f64>() * edge;
                    }
                    p
                })
                .collect();
            let radii: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 0.5 } else { 0.7 }).collect();
            let s = Search {
                x: &x,
                radii: &radii,
                edge,
                dim,
                skin: 0.3,
            };
            let grid = CellGrid::new(&x, edge, dim, 4);
            let offsets = image_offsets(edge);
            let mut total = 0;
            for i in 0..n {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                grid.around(&s, i, &mut a);
                s.all_pairs(i, &mut b);
                a.sort_unstable();
                b.sort_unstable();
                assert_eq!(a, b);
                total += a.len();
                for &(j, code) in &a {
                    let j = j as usize;
                    let o = offsets[code as usize];
                    let l = [0, 1, 2].map(|k| x[j][k] + o[k] - x[i][k]);
                    let raw = [0, 1, 2].map(|k| x[j][k] - x[i][k]);
                    let min = minimum_image(raw, edge, dim);
                    for k in 0..3 {
                        assert!((l[k] - min[k]).abs() < 1e-12);
                    }
                }
            }
            assert!(total > n);
        }
    }
}
