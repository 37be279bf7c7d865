//! The exact network response against a real DEM strain probe (`fixtures/lmp_strain_probe/`):
//! LAMMPS applied ±1e-5 of each of the six strain modes to fixture (a)'s static packing with
//! friction high enough that nothing slides, relaxed each to static equilibrium and recorded
//! the stress change. `C_exact` must match the measured 6×6 stiffness.
//!
//! Tolerance, judged against the Voigt stiffness (FIELD-NOTES: DEM probes carry their own
//! noise): 1.5% of the Voigt moduli for `B` and `G`, 2% of the largest Voigt entry for every
//! entry of `C`. Its parts: the ± probes differ by up to 0.42% of a column (contacts at
//! near-zero overlap open or close: the contact counts of the ± runs differ by up to 4); the
//! network row leaves out the geometric terms of the prestress and of the existing tangential
//! forces (under 0.5% for frictional packings at these overlaps, FIELD-NOTES); and LAMMPS's
//! contact arms are the radii where granmod splits |l| between them (a 1e-3 effect).

use granmod::EstimateKind;
use granmod::analysis::analyze;
use granmod::config::Estimates;
use granmod::contact::{DetectOptions, detect};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use std::path::PathBuf;

mod common;

#[test]
fn network_matches_the_lammps_strain_probe() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("lmp_strain_probe/moduli.json")).unwrap(),
    )
    .unwrap();
    // The stiffness as the change of the contact sum (1/V0) Σ f⊗l, rotation removed: what an
    // elastic network stiffness is, without the σ0-terms of the changing box.
    let probe = &json["variants"]["virial_over_V0"];
    let c_dem: Vec<Vec<f64>> = serde_json::from_value(probe["C"].clone()).unwrap();
    let (b_dem, g_dem) = (probe["B"].as_f64().unwrap(), probe["G"].as_f64().unwrap());
    assert_eq!(json["strain_amplitude"].as_f64(), Some(1e-5));

    let p = read_packing(
        &root.join("lmp_hooke_history/packing.dump.gz"),
        FrameSelection::Last,
        &ReadOptions::default(),
    )
    .unwrap();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    // The probe deck's springs: kn = 1e5, kt = 28571.428571428572.
    let o = common::linear_options(
        28571.428571428572 / 1e5,
        Estimates {
            voigt: true,
            best_fit: true,
            piecewise: true,
            piecewise_energy: false,
            network: granmod::Switch::On,
        },
    );
    let a = analyze(&p, &c, &o).unwrap();
    let get = |n: EstimateKind| common::get(&a, n);
    let (v, net) = (get(EstimateKind::Voigt), get(EstimateKind::Network));
    // Mandel (weights 1,1,1,√2,√2,√2) to the probe's convention C[I][J] = dσ_I / dε_J with
    // tensor strains: C = diag(1/w) M diag(w).
    let w = [1.0, 1.0, 1.0, 2f64.sqrt(), 2f64.sqrt(), 2f64.sqrt()];
    let m = net.stiffness.mandel();
    let mv = v.stiffness.mandel();
    let vmax = (0..6)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| (mv[(i, j)] * w[j] / w[i]).abs())
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for i in 0..6 {
        for j in 0..6 {
            let mine = m[(i, j)] * w[j] / w[i];
            worst = worst.max((mine - c_dem[i][j]).abs() / vmax);
        }
    }
    let (bv, gv) = (v.moduli.bulk, v.moduli.shear);
    let db = (net.moduli.bulk - b_dem) / bv;
    let dg = (net.moduli.shear - g_dem) / gv;
    println!(
        "network B {:.5e} G {:.5e}; DEM B {b_dem:.5e} G {g_dem:.5e}; Voigt B {bv:.5e} G {gv:.5e}; differences {db:+.2e} {dg:+.2e} of Voigt; worst entry {worst:.2e} of the largest Voigt entry",
        net.moduli.bulk, net.moduli.shear
    );
    assert!(
        db.abs() < 0.015,
        "B: network {} vs DEM {b_dem}",
        net.moduli.bulk
    );
    assert!(
        dg.abs() < 0.015,
        "G: network {} vs DEM {g_dem}",
        net.moduli.shear
    );
    assert!(
        worst < 0.02,
        "an entry of C differs by {worst:e} of the largest Voigt entry"
    );
    // Voigt, the upper bound, against the engine.
    assert!(bv > b_dem && gv > g_dem, "Voigt lies above the DEM moduli");
    // (The piece-wise estimate collapses on this packing, 2 % of the engine's moduli, because
    // of a few nearly singular local fabrics: being below the engine says nothing about it as
    // a bound, so this test does not claim one; docs/paper.md discusses the estimate.)
    // Best fit is not a lower bound on this packing (its G is twice the engine's): at z = 4.3
    // the frictional network is far from affine, and the paper's claim does not hold here.
    let bf = get(EstimateKind::BestFit).moduli;
    assert!(
        bf.shear > 1.5 * g_dem,
        "best fit G {} vs DEM {g_dem}",
        bf.shear
    );
}
