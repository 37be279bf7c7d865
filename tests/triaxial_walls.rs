//! Wall sets normal to several axes: closed forms for one sphere in a cell of walls (`f f f`,
//! and `f f p` where the walls can shear the sample along z), reciprocity of the couplings,
//! and LAMMPS (`fixtures/lmp_triaxial/`: 600 frictional Hookean spheres between six
//! frictional `wall/gran` planes, each upper wall moved normally by ±1e-6 and ±1e-5 of the
//! gap and relaxed to rest, every wall force recorded; `moduli.json` holds the measured
//! moduli).

mod common;

use granmod::analysis::analyze;
use granmod::config::{AnalysisConfig, Estimates, Walls};
use granmod::contact::{Contacts, from_list};
use granmod::wall::moduli::{Axis, Component, WallModuli};
use granmod::{Cell, ContactLaw, Dim, Packing, Tangential};
use std::path::PathBuf;

fn dir() -> PathBuf {
    common::engine::fixture_dir("lmp_triaxial")
}

fn packing() -> Packing {
    common::engine::last_frame(&dir().join("packing.dump"))
}

/// The engine's contact list, with its force on `b` per contact.
fn engine_contacts(p: &Packing) -> Contacts {
    common::engine::engine_contacts(p, &dir().join("contacts.dump"), "id1=2,id2=3", &[5, 8])
}

const KN: f64 = 1e5;
const KT: f64 = 28571.428571428572;

fn config(prestress: bool) -> AnalysisConfig {
    let mut c = AnalysisConfig::new(ContactLaw::Linear {
        kn: KN,
        ks: Tangential::Value(KT),
    });
    c.estimates = Estimates::only(&[granmod::EstimateKind::Voigt, granmod::EstimateKind::Network]);
    c.effects.prestress = prestress;
    c.effects.walls = Walls::Bodies;
    c.effects.moment_arms = granmod::estimate::network::MomentArms::Lammps;
    c
}

fn moduli(p: &Packing, c: &Contacts, cfg: &AnalysisConfig) -> WallModuli {
    let a = analyze(p, c, cfg).unwrap();
    a.walls
        .expect("walls as bodies")
        .moduli
        .expect("a cell of wall pairs")
}

fn no_contacts(p: &Packing) -> Contacts {
    from_list(p, &[]).unwrap()
}

/// One sphere pressing all six walls of a cube of side `L` (overlap δ/2 each): moving the
/// upper x wall by `d` moves the sphere by `u` against the lower wall's `kn`, the upper's
/// `kn` and the four side walls' tangential springs, which the sphere cannot roll off (the
/// rotation that frees one side wall loads the opposite one twice): `u = kn d / (2 kn + 4 kt)`
/// and `C_xxxx = kn (kn + 4 kt) / (2 kn + 4 kt) · L / L²`, alike for y and z; the side walls'
/// normal forces do not change (couplings 0); no shear is reported (no periodic axis).
#[test]
fn a_sphere_in_a_cube_of_walls_has_the_closed_form_moduli() {
    let l = 0.998;
    let cell = Cell::orthogonal([0.0; 3], [l; 3], [false; 3], Dim::Three);
    let p = Packing::new(cell, vec![[l / 2.0; 3]], vec![0.5]);
    let c = no_contacts(&p);
    for prestress in [false, true] {
        let m = moduli(&p, &c, &config(prestress));
        assert_eq!(m.axes.len(), 3, "{m:?}");
        let want = KN * (KN + 4.0 * KT) / (2.0 * KN + 4.0 * KT) * l / (l * l);
        for k in Axis::ALL {
            let got = m.get(Component::normal(k, k)).unwrap();
            assert!(
                (got - want).abs() < 1e-9 * want,
                "C_{k}{k}{k}{k}: {got} vs {want}"
            );
            for i in Axis::ALL.into_iter().filter(|i| *i != k) {
                let coupling = m.get(Component::normal(i, k)).unwrap();
                assert!(coupling.abs() < 1e-9 * want, "C_{i}{i}{k}{k} = {coupling}");
            }
        }
        // Three normals and six couplings; no shear.
        assert_eq!(m.moduli.len(), 9);
    }
}

/// One sphere between x walls and y walls, z periodic: moving the upper x wall along z by
/// `d` is a simple shear `γ_zx = d / L_x`. The y walls' tangential springs resist the
/// sphere's translation `u` along z (no rotation frees both); the x walls' two springs share
/// the rest through the spin about y. Free to turn: energy `kt (2u - d)²/4 + kt u²`, so `u =
/// d/4` and the wall's force `kt d / 4`; held from turning: `u = d/4` again, the force `3 kt d /
/// 4`. `C_zxzx = F L_x / (L_y L_z)`.
#[test]
fn a_sphere_between_x_and_y_walls_has_the_closed_form_shear() {
    let (l, lz) = (0.998, 3.0);
    let cell = Cell::orthogonal([0.0; 3], [l, l, lz], [false, false, true], Dim::Three);
    let p = Packing::new(cell, vec![[l / 2.0, l / 2.0, 1.0]], vec![0.5]);
    let c = no_contacts(&p);
    for (rotations, gain) in [(true, 0.25), (false, 0.75)] {
        let mut cfg = config(false);
        cfg.effects.rotations = if rotations {
            granmod::config::Switch::On
        } else {
            granmod::config::Switch::Off
        };
        let m = moduli(&p, &c, &cfg);
        assert_eq!(
            m.axes.iter().map(|a| a.axis).collect::<Vec<_>>(),
            [Axis::X, Axis::Y]
        );
        let want = gain * KT * l / (l * lz);
        for k in [Axis::X, Axis::Y] {
            let got = m.get(Component::shear(Axis::Z, k)).unwrap();
            assert!(
                (got - want).abs() < 1e-9 * want,
                "rotations {rotations}: C_z{k}z{k} {got} vs {want}"
            );
        }
        // The shear along the other walled axis is not a simple shear: not reported.
        assert_eq!(m.get(Component::shear(Axis::Y, Axis::X)), None);
        // The lateral coupling to the periodic axis: no pair contacts, zero.
        assert_eq!(m.get(Component::normal(Axis::Z, Axis::X)), Some(0.0));
    }
}

fn probe() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir().join("moduli.json")).unwrap()).unwrap()
}

/// The network row's block `C_iikk` over the three walled axes against the DEM probes (each
/// upper wall moved normally, the traction on every upper wall recorded; the mean of both
/// amplitudes of the central differences): within 4% by default and 1% with the pair
/// prestress, for the diagonal and for the couplings alike.
#[test]
fn network_meets_the_lammps_triaxial_probes() {
    let p = packing();
    let dem = probe();
    let mut failed = Vec::new();
    for (prestress, tol) in [(false, 0.04), (true, 0.01)] {
        let m = moduli(&p, &engine_contacts(&p), &config(prestress));
        assert_eq!(
            m.axes.iter().map(|a| a.axis).collect::<Vec<_>>(),
            Axis::ALL,
            "the box's six faces are the walls"
        );
        for k in Axis::ALL {
            for i in Axis::ALL {
                let c = Component::normal(i, k);
                let mine = m.get(c).unwrap();
                let theirs = dem["mean"][c.to_string()].as_f64().unwrap();
                let rel = (mine - theirs) / theirs;
                println!(
                    "prestress {prestress}: {c} network {mine:.6e} DEM {theirs:.6e} ({rel:+.3e})"
                );
                if rel.abs() >= tol {
                    failed.push(format!(
                        "{c}: {mine} vs DEM {theirs} ({rel:+.3e}), prestress {prestress}"
                    ));
                }
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// Without prestress the stiffness is symmetric, so the force on one wall per unit
/// displacement of another is the force on the other per unit displacement of the one
/// (Betti): `C_iikk = C_kkii`, to the solver's precision.
#[test]
fn the_couplings_are_reciprocal() {
    let p = packing();
    let m = moduli(&p, &engine_contacts(&p), &config(false));
    for (i, k) in [(Axis::X, Axis::Y), (Axis::X, Axis::Z), (Axis::Y, Axis::Z)] {
        let (a, b) = (
            m.get(Component::normal(i, k)).unwrap(),
            m.get(Component::normal(k, i)).unwrap(),
        );
        let scale = m.get(Component::normal(k, k)).unwrap();
        assert!(
            a > 0.0 && (a - b).abs() < 1e-8 * scale,
            "C_{i}{i}{k}{k} {a} vs C_{k}{k}{i}{i} {b}"
        );
    }
}
