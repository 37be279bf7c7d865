//! Each estimate after the contacts are known: Voigt (eqn 26), best fit with its global fabric
//! (eqn 30), piece-wise with its local fabrics (eqn 32), at the sizes of
//! `GRANMOD_BENCH_SIZES` (see `benches/common`). Run: `cargo bench --bench estimates`.

mod common;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn estimates(c: &mut Criterion) {
    granmod::app::memory::reuse_freed_memory();
    let base = common::fixture().expect("the fixture reads");
    let mut g = c.benchmark_group("estimates");
    g.sample_size(10);
    for k in common::tilings() {
        let p = common::tiled(&base, k).expect("periodic fixture tiles");
        let input = common::prepared(&p).expect("contacts, volumes, law");
        drop(p);
        let net = input.view();
        let n = net.n_particles;
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("voigt", n), &net, |b, net| {
            b.iter(|| black_box(common::stage_voigt(net)))
        });
        g.bench_with_input(BenchmarkId::new("best_fit", n), &net, |b, net| {
            b.iter(|| black_box(common::stage_best_fit(net).expect("best fit")))
        });
        g.bench_with_input(BenchmarkId::new("piecewise", n), &net, |b, net| {
            b.iter(|| black_box(common::stage_piecewise(net)))
        });
    }
    g.finish();
}

criterion_group!(benches, estimates);
criterion_main!(benches);
