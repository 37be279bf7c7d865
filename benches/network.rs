//! The network solve, both solvers, on the frictionless fixture (2000 spheres) and its 2³
//! tiling (16 000). Peak memory and larger sizes come from the example `network_scaling`
//! (one process per size). Run: `cargo bench --bench network`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use granmod::contact::law::Tangential;
use granmod::contact::{ContactLaw, DetectOptions, detect};
use granmod::estimate::network::{NetworkOptions, Solver, network};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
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
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
