//! The network row with the engines' incremental stiffness (`--prestress`: the normal and
//! tangential forces of the contact dump, their geometric terms, the Hertz history term, the
//! engine's moment arms) against the engines' own strain probes:
//! - `fixtures/lmp_strain_probe` (LAMMPS, fixture (a)): with the terms the network row meets
//!   the probe at least as well as without them;
//! - `fixtures/liggghts_strain_probe` (LIGGGHTS Hertz-Mindlin, fixture (d), the three normal
//!   modes): every probe within 1.5% of the Voigt modulus of its strain, and not without the
//!   Hertz terms' help at the bulk modulus (the 2.1% miss).
//!
//! Both probes are compared in their `virial_over_V0` variant, the rate of the contact virial
//! over the reference volume: what the network row's tangent is with prestress on.

mod common;

use granmod::analysis::{AnalysisResult as Analysis, analyze};
use granmod::config::{AnalysisConfig, Estimates};
use granmod::contact::law::{Material, Tangential};
use granmod::contact::{ContactLaw, Contacts};
use granmod::estimate::network::MomentArms;
use granmod::packing::Packing;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

/// The packing, the engine's contact list and the engine's force on `b` from `a` per contact:
/// the sum of the column groups `groups` (1-based first columns of x, y, z triples), which the
/// engines write as the force on the entry's first particle.
fn frame(fixture: &str, ids: &str, groups: &[usize]) -> (Packing, Contacts, Vec<[f64; 3]>) {
    let dir = common::engine::fixture_dir(fixture);
    let p = common::engine::last_frame(&dir.join("packing.dump.gz"));
    let mut c = common::engine::engine_contacts(&p, &dir.join("contacts.dump.gz"), ids, groups);
    let forces = c.forces.take().unwrap_or_default();
    (p, c, forces)
}

fn voigt_and_network() -> Estimates {
    Estimates::only(&[granmod::EstimateKind::Voigt, granmod::EstimateKind::Network])
}

/// The probe's convention `C[I][J] = dσ_I/dε_J` (tensor strains) from a Mandel 6×6.
fn probe_convention(a: &Analysis, name: &str) -> [[f64; 6]; 6] {
    let e = a.estimates.iter().find(|e| e.kind.name() == name).unwrap();
    let m = e.stiffness.mandel();
    let w = [1.0, 1.0, 1.0, 2f64.sqrt(), 2f64.sqrt(), 2f64.sqrt()];
    let mut c = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            c[i][j] = m[(i, j)] * w[j] / w[i];
        }
    }
    c
}

fn moduli_json(fixture: &str) -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string(root().join(fixture).join("moduli.json")).unwrap(),
    )
    .unwrap()
}

/// Worst entry over the largest Voigt entry, and (B, G) differences over the Voigt moduli.
fn lammps_misses(a: &Analysis, c_dem: &[Vec<f64>], b_dem: f64, g_dem: f64) -> (f64, f64, f64) {
    let (c, v) = (probe_convention(a, "network"), probe_convention(a, "voigt"));
    let vmax = v.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut worst: f64 = 0.0;
    for i in 0..6 {
        for j in 0..6 {
            worst = worst.max((c[i][j] - c_dem[i][j]).abs() / vmax);
        }
    }
    let get = |n: &str| {
        a.estimates
            .iter()
            .find(|e| e.kind.name() == n)
            .unwrap()
            .moduli
    };
    let (net, vo) = (get("network"), get("voigt"));
    (
        worst,
        (net.bulk - b_dem).abs() / vo.bulk,
        (net.shear - g_dem).abs() / vo.shear,
    )
}

#[test]
fn lammps_probe_is_met_at_least_as_well_with_the_prestress_terms() {
    let json = moduli_json("lmp_strain_probe");
    let probe = &json["variants"]["virial_over_V0"];
    let c_dem: Vec<Vec<f64>> = serde_json::from_value(probe["C"].clone()).unwrap();
    let (b_dem, g_dem) = (probe["B"].as_f64().unwrap(), probe["G"].as_f64().unwrap());
    // LAMMPS pair/local: the normal force in columns 5-7, the tangential in 8-10.
    let (p, c, forces) = frame("lmp_hooke_history", "id1=2,id2=3", &[5, 8]);
    let law = ContactLaw::Linear {
        kn: 1e5,
        ks: Tangential::Ratio(28571.428571428572 / 1e5),
    };
    let plain = AnalysisConfig {
        estimates: voigt_and_network(),
        ..AnalysisConfig::new(law.clone())
    };
    let mut with = plain.clone();
    with.effects.prestress = true;
    with.effects.moment_arms = MomentArms::Lammps;
    let a0 = analyze(&p, &c, &plain).unwrap();
    let mut cf = c.clone();
    cf.forces = Some(forces);
    let a1 = analyze(&p, &cf, &with).unwrap();
    let m0 = lammps_misses(&a0, &c_dem, b_dem, g_dem);
    let m1 = lammps_misses(&a1, &c_dem, b_dem, g_dem);
    println!(
        "without: worst entry {:.3e}, B {:.3e}, G {:.3e} (of Voigt)",
        m0.0, m0.1, m0.2
    );
    println!(
        "with:    worst entry {:.3e}, B {:.3e}, G {:.3e} (of Voigt)",
        m1.0, m1.1, m1.2
    );
    for n in &a1.notes {
        println!("note: {n}");
    }
    let r = a1.network.as_ref().unwrap();
    assert!(r.prestress && !r.symmetric, "{r:?}");
    assert!(
        m1.0 <= m0.0,
        "worst entry {} with vs {} without",
        m1.0,
        m0.0
    );
    assert!(
        m1.1.max(m1.2) <= m0.1.max(m0.2),
        "moduli {m1:?} with vs {m0:?} without"
    );
    assert!(m1.0 < 0.02 && m1.1 < 0.015 && m1.2 < 0.015, "{m1:?}");
}

/// Per probe (column J of the normal strains): the largest miss of its six stresses over the
/// Voigt modulus of that strain, `C_V[J][J]`.
fn liggghts_misses(a: &Analysis, c_dem: &[Vec<f64>]) -> [f64; 3] {
    let (c, v) = (probe_convention(a, "network"), probe_convention(a, "voigt"));
    let mut out = [0.0; 3];
    for (j, o) in out.iter_mut().enumerate() {
        *o = (0..6)
            .map(|i| (c[i][j] - c_dem[i][j]).abs() / v[j][j])
            .fold(0.0, f64::max);
    }
    out
}

fn liggghts(arms: MomentArms, prestress: bool) -> Analysis {
    // LIGGGHTS pair/gran/local: ids in columns 7 and 8, the total force on i in 10-12.
    let (p, mut c, forces) = frame("liggghts_hertz", "id1=7,id2=8", &[10]);
    let law = ContactLaw::HertzMindlin {
        materials: vec![Material {
            youngs_modulus: 1e7,
            poisson_ratio: 0.3,
        }],
    };
    c.forces = Some(forces);
    let mut o = AnalysisConfig {
        estimates: voigt_and_network(),
        ..AnalysisConfig::new(law)
    };
    o.effects.prestress = prestress;
    o.effects.moment_arms = arms;
    analyze(&p, &c, &o).unwrap()
}

#[test]
fn liggghts_probes_within_1p5_percent_of_voigt_with_the_hertz_terms() {
    let json = moduli_json("liggghts_strain_probe");
    assert_eq!(json["strain_amplitude"].as_f64(), Some(1e-5));
    let probe = &json["variants"]["virial_over_V0"];
    let c_dem: Vec<Vec<f64>> = serde_json::from_value(probe["C"].clone()).unwrap();
    let with = liggghts(MomentArms::Liggghts, true);
    let without = liggghts(MomentArms::Proportional, false);
    let (m1, m0) = (
        liggghts_misses(&with, &c_dem),
        liggghts_misses(&without, &c_dem),
    );
    println!("per probe xx yy zz, of Voigt: with {m1:?}, without {m0:?}");
    for n in &with.notes {
        println!("note: {n}");
    }
    for (j, m) in m1.iter().enumerate() {
        assert!(*m < 0.015, "probe {j}: {m:e} of the Voigt modulus");
    }
    // The engine's bulk modulus, 6 x 3 block: B = (sum of the normal block)/9.
    let b_dem = probe["B"].as_f64().unwrap();
    let bulk = |a: &Analysis, n: &str| {
        a.estimates
            .iter()
            .find(|e| e.kind.name() == n)
            .unwrap()
            .moduli
            .bulk
    };
    let bv = bulk(&with, "voigt");
    let (d1, d0) = (
        (bulk(&with, "network") - b_dem) / bv,
        (bulk(&without, "network") - b_dem) / bv,
    );
    println!("B: with {d1:+.3e}, without {d0:+.3e} of Voigt");
    assert!(d1.abs() < 0.005 && d1.abs() < d0.abs(), "{d1} vs {d0}");
    let _ = Path::new(".");
}

/// From the command line, LAMMPS's granular contact dump gives the whole contact force: its
/// normal part `fx fy fz` (columns 5-7) and its tangential part `p1 p2 p3` (columns 8-10) named
/// with `--contact-columns ...,ftx=8,fty=9,ftz=10`. The network tensor the CLI prints is the one
/// the library gives on the same forces summed here column by column, and the run's notes say
/// that the tangential terms were assembled.
#[test]
fn the_cli_takes_the_tangential_force_columns_of_a_lammps_contact_dump() {
    let dir = root().join("lmp_hooke_history");
    let ks = 28571.428571428572;
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_granmod"))
        .args(["analyze", "packing.dump.gz", "--kn", "1e5", "--ks"])
        .arg(ks.to_string())
        .args([
            "--estimates",
            "voigt,network",
            "--prestress",
            "--moment-arms",
            "lammps",
        ])
        .args(["--contacts-from", "contacts.dump.gz", "--contact-columns"])
        .arg("id1=2,id2=3,fx=5,fy=6,fz=7,ftx=8,fty=9,ftz=10")
        .arg("--json")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let notes = v["notes"].to_string();
    assert!(notes.contains("normal and tangential parts"), "{notes}");
    let cli: Vec<f64> =
        serde_json::from_value(v["estimates"]["network"]["components"].clone()).unwrap();

    let (p, mut c, forces) = frame("lmp_hooke_history", "id1=2,id2=3", &[5, 8]);
    c.forces = Some(forces);
    let mut config = AnalysisConfig {
        estimates: voigt_and_network(),
        ..AnalysisConfig::new(ContactLaw::Linear {
            kn: 1e5,
            ks: Tangential::Value(ks),
        })
    };
    config.effects.prestress = true;
    config.effects.moment_arms = MomentArms::Lammps;
    let lib = analyze(&p, &c, &config).unwrap();
    let e = lib.estimate(granmod::EstimateKind::Network).unwrap();
    let scale = e.moduli.bulk;
    let raw = e.raw.components();
    assert_eq!(cli.len(), raw.len());
    for (k, (a, b)) in cli.iter().zip(&raw).enumerate() {
        assert!((a - b).abs() <= 1e-9 * scale, "component {k}: {a} vs {b}");
    }
}
