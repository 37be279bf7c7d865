//! Volumes (`V`, `e`, `V^a`) at the sizes of `GRANMOD_BENCH_SIZES` (see `benches/common`).
//! Run: `cargo bench --bench volumes`.

mod common;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn volumes(c: &mut Criterion) {
    granmod::app::memory::reuse_freed_memory();
    let base = common::fixture().expect("the fixture reads");
    let mut g = c.benchmark_group("volumes");
    g.sample_size(10);
    for k in common::tilings() {
        let p = common::tiled(&base, k).expect("periodic fixture tiles");
        g.throughput(Throughput::Elements(p.len() as u64));
        g.bench_with_input(BenchmarkId::new("cell", p.len()), &p, |b, p| {
            b.iter(|| black_box(common::vols(p).expect("volumes")))
        });
    }
    g.finish();
}

criterion_group!(benches, volumes);
criterion_main!(benches);
