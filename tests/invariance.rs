//! Invariances of the whole pipeline (detection, volumes, estimates): rotating a packing
//! rotates every tensor and leaves the isotropic moduli unchanged; translating it or
//! relabelling its particles changes nothing; tiling a periodic packing changes no modulus;
//! the thread count changes no bit.

mod common;

use granmod::EstimateKind;
use granmod::analysis::analyze;
use granmod::cell::Dim;
use granmod::config::AnalysisConfig;
use granmod::contact::{DetectOptions, detect};
use granmod::packing::Packing;
use proptest::prelude::*;

fn random_packing(seed: u64, n: usize, dim: Dim) -> Packing {
    // About one particle per unit volume (area): a dense, overlapping but realistic network.
    let l = common::edge_for(n, dim, 1.1);
    common::random_packing(seed, n, dim, [l, 1.1 * l, l], (0.45, 0.70))
}

fn options() -> AnalysisConfig {
    common::linear_options(0.37, common::paper_estimates(false))
}

fn run(p: &Packing) -> granmod::AnalysisResult {
    let c = detect(p, &DetectOptions { tolerance: 0.2 }).unwrap();
    analyze(p, &c, &options()).unwrap()
}

fn rotation(dim: Dim, a: f64, b: f64, c: f64) -> [[f64; 3]; 3] {
    let rz = [
        [a.cos(), -a.sin(), 0.0],
        [a.sin(), a.cos(), 0.0],
        [0.0, 0.0, 1.0],
    ];
    if dim == Dim::Two {
        return rz;
    }
    let ry = [
        [b.cos(), 0.0, b.sin()],
        [0.0, 1.0, 0.0],
        [-b.sin(), 0.0, b.cos()],
    ];
    let rx = [
        [1.0, 0.0, 0.0],
        [0.0, c.cos(), -c.sin()],
        [0.0, c.sin(), c.cos()],
    ];
    let mul = |p: [[f64; 3]; 3], q: [[f64; 3]; 3]| {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    r[i][j] += p[i][k] * q[k][j];
                }
            }
        }
        r
    };
    mul(rz, mul(ry, rx))
}

fn apply(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn rotating_a_packing_rotates_the_tensors(seed in 1u64..1000, two_d in prop::bool::ANY, a in 0.0f64..6.3, b in 0.0f64..3.1, c in 0.0f64..6.3) {
        let dim = if two_d { Dim::Two } else { Dim::Three };
        let p = random_packing(seed, if two_d { 100 } else { 200 }, dim);
        let r = rotation(dim, a, b, c);
        let mut q = p.clone();
        q.positions = p.positions.iter().map(|x| apply(&r, *x)).collect();
        q.cell.origin = apply(&r, p.cell.origin);
        q.cell.edges = p.cell.edges.map(|e| apply(&r, e));
        let (x, y) = (run(&p), run(&q));
        prop_assert_eq!(x.contacts, y.contacts);
        for (e, f) in x.estimates.iter().zip(&y.estimates) {
            let rotated = e.raw.rotated(r);
            let d = (&rotated.m - &f.raw.m).norm_l2() / e.raw.m.norm_l2();
            // Rounding enters the piece-wise estimates through each local fabric inversion,
            // amplified by its condition number κ (at most the 1e8 limit for the fabrics
            // inverted as they are): allow κ·1e-15.
            let tol = if matches!(e.kind, EstimateKind::Piecewise | EstimateKind::PiecewiseEnergy) {
                let k = x.local_conditions.map_or(1.0, |c| c.max_regular);
                1e-10f64.max(1e-15 * k)
            } else {
                1e-10
            };
            prop_assert!(d < tol, "{}: rotated tensor differs by {:e} (tolerance {:e})", e.kind, d, tol);
            for (u, v) in [(e.moduli.bulk, f.moduli.bulk), (e.moduli.shear, f.moduli.shear), (e.moduli.youngs, f.moduli.youngs)] {
                prop_assert!(rel(u, v) < tol, "{}: modulus {} vs {}", e.kind, u, v);
            }
            prop_assert!((e.moduli.poisson - f.moduli.poisson).abs() < tol);
        }
    }
}

#[test]
fn translation_and_relabelling_change_nothing() {
    for dim in [Dim::Three, Dim::Two] {
        let p = random_packing(5, 120, dim);
        let base = run(&p);
        let mut t = p.clone();
        for x in t.positions.iter_mut() {
            x[0] += 1234.5;
            x[1] -= 77.25;
        }
        let mut perm = p.clone();
        let order: Vec<usize> = (0..p.len()).rev().collect();
        perm.positions = order.iter().map(|&i| p.positions[i]).collect();
        perm.radii = order.iter().map(|&i| p.radii[i]).collect();
        perm.ids = order.iter().map(|&i| p.ids[i]).collect();
        for other in [run(&t), run(&perm)] {
            assert_eq!(other.contacts, base.contacts);
            for (e, f) in base.estimates.iter().zip(&other.estimates) {
                let d = (&e.raw.m - &f.raw.m).norm_l2() / e.raw.m.norm_l2();
                assert!(d < 1e-10, "{dim:?} {}: {d:e}", e.kind);
            }
        }
    }
}

#[test]
fn tiling_changes_no_modulus() {
    for dim in [Dim::Three, Dim::Two] {
        let p = random_packing(9, 100, dim);
        let big = granmod::tile::tile(
            &p,
            if dim == Dim::Two {
                [3, 2, 1]
            } else {
                [2, 2, 2]
            },
        )
        .unwrap();
        let (x, y) = (run(&p), run(&big));
        assert_eq!(y.contacts, x.contacts * big.len() / p.len());
        for (e, f) in x.estimates.iter().zip(&y.estimates) {
            let d = (&e.raw.m - &f.raw.m).norm_l2() / e.raw.m.norm_l2();
            assert!(
                d < 1e-12,
                "{dim:?} {}: tiling changed the tensor by {d:e}",
                e.kind
            );
        }
    }
}

#[test]
fn thread_count_changes_no_bit() {
    let p = random_packing(21, 3000, Dim::Three);
    let (x, y) = (
        common::on_threads(1, || run(&p)),
        common::on_threads(2, || run(&p)),
    );
    for (e, f) in x.estimates.iter().zip(&y.estimates) {
        assert_eq!(e.raw.components(), f.raw.components(), "{}", e.kind);
        assert_eq!(e.moduli, f.moduli, "{}", e.kind);
    }
}

#[test]
fn thread_count_changes_no_bit_of_the_network_response_either() {
    // The network solve (assembly, ordering, factorization, refinement) on 1 and 2 threads:
    // the same bits, like the closed-form estimates above.
    for dim in [Dim::Three, Dim::Two] {
        let p = random_packing(23, 800, dim);
        let o = common::linear_options(0.37, common::paper_estimates(true));
        let go = || {
            let c = detect(&p, &DetectOptions::default()).unwrap();
            analyze(&p, &c, &o).unwrap()
        };
        let (x, y) = (common::on_threads(1, go), common::on_threads(2, go));
        let (e, f) = (x.estimates.last().unwrap(), y.estimates.last().unwrap());
        assert_eq!(e.kind, EstimateKind::Network);
        assert_eq!(e.raw.components(), f.raw.components(), "{dim:?}");
        assert_eq!(x.network.unwrap().residuals, y.network.unwrap().residuals);
    }
}
