//! The particles of one frame: ids, types, positions, radii, image flags and any other
//! per-particle columns the dump carried, together with the cell they live in.

use crate::cell::{Cell, CellGeometry, Dim};
use serde::Serialize;
use std::collections::HashMap;

/// A per-particle column kept by name (`vx`, `c_coord`, `f_...`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Field {
    /// The column name (as the dump header gives it, or `coordination`, `local_strain_xy`,
    /// ... for computed fields).
    pub name: String,
    /// One value per particle, in the packing's order.
    pub values: Vec<f64>,
}

/// The particles of one frame.
///
/// Particles are kept in the order of the file. Positions are as read (converted from scaled
/// or unwrapped coordinates to Cartesian ones inside the cell); use [`Packing::wrapped`] for
/// positions folded into the primary cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Packing {
    /// The simulation step the frame was written at.
    pub timestep: u64,
    /// The cell.
    pub cell: Cell,
    /// Particle ids (unique).
    pub ids: Vec<u64>,
    /// Particle types (1 where the dump has no type column).
    pub types: Vec<u32>,
    /// Centres, Cartesian. In 2D the z component is the dump's (usually 0).
    pub positions: Vec<[f64; 3]>,
    /// Radii (positive).
    pub radii: Vec<f64>,
    /// Image flags where the dump carried them (`ix iy iz`, or derived from unwrapped
    /// coordinates).
    pub images: Option<Vec<[i32; 3]>>,
    /// Every other column, by name, in header order.
    pub fields: Vec<Field>,
    /// What the reader noticed that a user should know (low printed precision, ...).
    pub warnings: Vec<String>,
}

/// Summary statistics of a list of numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Count.
    pub n: usize,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Arithmetic mean.
    pub mean: f64,
    /// Population standard deviation.
    pub std: f64,
}

impl Stats {
    /// Statistics of `v` (zeros for an empty list).
    pub fn of(v: &[f64]) -> Stats {
        if v.is_empty() {
            return Stats {
                n: 0,
                min: 0.0,
                max: 0.0,
                mean: 0.0,
                std: 0.0,
            };
        }
        let n = v.len() as f64;
        // On every core in fixed chunks (`crate::chunked`): a contact's stiffnesses are
        // millions of values, and a serial loop's bits are kept within one chunk.
        let (sum, min, max) = crate::chunked::reduce(
            v,
            || (0.0, f64::INFINITY, f64::NEG_INFINITY),
            |(s, lo, hi), x| (s + x, lo.min(*x), hi.max(*x)),
            |a, b| (a.0 + b.0, a.1.min(b.1), a.2.max(b.2)),
        );
        let mean = sum / n;
        let var = crate::chunked::sum_by(v, |x| (x - mean) * (x - mean)) / n;
        Stats {
            n: v.len(),
            min,
            max,
            mean,
            std: var.sqrt(),
        }
    }
}

impl Packing {
    /// A packing of particles with ids `1..=n` and type 1, without extra fields.
    pub fn new(cell: Cell, positions: Vec<[f64; 3]>, radii: Vec<f64>) -> Packing {
        let n = positions.len();
        Packing {
            timestep: 0,
            cell,
            ids: (1..=n as u64).collect(),
            types: vec![1; n],
            positions,
            radii,
            images: None,
            fields: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// 2D or 3D.
    pub fn dim(&self) -> Dim {
        self.cell.dim
    }

    /// A map from particle id to index in this packing.
    pub fn index_by_id(&self) -> HashMap<u64, usize> {
        self.ids
            .iter()
            .enumerate()
            .map(|(i, id)| (*id, i))
            .collect()
    }

    /// The column named `name`, if the dump had it.
    pub fn field(&self, name: &str) -> Option<&[f64]> {
        self.fields
            .iter()
            .find(|f| f.name == name)
            .map(|f| f.values.as_slice())
    }

    /// Solid volume of particle `i`: `4/3 π r³`, or `π r²` (an area) in 2D.
    pub fn solid_volume_of(&self, i: usize) -> f64 {
        let r = self.radii[i];
        match self.dim() {
            Dim::Three => 4.0 / 3.0 * std::f64::consts::PI * r * r * r,
            Dim::Two => std::f64::consts::PI * r * r,
        }
    }

    /// Total solid volume (area in 2D), overlaps not subtracted.
    pub fn solid_volume(&self) -> f64 {
        (0..self.len()).map(|i| self.solid_volume_of(i)).sum()
    }

    /// Solid volume over cell volume (overlaps not subtracted).
    pub fn volume_fraction(&self) -> f64 {
        self.solid_volume() / self.cell.volume()
    }

    /// Void ratio `e = (V - Σ v^a) / Σ v^a` with `V` the cell volume.
    pub fn void_ratio(&self) -> f64 {
        let vs = self.solid_volume();
        (self.cell.volume() - vs) / vs
    }

    /// Radius statistics over all particles.
    pub fn radius_stats(&self) -> Stats {
        Stats::of(&self.radii)
    }

    /// Radius statistics per particle type, sorted by type.
    pub fn radius_stats_by_type(&self) -> Vec<(u32, Stats)> {
        let mut by: std::collections::BTreeMap<u32, Vec<f64>> = Default::default();
        for (t, r) in self.types.iter().zip(&self.radii) {
            by.entry(*t).or_default().push(*r);
        }
        by.into_iter().map(|(t, v)| (t, Stats::of(&v))).collect()
    }

    /// Positions folded into the primary cell along periodic axes.
    pub fn wrapped(&self) -> Vec<[f64; 3]> {
        match CellGeometry::new(&self.cell) {
            Some(g) => self.positions.iter().map(|x| g.wrap(*x).0).collect(),
            None => self.positions.clone(),
        }
    }
}
