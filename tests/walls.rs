//! Walls as rigid bodies against closed forms and against LAMMPS (`fixtures/lmp_walls/`: 1000
//! frictional Hookean spheres between a fixed bottom wall and a top wall, x and y periodic,
//! the top wall moved by ±1e-6 and ±1e-5 of the gap in z, x and y and relaxed to rest, with
//! friction high enough that nothing slides; `moduli.json` holds the measured moduli).
//!
//! What the engine relies on (LAMMPS docs, fix wall/gran): the wall is a particle of
//! infinite radius with the pair style's kn, kt; the tangential force's moment arm is the
//! particle's radius. The probe deck gives the walls the pair law's kn, kt.

mod common;

use granmod::analysis::analyze;
use granmod::config::{AnalysisConfig, Estimates};
use granmod::contact::{Contacts, DetectOptions, detect};
use granmod::estimate::FrameView;
use granmod::estimate::network::walled::{WallLoad, WallSpring, walled_response};
use granmod::wall::moduli::{Axis, Component};
use granmod::wall::{WallSpec, build_walls, wall_contacts};
use granmod::{Cell, ContactLaw, Dim, Packing, Tangential};
use std::path::PathBuf;

fn dir() -> PathBuf {
    common::engine::fixture_dir("lmp_walls")
}

fn packing() -> Packing {
    common::engine::last_frame(&dir().join("packing.dump.gz"))
}

/// The engine's contact list, with its force on `b` per contact.
fn engine_contacts(p: &Packing) -> Contacts {
    common::engine::engine_contacts(p, &dir().join("contacts.dump.gz"), "id1=2,id2=3", &[5, 8])
}

const KN: f64 = 1e5;
const KT: f64 = 28571.428571428572;

fn zzzz() -> Component {
    Component::normal(Axis::Z, Axis::Z)
}

fn config(prestress: bool) -> AnalysisConfig {
    let mut c = AnalysisConfig::new(ContactLaw::Linear {
        kn: KN,
        ks: Tangential::Value(KT),
    });
    c.estimates = Estimates::only(&[granmod::EstimateKind::Voigt, granmod::EstimateKind::Network]);
    c.effects.prestress = prestress;
    // LAMMPS's contact arms: the full radii (REFS: torques use the full radii).
    c.effects.moment_arms = granmod::estimate::network::MomentArms::Lammps;
    c
}

fn probe() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir().join("moduli.json")).unwrap()).unwrap()
}

/// The network row's wall moduli against the DEM probes (the mean of both amplitudes, each the
/// central difference of the ± probes): within 4% by default, 1% with the pair prestress.
#[test]
fn network_meets_the_lammps_wall_probes() {
    let p = packing();
    let dem = probe();
    let mut failed = Vec::new();
    for (prestress, tol) in [(false, 0.04), (true, 0.01)] {
        let c = engine_contacts(&p);
        let a = analyze(&p, &c, &config(prestress)).unwrap();
        let w = a
            .walls
            .as_ref()
            .expect("walls as bodies: the box's own z axis is f");
        let m = w.moduli.as_ref().unwrap();
        assert_eq!(m.axes.len(), 1);
        assert_eq!(m.axes[0].axis, Axis::Z);
        for name in ["C_zzzz", "C_xzxz", "C_yzyz"] {
            let mine = m.get(name.parse().unwrap()).unwrap();
            let theirs = dem["mean"][name].as_f64().unwrap();
            let rel = (mine - theirs) / theirs;
            println!(
                "prestress {prestress}: {name} network {mine:.6e} DEM {theirs:.6e} ({rel:+.3e})"
            );
            if rel.abs() >= tol {
                failed.push(format!(
                    "{name}: {mine} vs DEM {theirs} ({rel:+.3e}), prestress {prestress}"
                ));
            }
        }
        for name in ["C_xxzz", "C_yyzz"] {
            let mine = m.get(name.parse().unwrap()).unwrap();
            let theirs = dem["mean"][name].as_f64().unwrap();
            // Judged against the oedometric modulus: a coupling, smaller than it.
            let rel = (mine - theirs) / dem["mean"]["C_zzzz"].as_f64().unwrap();
            println!(
                "prestress {prestress}: {name} network {mine:.6e} DEM {theirs:.6e} ({rel:+.3e} of C_zzzz)"
            );
            if rel.abs() >= 2.0 * tol {
                failed.push(format!(
                    "{name}: {mine} vs DEM {theirs}, prestress {prestress}"
                ));
            }
        }
        // Voigt is still the periodic estimate, and the report says the walls are ignored.
        assert!(a.notes.iter().any(|n| n.contains("ignore the walls")));
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// At rest the top wall's traction (the engine's wall forces) equals the full virial of the
/// engine's pair forces and wall forces, with the wall contacts' arms to the plane.
#[test]
fn wall_traction_and_full_virial_agree_at_rest() {
    let p = packing();
    let c = engine_contacts(&p);
    let walls = build_walls(&p, p.cell.periodic(), &[]).unwrap();
    assert_eq!(walls.len(), 2);
    assert!(walls[1].moves && !walls[0].moves);
    let wc = wall_contacts(&p, &walls, 0.0).unwrap();
    let col = |name: &str| p.field(name).unwrap().to_vec();
    let (bot, top) = (col("f_wbot[1]"), col("f_wtop[1]"));
    let fb = [col("f_wbot[2]"), col("f_wbot[3]"), col("f_wbot[4]")];
    let ft = [col("f_wtop[2]"), col("f_wtop[3]"), col("f_wtop[4]")];
    // The contacts found by geometry are the engine's, with the engine's normal force kn δ.
    assert_eq!(
        wc.iter().filter(|w| w.wall == 0).count(),
        bot.iter().filter(|f| **f > 0.0).count()
    );
    assert_eq!(
        wc.iter().filter(|w| w.wall == 1).count(),
        top.iter().filter(|f| **f > 0.0).count()
    );
    let mut wall_forces = Vec::new();
    for w in &wc {
        let f = if w.wall == 0 { &fb } else { &ft };
        let force = [f[0][w.particle], f[1][w.particle], f[2][w.particle]];
        let fnorm: f64 = (0..3).map(|i| force[i] * w.normal[i]).sum();
        assert!(
            (fnorm - KN * w.overlap).abs() < 1e-6 * KN * w.overlap.max(1e-3),
            "{fnorm} vs kn δ {}",
            KN * w.overlap
        );
        wall_forces.push(force);
    }
    let widths = p.cell.widths();
    let (area, gap) = (widths[0] * widths[1], widths[2]);
    let top_forces: Vec<[f64; 3]> = wc
        .iter()
        .zip(&wall_forces)
        .filter(|(w, _)| w.wall == 1)
        .map(|(_, f)| *f)
        .collect();
    let t = granmod::wall::stress::traction(&top_forces, area);
    let v = granmod::wall::stress::virial(
        &c.list,
        c.forces.as_ref().unwrap(),
        &wc,
        &wall_forces,
        &p.positions,
        area * gap,
    );
    println!(
        "traction {t:?}; virial column z [{:.9e}, {:.9e}, {:.9e}]",
        v[0][2], v[1][2], v[2][2]
    );
    // Rest: the engine's residual forces are at most 1e-6 of the wall's (kerel < 1e-15).
    for i in 0..3 {
        assert!(
            (t[i] - v[i][2]).abs() < 1e-6 * t[2].abs(),
            "sigma_{i}z: traction {} virial {}",
            t[i],
            v[i][2]
        );
    }
    assert!(t[2] < 0.0, "the walls compress the sample");
    // The report's own rest stress (the law's normal wall forces, the engine's pair forces).
    let a = analyze(&p, &c, &config(false)).unwrap();
    let rest = a.walls.unwrap().rest.unwrap();
    assert!(rest.normal_difference < 1e-6, "{rest:?}");
    assert_eq!(rest.traction.len(), 1);
    assert!((rest.traction[0].1[2] - t[2]).abs() < 1e-6 * t[2].abs());
}

/// One sphere between two walls, no pairs: the normal springs act in series (`kn/2`); in
/// shear the sphere rolls between the plates (no force) when it may turn, and the tangential
/// springs act in series (`kt/2`) when it may not.
#[test]
fn a_sphere_between_two_walls_has_the_closed_form_response() {
    let cell = Cell::orthogonal([0.0; 3], [3.0, 3.0, 0.998], [true, true, false], Dim::Three);
    let p = Packing::new(cell, vec![[1.0, 1.0, 0.499]], vec![0.5]);
    let net = FrameView {
        dim: Dim::Three,
        volume: p.cell.volume(),
        n_particles: 1,
        contacts: &[],
        kn: &[],
        ks: &[],
        local_volume: &[1.0],
    };
    let springs = [
        WallSpring {
            particle: 0,
            normal: [0.0, 0.0, 1.0],
            kn: KN,
            kt: KT,
            wall: 0,
            geometric: None,
        },
        WallSpring {
            particle: 0,
            normal: [0.0, 0.0, -1.0],
            kn: KN,
            kt: KT,
            wall: 1,
            geometric: None,
        },
    ];
    let turning = walled_response(
        &net,
        &p.radii,
        &springs,
        &WallLoad::unit_axes(1),
        true,
        None,
        &p.positions,
    )
    .unwrap();
    assert!(
        (turning.force[2][1][2] - KN / 2.0).abs() < 1e-9 * KN,
        "{:?}",
        turning.force
    );
    assert!(turning.force[0][1][0].abs() < 1e-9 * KT && turning.force[1][1][1].abs() < 1e-9 * KT);
    let sliding = walled_response(
        &net,
        &p.radii,
        &springs,
        &WallLoad::unit_axes(1),
        false,
        None,
        &p.positions,
    )
    .unwrap();
    assert!(
        (sliding.force[0][1][0] - KT / 2.0).abs() < 1e-9 * KT,
        "{:?}",
        sliding.force
    );
    assert!((sliding.force[1][1][1] - KT / 2.0).abs() < 1e-9 * KT);
    assert!((sliding.force[2][1][2] - KN / 2.0).abs() < 1e-9 * KN);
    // Off-diagonal: a normal displacement pulls nothing sideways.
    assert!(sliding.force[2][1][0].abs() < 1e-9 * KN && turning.force[0][1][2].abs() < 1e-9 * KN);
}

/// A declared wall no particle touches gives a warning with the gap, not a crash.
#[test]
fn a_wall_no_particle_touches_is_a_warning() {
    let p = packing();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let h = p.cell.widths()[2];
    let mut cfg = config(false);
    cfg.walls = vec![
        WallSpec::plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        WallSpec::plane([0.0, 0.0, h + 0.25], [0.0, 0.0, -1.0]),
    ];
    let a = analyze(&p, &c, &cfg).unwrap();
    let warned: Vec<&String> = a
        .notes
        .iter()
        .filter(|n| n.contains("no particle touches it"))
        .collect();
    assert_eq!(warned.len(), 1, "{:?}", a.notes);
    // The gap named is the nearest sphere surface's distance from the declared plane.
    let gap = p
        .positions
        .iter()
        .zip(&p.radii)
        .map(|(x, r)| h + 0.25 - x[2] - r)
        .fold(f64::INFINITY, f64::min);
    assert!(gap > 0.2 && gap < 0.25);
    assert!(
        warned[0].contains(&format!("{gap:.6e}")),
        "the gap {gap:.6e} is named: {}",
        warned[0]
    );
    let m = a.walls.unwrap().moduli.unwrap();
    assert_eq!(m.get(zzzz()), Some(0.0));
}

/// A wall file that does not parse names the file and the line; a periodic axis forced on
/// the box's f axis is an error unless confirmed.
#[test]
fn bad_wall_input_is_an_error_with_file_and_line() {
    let bad =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs/walls_bad_normal.toml");
    let e = granmod::wall::file::read_wall_file(&bad).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("walls_bad_normal.toml") && e.line() == Some(3),
        "{msg}"
    );
    // The corpus's wall file whose upper wall stands above every particle: a warning.
    let far =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs/walls_untouched.toml");
    let p = packing();
    let mut cfg = config(false);
    cfg.walls = granmod::wall::file::read_wall_file(&far).unwrap();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let a = analyze(&p, &c, &cfg).unwrap();
    assert!(
        a.notes
            .iter()
            .any(|n| n.contains("wall 2") && n.contains("no particle touches it")),
        "{:?}",
        a.notes
    );
    let forced = granmod::wall::checks::forced_periodic(&p.cell, [true, true, true], false);
    assert!(forced.unwrap_err().to_string().contains("--force-periodic"));
    assert!(granmod::wall::checks::forced_periodic(&p.cell, [true, true, true], true).is_ok());
    assert!(granmod::wall::checks::forced_periodic(&p.cell, [true, true, false], false).is_ok());
}

/// The rattler criterion counts wall contacts: two spheres stacked between the walls, each
/// held by one pair contact and one wall, carry the walls' load and are no rattlers.
#[test]
fn the_rattler_criterion_counts_wall_contacts() {
    // Gap 1.998: each sphere overlaps its wall and the other by 1e-3 / 2 and 1e-3.
    let cell = Cell::orthogonal([0.0; 3], [4.0, 4.0, 1.997], [true, true, false], Dim::Three);
    let p = Packing::new(
        cell,
        vec![[2.0, 2.0, 0.4995], [2.0, 2.0, 1.4975]],
        vec![0.5, 0.5],
    );
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert_eq!(c.list.len(), 1);
    let mut cfg = config(false);
    cfg.policies.remove_rattlers = true;
    let a = analyze(&p, &c, &cfg).unwrap();
    assert_eq!(a.coordination.rattlers, 0, "{:?}", a.coordination);
    // With free faces (no walls) the same two spheres are rattlers.
    let mut open = config(false);
    open.effects.walls = granmod::Walls::Free;
    open.policies.remove_rattlers = true;
    open.estimates = Estimates::only(&[granmod::EstimateKind::Voigt]);
    let b = analyze(&p, &c, &open).unwrap();
    assert_eq!(b.coordination.rattlers, 2);
}
