//! Soft contacts, local fabric policies and the infinite-compliance limit, each as a named hard
//! case on a 2 × 2 × 2 simple cubic lattice whose contacts are written by hand, so that every
//! expected modulus follows from the paper's sums with pencil and paper (derivations in the
//! comments): axis-aligned contacts make every fabric diagonal and every flexibility diagonal
//! in Mandel form, so a stiffness entry is the inverse of one flexibility entry.
//!
//! The lattice: particle `4i + 2j + k` at `(i, j, k) + 1/2` in the periodic cell `[0, 2]³`,
//! radius 1/2; each particle has a contact to its `+x`, `+y` and `+z` neighbour (24 contacts,
//! `l` a unit axis vector). `V = 8`, every local volume `V^a = 1`, the global fabric
//! `F = (1/V) Σ l⊗l = I` and every local fabric `F^a = (1/(2V^a)) Σ_{c∋a} l⊗l = I`. With
//! `A = I` best fit and piece-wise give `C_xxxx = kn` and Mandel `C_66 = ks` (Voigt too).

use granmod::analysis::{AnalysisResult, analyze};
use granmod::cell::{Cell, Dim};
use granmod::config::{AnalysisConfig, Estimates};
use granmod::contact::law::Tangential;
use granmod::contact::{Contact, ContactLaw, Contacts};
use granmod::estimate::fabric::{self, LocalPolicy, LocalStatus, invert};
use granmod::estimate::piecewise::{PiecewiseForm, piecewise};
use granmod::estimate::soft::SoftPolicy;
use granmod::estimate::{Estimate, FrameView};
use granmod::packing::Packing;
use granmod::{EstimateKind, Switch};

const EX: [f64; 3] = [1.0, 0.0, 0.0];
const EY: [f64; 3] = [0.0, 1.0, 0.0];
const EZ: [f64; 3] = [0.0, 0.0, 1.0];

fn index(i: usize, j: usize, k: usize) -> usize {
    4 * (i % 2) + 2 * (j % 2) + (k % 2)
}

/// The lattice packing, with `extra` particles of radius 0.1 appended at the cell centre.
fn lattice(extra: usize) -> Packing {
    let mut pos = Vec::new();
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                pos.push([i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5]);
            }
        }
    }
    let mut rad = vec![0.5; 8];
    for _ in 0..extra {
        pos.push([1.0, 1.0, 1.0]);
        rad.push(0.1);
    }
    let cell = Cell::orthogonal([0.0; 3], [2.0; 3], [true; 3], Dim::Three);
    Packing::new(cell, pos, rad)
}

fn contact(a: usize, b: usize, l: [f64; 3], overlap: f64) -> Contact {
    Contact::new(a, b, l, overlap, [0; 3])
}

/// The 24 lattice contacts, each with overlap `overlap`.
fn lattice_contacts(overlap: f64) -> Vec<Contact> {
    let mut out = Vec::new();
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                let a = index(i, j, k);
                out.push(contact(a, index(i + 1, j, k), EX, overlap));
                out.push(contact(a, index(i, j + 1, k), EY, overlap));
                out.push(contact(a, index(i, j, k + 1), EZ, overlap));
            }
        }
    }
    out
}

fn contacts(n_particles: usize, list: Vec<Contact>) -> Contacts {
    Contacts {
        n_particles,
        dim: Dim::Three,
        list,
        coincident: Vec::new(),
        tolerance: 0.0,
        candidates: 0,
        source: None,
        ghosts: 0,
        trees: 0,
        forces: None,
    }
}

/// The LAMMPS Hertz law with `Kn = Kt = 1e4`: at overlap `4e-4` and `R* = 1/4`,
/// `√(R* δ) = 0.01`, so `kn = 3/2 Kn 0.01 = 150` and `ks = Kt 0.01 = 100`.
const KN: f64 = 150.0;
const KS: f64 = 100.0;
const DELTA: f64 = 4e-4;

fn hertz_options(soft: SoftPolicy) -> AnalysisConfig {
    let mut o = AnalysisConfig::new(ContactLaw::HertzLammps { kn: 1e4, kt: 1e4 });
    o.estimates = Estimates {
        voigt: true,
        best_fit: true,
        piecewise: true,
        piecewise_energy: false,
        network: Switch::Off,
    };
    o.policies.soft_contacts = soft;
    o
}

fn get<'a>(a: &'a AnalysisResult, name: &str) -> &'a Estimate {
    a.estimates
        .iter()
        .find(|e| e.kind.name() == name)
        .unwrap_or_else(|| panic!("no {name} row; notes {:?}", a.notes))
}

/// The Mandel stiffness entry `(i, i)`.
fn mandel(e: &Estimate, i: usize) -> f64 {
    e.stiffness.mandel()[(i, i)]
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * want.abs(),
        "{what}: got {got:e}, want {want:e}"
    );
}

#[test]
fn zero_stiffness_pairs_carry_nothing() {
    // Eight diagonal pairs at zero overlap: a Hertz law gives them kn = ks = 0. They must leave
    // the fabrics and the sums, so best fit and piece-wise stay the lattice's (kn, ks); kept
    // as infinite compliances they drove every modulus to zero.
    let mut list = lattice_contacts(DELTA);
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                let (a, b) = (index(i, j, k), index(i + 1, j + 1, k));
                list.push(contact(a, b, [1.0, 1.0, 0.0], 0.0));
            }
        }
    }
    assert_eq!(list.len(), 32);
    let a = analyze(
        &lattice(0),
        &contacts(8, list),
        &hertz_options(SoftPolicy::DEFAULT),
    )
    .unwrap();
    assert_eq!(a.zero_stiffness, 8);
    for name in ["voigt", "best_fit", "piecewise"] {
        let e = get(&a, name);
        close(mandel(e, 0), KN, 1e-12, name);
        close(mandel(e, 5), KS, 1e-12, name);
        assert_eq!(e.infinite_compliance_contacts, 0, "{name}");
        let used = e.contacts.unwrap();
        assert_eq!((used.used, used.zero_stiffness), (24, 8), "{name}");
    }
    let json =
        granmod::app::report::record::to_json(&a, serde_json::json!({}), serde_json::json!({}));
    assert_eq!(
        json["estimates"]["best_fit"]["contacts_used"]["zero_stiffness"],
        8
    );
    assert!(
        a.notes
            .iter()
            .any(|n| n.contains("8 contacts have zero normal stiffness"))
    );
}

/// The lattice plus one contact between particles 0 and 4 (x-neighbours) along `e_x`, with
/// overlap `4e-4 × 1e-12`: `kn' = 150 × 1e-6`, `ks' = 100 × 1e-6`.
fn lattice_with_grazing_contact(soft: SoftPolicy) -> AnalysisResult {
    let mut list = lattice_contacts(DELTA);
    list.push(contact(0, 4, EX, DELTA * 1e-12));
    analyze(&lattice(0), &contacts(8, list), &hertz_options(soft)).unwrap()
}

/// Best fit and piece-wise `(C_xxxx, Mandel C_66)` of the lattice plus the extra x-contact
/// of stiffness `(kn2, ks2)`. Best fit: `F = diag(9, 8, 8)/8`, so `g = A l = (8/9) e_x` on
/// x-contacts and `l` on the others; `H_xxxx = (1/8)(8/9)² (8/kn + 1/kn2)`,
/// `H_66 = (1/2)(1/ks + (1/8)(8/9)² (8/ks + 1/ks2))`. Piece-wise: particles 0 and 4 have
/// `F^a = diag(3/2, 1, 1)`, `A^a = diag(2/3, 1, 1)`; of the 2 × 9 ends of x-contacts, 12
/// (lattice contacts between other particles) see `g_x = 1`, 4 (the two lattice contacts
/// 0-4) and the 2 ends of the extra one see `2/3`: `H_xxxx = (1/16)(12/kn + (16/9)/kn +
/// (8/9)/kn2)`, and `H_66 = (1/2)(1/ks + (1/16)(12/ks + (16/9)/ks + (8/9)/ks2))`.
fn extra_contact_moduli(kn2: f64, ks2: f64) -> ([f64; 2], [f64; 2]) {
    let f = 64.0 / 81.0;
    let best = [
        1.0 / (f / 8.0 * (8.0 / KN + 1.0 / kn2)),
        1.0 / (0.5 * (1.0 / KS + f / 8.0 * (8.0 / KS + 1.0 / ks2))),
    ];
    let ends = |k: f64, k2: f64| (12.0 / k + 16.0 / 9.0 / k + 8.0 / 9.0 / k2) / 16.0;
    let piece = [
        1.0 / ends(KN, kn2),
        1.0 / (0.5 * (1.0 / KS + ends(KS, ks2))),
    ];
    (best, piece)
}

#[test]
fn grazing_contact_under_each_soft_contact_policy() {
    let (kn2, ks2) = (KN * 1e-6, KS * 1e-6);
    // drop (the default, floor 1e-3 of the median 150): the lattice's moduli exactly.
    let a = lattice_with_grazing_contact(SoftPolicy::DEFAULT);
    for name in ["best_fit", "piecewise"] {
        let e = get(&a, name);
        close(mandel(e, 0), KN, 1e-10, name);
        close(mandel(e, 5), KS, 1e-10, name);
        let u = e.contacts.unwrap();
        assert_eq!((u.used, u.below_floor), (24, 1), "{name}");
        close(u.kn_floor, 0.15, 1e-12, "floor");
    }
    assert_eq!(get(&a, "voigt").contacts.unwrap().used, 25);
    assert!(
        a.notes
            .iter()
            .any(|n| n.contains("1 contacts have kn below"))
    );
    // keep: the grazing contact's compliance 1/kn2 dominates, as the sums say.
    let a = lattice_with_grazing_contact(SoftPolicy::Keep);
    let (best, piece) = extra_contact_moduli(kn2, ks2);
    for (name, want) in [("best_fit", best), ("piecewise", piece)] {
        let e = get(&a, name);
        close(mandel(e, 0), want[0], 1e-9, name);
        close(mandel(e, 5), want[1], 1e-9, name);
        close(e.contacts.unwrap().min_relative_kn, 1e-6, 1e-9, "softest");
    }
    assert!(best[0] < 1e-2 * KN, "the case discriminates: {best:?}");
    assert!(
        a.notes
            .iter()
            .any(|n| n.contains("soft-contact policy keep"))
    );
    // clamp: kn2 raised to 0.15 and ks2 in proportion (0.1).
    let a = lattice_with_grazing_contact(SoftPolicy::Clamp(1e-3));
    let (best, piece) = extra_contact_moduli(0.15, 0.1);
    for (name, want) in [("best_fit", best), ("piecewise", piece)] {
        let e = get(&a, name);
        close(mandel(e, 0), want[0], 1e-9, name);
        close(mandel(e, 5), want[1], 1e-9, name);
        assert_eq!(e.contacts.unwrap().used, 25);
    }
}

/// The lattice without the two z-contacts between particles 0 and 1 (a linear law, kn = 1,
/// ks = 1/2): particles 0 and 1 keep only x and y contacts, `F^a = diag(1, 1, 0)` (singular).
fn lattice_with_two_planar_particles(policy: LocalPolicy) -> AnalysisResult {
    planar_case(policy, "piecewise")
}

fn planar_case(policy: LocalPolicy, estimates: &str) -> AnalysisResult {
    let list: Vec<Contact> = lattice_contacts(0.0)
        .into_iter()
        .filter(|c| !(c.l == EZ && ((c.a(), c.b()) == (0, 1) || (c.a(), c.b()) == (1, 0))))
        .collect();
    assert_eq!(list.len(), 22);
    let mut o = AnalysisConfig::new(ContactLaw::Linear {
        kn: 1.0,
        ks: Tangential::Value(0.5),
    });
    let kinds: Vec<EstimateKind> = estimates.split(',').map(|w| w.parse().unwrap()).collect();
    o.estimates = Estimates::only(&kinds);
    o.policies.local_fabric = policy;
    analyze(&lattice(0), &contacts(8, list), &o).unwrap()
}

#[test]
fn piecewise_policies_on_two_singular_fabrics() {
    let (hn, hs) = (1.0, 2.0);
    // pinv: A^0 = A^1 = diag(1, 1, 0), so x and y contacts see g = l everywhere; the 6 z-contacts
    // left have 12 ends, none at 0 or 1: H_zzzz = (12/16) hn, H_55 = (1/2)(3/4 + 1) hs.
    let a = lattice_with_two_planar_particles(LocalPolicy::PseudoInverse);
    let e = get(&a, "piecewise");
    assert_eq!(a.local.unwrap().singular, 2);
    close(mandel(e, 0), 1.0 / hn, 1e-12, "pinv xx");
    close(mandel(e, 2), 4.0 / 3.0 / hn, 1e-12, "pinv zz");
    close(mandel(e, 4), 1.0 / (0.875 * hs), 1e-12, "pinv xz");
    close(mandel(e, 5), 1.0 / hs, 1e-12, "pinv xy");
    // exclude: particles 0 and 1 leave, and so do their regions: V = 8 - 2. Each direction
    // keeps 12 ends over 2 × 6: the lattice's moduli exactly (without the renormalisation
    // every entry would be 4/3 too stiff).
    let a = lattice_with_two_planar_particles(LocalPolicy::Exclude);
    let e = get(&a, "piecewise");
    for (i, want) in [(0, 1.0), (2, 1.0), (3, 0.5), (4, 0.5), (5, 0.5)] {
        close(mandel(e, i), want, 1e-12, &format!("exclude {i}"));
    }
    // The same through the stored local fabrics (the energy-consistent form asks for them).
    // That form counts each contact once with (A^a + A^b)/2, an excluded end taking the other
    // end's I, and keeps V = 8: x and y as the lattice, H_zzzz = (6/8) hn, H_55 = (7/8) hs.
    let a = planar_case(LocalPolicy::Exclude, "piecewise,piecewise-energy");
    close(
        mandel(get(&a, "piecewise"), 2),
        1.0,
        1e-12,
        "exclude, stored",
    );
    let e = get(&a, "piecewise_energy");
    for (i, want) in [(0, 1.0), (2, 4.0 / 3.0), (4, 1.0 / 1.75), (5, 0.5)] {
        close(mandel(e, i), want, 1e-12, &format!("energy exclude {i}"));
    }
    // regularize:0.3 on the two singular fabrics only: shift s = 0.3 tr(F)/3 = 0.2, so
    // A^0 = A^1 = diag(1/1.2, 1/1.2, 5); the regular fabrics stay I. x (and y) contacts have
    // 4 ends at 0 or 1 seeing g = l/1.2: H_xxxx = (12 + 4/1.44)/16 hn; z as under pinv.
    let a = lattice_with_two_planar_particles(LocalPolicy::Regularize(0.3));
    let e = get(&a, "piecewise");
    let w = (12.0 + 4.0 / 1.44) / 16.0;
    close(mandel(e, 0), 1.0 / (w * hn), 1e-12, "regularize xx");
    close(mandel(e, 2), 4.0 / 3.0 / hn, 1e-12, "regularize zz");
    close(mandel(e, 5), 1.0 / (w * hs), 1e-12, "regularize xy");
    close(
        mandel(e, 4),
        1.0 / (0.5 * (0.75 + w) * hs),
        1e-12,
        "regularize xz",
    );
}

#[test]
fn pinv_filter_is_continuous_across_the_condition_limit() {
    // F = diag(1, 1, ε): the filter gives A_zz = ε / (ε² + μ²), μ = 1/condition_limit = 1e-8.
    let mu = 1.0 / LocalPolicy::condition_limit();
    let a_zz = |eps: f64| {
        let f = invert(
            Dim::Three,
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, eps]],
            LocalPolicy::PseudoInverse,
        );
        (f.a[2][2], f.status)
    };
    for eps in [1e-3, 1e-7, 1e-8, 1e-9, 1e-12] {
        close(a_zz(eps).0, eps / (eps * eps + mu * mu), 1e-12, "A_zz");
    }
    let below = a_zz(mu * (1.0 - 1e-9));
    let above = a_zz(mu * (1.0 + 1e-9));
    assert_eq!(below.1, LocalStatus::IllConditioned);
    assert_eq!(above.1, LocalStatus::Regular);
    close(below.0, above.0, 1e-12, "no jump at the limit");
    close(above.0, 0.5 / mu, 1e-9, "A_zz at the limit is 1/(2μ)");
    // Exactly singular: the null direction is dropped, the others are inverted.
    let f = invert(
        Dim::Three,
        [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]],
        LocalPolicy::PseudoInverse,
    );
    assert_eq!(f.status, LocalStatus::Singular);
    assert_eq!(f.a[2][2], 0.0);
    close(f.a[0][0], 0.5, 1e-15, "A_xx");
}

#[test]
fn singular_and_non_finite_fabrics_in_2d() {
    // All contacts of a disk along one direction n: F = n⊗n is singular, its pseudo-inverse
    // n⊗n; the padded 3 × 3 form had a second zero eigenvalue to mix with.
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let f = [[c * c, c * s, 0.0], [c * s, s * s, 0.0], [0.0, 0.0, 0.0]];
    let fab = invert(Dim::Two, f, LocalPolicy::PseudoInverse);
    assert_eq!(fab.status, LocalStatus::Singular);
    assert!(fab.condition.is_infinite());
    for i in 0..2 {
        for j in 0..2 {
            assert!((fab.a[i][j] - f[i][j]).abs() < 1e-14, "{:?}", fab.a);
        }
    }
    let mut bad = f;
    bad[0][1] = f64::NAN;
    assert_eq!(
        invert(Dim::Two, bad, LocalPolicy::PseudoInverse).status,
        LocalStatus::NonFinite
    );
    assert_eq!(
        invert(Dim::Two, [[0.0; 3]; 3], LocalPolicy::PseudoInverse).status,
        LocalStatus::NoContacts
    );
}

#[test]
fn infinite_compliance_decided_on_unit_directions() {
    // The lattice (kn = 1, ks = 1/2) plus two frictionless contacts (kn = 1, ks = 0): P along
    // e_x between 0 and 4, Q along e_z between 6 and 7. Their tangential terms are infinite:
    // P spans the shear directions xy and xz, Q spans xz and yz, so all three shear directions
    // have infinite compliance and the limit stiffness is zero in each. Particles 6 and 7 get
    // local volumes of 1e-7: Q's terms g = A^a l are ~1e-7 of P's, and a cut relative to the
    // largest unnormalised term missed yz.
    let p = lattice(0);
    let mut list = lattice_contacts(0.0);
    list.push(contact(0, 4, EX, 0.0));
    list.push(contact(6, 7, EZ, 0.0));
    let kn = vec![1.0; 26];
    let mut ks = vec![0.5; 26];
    ks[24..].fill(0.0);
    let mut local_volume = vec![1.0; 8];
    local_volume[6] = 1e-7;
    local_volume[7] = 1e-7;
    let net = FrameView {
        dim: Dim::Three,
        volume: 8.0,
        n_particles: p.len(),
        contacts: &list,
        kn: &kn,
        ks: &ks,
        local_volume: &local_volume,
    };
    let local = fabric::local(&net, LocalPolicy::PseudoInverse);
    let e = piecewise(&net, &local, PiecewiseForm::Paper);
    let inv = e.inversion.unwrap();
    assert_eq!(inv.infinite, 3, "{inv:?}");
    let m = e.stiffness.mandel();
    for i in 3..6 {
        assert!(m[(i, i)].abs() <= 1e-12 * m[(0, 0)], "shear {i}: {m:?}");
    }
    assert!(m[(0, 0)] > 0.0);
}

/// The lattice (linear law kn = 1, ks = 1/2) plus particles 8.. each touching particle 0
/// once, with `|l| = 0.6` (rattlers for a minimum of 3 contacts).
fn lattice_with_rattlers(n: usize) -> (Packing, Contacts) {
    let mut list = lattice_contacts(0.0);
    for k in 0..n {
        list.push(contact(0, 8 + k, [0.6, 0.0, 0.0], 0.0));
    }
    (lattice(n), contacts(8 + n, list))
}

fn linear_rattler_options(remove: bool) -> AnalysisConfig {
    let mut o = AnalysisConfig::new(ContactLaw::Linear {
        kn: 1.0,
        ks: Tangential::Value(0.5),
    });
    o.estimates = Estimates::only(&[
        EstimateKind::Voigt,
        EstimateKind::BestFit,
        EstimateKind::Piecewise,
    ]);
    o.policies.remove_rattlers = remove;
    o.policies.rattler_min = Some(3);
    o
}

#[test]
fn rattler_removal_and_the_closed_forms() {
    // With the two rattlers' contacts left out, the estimates and the closed forms both see
    // the 24 lattice contacts: the Voigt identity (eqn 42 with r² = mean |l|²/4 = 1/4) holds
    // to rounding, and B = 4 N r² kn / (9 V) = 4·24·(1/4)/72 = 1/3.
    let (p, c) = lattice_with_rattlers(2);
    let a = analyze(&p, &c, &linear_rattler_options(true)).unwrap();
    let (_, cf) = a
        .closed_forms
        .iter()
        .find(|(n, _)| *n == EstimateKind::Voigt)
        .unwrap();
    assert_eq!(cf.contacts.n_contacts, 24);
    assert!(
        cf.deviation_bulk.abs() < 1e-14 && cf.deviation_youngs.abs() < 1e-14,
        "{cf:?}"
    );
    close(get(&a, "voigt").moduli.bulk, 1.0 / 3.0, 1e-14, "B");
    close(cf.contacts.rms_half_branch, 0.5, 1e-15, "r");
    // Kept, the rattlers' contacts enter both, and the identity holds on those 26.
    let a = analyze(&p, &c, &linear_rattler_options(false)).unwrap();
    let (_, cf) = a
        .closed_forms
        .iter()
        .find(|(n, _)| *n == EstimateKind::Voigt)
        .unwrap();
    assert_eq!(cf.contacts.n_contacts, 26);
    assert!(cf.deviation_bulk.abs() < 1e-14, "{cf:?}");
}

#[test]
fn every_contact_removed_gives_no_closed_form_and_no_nan() {
    // Two particles with one contact between them: both are rattlers for a minimum of 3.
    let cell = Cell::orthogonal([0.0; 3], [4.0; 3], [true; 3], Dim::Three);
    let p = Packing::new(cell, vec![[1.0, 1.0, 1.0], [2.0, 1.0, 1.0]], vec![0.5, 0.5]);
    let c = contacts(2, vec![contact(0, 1, EX, 0.0)]);
    let a = analyze(&p, &c, &linear_rattler_options(true)).unwrap();
    assert_eq!(a.contacts, 0);
    assert!(a.closed_forms.is_empty());
    assert!(
        a.notes.iter().any(|n| n.contains("no closed form")),
        "{:?}",
        a.notes
    );
    for e in &a.estimates {
        let m = e.moduli;
        for v in [m.bulk, m.shear, m.youngs, m.poisson, e.anisotropy] {
            assert!(v.is_finite(), "{}: {m:?}", e.kind);
        }
    }
    let json =
        granmod::app::report::record::to_json(&a, serde_json::json!({}), serde_json::json!({}));
    for k in ["mean_half_branch", "rms_half_branch", "nominal"] {
        assert!(json["radii"][k].is_number(), "{k}: {}", json["radii"]);
    }
}
