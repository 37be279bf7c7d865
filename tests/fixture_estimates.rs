//! The estimates on every engine-made fixture: the Voigt identity (eqn 42/43 with
//! `r² = mean |l|²/4`) to 1e-12, best fit against eqn 44/45 within a tolerance derived from
//! the fixture's own fabric anisotropy, Voigt above best fit in the energy sense, the ordering
//! of Voigt and piece-wise reported, and finite results for `Ks/Kn` from 1e-12 to 1e3.

use granmod::analysis::{AnalysisOptions, EstimateSet, analyze};
use granmod::contact::law::Tangential;
use granmod::contact::{ContactLaw, DetectOptions, detect};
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

fn options(ratio: f64) -> AnalysisOptions {
    AnalysisOptions {
        law: ContactLaw::Linear {
            kn: 1e5,
            ks: Tangential::Ratio(ratio),
        },
        estimates: EstimateSet {
            voigt: true,
            best_fit: true,
            piecewise: true,
            piecewise_energy: true,
            network: Some(false),
        },
        local_policy: Default::default(),
        volume: Default::default(),
        remove_rattlers: false,
        network: Default::default(),
    }
}

#[test]
fn estimates_on_every_fixture() {
    for path in fixtures() {
        let name = path
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .to_string();
        let p = read_packing(&path, FrameSelection::Last, &ReadOptions::default()).unwrap();
        let c = detect(&p, &DetectOptions::default()).unwrap();
        let a = analyze(&p, &c, &options(0.4)).unwrap();
        let get = |n: &str| a.estimates.iter().find(|e| e.name == n).unwrap();
        let cf = |n: &str| &a.closed_forms.iter().find(|(k, _)| k == n).unwrap().1;
        // The Voigt identity.
        let v = cf("voigt");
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
        let b = cf("best_fit");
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
        let (cv, cb) = (&get("voigt").stiffness, &get("best_fit").stiffness);
        let ev = cv.minus(cb).eigenvalues();
        let top = cv.eigenvalues().last().copied().unwrap();
        assert!(
            ev[0] > -1e-12 * top,
            "{name}: C_voigt - C_best_fit has eigenvalue {:e}",
            ev[0]
        );
        // The ordering of Voigt and piece-wise, reported.
        let pw = get("piecewise");
        let evp = cv.minus(&pw.stiffness).eigenvalues();
        println!(
            "{name}: E voigt {:.5e}, best fit {:.5e}, piecewise {:.5e}; min eig(C_V - C_PW)/max eig(C_V) = {:.3e}; best-fit deviation {:.2e} (tolerance {tol:.2e})",
            get("voigt").moduli.youngs,
            get("best_fit").moduli.youngs,
            pw.moduli.youngs,
            evp[0] / top,
            b.deviation_youngs
        );
    }
}

#[test]
fn finite_results_from_tiny_to_huge_stiffness_ratios() {
    let path = fixtures()
        .into_iter()
        .find(|p| p.to_string_lossy().contains("lmp_hooke_history"))
        .unwrap();
    let p = read_packing(&path, FrameSelection::Last, &ReadOptions::default()).unwrap();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let mut last_e = f64::INFINITY;
    for ratio in [1e3, 10.0, 1.0, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 0.0] {
        let a = analyze(&p, &c, &options(ratio)).unwrap();
        for e in &a.estimates {
            let m = e.moduli;
            for v in [m.bulk, m.shear, m.youngs, m.poisson, e.anisotropy] {
                assert!(
                    v.is_finite(),
                    "ks/kn = {ratio}: {} has a non-finite modulus: {m:?}",
                    e.name
                );
            }
            assert!(
                e.raw.components().iter().all(|x| x.is_finite()),
                "ks/kn = {ratio}: {}",
                e.name
            );
        }
        let bf = a
            .estimates
            .iter()
            .find(|e| e.name == "best_fit")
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
