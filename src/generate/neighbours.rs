//! Verlet neighbour lists for the generator, built from a cell list in a periodic cubic
//! (square) cell, and the test for when they must be rebuilt.
//!
//! A list holds, for every particle, every other particle within `r_i + r_j + skin` (both
//! directions, so forces are summed per particle without write conflicts and in a fixed
//! order). It stays valid while no pair outside it can have come into contact: the particles'
//! non-affine moves since the build and the affine shrinking of the cell together must not use
//! up the skin.

use crate::error::{Error, Result};
use rayon::prelude::*;

/// Neighbour lists of one build.
#[derive(Debug, Clone)]
pub(crate) struct Neighbours {
    start: Vec<usize>,
    list: Vec<u32>,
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
        let per: Vec<Vec<u32>> = if m < 3 {
            brute_force(x, radii, edge, dim, skin)
        } else {
            CellGrid::new(x, edge, dim, m).neighbours(x, radii, skin)
        };
        let mut start = Vec::with_capacity(x.len() + 1);
        start.push(0);
        for v in &per {
            start.push(start[start.len() - 1] + v.len());
        }
        let list = per.into_iter().flatten().collect();
        Ok(Neighbours {
            start,
            list,
            x_ref: x.to_vec(),
            edge_ref: edge,
            skin,
            sigma_max,
        })
    }

    /// The neighbours of particle `i`.
    #[inline]
    pub(crate) fn of(&self, i: usize) -> &[u32] {
        &self.list[self.start[i]..self.start[i + 1]]
    }

    /// Number of pairs in the lists.
    pub(crate) fn pairs(&self) -> usize {
        self.list.len() / 2
    }

    /// Whether a pair outside the lists may now overlap, for positions `x` in a cell of `edge`.
    pub(crate) fn stale(&self, x: &[[f64; 3]], edge: f64, dim: usize) -> bool {
        let s = edge / self.edge_ref;
        let u_max = x
            .par_iter()
            .zip(&self.x_ref)
            .map(|(a, b)| {
                let d = [a[0] - s * b[0], a[1] - s * b[1], a[2] - s * b[2]];
                norm2(minimum_image(d, edge, dim))
            })
            .reduce(|| 0.0, f64::max)
            .sqrt();
        2.0 * u_max >= s * self.skin - (1.0 - s).max(0.0) * self.sigma_max
    }
}

#[inline]
fn norm2(d: [f64; 3]) -> f64 {
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

fn within(
    x: &[[f64; 3]],
    radii: &[f64],
    edge: f64,
    dim: usize,
    skin: f64,
    i: usize,
    j: usize,
) -> bool {
    let d = [x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]];
    let cut = radii[i] + radii[j] + skin;
    norm2(minimum_image(d, edge, dim)) <= cut * cut
}

/// All pairs, for cells too small for a 3-wide cell grid (a few hundred particles at most).
fn brute_force(x: &[[f64; 3]], radii: &[f64], edge: f64, dim: usize, skin: f64) -> Vec<Vec<u32>> {
    (0..x.len())
        .into_par_iter()
        .map(|i| {
            (0..x.len())
                .filter(|&j| j != i && within(x, radii, edge, dim, skin, i, j))
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}

/// Particles binned into `m^dim` cells of edge at least the largest cut-off.
struct CellGrid {
    m: usize,
    dim: usize,
    edge: f64,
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
            edge,
            cell_of,
            start,
            members,
        }
    }

    /// The cells around cell `c` (itself included), each once.
    fn around(&self, c: usize) -> Vec<usize> {
        let m = self.m as isize;
        let mut coord = [0isize; 3];
        let mut rest = c;
        for v in coord.iter_mut().take(self.dim) {
            *v = (rest % self.m) as isize;
            rest /= self.m;
        }
        let mut out = Vec::with_capacity(27);
        let span = |k: usize| if k < self.dim { -1..=1 } else { 0..=0 };
        for dz in span(2) {
            for dy in span(1) {
                for dx in span(0) {
                    let q = [coord[0] + dx, coord[1] + dy, coord[2] + dz];
                    let mut id = 0;
                    for k in (0..self.dim).rev() {
                        id = id * self.m + q[k].rem_euclid(m) as usize;
                    }
                    out.push(id);
                }
            }
        }
        out
    }

    fn neighbours(&self, x: &[[f64; 3]], radii: &[f64], skin: f64) -> Vec<Vec<u32>> {
        (0..x.len())
            .into_par_iter()
            .map(|i| {
                let mut v = Vec::with_capacity(16);
                for c in self.around(self.cell_of[i]) {
                    for &j in &self.members[self.start[c]..self.start[c + 1]] {
                        let j = j as usize;
                        if j != i && within(x, radii, self.edge, self.dim, skin, i, j) {
                            v.push(j as u32);
                        }
                    }
                }
                v.sort_unstable();
                v
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The cell list finds exactly the pairs an all-pairs search finds.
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
            let grid = CellGrid::new(&x, edge, dim, 4).neighbours(&x, &radii, 0.3);
            let all = brute_force(&x, &radii, edge, dim, 0.3);
            assert_eq!(grid, all);
            assert!(all.iter().map(Vec::len).sum::<usize>() > n);
        }
    }
}
