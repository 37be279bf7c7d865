//! Contact detection at about 10^4, 10^5 and 10^6 spheres: the LAMMPS fixture (2000 frictional
//! spheres) tiled 2³, 4³ and 8³ times. Run: `cargo bench --bench contacts`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use granmod::contact::{DetectOptions, detect};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use std::hint::black_box;
use std::path::Path;

fn fixture() -> granmod::Packing {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/lmp_hooke_history/packing.dump.gz");
    read_packing(&path, FrameSelection::Last, &ReadOptions::default()).expect("the fixture reads")
}

fn contacts(c: &mut Criterion) {
    let base = fixture();
    let mut g = c.benchmark_group("contacts");
    g.sample_size(10);
    for k in [2usize, 4, 8] {
        let p = granmod::tile::tile(&base, [k, k, k]).expect("periodic fixture tiles");
        g.throughput(Throughput::Elements(p.len() as u64));
        g.bench_with_input(BenchmarkId::new("detect", p.len()), &p, |b, p| {
            b.iter(|| black_box(detect(p, &DetectOptions::default()).expect("detect")))
        });
    }
    g.finish();
}

criterion_group!(benches, contacts);
criterion_main!(benches);
