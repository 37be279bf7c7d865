//! Hard cases, one named test each, each asserting the behaviour it expects: singular and
//! ill-conditioned local fabrics under each policy, `Ks = 0` and `Ks > Kn`, no contacts, a single
//! particle, coincident centres, a cell thinner than two diameters, huge coordinates, rattlers,
//! collinear and coplanar contacts, a particle touching its own image, scaling of every length.

mod common;

use granmod::EstimateKind;
use granmod::analysis::{AnalysisResult, analyze};
use granmod::cell::{Cell, Dim};
use granmod::config::AnalysisConfig;
use granmod::contact::{DetectOptions, detect};
use granmod::estimate::fabric::{LocalPolicy, LocalStatus, invert};
use granmod::packing::Packing;

fn opts(ratio: f64, policy: LocalPolicy) -> AnalysisConfig {
    let mut o = common::linear_options(ratio, common::paper_estimates(true));
    o.policies.local_fabric = policy;
    o
}

fn all_finite(a: &granmod::AnalysisResult) {
    for e in &a.estimates {
        let m = e.moduli;
        for v in [m.bulk, m.shear, m.youngs, m.poisson, e.anisotropy] {
            assert!(v.is_finite(), "{}: {m:?}", e.kind);
        }
        assert!(
            e.raw.components().iter().all(|x| x.is_finite()),
            "{}",
            e.kind
        );
    }
}

/// A simple cubic lattice (6 contacts each) with one extra particle touching 1 or 2 others.
fn lattice_with_loose_particle(extra_contacts: usize) -> Packing {
    let n = 4;
    let mut pos = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                pos.push([i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5]);
            }
        }
    }
    let cell = Cell::orthogonal([0.0; 3], [n as f64; 3], [true; 3], Dim::Three);
    let mut rad = vec![0.5005; pos.len()];
    // Shrink one lattice particle's neighbours' reach: replace particle 0 by a small one in a
    // corner of its site, touching `extra_contacts` neighbours only.
    rad[0] = 0.3;
    pos[0] = match extra_contacts {
        // 0.799 from the neighbour at x = 1.5 (reach 0.8005), 1.2 from the one at x = -0.5.
        1 => [0.5 + 0.201, 0.5, 0.5],
        // 0.738 from the neighbours at (1.5, 0.5) and (0.5, 1.5), 0.919 from (1.5, 1.5).
        _ => [0.5 + 0.35, 0.5 + 0.35, 0.5],
    };
    Packing::new(cell, pos, rad)
}

#[test]
fn particles_with_one_and_two_contacts() {
    for k in [1usize, 2] {
        let p = lattice_with_loose_particle(k);
        let c = detect(&p, &DetectOptions::default()).unwrap();
        let z0 = c.list.iter().filter(|x| x.a() == 0 || x.b() == 0).count();
        assert_eq!(z0, k, "the loose particle has {k} contacts");
        for policy in [
            LocalPolicy::PseudoInverse,
            LocalPolicy::Exclude,
            LocalPolicy::Regularize(0.1),
        ] {
            let a = analyze(&p, &c, &opts(0.4, policy)).unwrap();
            all_finite(&a);
            let counts = a.local.unwrap();
            assert_eq!(
                counts.singular, 1,
                "{k} contacts: one singular local fabric"
            );
            assert!(
                a.notes.iter().any(|n| n.contains("singular")),
                "the report says what was done"
            );
        }
    }
}

#[test]
fn coplanar_contacts_in_3d_and_collinear_in_2d_are_singular() {
    let f3 = {
        // Four branch vectors in the xy plane.
        let l = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.7, -0.7, 0.0],
        ];
        let mut f = [[0.0; 3]; 3];
        for v in l {
            for i in 0..3 {
                for j in 0..3 {
                    f[i][j] += v[i] * v[j];
                }
            }
        }
        f
    };
    let r = invert(Dim::Three, f3, LocalPolicy::PseudoInverse);
    assert_eq!(r.status, LocalStatus::Singular);
    assert!(r.a.iter().flatten().all(|x| x.is_finite()));
    assert_eq!(
        r.a[2][2], 0.0,
        "the pseudo-inverse drops the missing direction"
    );
    // Collinear in 2D: branch vectors along one line.
    let f2 = [[2.0, 2.0, 0.0], [2.0, 2.0, 0.0], [0.0, 0.0, 0.0]];
    let r = invert(Dim::Two, f2, LocalPolicy::PseudoInverse);
    assert_eq!(r.status, LocalStatus::Singular);
    assert!(r.a.iter().flatten().all(|x| x.is_finite()));
    // Nearly coplanar: full rank but beyond the condition limit.
    let mut g = f3;
    g[2][2] = 1e-10;
    assert_eq!(
        invert(Dim::Three, g, LocalPolicy::PseudoInverse).status,
        LocalStatus::IllConditioned
    );
    // Regularization restores a finite, full-rank inverse.
    let reg = invert(Dim::Three, f3, LocalPolicy::Regularize(0.1));
    assert!(reg.a[2][2] > 0.0 && reg.a[2][2].is_finite());
}

#[test]
fn ks_zero_exactly_and_ks_above_kn() {
    let p = lattice_with_loose_particle(2);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let a = analyze(&p, &c, &opts(0.0, LocalPolicy::default())).unwrap();
    all_finite(&a);
    let bf = a.estimate(EstimateKind::BestFit).unwrap();
    assert!(bf.infinite_compliance_contacts == c.len());
    // Ks = 0 is the limit Ks -> 0: the same stiffness as at Ks/Kn = 1e-10, to about that ratio.
    // (On this simple cubic lattice the contacts lie along the axes, so normal springs alone
    // resist all three axial strains: the limit keeps E > 0, unlike isotropic packings where
    // only the fabric direction survives and E -> 0, ν -> 1/2; see fixture_estimates.rs.)
    let small = analyze(&p, &c, &opts(1e-10, LocalPolicy::default())).unwrap();
    for name in [
        EstimateKind::BestFit,
        EstimateKind::Piecewise,
        EstimateKind::Network,
        EstimateKind::Voigt,
    ] {
        let x = common::get(&a, name);
        let y = common::get(&small, name);
        let d =
            (&x.stiffness.vd - &y.stiffness.vd).norm_l2() / y.stiffness.vd.norm_l2().max(1e-300);
        assert!(
            d < 1e-6,
            "{name}: Ks = 0 differs from Ks = 1e-10 Kn by {d:e}"
        );
    }
    let net = a.estimate(EstimateKind::Network).unwrap();
    assert!(net.moduli.bulk > 0.0);
    let b = analyze(&p, &c, &opts(10.0, LocalPolicy::default())).unwrap();
    all_finite(&b);
}

#[test]
fn a_packing_without_contacts() {
    let cell = Cell::orthogonal([0.0; 3], [10.0; 3], [true; 3], Dim::Three);
    let p = Packing::new(cell, vec![[1.0, 1.0, 1.0], [5.0, 5.0, 5.0]], vec![0.5, 0.5]);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert!(c.is_empty());
    let a = analyze(&p, &c, &opts(0.4, LocalPolicy::default())).unwrap();
    all_finite(&a);
    assert!(
        a.notes.iter().any(|n| n.contains("no contacts")),
        "{:?}",
        a.notes
    );
    let v = a.estimate(EstimateKind::Voigt).unwrap();
    assert_eq!(v.moduli.bulk, 0.0);
}

#[test]
fn coincident_centres_are_left_out_and_reported() {
    let cell = Cell::orthogonal([0.0; 3], [10.0; 3], [true; 3], Dim::Three);
    let p = Packing::new(
        cell,
        vec![[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.9, 1.0, 1.0]],
        vec![0.5; 3],
    );
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert_eq!(c.coincident, vec![(0, 1)]);
    assert_eq!(c.len(), 2);
    assert!(c.list.iter().all(|k| k.n().iter().all(|x| x.is_finite())));
}

#[test]
fn a_periodic_cell_thinner_than_two_diameters() {
    // A cell 1.5 diameters thick in z: particle 0 touches particle 1 directly
    // (|l| = sqrt(0.25 + 0.49) = 0.860) and through the lower z face (|l| = sqrt(0.25 + 0.64)
    // = 0.943): two distinct contacts between the same pair.
    let cell = Cell::orthogonal([0.0; 3], [6.0, 6.0, 1.5], [true; 3], Dim::Three);
    let p = Packing::new(cell, vec![[1.0, 1.0, 0.2], [1.5, 1.0, 0.9]], vec![0.5, 0.5]);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let keys: Vec<_> = c.list.iter().map(|k| (k.a(), k.b(), k.image)).collect();
    assert_eq!(keys, vec![(0, 1, [0, 0, -1]), (0, 1, [0, 0, 0])]);
    assert!((c.list[0].length() - 0.89f64.sqrt()).abs() < 1e-12);
    // Thinner still: 0.9 diameters, each particle touches its own image.
    let cell = Cell::orthogonal([0.0; 3], [6.0, 6.0, 0.9], [true; 3], Dim::Three);
    let p = Packing::new(cell, vec![[1.0, 1.0, 0.2]], vec![0.5]);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert_eq!(c.len(), 1);
    assert_eq!(
        (c.list[0].a(), c.list[0].b(), c.list[0].image),
        (0, 0, [0, 0, 1])
    );
    assert!((c.list[0].overlap - 0.1).abs() < 1e-12);
}

#[test]
fn coordinates_offset_by_a_million_with_millimetre_radii() {
    let r = 1e-3;
    let off = 1e6;
    let cell = Cell::orthogonal([off; 3], [off + 1.0; 3], [true; 3], Dim::Three);
    let gap = 2.0 * r * (1.0 - 1e-4);
    let p = Packing::new(
        cell,
        vec![
            [off + 0.5, off + 0.5, off + 0.5],
            [off + 0.5 + gap, off + 0.5, off + 0.5],
        ],
        vec![r; 2],
    );
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert_eq!(c.len(), 1);
    // |l| = 2e-3 from coordinates of 1e6: the positions carry 1e6 * 2^-52 ≈ 2.2e-10 absolute
    // rounding, i.e. about 1e-7 of |l|; the branch vector is right to that.
    let l = c.list[0].l[0];
    assert!(((l - gap) / gap).abs() < 2e-7, "branch vector {l} vs {gap}");
}

/// Scale every length of a packing by `s`.
fn scaled(p: &Packing, s: f64) -> Packing {
    let mut q = p.clone();
    q.cell.origin = p.cell.origin.map(|x| x * s);
    q.cell.edges = p.cell.edges.map(|e| e.map(|x| x * s));
    q.positions = p.positions.iter().map(|x| x.map(|v| v * s)).collect();
    q.radii = p.radii.iter().map(|r| r * s).collect();
    q
}

/// Every estimate's `B` and `G` in `a` are `expect` times those in `base`, judged against the
/// Voigt moduli (a floppy network's own moduli are rounding noise), to 1e-9.
fn assert_moduli_scaled(dim: Dim, s: f64, base: &AnalysisResult, a: &AnalysisResult, expect: f64) {
    let v = base.estimates[0].moduli;
    for (e, f) in base.estimates.iter().zip(&a.estimates) {
        for (x, y, scale) in [
            (e.moduli.bulk, f.moduli.bulk, v.bulk),
            (e.moduli.shear, f.moduli.shear, v.shear),
        ] {
            let d = (y - x * expect).abs() / (scale * expect);
            assert!(
                d < 1e-9,
                "{dim:?} {} at s = {s}: off by {d:e} of Voigt",
                e.kind
            );
        }
    }
}

#[test]
fn length_scales_of_1e_minus_9_and_1e3_scale_as_dimensional_analysis_says() {
    // With stiffnesses in force per length, C = (1/V) Σ l K l scales as s² / s^d: as 1/s in
    // 3D and not at all in 2D. Every estimate, the network row included, must follow exactly.
    for dim in [Dim::Three, Dim::Two] {
        let l = common::edge_for(300, dim, 1.0);
        let p = common::random_packing(41, 300, dim, [l; 3], (0.45, 0.65));
        let run = |q: &Packing, tol: f64| {
            let c = detect(q, &DetectOptions { tolerance: tol }).unwrap();
            analyze(q, &c, &opts(0.4, LocalPolicy::default())).unwrap()
        };
        let base = run(&p, 0.0);
        for s in [1e-9, 1e3] {
            let a = run(&scaled(&p, s), 0.0);
            assert_eq!(
                a.contacts, base.contacts,
                "{dim:?} s = {s}: the contacts are scale-free"
            );
            let expect = if dim == Dim::Three { 1.0 / s } else { 1.0 };
            // Judged against the Voigt moduli: a floppy network's own moduli are rounding noise.
            assert_moduli_scaled(dim, s, &base, &a, expect);
            let v = base.estimates[0].moduli;
            for (e, f) in base.estimates.iter().zip(&a.estimates) {
                if e.moduli.shear > 1e-6 * v.shear {
                    assert!(
                        (e.moduli.poisson - f.moduli.poisson).abs() < 1e-9,
                        "{dim:?} {}",
                        e.kind
                    );
                }
            }
        }
    }
}

#[test]
fn hertz_stiffness_spread_over_six_decades() {
    // Hertz kn ∝ sqrt(overlap): overlaps from 1e-14 to 1e-2 of a radius spread kn over six
    // decades. Nothing may become non-finite, and Voigt stays above the exact response.
    let cell = Cell::orthogonal([0.0; 3], [4.0; 3], [true; 3], Dim::Three);
    let base = common::random_packing(7, 60, Dim::Three, [4.0; 3], (0.7, 0.9));
    let c = detect(&base, &DetectOptions::default()).unwrap();
    assert!(c.len() > 50);
    // The law reads each contact's overlap: give them a log-uniform spread from 1e-14 to 1e-2.
    let mut contacts = c.clone();
    for (k, x) in contacts.list.iter_mut().enumerate() {
        x.overlap = 10f64.powf(-14.0 + 12.0 * (k as f64 / (c.len() - 1) as f64));
    }
    let mut o = opts(0.4, LocalPolicy::default());
    o.law = granmod::contact::ContactLaw::HertzLammps { kn: 1e6, kt: 4e5 };
    let a = analyze(
        &Packing {
            cell,
            ..base.clone()
        },
        &contacts,
        &o,
    )
    .unwrap();
    all_finite(&a);
    assert!(
        a.kn.max / a.kn.min > 0.99e6,
        "kn spans {:e}",
        a.kn.max / a.kn.min
    );
    let low = a
        .below_voigt
        .iter()
        .map(|(_, v)| *v)
        .fold(f64::INFINITY, f64::min);
    assert!(
        low > -1e-9,
        "an estimate lies above Voigt: {:?}",
        a.below_voigt
    );
}

#[test]
fn polydispersity_one_to_twenty() {
    let p = common::polydisperse(1500, 17, 0.6);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let a = analyze(&p, &c, &opts(0.4, LocalPolicy::default())).unwrap();
    all_finite(&a);
    let low = a
        .below_voigt
        .iter()
        .map(|(_, v)| *v)
        .fold(f64::INFINITY, f64::min);
    assert!(low > -1e-9, "{:?}", a.below_voigt);
    // The volumes add up whatever the sizes.
    assert!((a.volumes.local.iter().sum::<f64>() / a.volumes.total - 1.0).abs() < 1e-12);
}

fn find(a: &granmod::AnalysisResult, name: EstimateKind) -> &granmod::estimate::Estimate {
    common::get(a, name)
}

/// `‖x - y‖ / ‖y‖` of the symmetric stiffness matrices.
fn rel(x: &granmod::estimate::Estimate, y: &granmod::estimate::Estimate) -> f64 {
    (&x.stiffness.vd - &y.stiffness.vd).norm_l2() / y.stiffness.vd.norm_l2().max(1e-300)
}

#[test]
fn a_rattler_is_flagged_and_carries_no_load_in_the_network() {
    // The loose particle with a single contact is a rattler under any criterion (a frictional
    // law needs 2 contacts). In the exact network response it carries no load: it follows its
    // neighbour, so leaving it out (or its contact) changes the network stiffness by rounding
    // only, while Voigt loses exactly that contact's term l K l / V.
    let p = lattice_with_loose_particle(1);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let base = analyze(&p, &c, &opts(0.4, LocalPolicy::default())).unwrap();
    assert_eq!(base.coordination.rattlers, 1);
    assert!(base.coordination.rattler[0]);
    let mut o = opts(0.4, LocalPolicy::default());
    o.policies.remove_rattlers = true;
    let cut = analyze(&p, &c, &o).unwrap();
    assert_eq!(
        cut.contacts,
        c.len() - 1,
        "the rattler's one contact is left out"
    );
    assert!(
        cut.notes.iter().any(|n| n.contains("rattlers")),
        "{:?}",
        cut.notes
    );
    let d = rel(
        find(&cut, EstimateKind::Network),
        find(&base, EstimateKind::Network),
    );
    assert!(d < 1e-10, "network moved by {d:e} without the rattler");
    // Voigt: the difference is the rattler's contact alone, kn n⊗n⊗n⊗n |l|² / V plus the
    // tangential part; its xxxx component is kn l_x² n_x² / V (the contact lies along x).
    let k = c.list.iter().find(|k| k.a() == 0 || k.b() == 0).unwrap();
    let dv = find(&base, EstimateKind::Voigt).raw.get(0, 0, 0, 0)
        - find(&cut, EstimateKind::Voigt).raw.get(0, 0, 0, 0);
    let expect = 1e5 * k.l[0] * k.l[0] * k.n()[0] * k.n()[0] / 64.0;
    assert!((dv - expect).abs() < 1e-9 * expect, "{dv} vs {expect}");
}

#[test]
fn ks_over_kn_of_1e_minus_12_and_1e3() {
    let p = common::random_packing(
        5,
        400,
        Dim::Three,
        [common::edge_for(400, Dim::Three, 1.0); 3],
        (0.55, 0.7),
    );
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let run = |r: f64| analyze(&p, &c, &opts(r, LocalPolicy::default())).unwrap();
    // 1e-12 is the Ks -> 0 limit to about that ratio (times the condition of the limit),
    // measured against the Voigt stiffness: the piece-wise estimate of this isotropic packing
    // goes to zero with Ks (each particle's flexibility is dominated by 1/Ks), so its own norm
    // is no scale.
    let zero = run(0.0);
    let tiny = run(1e-12);
    all_finite(&tiny);
    let scale = find(&zero, EstimateKind::Voigt).stiffness.vd.norm_l2();
    for name in [
        EstimateKind::Voigt,
        EstimateKind::BestFit,
        EstimateKind::Piecewise,
        EstimateKind::PiecewiseEnergy,
        EstimateKind::Network,
    ] {
        let (x, y) = (find(&tiny, name), find(&zero, name));
        let d = (&x.stiffness.vd - &y.stiffness.vd).norm_l2() / scale;
        assert!(
            d < 1e-6,
            "{name}: Ks/Kn = 1e-12 is {d:e} of Voigt away from Ks = 0"
        );
    }
    // 1e3: Voigt (eqn 26) is linear in the contact stiffness, C(ks) = C(0) + ks/kn (C(kn) - C(0));
    // the exact network response stays below it (minimum potential energy).
    let one = run(1.0);
    let big = run(1e3);
    all_finite(&big);
    let v = |a: &granmod::AnalysisResult| find(a, EstimateKind::Voigt).stiffness.vd.clone();
    let lin = &v(&zero) + (&v(&one) - &v(&zero)) * faer::Scale(1e3);
    let d = (&v(&big) - &lin).norm_l2() / lin.norm_l2();
    assert!(d < 1e-12, "Voigt is not linear in ks: {d:e}");
    let net = big
        .below_voigt
        .iter()
        .find(|(n, _)| *n == EstimateKind::Network)
        .unwrap()
        .1;
    assert!(net > -1e-9, "network above Voigt at Ks/Kn = 1e3: {net:e}");
    for e in &big.estimates {
        assert!(
            e.moduli.shear > 0.0 && e.moduli.bulk > 0.0,
            "{}: {:?}",
            e.kind,
            e.moduli
        );
    }
}

#[test]
fn a_particle_touching_its_own_image_in_a_thin_cell() {
    // One sphere in a periodic cell 0.9 diameters thick: its only contact is with its own image,
    // l = (0, 0, 0.9). Voigt C_zzzz = kn l_z² / V exactly. Translating the sphere moves its
    // image with it, so the normal stretch cannot relax; but a rotation ω slides the two touching
    // surfaces past each other by 2r ω × n, any tangential vector, and so relaxes the tangential
    // spring entirely: the network response is Voigt with normal springs only.
    let cell = Cell::orthogonal([0.0; 3], [6.0, 6.0, 0.9], [true; 3], Dim::Three);
    let p = Packing::new(cell, vec![[1.0, 1.0, 0.2]], vec![0.5]);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let mut o = opts(0.4, LocalPolicy::default());
    o.estimates = common::paper_estimates(true);
    o.estimates.best_fit = false; // one direction of contact: the fabric is singular
    let a = analyze(&p, &c, &o).unwrap();
    all_finite(&a);
    let cz = find(&a, EstimateKind::Voigt).raw.get(2, 2, 2, 2);
    let expect = 1e5 * 0.81 / (6.0 * 6.0 * 0.9);
    assert!((cz - expect).abs() < 1e-12 * expect, "{cz} vs {expect}");
    let normal_only = analyze(&p, &c, &{
        let mut q = o.clone();
        q.law = granmod::contact::ContactLaw::Linear {
            kn: 1e5,
            ks: granmod::contact::law::Tangential::Ratio(0.0),
        };
        q
    })
    .unwrap();
    let d = rel(
        find(&a, EstimateKind::Network),
        find(&normal_only, EstimateKind::Voigt),
    );
    assert!(
        d < 1e-9,
        "network differs from normal-spring Voigt by {d:e}"
    );
    assert!(
        rel(
            find(&a, EstimateKind::Network),
            find(&a, EstimateKind::Voigt)
        ) > 0.1,
        "the rotation relaxes shear"
    );
}

#[test]
fn a_single_particle_has_no_stiffness_and_says_so() {
    let cell = Cell::orthogonal([0.0; 3], [10.0; 3], [true; 3], Dim::Three);
    let p = Packing::new(cell, vec![[1.0, 1.0, 1.0]], vec![0.5]);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert!(c.is_empty());
    let a = analyze(&p, &c, &opts(0.4, LocalPolicy::default())).unwrap();
    assert_eq!((a.contacts, a.coordination.rattlers), (0, 1));
    assert!(
        a.notes.iter().any(|n| n.contains("no contacts")),
        "{:?}",
        a.notes
    );
    for e in &a.estimates {
        assert!(
            e.stiffness.vd.norm_l2() == 0.0,
            "{}: a lone sphere resists nothing",
            e.kind
        );
    }
}

#[test]
fn branch_vectors_at_an_offset_of_a_million_with_millimetre_radii() {
    // Spheres of radius 1e-3 in a periodic cell whose origin is at 1e6. The stored coordinates
    // carry their own rounding (ulp(1e6) = 1.2e-10, 6e-8 of |l| = 2e-3); the branch vectors must
    // lose nothing beyond it: each equals the exact difference of the stored coordinates plus
    // the image shift, to 1e-9 relative, across the periodic faces too.
    let r = 1e-3;
    let off = 1e6;
    let edge = 16.0 * r;
    let base = common::random_packing(3, 300, Dim::Three, [edge; 3], (r, r));
    let mut p = base.clone();
    p.cell.origin = [off; 3];
    p.positions = base.positions.iter().map(|x| x.map(|v| v + off)).collect();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let c0 = detect(&base, &DetectOptions::default()).unwrap();
    assert!(c.len() > 100);
    let mut crossing = 0;
    for k in &c.list {
        let (xa, xb) = (p.positions[k.a()], p.positions[k.b()]);
        if k.image != [0; 3] {
            crossing += 1;
        }
        for i in 0..3 {
            // Sterbenz: xb - xa is exact for floats this close; the image shift is a multiple
            // of the (exactly representable) edge.
            let exact = (xb[i] - xa[i]) + k.image[i] as f64 * edge;
            assert!(
                (k.l[i] - exact).abs() <= 1e-9 * k.length(),
                "component {i}: {} vs {exact}",
                k.l[i]
            );
        }
    }
    assert!(crossing > 0, "some contacts cross the periodic faces");
    // Against the packing at the origin: the same contacts, each branch vector component
    // within the coordinates' own rounding: half an ulp(1e6) = 5.8e-11 for each of the two
    // stored coordinates.
    let ulp = 1e6f64.next_up() - 1e6;
    assert_eq!(c.len(), c0.len());
    for (x, y) in c.list.iter().zip(&c0.list) {
        assert_eq!((x.a(), x.b(), x.image), (y.a(), y.b(), y.image));
        for i in 0..3 {
            assert!((x.l[i] - y.l[i]).abs() <= ulp, "{} vs {}", x.l[i], y.l[i]);
        }
    }
}

#[test]
fn hertz_moduli_scale_as_dimensional_analysis_says() {
    // Hertz (LAMMPS): kn = 3/2 Kn sqrt(r* δ) with Kn a force per area. Lengths × s make every
    // contact's kn × s, and C = (1/V) Σ l K l × s · s² / s^d: unchanged in 3D, × s in 2D.
    for dim in [Dim::Three, Dim::Two] {
        let l = common::edge_for(300, dim, 1.0);
        let p = common::random_packing(43, 300, dim, [l; 3], (0.5, 0.7));
        let mut o = opts(0.4, LocalPolicy::default());
        o.law = granmod::contact::ContactLaw::HertzLammps { kn: 1e6, kt: 4e5 };
        let run = |q: &Packing| {
            let c = detect(q, &DetectOptions::default()).unwrap();
            analyze(q, &c, &o).unwrap()
        };
        let base = run(&p);
        for s in [1e-9, 1e3] {
            let a = run(&scaled(&p, s));
            assert_eq!(a.contacts, base.contacts);
            let expect = if dim == Dim::Three { 1.0 } else { s };
            assert!(
                (a.kn.mean / (base.kn.mean * s) - 1.0).abs() < 1e-12,
                "kn scales as s"
            );
            assert_moduli_scaled(dim, s, &base, &a, expect);
        }
    }
}

#[test]
fn collinear_contacts_in_2d_and_coplanar_ones_in_3d_through_the_whole_analysis() {
    // 2D: a periodic row of 8 disks along x, spacing 1, radius 0.5005: each touches its two
    // neighbours on one line. Every local fabric and the global one have rank 1: the best fit
    // does not exist (a note says so), every local fabric is singular. Voigt C_xxxx =
    // kn N l² / V with N = 8 contacts of l = 1 in V = 8 × 4. In the exact response the disks
    // roll (rotation ω slides the surfaces by 2rω) and relax every tangential spring, and the
    // normal springs in series stretch uniformly: the network is Voigt with normal springs only.
    let cell = Cell::orthogonal([0.0, 0.0, -0.5], [8.0, 4.0, 0.5], [true; 3], Dim::Two);
    let row = Packing::new(
        cell,
        (0..8).map(|i| [i as f64 + 0.5, 2.0, 0.0]).collect(),
        vec![0.5005; 8],
    );
    let c = detect(&row, &DetectOptions::default()).unwrap();
    assert_eq!(c.len(), 8);
    let a = analyze(&row, &c, &opts(0.4, LocalPolicy::default())).unwrap();
    all_finite(&a);
    assert!(a.estimates.iter().all(|e| e.kind != EstimateKind::BestFit));
    assert!(
        a.notes
            .iter()
            .any(|n| n.contains("best fit skipped") && n.contains("do not span")),
        "{:?}",
        a.notes
    );
    assert_eq!(a.local.unwrap().singular, 8);
    let expect = 1e5 * 8.0 / 32.0;
    let cx = find(&a, EstimateKind::Voigt).raw.get(0, 0, 0, 0);
    assert!((cx - expect).abs() < 1e-12 * expect, "{cx} vs {expect}");
    let net = find(&a, EstimateKind::Network).raw.get(0, 0, 0, 0);
    assert!(
        (net - expect).abs() < 1e-9 * expect,
        "network {net} vs {expect}"
    );
    assert!(
        find(&a, EstimateKind::Network).raw.get(0, 1, 0, 1).abs() < 1e-9 * expect,
        "shear relaxed"
    );
    // 3D: a flat square layer of spheres in a tall periodic cell: contacts in the xy plane
    // only, so every local fabric and the global one have rank 2.
    let cell = Cell::orthogonal([0.0; 3], [6.0, 6.0, 10.0], [true; 3], Dim::Three);
    let layer = Packing::new(
        cell,
        (0..36)
            .map(|k| [(k % 6) as f64 + 0.5, (k / 6) as f64 + 0.5, 5.0])
            .collect(),
        vec![0.5005; 36],
    );
    let c = detect(&layer, &DetectOptions::default()).unwrap();
    assert_eq!(c.len(), 72);
    let a = analyze(&layer, &c, &opts(0.4, LocalPolicy::default())).unwrap();
    all_finite(&a);
    assert_eq!(a.local.unwrap().singular, 36);
    assert!(
        a.notes.iter().any(|n| n.contains("do not span")),
        "{:?}",
        a.notes
    );
    assert_eq!(
        find(&a, EstimateKind::Voigt).raw.get(2, 2, 2, 2),
        0.0,
        "nothing resists z"
    );
}
