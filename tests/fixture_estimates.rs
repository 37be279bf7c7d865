//! The estimates on every engine-made fixture: the Voigt identity (eqn 42/43 with
//! `r² = mean |l|²/4`) to 1e-12, best fit against eqn 44/45 within a tolerance derived from
//! the fixture's own fabric anisotropy, Voigt above best fit in the energy sense, the ordering
//! of Voigt and piece-wise reported, and finite results for `Ks/Kn` from 1e-12 to 1e3.

mod common;

use granmod::EstimateKind;
use granmod::analysis::analyze;
use granmod::config::{AnalysisConfig, Estimates};
use granmod::contact::{DetectOptions, detect};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use std::path::PathBuf;

/// Every fixture's particle dump.
pub fn fixtures() -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&root).unwrap() {
        let dir = entry.unwrap().path();
        for name in ["packing.dump.gz", "packing.dump"] {
            if dir.join(name).exists() {
                out.push(dir.join(name));
            }
        }
    }
    out.sort();
    assert!(out.len() >= 6, "expected the six fixtures, found {out:?}");
    out
}

fn voigt_and_network() -> Estimates {
    Estimates {
        voigt: true,
        best_fit: false,
        piecewise: false,
        piecewise_energy: false,
        network: granmod::Switch::On,
    }
}

/// The particle dump of the fixture whose folder name contains `part`.
fn fixture(part: &str) -> std::path::PathBuf {
    fixtures()
        .into_iter()
        .find(|p| p.to_string_lossy().contains(part))
        .unwrap()
}

/// A fixture's name, its last frame and its contacts.
fn load(path: &std::path::Path) -> (String, granmod::Packing, granmod::contact::Contacts) {
    let name = path
        .parent()
        .unwrap()
        .file_name()
        .unwrap()
        .to_string_lossy()
        .to_string();
    let p = read_packing(path, FrameSelection::Last, &ReadOptions::default()).unwrap();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    (name, p, c)
}

fn options(ratio: f64) -> AnalysisConfig {
    common::linear_options(ratio, common::paper_estimates(false))
}

#[test]
fn estimates_on_every_fixture() {
    for path in fixtures() {
        let (name, p, c) = load(&path);
        let a = analyze(&p, &c, &options(0.4)).unwrap();
        let get = |n: EstimateKind| common::get(&a, n);
        let cf = |n: EstimateKind| a.closed_form(n).unwrap();
        // The Voigt identity.
        let v = cf(EstimateKind::Voigt);
        assert!(
            v.deviation_youngs.abs() < 1e-12 && v.deviation_bulk.abs() < 1e-12,
            "{name}: {v:?}"
        );
        assert!(v.deviation_poisson.abs() < 1e-12, "{name}");
        // Best fit against eqn 44/45: the deviation is second order in the fabric's anisotropy
        // `a` (largest relative deviation of an eigenvalue of F from their mean) plus the
        // sampling term of about 0.5/N of random normals (NOTES.md); allow twice both.
        let f = a.fabric.unwrap();
        let d = p.dim().n();
        let mean = f.eigenvalues[..d].iter().sum::<f64>() / d as f64;
        let aniso = f.eigenvalues[..d]
            .iter()
            .map(|x| (x - mean).abs())
            .fold(0.0, f64::max)
            / mean;
        let tol = 2.0 * aniso * aniso + 1.0 / c.len() as f64;
        let b = cf(EstimateKind::BestFit);
        assert!(
            b.deviation_youngs.abs() < tol,
            "{name}: best fit E deviates by {:e}, tolerance {tol:e}",
            b.deviation_youngs
        );
        assert!(
            b.deviation_bulk.abs() < 1e-12,
            "{name}: B of best fit equals B of Voigt (eqns 42, 44)"
        );
        // Voigt above best fit in the energy sense: C_V - H⁻¹ is positive semi-definite.
        let (cv, cb) = (
            &get(EstimateKind::Voigt).stiffness,
            &get(EstimateKind::BestFit).stiffness,
        );
        let ev = cv.minus(cb).eigenvalues();
        let top = cv.eigenvalues().last().copied().unwrap();
        assert!(
            ev[0] > -1e-12 * top,
            "{name}: C_voigt - C_best_fit has eigenvalue {:e}",
            ev[0]
        );
        // The ordering of Voigt and piece-wise, reported.
        let pw = get(EstimateKind::Piecewise);
        let evp = cv.minus(&pw.stiffness).eigenvalues();
        println!(
            "{name}: E voigt {:.5e}, best fit {:.5e}, piecewise {:.5e}; min eig(C_V - C_PW)/max eig(C_V) = {:.3e}; best-fit deviation {:.2e} (tolerance {tol:.2e})",
            get(EstimateKind::Voigt).moduli.youngs,
            get(EstimateKind::BestFit).moduli.youngs,
            pw.moduli.youngs,
            evp[0] / top,
            b.deviation_youngs
        );
    }
}

#[test]
fn the_exact_network_response_lies_below_voigt_on_every_fixture() {
    for path in fixtures() {
        let (name, p, c) = load(&path);
        let mut o = options(0.2857142857142857);
        o.estimates = voigt_and_network();
        // The walled fixture too as a periodic tensor (walls as bodies report wall moduli
        // instead, tested in tests/walls.rs): its z-face particles held affinely.
        o.effects.walls = granmod::Walls::Affine;
        let a = analyze(&p, &c, &o).unwrap();
        let (v, n) = (&a.estimates[0].stiffness, &a.estimates[1].stiffness);
        let ev = v.minus(n).eigenvalues();
        let top = v.eigenvalues().last().copied().unwrap();
        assert!(
            ev[0] > -1e-10 * top,
            "{name}: C_voigt - C_exact has eigenvalue {:e}",
            ev[0]
        );
        let r = a.network.as_ref().unwrap();
        assert!(
            r.residuals.iter().all(|x| *x < 1e-10),
            "{name}: residuals {:?}",
            r.residuals
        );
        println!(
            "{name}: network E {:.5e} G {:.5e} (Voigt G {:.5e}); {} DOFs solved; {}",
            a.estimates[1].moduli.youngs,
            a.estimates[1].moduli.shear,
            a.estimates[0].moduli.shear,
            r.dof_solved,
            r.solver
        );
    }
}

#[test]
fn direct_and_cg_agree_on_a_fixture_with_rattlers_and_with_ks_zero() {
    use granmod::estimate::network::Solver;
    let path = fixture("lmp_hooke_history");
    let (_, p, c) = load(&path);
    for ratio in [0.2857142857142857, 0.0] {
        let mut moduli = Vec::new();
        let tol = 1e-9;
        for solver in [
            Solver::Direct,
            Solver::Cg {
                tol,
                max_iter: 200_000,
                precond: Default::default(),
            },
        ] {
            let mut o = options(ratio);
            o.estimates = Estimates {
                voigt: false,
                ..voigt_and_network()
            };
            o.network = solver;
            let a = analyze(&p, &c, &o).unwrap();
            assert!(a.coordination.rattlers > 0, "the fixture has rattlers");
            moduli.push((a.estimates[0].stiffness.clone(), a.network.clone().unwrap()));
        }
        // Errors are judged against the Voigt stiffness (FIELD-NOTES): with ks = 0 this
        // hypostatic network (z ≈ 4.3 < 6) is floppy and its own moduli are zero to rounding.
        let kn = vec![1e5; c.len()];
        let ks = vec![1e5 * ratio; c.len()];
        let lv = granmod::volume::volumes(&p, Default::default())
            .unwrap()
            .local;
        let net = granmod::estimate::FrameView {
            dim: p.dim(),
            volume: p.cell.volume(),
            n_particles: p.len(),
            contacts: &c.list,
            kn: &kn,
            ks: &ks,
            local_volume: &lv,
        };
        let scale = granmod::estimate::voigt::voigt(&net).stiffness.vd.norm_l2();
        let d = (&moduli[0].0.vd - &moduli[1].0.vd).norm_l2() / scale;
        // The energy error of CG is quadratic in its residual; 1e3·tol is a loose bound.
        assert!(
            d < 1e3 * tol,
            "ks/kn = {ratio}: direct and CG differ by {d:e} ({:?})",
            moduli[1].1.iterations
        );
    }
}

#[test]
fn prestress_brings_the_frictionless_shear_modulus_to_the_near_jamming_law() {
    // Frictionless packings near jamming: G ≈ G_Voigt (1 - 6/z) (Zaccone & Scossa-Romano 2011,
    // FIELD-NOTES.md), with z over the particles that carry load. The geometric stiffness of
    // the contact forces is what makes the network meet it; the law is approximate, hence 15%.
    let path = fixture("frictionless");
    let (_, p, c) = load(&path);
    let mut o = options(0.0);
    o.estimates = voigt_and_network();
    let plain = analyze(&p, &c, &o).unwrap();
    o.effects.prestress = true;
    let pre = analyze(&p, &c, &o).unwrap();
    let z = pre.coordination.mean_without_rattlers;
    let g_law = pre.estimates[0].moduli.shear * (1.0 - 6.0 / z);
    let (g0, g1) = (
        plain.estimates[1].moduli.shear,
        pre.estimates[1].moduli.shear,
    );
    println!(
        "frictionless: G network {g0:.4e} without prestress, {g1:.4e} with; G_V (1 - 6/z) = {g_law:.4e} (z = {z:.4})"
    );
    assert!(
        ((g1 - g_law) / g_law).abs() < 0.15,
        "with prestress G = {g1:e}, law {g_law:e}"
    );
    assert!(g0 > 1.5 * g1, "prestress matters here: {g0:e} vs {g1:e}");
}

#[test]
fn finite_results_from_tiny_to_huge_stiffness_ratios() {
    let path = fixture("lmp_hooke_history");
    let (_, p, c) = load(&path);
    let mut last_e = f64::INFINITY;
    for ratio in [1e3, 10.0, 1.0, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 0.0] {
        let a = analyze(&p, &c, &options(ratio)).unwrap();
        for e in &a.estimates {
            let m = e.moduli;
            for v in [m.bulk, m.shear, m.youngs, m.poisson, e.anisotropy] {
                assert!(
                    v.is_finite(),
                    "ks/kn = {ratio}: {} has a non-finite modulus: {m:?}",
                    e.kind
                );
            }
            assert!(
                e.raw.components().iter().all(|x| x.is_finite()),
                "ks/kn = {ratio}: {}",
                e.kind
            );
        }
        let bf = a
            .estimates
            .iter()
            .find(|e| e.kind == EstimateKind::BestFit)
            .unwrap()
            .moduli;
        // Best fit: E falls with Ks and tends to 0, ν tends to 1/2.
        assert!(
            bf.youngs <= last_e * (1.0 + 1e-12),
            "ks/kn = {ratio}: E rose"
        );
        last_e = bf.youngs;
        if ratio <= 1e-8 {
            assert!(
                (bf.poisson - 0.5).abs() < 1e-4,
                "ks/kn = {ratio}: nu = {}",
                bf.poisson
            );
            assert!(bf.youngs < 1e-4 * 1e5, "ks/kn = {ratio}: E = {}", bf.youngs);
        }
        if ratio > 1.0 {
            // Ks > Kn: ν of best fit is negative, as eqn 44 says.
            assert!(bf.poisson < 0.0, "ks/kn = {ratio}: nu = {}", bf.poisson);
        }
    }
}
