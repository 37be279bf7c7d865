//! The benches' workloads (`benches/common`, the functions every bench times) run on the
//! 2000-sphere fixture and its 2³ tiling, and their results are checked against properties
//! that do not come from the code under test: a written dump reads back exactly, tiling a
//! periodic packing multiplies its contacts by the number of copies and leaves every intensive
//! quantity unchanged, local volumes add up to the cell, and Voigt with uniform stiffness
//! equals its closed form (eqns 42-43 with the rms half-branch).

#[path = "../benches/common/mod.rs"]
mod workload;

use granmod::EstimateKind;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn parse_reads_back_what_was_written() {
    let p = workload::fixture().unwrap();
    let (_dir, path, bytes) = workload::write_dump(&p).unwrap();
    assert!(bytes > 100 * p.len() as u64, "{bytes} bytes");
    let q = workload::parse(&path).unwrap();
    assert_eq!(q.len(), p.len());
    assert_eq!(q.ids, p.ids);
    assert_eq!(q.radii, p.radii);
    // Shortest round-trip formatting: every coordinate comes back bit for bit.
    assert_eq!(q.positions, p.positions);
}

#[test]
fn stages_on_a_tiling_match_the_fixture() {
    let base = workload::fixture().unwrap();
    let big = workload::tiled(&base, 2).unwrap();
    assert_eq!(big.len(), 8 * base.len());
    let (a, b) = (
        workload::prepared(&base).unwrap(),
        workload::prepared(&big).unwrap(),
    );
    assert_eq!(b.contacts.len(), 8 * a.contacts.len());
    for v in [&a.volumes, &b.volumes] {
        let sum: f64 = v.local.iter().sum();
        assert!(rel(sum, v.total) < 1e-12);
    }
    assert!(rel(b.volumes.total, 8.0 * a.volumes.total) < 1e-12);
    let (na, nb) = (a.view(), b.view());
    let pairs = [
        (workload::stage_voigt(&na), workload::stage_voigt(&nb)),
        (
            workload::stage_best_fit(&na).unwrap(),
            workload::stage_best_fit(&nb).unwrap(),
        ),
        (
            workload::stage_piecewise(&na),
            workload::stage_piecewise(&nb),
        ),
    ];
    for (x, y) in &pairs {
        assert_eq!(x.kind, y.kind);
        for (u, v) in [
            (x.moduli.bulk, y.moduli.bulk),
            (x.moduli.shear, y.moduli.shear),
        ] {
            assert!(rel(v, u) < 1e-10, "{}: {u} vs {v}", x.kind);
        }
    }
    // The streamed piece-wise sum is the stored one, added in another order.
    let stored = workload::stage_piecewise_stored(&na);
    assert!(rel(stored.moduli.bulk, pairs[2].0.moduli.bulk) < 1e-12);
    assert!(rel(stored.moduli.shear, pairs[2].0.moduli.shear) < 1e-12);
    // The ordering the paper proves: Voigt above best fit. Their bulk moduli coincide on
    // this fixture to rounding (26114.0768075662 both, to 15 digits, in either order
    // depending on the order of summation), so the bound is checked to 1e-12 of it.
    let (voigt, best_fit) = (pairs[0].0.moduli.bulk, pairs[1].0.moduli.bulk);
    assert!(
        voigt >= best_fit * (1.0 - 1e-12),
        "Voigt B {voigt} below best fit {best_fit}"
    );
}

#[test]
fn end_to_end_voigt_equals_its_closed_form() {
    let p = workload::fixture().unwrap();
    let (_dir, path, _) = workload::write_dump(&p).unwrap();
    let a = workload::end_to_end(&path).unwrap();
    assert_eq!(a.particles, 2000);
    let names: Vec<EstimateKind> = a.estimates.iter().map(|e| e.kind).collect();
    assert_eq!(
        names,
        [
            EstimateKind::Voigt,
            EstimateKind::BestFit,
            EstimateKind::Piecewise
        ]
    );
    let (_, voigt) = a
        .closed_forms
        .iter()
        .find(|(name, _)| *name == EstimateKind::Voigt)
        .unwrap();
    assert!(a.uniform_stiffness);
    assert!(voigt.deviation_bulk.abs() < 1e-10, "{voigt:?}");
}

#[test]
fn bench_sizes_name_tilings_near_the_powers_of_ten() {
    assert_eq!(workload::tilings_from(None), [2]);
    let k = workload::tilings_from(Some("1e4, 1e5,1e6,bogus"));
    assert_eq!(k, [2, 4, 8]);
    for (k, n) in k.iter().zip([1e4, 1e5, 1e6]) {
        let spheres = (workload::BASE * k * k * k) as f64;
        assert!(spheres >= n && spheres < 1.7 * n, "{spheres} for {n}");
    }
}
