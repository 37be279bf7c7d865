//! Volumes: the assembly volume `V`, the solid volume, the void ratio `e`, and the local volume
//! of each particle `V^a = v^a (1 + e)` (eqns 14-15 of the paper), so that `Σ V^a = V`.
//! In 2D every "volume" is an area.

use crate::cell::Dim;
use crate::error::{Error, Result};
use crate::packing::Packing;
use parry3d_f64::math::Vector;
use parry3d_f64::shape::{ConvexPolyhedron, Shape};
use serde::{Deserialize, Serialize};

/// How the assembly volume `V` is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum VolumeMethod {
    /// The cell: the periodic cell, or the box of a non-periodic dump.
    #[default]
    Cell,
    /// The convex hull of the particles (non-periodic packings only), computed with parry3d
    /// from points on each particle's surface (26 directions in 3D, 16 in 2D): slightly inside
    /// the hull of the true spheres, by at most `r (1 - cos 27°)` in 3D.
    ConvexHull,
}

/// The volumes of a packing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Volumes {
    /// How `V` was measured.
    pub method: VolumeMethod,
    /// `V`.
    pub total: f64,
    /// `Σ v^a` (overlaps not subtracted).
    pub solid: f64,
    /// `e = (V - Σ v^a) / Σ v^a`.
    pub void_ratio: f64,
    /// `V^a = v^a (1 + e)`, per particle.
    pub local: Vec<f64>,
}

fn directions(dim: Dim) -> Vec<[f64; 3]> {
    match dim {
        Dim::Three => {
            let mut d = Vec::new();
            for x in -1..=1 {
                for y in -1..=1 {
                    for z in -1..=1 {
                        if (x, y, z) != (0, 0, 0) {
                            let v = [x as f64, y as f64, z as f64];
                            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                            d.push([v[0] / n, v[1] / n, v[2] / n]);
                        }
                    }
                }
            }
            d
        }
        Dim::Two => (0..16)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 16.0;
                [t.cos(), t.sin(), 0.0]
            })
            .collect(),
    }
}

/// The convex hull volume (area in 2D) of the particles.
pub fn hull_volume(packing: &Packing) -> Result<f64> {
    let dirs = directions(packing.dim());
    let mut pts = Vec::with_capacity(packing.len() * dirs.len() * 2);
    for (x, r) in packing.positions.iter().zip(&packing.radii) {
        for d in &dirs {
            let p = [x[0] + r * d[0], x[1] + r * d[1], x[2] + r * d[2]];
            match packing.dim() {
                Dim::Three => pts.push(Vector::new(p[0], p[1], p[2])),
                // A prism of unit height over the disks: its volume is their hull's area.
                Dim::Two => {
                    pts.push(Vector::new(p[0], p[1], 0.0));
                    pts.push(Vector::new(p[0], p[1], 1.0));
                }
            }
        }
    }
    let hull = ConvexPolyhedron::from_convex_hull(&pts).ok_or_else(|| {
        Error::Invalid(
            "the convex hull of the particles is degenerate (too few or coplanar particles)".into(),
        )
    })?;
    Ok(hull.mass_properties(1.0).mass())
}

/// Compute the volumes of a packing.
pub fn volumes(packing: &Packing, method: VolumeMethod) -> Result<Volumes> {
    let total = match method {
        VolumeMethod::Cell => packing.cell.volume(),
        VolumeMethod::ConvexHull => {
            if packing.cell.periodic()[..packing.dim().n()]
                .iter()
                .any(|p| *p)
            {
                return Err(Error::Invalid(
                    "a convex-hull volume needs a non-periodic packing; this cell is periodic"
                        .into(),
                ));
            }
            hull_volume(packing)?
        }
    };
    let v: Vec<f64> = (0..packing.len())
        .map(|i| packing.solid_volume_of(i))
        .collect();
    let solid: f64 = v.iter().sum();
    if !(solid > 0.0) {
        return Err(Error::Invalid(
            "the packing has no solid volume (no particles)".into(),
        ));
    }
    // V^a = v^a (1+e) = v^a V / Σv: written as a ratio so that Σ V^a = V to rounding.
    let scale = total / solid;
    Ok(Volumes {
        method,
        total,
        solid,
        void_ratio: (total - solid) / solid,
        local: v.iter().map(|va| va * scale).collect(),
    })
}
