//! The seeded random start: centres uniform in a cell sized for the start packing fraction
//! (overlaps allowed; the minimisation removes them), drawn in particle order from ChaCha8 so
//! that a seed gives the same start on every machine.

use super::GenerateOptions;
use super::forces::System;
use crate::cell::Dim;
use crate::error::Result;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Solid volume (area in 2D) of disks or spheres of these radii.
pub(crate) fn solid_volume(dim: Dim, radii: &[f64]) -> f64 {
    let pi = std::f64::consts::PI;
    match dim {
        Dim::Three => radii.iter().map(|r| 4.0 / 3.0 * pi * r * r * r).sum(),
        Dim::Two => radii.iter().map(|r| pi * r * r).sum(),
    }
}

/// Cell edge at which `radii` fill the fraction `phi`.
pub(crate) fn edge_for(dim: Dim, radii: &[f64], phi: f64) -> f64 {
    (solid_volume(dim, radii) / phi).powf(1.0 / dim.n() as f64)
}

/// The random start of a run.
pub(crate) fn random(opts: &GenerateOptions, radii: &[f64]) -> Result<System> {
    let phi0 = match opts.target {
        // At a fixed fraction the cell never changes: start there.
        super::Target::Fraction(f) => f,
        super::Target::Pressure(_) => opts.start_fraction,
    };
    let edge = edge_for(opts.dim, radii, phi0);
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let d = opts.dim.n();
    let x: Vec<[f64; 3]> = (0..radii.len())
        .map(|_| {
            let mut p = [0.0; 3];
            for v in p.iter_mut().take(d) {
                *v = rng.random::<f64>() * edge;
            }
            p
        })
        .collect();
    System::new(opts.dim, edge, x, radii.to_vec(), opts.skin)
}
