//! Unstable modes named, against a closed form: a periodic square lattice of frictionless
//! disks under compression is in equilibrium but unstable. With the normal-force geometric
//! term `-(f/l)(I - n n)` each contact resists transverse motion with `-f/l`, and the Bloch
//! dynamical matrix of the lattice (spacing `l`, contacts along x and y) is
//! `D(k) = 2(1 - cos k_x l) K_x + 2(1 - cos k_y l) K_y`, `K_x = k_n e_x e_x - (f/l) e_y e_y`
//! (and x, y swapped). Its eigenvalues are therefore known exactly: a y-polarised wave with
//! `k_y = 0` has `-2(1 - cos k_x l) f/l`, the most negative `-4 f/l` at `k_x = π/l`, where every
//! particle moves by the same amount. The report's count, most negative eigenvalue and the
//! per-particle mode field are checked against that. (The solve pins one disk's translations;
//! measured in the plain length of the pinned unknowns, the worst eigenvalue of the 4 x 4
//! lattice came out 15% less negative, -0.00342 for -0.00400: the search measures a mode
//! without its mean translation, which makes it independent of the pinned disk.)

use granmod::cell::Dim;
use granmod::config::AnalysisConfig;
use granmod::contact::{DetectOptions, detect};
use granmod::fields::particle_fields;
use granmod::plan::{DataShape, Io, Plan};
use granmod::{Cell, ContactLaw, EstimateKind, Packing, Switch, Tangential};

const KN: f64 = 1e5;

/// `cells` x `cells` disks of diameter 1 at spacing `1 - squeeze` in a periodic square.
fn square_lattice(cells: usize, squeeze: f64) -> Packing {
    let a = 1.0 - squeeze;
    let l = a * cells as f64;
    let cell = Cell::orthogonal([0.0, 0.0, -0.5], [l, l, 0.5], [true; 3], Dim::Two);
    let pos = (0..cells * cells)
        .map(|k| [(k % cells) as f64 * a, (k / cells) as f64 * a, 0.0])
        .collect();
    Packing::new(cell, pos, vec![0.5; cells * cells])
}

fn prestressed(p: &Packing) -> granmod::AnalysisResult {
    let c = detect(p, &DetectOptions::default()).unwrap();
    assert_eq!(c.len(), 2 * p.len(), "four contacts a disk");
    let mut config = AnalysisConfig::new(ContactLaw::Linear {
        kn: KN,
        ks: Tangential::Value(0.0),
    })
    .with_estimates(&[EstimateKind::Network]);
    config.effects.prestress = true;
    config.effects.rotations = Switch::Off;
    let io = Io {
        particle_fields: true,
        ..Io::in_memory()
    };
    granmod::execute(&Plan::new(&config, &DataShape::of(p), &io), p, &c).unwrap()
}

fn field<'a>(fields: &'a [granmod::fields::Field], name: &str) -> &'a [f64] {
    &fields
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("no field {name}"))
        .values
}

/// 3 x 3 cells: `k_x l ∈ {2π/3, 4π/3}` give `-3 f/l` for both polarisations, four negative
/// modes in all (fewer than the block searched, so the count is exact).
#[test]
fn a_compressed_square_lattice_has_four_negative_modes_of_minus_three_f_over_l() {
    let squeeze = 1e-3;
    let a = prestressed(&square_lattice(3, squeeze));
    let u = a.network.as_ref().unwrap().unstable.as_ref().unwrap();
    assert_eq!(u.count, 4, "{u:?}");
    assert!(u.count < u.searched);
    let expected = -3.0 * squeeze / (1.0 - squeeze); // -3 f/(l kn), f = kn * squeeze
    assert!(
        (u.lowest_relative - expected).abs() < 1e-6 * expected.abs(),
        "{} vs {expected}",
        u.lowest_relative
    );
    assert!(
        !u.rolling && u.rotational_share == 0.0,
        "no rotations solved"
    );
    let modulus = a.estimate(EstimateKind::Network).unwrap().moduli;
    assert!(
        modulus.bulk.is_finite() && modulus.bulk > 0.0,
        "the load does not excite them"
    );
}

/// 4 x 4 cells: the worst mode `-4 f/l` (at `k = (π/l, 0)` and `(0, π/l)`) moves every particle
/// by the same amount, so 90% of it lives on 15 of the 16 disks, and the written field is that
/// mode: unit length, the same squared amplitude `1/16` on every disk, alternating in sign.
#[test]
fn the_worst_mode_of_a_square_lattice_is_written_particle_by_particle() {
    let squeeze = 1e-3;
    let p = square_lattice(4, squeeze);
    let a = prestressed(&p);
    let u = a.network.as_ref().unwrap().unstable.as_ref().unwrap();
    let expected = -4.0 * squeeze / (1.0 - squeeze);
    assert!(
        (u.lowest_relative - expected).abs() < 1e-6 * expected.abs(),
        "{} vs {expected}",
        u.lowest_relative
    );
    assert_eq!(u.particles_90.len(), 15);
    let fields = particle_fields(&a, None).unwrap();
    let amp = field(&fields, "unstable_mode_amplitude");
    assert_eq!(amp.len(), 16);
    assert!((amp.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    for v in amp {
        assert!((v - 1.0 / 16.0).abs() < 1e-3 / 16.0, "{amp:?}");
    }
    // In the degenerate pair, the y part alternates with x and the x part with y.
    let (ux, uy) = (
        field(&fields, "unstable_mode_ux"),
        field(&fields, "unstable_mode_uy"),
    );
    for k in 0..16 {
        let right = (k / 4) * 4 + (k % 4 + 1) % 4;
        let up = (k + 4) % 16;
        assert!((uy[right] + uy[k]).abs() < 1e-4, "uy alternates along x");
        assert!((ux[up] + ux[k]).abs() < 1e-4, "ux alternates along y");
    }
    assert!(field(&fields, "unstable_mode_rz").iter().all(|v| *v == 0.0));
}

/// Without prestress the same lattice is stable (`D(k)` has only `k_n` terms): no mode, and no
/// mode field.
#[test]
fn without_prestress_there_is_no_mode_field() {
    let p = square_lattice(4, 1e-3);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let config = AnalysisConfig::new(ContactLaw::Linear {
        kn: KN,
        ks: Tangential::Value(0.0),
    })
    .with_estimates(&[EstimateKind::Network]);
    let io = Io {
        particle_fields: true,
        ..Io::in_memory()
    };
    let a = granmod::execute(&Plan::new(&config, &DataShape::of(&p), &io), &p, &c).unwrap();
    assert!(a.network.as_ref().unwrap().unstable.is_none());
    let fields = particle_fields(&a, None).unwrap();
    assert!(fields.iter().all(|f| !f.name.starts_with("unstable_mode")));
}
