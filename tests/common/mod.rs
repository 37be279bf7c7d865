//! Helpers shared by the integration tests: a small deterministic random generator, random
//! periodic packings, and analysis options for a linear contact law.

#![allow(dead_code)]

pub mod engine;

use granmod::cell::{Cell, Dim};
use granmod::config::{AnalysisConfig, Estimates, Switch};
use granmod::contact::ContactLaw;
use granmod::contact::law::Tangential;
use granmod::packing::Packing;

/// Uniform numbers in [0, 1) from a xorshift generator: deterministic, so that a failing case
/// (and proptest's shrinking) keeps its packing.
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed | 1;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` particles at uniform random positions in the periodic box `[0, edge]` (in 2D the
/// plane `z = 0`, in a box from -0.5 to 0.5 in z), radii uniform in `[r_lo, r_hi)`.
pub fn random_packing(
    seed: u64,
    n: usize,
    dim: Dim,
    edge: [f64; 3],
    radius: (f64, f64),
) -> Packing {
    let mut next = uniform(seed);
    let (zlo, zhi) = if dim == Dim::Two {
        (-0.5, 0.5)
    } else {
        (0.0, edge[2])
    };
    let cell = Cell::orthogonal([0.0, 0.0, zlo], [edge[0], edge[1], zhi], [true; 3], dim);
    let pos = (0..n)
        .map(|_| {
            [
                edge[0] * next(),
                edge[1] * next(),
                if dim == Dim::Two {
                    0.0
                } else {
                    edge[2] * next()
                },
            ]
        })
        .collect();
    let rad = (0..n)
        .map(|_| radius.0 + (radius.1 - radius.0) * next())
        .collect();
    Packing::new(cell, pos, rad)
}

/// The edge of a cubic (square) box holding `n` particles at `density` per unit volume (area).
pub fn edge_for(n: usize, dim: Dim, density: f64) -> f64 {
    match dim {
        Dim::Two => (n as f64 / density).sqrt(),
        Dim::Three => (n as f64 / density).cbrt(),
    }
}

/// Analysis options for the linear law `kn = 1e5`, `ks = ratio · kn`, with these estimates.
pub fn linear_options(ratio: f64, estimates: Estimates) -> AnalysisConfig {
    AnalysisConfig {
        estimates,
        ..AnalysisConfig::new(ContactLaw::Linear {
            kn: 1e5,
            ks: Tangential::Ratio(ratio),
        })
    }
}

/// Every estimate of the paper, with or without the network row.
pub fn paper_estimates(network: bool) -> Estimates {
    Estimates {
        voigt: true,
        best_fit: true,
        piecewise: true,
        piecewise_energy: true,
        network: if network { Switch::On } else { Switch::Off },
    }
}

/// One estimate of a result, which the test's plan computes.
pub fn get(
    a: &granmod::AnalysisResult,
    kind: granmod::EstimateKind,
) -> &granmod::estimate::Estimate {
    a.estimate(kind)
        .unwrap_or_else(|| panic!("the plan computes {kind}"))
}

/// Run `f` on a rayon pool of `threads` threads.
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// `n` spheres with radii spread over 1:20 (number-weighted towards small ones, `r = 0.05 ·
/// 20^(u³)`) at random positions in a periodic cube sized for the volume fraction `phi`.
pub fn polydisperse(n: usize, seed: u64, phi: f64) -> Packing {
    let mut next = uniform(seed);
    let rad: Vec<f64> = (0..n).map(|_| 0.05 * 20f64.powf(next().powi(3))).collect();
    let solid: f64 = rad
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
        .sum();
    let l = (solid / phi).cbrt();
    let cell = Cell::orthogonal([0.0; 3], [l; 3], [true; 3], Dim::Three);
    let pos = (0..n)
        .map(|_| [l * next(), l * next(), l * next()])
        .collect();
    Packing::new(cell, pos, rad)
}

/// A perfect crystal in a periodic cell: FCC (3D) or triangular (2D), touching neighbours.
pub fn crystal(dim: Dim, cells: usize) -> Packing {
    let r = 0.5;
    let mut pos = Vec::new();
    let cell = match dim {
        Dim::Three => {
            let a = 2.0 * r * 2f64.sqrt();
            let basis = [
                [0.0, 0.0, 0.0],
                [0.5, 0.5, 0.0],
                [0.5, 0.0, 0.5],
                [0.0, 0.5, 0.5],
            ];
            for i in 0..cells {
                for j in 0..cells {
                    for k in 0..cells {
                        for b in basis {
                            pos.push([
                                (i as f64 + b[0]) * a,
                                (j as f64 + b[1]) * a,
                                (k as f64 + b[2]) * a,
                            ]);
                        }
                    }
                }
            }
            let l = a * cells as f64;
            Cell::orthogonal([0.0; 3], [l; 3], [true; 3], dim)
        }
        Dim::Two => {
            let a = 2.0 * r;
            let h = a * 3f64.sqrt() / 2.0;
            for j in 0..2 * cells {
                for i in 0..2 * cells {
                    pos.push([(i as f64 + 0.5 * (j % 2) as f64) * a, j as f64 * h, 0.0]);
                }
            }
            Cell::orthogonal(
                [0.0, 0.0, -0.5],
                [2.0 * cells as f64 * a, 2.0 * cells as f64 * h, 0.5],
                [true; 3],
                dim,
            )
        }
    };
    let n = pos.len();
    Packing::new(cell, pos, vec![r; n])
}
