//! The generator's particle system and its harmonic contact forces: `f = kn δ` along the
//! centre line for every overlap `δ = r_i + r_j - |l| > 0` (kn = 1), the energy `kn δ² / 2`
//! and the contact virial `Σ f |l|` that gives the pressure.

use super::neighbours::{Neighbours, image_offsets, minimum_image};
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
    /// The seed's index of the particle in each slot (`order[slot] = id - 1`): slots are
    /// kept in spatial order ([`System::reorder`]), the output in the seed's order.
    pub order: Vec<usize>,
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
    /// `Σ F_i·v_i` over particles, for the velocities passed to [`System::forces`].
    pub fv: f64,
    /// `Σ |F_i|²`.
    pub ff: f64,
    /// `Σ |v_i|²`.
    pub vv: f64,
}

/// Particles per parallel work item of a force evaluation: every sum is formed per chunk in
/// particle order and the chunks are added in order, so no result depends on the thread count.
pub(crate) const CHUNK: usize = 1024;

/// One chunk's sums: energy, virial, force sum, F·v, |F|², |v|², contact ends, max |F|².
#[derive(Clone, Copy, Default)]
struct Partial {
    energy: f64,
    virial: f64,
    force_sum: f64,
    fv: f64,
    ff: f64,
    vv: f64,
    ends: usize,
    max_f2: f64,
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
        let n = radii.len();
        let d_mean = 2.0 * radii.iter().sum::<f64>() / n as f64;
        let neighbours = Neighbours::build(&x, &radii, edge, dim.n(), skin * d_mean)?;
        Ok(System {
            dim,
            edge,
            x,
            radii,
            neighbours,
            skin: skin * d_mean,
            d_mean,
            order: (0..n).collect(),
        })
    }

    /// Put the slots in Morton order of the positions (and rebuild the lists), so that
    /// neighbours sit at nearby slots; the seed's indices follow in [`System::order`].
    pub fn reorder(&mut self) -> Result<()> {
        self.fold();
        let perm = super::order::morton(&self.x, self.edge, self.dim.n());
        self.x = super::order::gather(&self.x, &perm);
        self.radii = super::order::gather(&self.radii, &perm);
        self.order = super::order::gather(&self.order, &perm);
        self.rebuild()
    }

    /// Cell volume (area in 2D).
    pub fn volume(&self) -> f64 {
        self.edge.powi(self.dim.n() as i32)
    }

    /// Rebuild the neighbour lists if they may have gone stale; returns whether it did.
    pub fn refresh(&mut self) -> Result<bool> {
        if !self.neighbours.stale(&self.x, self.edge) {
            return Ok(false);
        }
        self.rebuild()?;
        Ok(true)
    }

    /// Rebuild the neighbour lists if the largest squared displacement since the last build
    /// (`drift2`, measured by the caller) may have used up the skin; returns whether it did.
    pub fn refresh_after(&mut self, drift2: f64) -> Result<bool> {
        if !self.neighbours.stale_after(drift2, self.edge) {
            return Ok(false);
        }
        self.rebuild()?;
        Ok(true)
    }

    /// Fold the positions into the cell and build the lists afresh.
    fn rebuild(&mut self) -> Result<()> {
        let d = self.dim.n();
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
        Ok(())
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

    /// Net contact force on every particle (into `f`) and the sums over contacts, with the
    /// power sums against the velocities `v`.
    pub fn forces(&self, f: &mut [[f64; 3]], v: &[[f64; 3]]) -> Totals {
        let offsets = image_offsets(self.edge);
        let parts: Vec<Partial> = f
            .par_chunks_mut(CHUNK)
            .zip(v.par_chunks(CHUNK))
            .enumerate()
            .map(|(c, (fc, vc))| self.chunk_forces(c * CHUNK, fc, vc, &offsets))
            .collect();
        let mut t = Totals::default();
        let (mut ends, mut max_f2) = (0, 0.0f64);
        for p in parts {
            t.energy += p.energy;
            t.virial += p.virial;
            t.force_sum += p.force_sum;
            t.fv += p.fv;
            t.ff += p.ff;
            t.vv += p.vv;
            ends += p.ends;
            max_f2 = max_f2.max(p.max_f2);
        }
        // Every contact is seen from both ends, and every end adds half of it above.
        t.contacts = ends / 2;
        t.max_force = max_f2.sqrt();
        t
    }

    /// The forces on particles `first..first + f.len()`: the hot loop, over
    /// every entry branch-free (see below).
    fn chunk_forces(
        &self,
        first: usize,
        f: &mut [[f64; 3]],
        v: &[[f64; 3]],
        offsets: &[[f64; 3]; 27],
    ) -> Partial {
        let (x, radii) = (&self.x[..], &self.radii[..]);
        let mut s = Partial::default();
        for (k, (fi, vi)) in f.iter_mut().zip(v).enumerate() {
            let i = first + k;
            let (xi, ri) = (x[i], radii[i]);
            let (js, codes) = self.neighbours.of(i);
            let mut acc = [0.0; 3];
            for (&j, &code) in js.iter().zip(codes) {
                let (xj, o) = (x[j as usize], offsets[code as usize]);
                let l = [
                    xj[0] + o[0] - xi[0],
                    xj[1] + o[1] - xi[1],
                    xj[2] + o[2] - xi[2],
                ];
                let r2 = l[0] * l[0] + l[1] * l[1] + l[2] * l[2];
                let sigma = ri + radii[j as usize];
                // Branch-free: about half the entries touch, so a branch here mispredicts
                // often; a pair out of contact adds exact zeros. (A coincident pair, `l = 0`,
                // gets no force; the contact list refuses it in the end.)
                let dist = r2.sqrt();
                let delta = (sigma - dist).max(0.0);
                let fm = delta / dist.max(1e-300);
                acc[0] -= fm * l[0];
                acc[1] -= fm * l[1];
                acc[2] -= fm * l[2];
                s.energy += 0.25 * delta * delta;
                s.virial += 0.5 * delta * dist;
                s.force_sum += 0.5 * delta;
                s.ends += usize::from(delta > 0.0);
            }
            *fi = acc;
            let f2 = acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2];
            s.max_f2 = s.max_f2.max(f2);
            s.ff += f2;
            s.fv += acc[0] * vi[0] + acc[1] * vi[1] + acc[2] * vi[2];
            s.vv += vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
        }
        s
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
            for &j in self.neighbours.of(i).0 {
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

    /// The packing in the seed's order: ids `1..N`, the given types (by id), positions
    /// folded into the cell.
    pub fn packing(&mut self, types: Vec<u32>) -> Packing {
        self.fold();
        let cell = super::cell_of(self.dim, self.edge, self.d_mean);
        let x = super::order::scatter(&self.x, &self.order);
        let radii = super::order::scatter(&self.radii, &self.order);
        let mut p = Packing::new(cell, x, radii);
        p.types = types;
        p
    }
}
