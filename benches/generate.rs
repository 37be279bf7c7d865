//! The jamming generator: N monodisperse spheres compressed to p = 1e-3 (kn/d) from a seeded
//! random start, FIRE to a relative residual of 1e-6, with either pressure control (the cell
//! coordinate, or fixed-fraction minimisations moved by a secant). N is `GRANMOD_BENCH_GENERATE_N`
//! (default 10^4, so that criterion's ten samples stay short; the target is 10^5 in
//! at most 60 s on 2 cores): `GRANMOD_BENCH_GENERATE_N=100000 cargo bench --bench generate`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use granmod::Dim;
use granmod::generate::{GenerateOptions, PressureControl, Target, generate};
use std::hint::black_box;

fn size() -> usize {
    std::env::var("GRANMOD_BENCH_GENERATE_N")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .map_or(10_000, |n| n as usize)
}

fn bench(c: &mut Criterion) {
    granmod::app::memory::reuse_freed_memory();
    let n = size();
    let mut g = c.benchmark_group("generate");
    g.sample_size(10);
    for control in [PressureControl::Cell, PressureControl::Fraction] {
        let mut opts = GenerateOptions::new(n, Dim::Three, Target::Pressure(1e-3));
        opts.control = control;
        let id = BenchmarkId::new(format!("p=1e-3 {control:?}"), n);
        g.bench_with_input(id, &opts, |b, o| {
            b.iter(|| {
                let r = generate(o).expect("generates");
                assert!(r.protocol.converged);
                black_box(r)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
