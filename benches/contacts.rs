//! Contact detection at about 10^4, 10^5 and 10^6 spheres: the LAMMPS fixture (2000 frictional
//! spheres) tiled 2³, 4³ and 8³ times (sizes chosen by `GRANMOD_BENCH_SIZES`, see
//! `benches/common`), with the search `detect` chooses (a cell list for these equal spheres)
//! beside the kd-trees on the same points, and the rattler pass on the contacts found. Run:
//! `cargo bench --bench contacts`.

mod common;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use granmod::contact::{DetectOptions, Search, detect_with};
use std::hint::black_box;

fn contacts(c: &mut Criterion) {
    granmod::app::memory::reuse_freed_memory();
    let base = common::fixture().expect("the fixture reads");
    let mut g = c.benchmark_group("contacts");
    g.sample_size(10);
    for k in common::tilings() {
        let p = common::tiled(&base, k).expect("periodic fixture tiles");
        g.throughput(Throughput::Elements(p.len() as u64));
        g.bench_with_input(BenchmarkId::new("detect", p.len()), &p, |b, p| {
            b.iter(|| black_box(common::contacts(p).expect("detect")))
        });
        g.bench_with_input(BenchmarkId::new("detect_kd_trees", p.len()), &p, |b, p| {
            let opts = DetectOptions::default();
            b.iter(|| black_box(detect_with(p, &opts, Search::KdTrees).expect("detect")))
        });
        let found = common::contacts(&p).expect("detect");
        let s = common::law().stiffness(&p, &found).expect("stiffness");
        g.bench_with_input(BenchmarkId::new("rattlers", p.len()), &found, |b, found| {
            b.iter(|| black_box(common::coordination(&p, found, &s)))
        });
    }
    g.finish();
}

criterion_group!(benches, contacts);
criterion_main!(benches);
