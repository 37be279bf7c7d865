//! End to end: read a plain-text dump, find the contacts, and run Voigt, best fit and
//! piece-wise through `analysis::analyze`, at the sizes of `GRANMOD_BENCH_SIZES` (see
//! `benches/common`). The 10^7 run is the example `large_pipeline`. Run:
//! `cargo bench --bench end_to_end`.

mod common;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn end_to_end(c: &mut Criterion) {
    granmod::app::memory::reuse_freed_memory();
    let base = common::fixture().expect("the fixture reads");
    let mut g = c.benchmark_group("end_to_end");
    g.sample_size(10);
    for k in common::tilings() {
        let p = common::tiled(&base, k).expect("periodic fixture tiles");
        let (_dir, path, _) = common::write_dump(&p).expect("temporary dump");
        g.throughput(Throughput::Elements(p.len() as u64));
        g.bench_with_input(BenchmarkId::new("analyze", p.len()), &path, |b, path| {
            b.iter(|| black_box(common::end_to_end(path).expect("pipeline")))
        });
    }
    g.finish();
}

criterion_group!(benches, end_to_end);
criterion_main!(benches);
