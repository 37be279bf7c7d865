//! The network solve, both solvers, on the frictionless fixture (2000 spheres) and its 2³
//! tiling (16 000); and the matrix-free CG to 1e-6 on the frictional fixture tiled to the sizes
//! of `GRANMOD_BENCH_SIZES` (default `1e4`: 16 000 spheres; `1e5`: 128 000; `1e6`: 1 024 000).
//! Peak memory comes from the example `network_scaling` (one process per size). Run:
//! `cargo bench --bench network`, or `GRANMOD_BENCH_SIZES=1e5,1e6 cargo bench --bench network`.
//! Tiled packings have the spectrum of a crystal of copies of the base cell, and the strain
//! loads live in its periodic sector: the CG iteration count does not grow with the tiling.
//!
//! `prestress/*`: the cost of the incremental stiffness's terms on the LIGGGHTS Hertz fixture
//! (2000 spheres; its 2³ tiling, 16 000, with `GRANMOD_BENCH_SIZES=1e4`), direct solver:
//! `none` (no prestress: Cholesky), `normal` (term (a) only: `L B Lᵀ`), `all` (a)-(d) with
//! tangential forces (non-symmetric: GMRES on the factor of its symmetric part) and the
//! unstable-mode search (`common/prestress.rs`). Run: `cargo bench --bench network -- prestress`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use granmod::contact::law::Tangential;
use granmod::contact::{ContactLaw, DetectOptions, detect};
use granmod::estimate::network::{NetworkOptions, Solver, network};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use std::hint::black_box;

mod common;

fn bench(c: &mut Criterion) {
    granmod::app::memory::reuse_freed_memory();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/lmp_hooke_frictionless/packing.dump.gz");
    let base = read_packing(&path, FrameSelection::Last, &ReadOptions::default()).expect("fixture");
    let mut g = c.benchmark_group("network");
    g.sample_size(10);
    for k in [1usize, 2] {
        let p = granmod::tile::tile(&base, [k, k, k]).expect("tile");
        let contacts = detect(&p, &DetectOptions::default()).expect("detect");
        let law = ContactLaw::Linear {
            kn: 1e5,
            ks: Tangential::Ratio(0.2857142857142857),
        };
        let plan = granmod::Plan::for_packing(&granmod::AnalysisConfig::new(law.clone()), &p);
        let frame = granmod::PreparedFrame::new(&plan, &p, &contacts).expect("prepared frame");
        let net = frame.view();
        let boundary = vec![false; p.len()];
        for (name, solver) in [
            ("direct", Solver::Direct),
            (
                "cg_1e-8",
                Solver::Cg {
                    tol: 1e-8,
                    max_iter: 1_000_000,
                    precond: Default::default(),
                },
            ),
        ] {
            g.bench_with_input(BenchmarkId::new(name, p.len()), &net, |b, net| {
                b.iter(|| {
                    black_box(
                        network(
                            net,
                            &p.radii,
                            &boundary,
                            &NetworkOptions {
                                rotations: true,
                                solver,
                            },
                            None,
                        )
                        .expect("solve"),
                    )
                })
            });
        }
    }
    for k in common::tilings() {
        let base = common::fixture().expect("fixture");
        let p = common::tiled(&base, k).expect("tile");
        let contacts = detect(&p, &DetectOptions::default()).expect("detect");
        let plan = granmod::Plan::for_packing(&granmod::AnalysisConfig::new(common::law()), &p);
        let frame = granmod::PreparedFrame::new(&plan, &p, &contacts).expect("prepared frame");
        let net = frame.view();
        let boundary = vec![false; p.len()];
        let opts = NetworkOptions {
            rotations: true,
            solver: Solver::Cg {
                tol: 1e-6,
                max_iter: 100_000,
                precond: Default::default(),
            },
        };
        g.bench_with_input(
            BenchmarkId::new("frictional_cg_1e-6", p.len()),
            &net,
            |b, net| {
                b.iter(|| black_box(network(net, &p.radii, &boundary, &opts, None).expect("solve")))
            },
        );
    }
    g.finish();
}

fn bench_prestress(c: &mut Criterion) {
    granmod::app::memory::reuse_freed_memory();
    use common::prestress::{Variant, forces, hertz_law, hertz_packing, prestress};
    use granmod::estimate::network::network_prestressed;
    let mut g = c.benchmark_group("prestress");
    g.sample_size(10);
    g.sampling_mode(criterion::SamplingMode::Flat);
    for k in prestress_tilings() {
        let p = hertz_packing(k).expect("fixture");
        let contacts = detect(&p, &DetectOptions::default()).expect("detect");
        let law = hertz_law();
        let plan = granmod::Plan::for_packing(&granmod::AnalysisConfig::new(law.clone()), &p);
        let frame = granmod::PreparedFrame::new(&plan, &p, &contacts).expect("prepared frame");
        let net = frame.view();
        let (normal, tangential) = forces(&contacts, &frame.kn, &law);
        let boundary = vec![false; p.len()];
        let opts = NetworkOptions {
            rotations: true,
            solver: Solver::Direct,
        };
        for variant in Variant::ALL {
            let pre = prestress(variant, &normal, &tangential);
            g.bench_with_input(BenchmarkId::new(variant.name(), p.len()), &net, |b, net| {
                b.iter(|| {
                    black_box(
                        network_prestressed(net, &p.radii, &boundary, &opts, pre.as_ref())
                            .expect("solve"),
                    )
                })
            });
        }
    }
    g.finish();
}

/// The fixture alone by default; its 2³ tiling (16 000 spheres, tens of seconds a solve) with
/// `GRANMOD_BENCH_SIZES` naming `1e4`. `examples/prestress_cost.rs` times one solve of each.
fn prestress_tilings() -> Vec<usize> {
    let mut k = vec![1];
    if std::env::var("GRANMOD_BENCH_SIZES").is_ok_and(|s| s.contains("1e4")) {
        k.push(2);
    }
    k
}

criterion_group!(benches, bench, bench_prestress);
criterion_main!(benches);
