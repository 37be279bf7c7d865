//! Exact identities of the estimates, to 1e-12 relative: closed forms for normals with
//! isotropic moments (icosahedron, hexagon), piece-wise equal to best fit for equal local
//! fabrics (perfect crystals), the fabric average (eqn 17), the average strain of an affine
//! field (eqns 9, 21), and the Voigt bulk and shear identities.

mod common;

use granmod::cell::Dim;
use granmod::closed_form::{self, ClosedFormInput};
use granmod::contact::{Contact, DetectOptions, detect};
use granmod::estimate::{
    FrameView, best_fit::best_fit, fabric, kinematics, piecewise, voigt::voigt,
};
use granmod::packing::Packing;
use granmod::tensor::Isotropic;

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

fn assert_moduli(got: Isotropic, want: Isotropic, tol: f64, what: &str) {
    // ν is a ratio that can be zero (Ks = Kn): compare it absolutely.
    assert!(
        (got.poisson - want.poisson).abs() < tol,
        "{what}: nu = {}, closed form {}",
        got.poisson,
        want.poisson
    );
    for (g, w, name) in [
        (got.bulk, want.bulk, "B"),
        (got.shear, want.shear, "G"),
        (got.youngs, want.youngs, "E"),
    ] {
        assert!(
            rel(g, w) < tol,
            "{what}: {name} = {g:e}, closed form {w:e}, rel {:e}",
            rel(g, w)
        );
    }
}

/// The 12 vertices of an icosahedron, unit length.
fn icosahedron() -> Vec<[f64; 3]> {
    let p = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v = Vec::new();
    for s1 in [-1.0, 1.0] {
        for s2 in [-1.0, 1.0] {
            v.push([0.0, s1, s2 * p]);
            v.push([s1, s2 * p, 0.0]);
            v.push([s2 * p, 0.0, s1]);
        }
    }
    let n = (1.0 + p * p).sqrt();
    v.into_iter()
        .map(|x| [x[0] / n, x[1] / n, x[2] / n])
        .collect()
}

fn hexagon() -> Vec<[f64; 3]> {
    (0..6)
        .map(|k| {
            let t = std::f64::consts::PI / 3.0 * k as f64 + 0.3;
            [t.cos(), t.sin(), 0.0]
        })
        .collect()
}

/// One centre particle (index 0) touching neighbours at `2r` along each normal.
fn star(normals: &[[f64; 3]], r: f64) -> Vec<Contact> {
    normals
        .iter()
        .enumerate()
        .map(|(k, n)| {
            Contact::new(
                0,
                k + 1,
                [2.0 * r * n[0], 2.0 * r * n[1], 2.0 * r * n[2]],
                0.0,
                [0; 3],
            )
        })
        .collect()
}

fn check_closed_forms(dim: Dim, normals: &[[f64; 3]]) {
    let r = 0.37;
    let volume = 5.3;
    let contacts = star(normals, r);
    let local = vec![volume / (contacts.len() + 1) as f64; contacts.len() + 1];
    for ratio in [1e-6, 1e-4, 1e-2, 0.1, 0.4, 1.0, 3.0, 10.0] {
        let (kn, ks) = (2.5e5, 2.5e5 * ratio);
        let knv = vec![kn; contacts.len()];
        let ksv = vec![ks; contacts.len()];
        let net = FrameView {
            dim,
            volume,
            n_particles: contacts.len() + 1,
            contacts: &contacts,
            kn: &knv,
            ks: &ksv,
            local_volume: &local,
        };
        let x = ClosedFormInput {
            n_contacts: contacts.len() as f64,
            volume,
            kn,
            ks,
            r,
        };
        let v = voigt(&net);
        assert_moduli(
            v.moduli,
            closed_form::voigt(dim, x),
            1e-12,
            &format!("Voigt {dim:?} ks/kn={ratio}"),
        );
        assert!(v.anisotropy < 1e-12, "Voigt anisotropy {}", v.anisotropy);
        let f = fabric::global(&net).unwrap();
        let b = best_fit(&net, &f);
        assert_moduli(
            b.moduli,
            closed_form::best_fit(dim, x),
            1e-12,
            &format!("best fit {dim:?} ks/kn={ratio}"),
        );
    }
}

#[test]
fn icosahedron_normals_meet_eqns_42_and_44() {
    check_closed_forms(Dim::Three, &icosahedron());
}

#[test]
fn hexagon_normals_meet_eqns_43_and_45() {
    check_closed_forms(Dim::Two, &hexagon());
}

fn network_of<'a>(
    p: &Packing,
    c: &'a [Contact],
    kn: &'a [f64],
    ks: &'a [f64],
    lv: &'a [f64],
) -> FrameView<'a> {
    FrameView {
        dim: p.dim(),
        volume: p.cell.volume(),
        n_particles: p.len(),
        contacts: c,
        kn,
        ks,
        local_volume: lv,
    }
}

#[test]
fn piecewise_equals_best_fit_when_local_fabrics_are_equal() {
    for dim in [Dim::Three, Dim::Two] {
        let p = common::crystal(dim, 3);
        // A tolerance makes the touching (zero-overlap) pairs robust against rounding.
        let c = detect(&p, &DetectOptions { tolerance: 1e-9 }).unwrap();
        let z = 2.0 * c.len() as f64 / p.len() as f64;
        assert_eq!(z, if dim == Dim::Three { 12.0 } else { 6.0 });
        let vol = granmod::volume::volumes(&p, Default::default()).unwrap();
        let kn = vec![1e5; c.len()];
        let ks = vec![3e4; c.len()];
        let net = network_of(&p, &c.list, &kn, &ks, &vol.local);
        let bf = best_fit(&net, &fabric::global(&net).unwrap());
        for form in [
            piecewise::PiecewiseForm::Paper,
            piecewise::PiecewiseForm::EnergyConsistent,
        ] {
            let local = fabric::local(&net, Default::default());
            let pw = piecewise::piecewise(&net, &local, form);
            let d = (&pw.raw.m - &bf.raw.m).norm_l2() / bf.raw.m.norm_l2();
            assert!(d < 1e-12, "{dim:?} {form:?}: relative difference {d:e}");
            assert!(rel(pw.moduli.youngs, bf.moduli.youngs) < 1e-12);
        }
        if dim == Dim::Two {
            // The triangular lattice is the hexagon: best fit meets eqn 45 exactly.
            let x = ClosedFormInput {
                n_contacts: c.len() as f64,
                volume: vol.total,
                kn: 1e5,
                ks: 3e4,
                r: 0.5,
            };
            assert_moduli(
                bf.moduli,
                closed_form::best_fit(dim, x),
                1e-12,
                "triangular lattice",
            );
        }
    }
}

/// A random periodic packing with contacts from a tolerance (no engine needed).
fn random_packing(
    seed: u64,
    n: usize,
    dim: Dim,
    tol: f64,
) -> (Packing, granmod::contact::Contacts) {
    let p = common::random_packing(seed, n, dim, [6.0; 3], (0.4, 0.7));
    let c = detect(&p, &DetectOptions { tolerance: tol }).unwrap();
    (p, c)
}

#[test]
fn volume_average_of_local_fabrics_is_the_fabric() {
    for dim in [Dim::Three, Dim::Two] {
        let (p, c) = random_packing(7, 300, dim, 0.3);
        let vol = granmod::volume::volumes(&p, Default::default()).unwrap();
        let sum_local: f64 = vol.local.iter().sum();
        assert!(rel(sum_local, vol.total) < 1e-12);
        let kn = vec![1.0; c.len()];
        let net = network_of(&p, &c.list, &kn, &kn, &vol.local);
        let f = fabric::global(&net).unwrap();
        let local = fabric::local(&net, Default::default());
        let mut avg = [[0.0; 3]; 3];
        for (a, fa) in local.fabrics.iter().enumerate() {
            for i in 0..3 {
                for j in 0..3 {
                    avg[i][j] += vol.local[a] * fa.f[i][j] / vol.total;
                }
            }
        }
        let scale = f.f[0][0].abs();
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (avg[i][j] - f.f[i][j]).abs() < 1e-12 * scale,
                    "{dim:?} F[{i}][{j}]"
                );
            }
        }
    }
}

#[test]
fn average_strain_of_an_affine_field_is_that_strain() {
    for dim in [Dim::Three, Dim::Two] {
        let (p, c) = random_packing(11, 300, dim, 1.0);
        let vol = granmod::volume::volumes(&p, Default::default()).unwrap();
        let kn = vec![1.0; c.len()];
        let net = network_of(&p, &c.list, &kn, &kn, &vol.local);
        let f = fabric::global(&net).unwrap();
        let d = dim.n();
        let mut eps = [[0.0; 3]; 3];
        for i in 0..d {
            for j in 0..d {
                eps[i][j] = 1e-3 * (1.0 + i as f64 + 2.0 * j as f64 * (i as f64 - 0.5));
            }
        }
        let delta: Vec<[f64; 3]> = c.list.iter().map(|k| fabric::apply(&eps, k.l)).collect();
        let got = kinematics::average_strain(&net, &f.a, &delta);
        let local = fabric::local(&net, fabric::LocalPolicy::Exclude);
        // Eqn 21 is exact only when every particle's own fit is exact: all regular.
        let got_local = kinematics::average_strain_piecewise(&net, &local, &delta);
        let all_regular =
            local.counts.singular + local.counts.ill_conditioned + local.counts.no_contacts == 0;
        assert!(
            all_regular,
            "{dim:?}: the test packing must have only regular local fabrics: {:?}",
            local.counts
        );
        for i in 0..d {
            for j in 0..d {
                assert!(
                    (got[i][j] - eps[i][j]).abs() < 1e-15,
                    "eqn 9 {dim:?} [{i}][{j}]: {} vs {}",
                    got[i][j],
                    eps[i][j]
                );
                assert!(
                    (got_local[i][j] - eps[i][j]).abs() < 1e-14,
                    "eqn 21 {dim:?}"
                );
            }
        }
        // Mean-field forces for a stress do the work of the stress (eqn 3 with eqn 9): for any
        // strain, (1/V) Σ f·Δ = σ:ε.
        let sigma = [[2.0, 0.3, 0.1], [0.3, -1.0, 0.2], [0.1, 0.2, 0.5]];
        let forces = kinematics::mean_field_forces(&net, &f.a, &sigma);
        let work: f64 = forces
            .iter()
            .zip(&delta)
            .map(|(f, dl)| f[0] * dl[0] + f[1] * dl[1] + f[2] * dl[2])
            .sum::<f64>()
            / vol.total;
        let se: f64 = (0..d)
            .flat_map(|i| (0..d).map(move |j| (i, j)))
            .map(|(i, j)| sigma[i][j] * eps[i][j])
            .sum();
        assert!(rel(work, se) < 1e-12, "{dim:?}: work {work} vs σ:ε {se}");
    }
}

#[test]
fn voigt_bulk_and_shear_identities_hold_on_any_packing() {
    for dim in [Dim::Three, Dim::Two] {
        let (p, c) = random_packing(3, 400, dim, 0.3);
        let (knu, ksu) = (1e5, 4e4);
        let kn = vec![knu; c.len()];
        let ks = vec![ksu; c.len()];
        let vol = granmod::volume::volumes(&p, Default::default()).unwrap();
        let net = network_of(&p, &c.list, &kn, &ks, &vol.local);
        let v = voigt(&net);
        let r2 = c.list.iter().map(|k| k.length().powi(2) / 4.0).sum::<f64>() / c.len() as f64;
        let x = ClosedFormInput {
            n_contacts: c.len() as f64,
            volume: vol.total,
            kn: knu,
            ks: ksu,
            r: r2.sqrt(),
        };
        assert_moduli(
            v.moduli,
            closed_form::voigt(dim, x),
            1e-12,
            &format!("{dim:?} random packing"),
        );
    }
}
