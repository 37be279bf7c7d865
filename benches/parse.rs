//! Parsing a plain-text dump (MB/s): the fixture tiled to the sizes of
//! `GRANMOD_BENCH_SIZES` (see `benches/common`), written to a temporary file first. The file
//! is in the page cache after the first read, so this is the parser, not the disk. Run:
//! `cargo bench --bench parse`.

mod common;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn parse(c: &mut Criterion) {
    granmod::app::memory::reuse_freed_memory();
    let base = common::fixture().expect("the fixture reads");
    let mut g = c.benchmark_group("parse");
    g.sample_size(10);
    for k in common::tilings() {
        let p = common::tiled(&base, k).expect("periodic fixture tiles");
        let (_dir, path, bytes) = common::write_dump(&p).expect("temporary dump");
        drop(p);
        g.throughput(Throughput::Bytes(bytes));
        g.bench_with_input(
            BenchmarkId::new("plain", 2000 * k * k * k),
            &path,
            |b, path| b.iter(|| black_box(common::parse(path).expect("parse"))),
        );
    }
    g.finish();
}

criterion_group!(benches, parse);
criterion_main!(benches);
