//! The generator's particle system and its harmonic contact forces: `f = kn δ` along the
//! centre line for every overlap `δ = r_i + r_j - |l| > 0` (kn = 1), the energy `kn δ² / 2`
//! and the contact virial `Σ f |l|` that gives the pressure.

use super::neighbours::{Neighbours, minimum_image};
use crate::cell::Dim;
use crate::error::Result;
use crate::packing::Packing;
use rayon::prelude::*;

/// Particles in a periodic cubic (square) cell with their neighbour lists.
#[derive(Debug, Clone)]
pub(crate) struct System {
    pub dim: Dim,
    /// Cell edge.
    pub edge: f64,
    /// Centres (z = 0 in 2D); folded into the cell at every neighbour-list build.
    pub x: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
    pub neighbours: Neighbours,
    pub skin: f64,
    pub d_mean: f64,
}

/// Sums over the contacts of one force evaluation, in particle-index order.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Totals {
    pub energy: f64,
    /// `Σ f |l|` over contacts.
    pub virial: f64,
    /// `Σ f` over contacts.
    pub force_sum: f64,
    pub contacts: usize,
    /// Largest `|F_i|`.
    pub max_force: f64,
}

impl Totals {
    /// Mean contact force (zero without contacts).
    pub fn mean_contact_force(&self) -> f64 {
        if self.contacts == 0 {
            0.0
        } else {
            self.force_sum / self.contacts as f64
        }
    }
}

pub(crate) use crate::vec3::norm;

impl System {
    pub fn new(dim: Dim, edge: f64, x: Vec<[f64; 3]>, radii: Vec<f64>, skin: f64) -> Result<Self> {
        let d_mean = 2.0 * radii.iter().sum::<f64>() / radii.len() as f64;
        let neighbours = Neighbours::build(&x, &radii, edge, dim.n(), skin * d_mean)?;
        Ok(System {
            dim,
            edge,
            x,
            radii,
            neighbours,
            skin: skin * d_mean,
            d_mean,
        })
    }

    /// Cell volume (area in 2D).
    pub fn volume(&self) -> f64 {
        self.edge.powi(self.dim.n() as i32)
    }

    /// Rebuild the neighbour lists if they may have gone stale; returns whether it did.
    pub fn refresh(&mut self) -> Result<bool> {
        let d = self.dim.n();
        if !self.neighbours.stale(&self.x, self.edge, d) {
            return Ok(false);
        }
        let edge = self.edge;
        for p in self.x.iter_mut() {
            for v in p.iter_mut().take(d) {
                *v = v.rem_euclid(edge);
                if *v >= edge {
                    *v = 0.0;
                }
            }
        }
        self.neighbours = Neighbours::build(&self.x, &self.radii, edge, d, self.skin)?;
        Ok(true)
    }

    /// Branch vector from `i` to the nearest image of `j`.
    #[inline]
    fn branch(&self, i: usize, j: usize) -> [f64; 3] {
        let (a, b) = (self.x[i], self.x[j]);
        minimum_image(
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            self.edge,
            self.dim.n(),
        )
    }

    /// Net contact force on every particle (into `f`) and the sums over contacts.
    pub fn forces(&self, f: &mut [[f64; 3]]) -> Totals {
        // Per particle: energy, virial, force sum, contact count, each contact seen from both
        // ends and halved, so every sum below is over particles in index order.
        let mut per = vec![[0.0f64; 4]; self.x.len()];
        f.par_iter_mut()
            .zip(per.par_iter_mut())
            .enumerate()
            .for_each(|(i, (fi, pi))| {
                let mut acc = [0.0; 3];
                let mut s = [0.0; 4];
                for &j in self.neighbours.of(i) {
                    let l = self.branch(i, j as usize);
                    let dist = norm(l);
                    let delta = self.radii[i] + self.radii[j as usize] - dist;
                    if delta > 0.0 && dist > 0.0 {
                        let fm = delta / dist;
                        for k in 0..3 {
                            acc[k] -= fm * l[k];
                        }
                        s[0] += 0.25 * delta * delta;
                        s[1] += 0.5 * delta * dist;
                        s[2] += 0.5 * delta;
                        s[3] += 0.5;
                    }
                }
                *fi = acc;
                *pi = s;
            });
        let mut t = Totals::default();
        let mut contacts2 = 0.0;
        for (i, s) in per.iter().enumerate() {
            t.energy += s[0];
            t.virial += s[1];
            t.force_sum += s[2];
            contacts2 += s[3];
            t.max_force = t.max_force.max(norm(f[i]));
        }
        t.contacts = contacts2.round() as usize;
        t
    }

    /// Pressure `Σ f |l| / (d V)` reduced by `kn / d̄` (3D) or `kn` (2D).
    pub fn reduced_pressure(&self, t: &Totals) -> f64 {
        let d = self.dim.n();
        t.virial / (d as f64 * self.volume()) * self.d_mean.powi(d as i32 - 2)
    }

    /// Pairs `i < j` with positive overlap: `(i, j, l, image)` with `l = x_j + L·image - x_i`
    /// for the positions as they stand (which [`System::fold`] puts in the cell).
    pub fn touching_pairs(&self) -> Vec<(usize, usize, [f64; 3], [i32; 3])> {
        let mut out = Vec::new();
        for i in 0..self.x.len() {
            for &j in self.neighbours.of(i) {
                let j = j as usize;
                if j <= i {
                    continue;
                }
                let l = self.branch(i, j);
                if self.radii[i] + self.radii[j] - norm(l) > 0.0 {
                    let mut image = [0i32; 3];
                    for k in 0..self.dim.n() {
                        let raw = self.x[j][k] - self.x[i][k];
                        image[k] = ((l[k] - raw) / self.edge).round() as i32;
                    }
                    out.push((i, j, l, image));
                }
            }
        }
        out
    }

    /// Fold every position into `[0, edge)`.
    pub fn fold(&mut self) {
        let edge = self.edge;
        for p in self.x.iter_mut() {
            for v in p.iter_mut().take(self.dim.n()) {
                *v = v.rem_euclid(edge);
                if *v >= edge {
                    *v = 0.0;
                }
            }
        }
    }

    /// The packing: ids `1..N`, the given types, positions folded into the cell.
    pub fn packing(&mut self, types: Vec<u32>) -> Packing {
        self.fold();
        let cell = super::cell_of(self.dim, self.edge, self.d_mean);
        let mut p = Packing::new(cell, self.x.clone(), self.radii.clone());
        p.types = types;
        p
    }
}
