//! The report's condition numbers and residuals: the global fabric, the local fabrics, every
//! estimate's inversion and the network solve, in the table and the JSON record, each checked
//! against a packing whose conditioning is known in closed form, with the warning notes above
//! their thresholds.

mod common;

use granmod::EstimateKind;
use granmod::analysis::{AnalysisResult, analyze};
use granmod::app::report::record::to_json;
use granmod::app::report::table::table;
use granmod::cell::{Cell, Dim};
use granmod::contact::{ContactLaw, DetectOptions, detect};
use granmod::packing::Packing;
use serde_json::json;

/// A square lattice (spacing 1) in the xy plane of a tall periodic cell, the particles lifted
/// by `eps` in z on alternate sites. Every contact is `(±1, 0, ±eps)` or `(0, ±1, ±eps)` and
/// the off-diagonal sums cancel, so the global fabric is `diag(N, N, 2N eps²) / V` and every
/// local fabric `diag(2, 2, 4 eps²) / (2 V^a)`: both have condition `1 / (2 eps²)`.
fn lifted_lattice(eps: f64) -> Packing {
    let n = 6;
    let cell = Cell::orthogonal([0.0; 3], [n as f64, n as f64, 10.0], [true; 3], Dim::Three);
    let mut pos = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let z = 5.0 + if (i + j) % 2 == 1 { eps } else { 0.0 };
            pos.push([i as f64 + 0.5, j as f64 + 0.5, z]);
        }
    }
    Packing::new(cell, pos, vec![0.5005; n * n])
}

fn run(p: &Packing) -> AnalysisResult {
    let c = detect(p, &DetectOptions::default()).unwrap();
    let o = common::linear_options(0.4, common::paper_estimates(true));
    analyze(p, &c, &o).unwrap()
}

#[test]
fn fabric_conditions_match_the_closed_form_and_warn_above_the_limit() {
    for (eps, warn) in [(1e-2, false), (1e-5, true)] {
        let a = run(&lifted_lattice(eps));
        assert_eq!(a.contacts, 72);
        let expect = 1.0 / (2.0 * eps * eps);
        let f = a.fabric.as_ref().unwrap();
        assert!(
            (f.condition / expect - 1.0).abs() < 1e-6,
            "eps {eps}: global condition {} vs {expect}",
            f.condition
        );
        // The residual of a sound inversion is rounding times the condition.
        assert!(f.residual < 1e-15 * expect, "{}", f.residual);
        let local = a.local_conditions.unwrap();
        assert_eq!(local.count, 36);
        let worst = if warn {
            local.max_finite
        } else {
            local.max_regular
        };
        assert!((local.median / expect - 1.0).abs() < 1e-6, "{local:?}");
        assert!((worst / expect - 1.0).abs() < 1e-6, "{local:?}");
        let noted = a
            .notes
            .iter()
            .any(|n| n.contains("global fabric is ill-conditioned"));
        assert_eq!(noted, warn, "eps {eps}: {:?}", a.notes);
        let counts = a.local.unwrap();
        assert_eq!(counts.ill_conditioned, if warn { 36 } else { 0 });
        // The table and the JSON record carry them.
        let t = table(&a, "test", "linear");
        assert!(t.contains(&format!("condition {:.3}", f.condition)), "{t}");
        assert!(
            t.contains(&format!("condition median {:.3e}", local.median)),
            "{t}"
        );
        let j = to_json(&a, json!(null), json!(null));
        assert_eq!(j["fabric"]["condition"].as_f64(), Some(f.condition));
        assert_eq!(
            j["local_fabrics"]["conditions"]["median"].as_f64(),
            Some(local.median)
        );
    }
}

#[test]
fn every_inversion_and_the_network_solve_report_condition_and_residual() {
    let l = common::edge_for(400, Dim::Three, 1.0);
    let p = common::random_packing(9, 400, Dim::Three, [l; 3], (0.55, 0.7));
    let a = run(&p);
    let t = table(&a, "test", "linear");
    // The estimate rows are columns: each name padded to the header's 17 characters, so
    // every row's moduli start under the header's.
    for e in &a.estimates {
        let row = t
            .lines()
            .find(|l| l.starts_with(&format!("{} ", e.kind.name())))
            .unwrap();
        assert_eq!(row[..17].trim_end(), e.kind.name(), "{t}");
        assert!(row[17..].starts_with(' '), "{t}");
    }
    let j = to_json(&a, json!(null), json!(null));
    for e in &a.estimates {
        let Some(r) = e.inversion else {
            // Stiffness estimates (Voigt, network) invert nothing.
            assert!(
                e.kind == EstimateKind::Voigt || e.kind == EstimateKind::Network,
                "{}",
                e.kind
            );
            continue;
        };
        assert!(
            r.condition.is_finite() && r.condition >= 1.0,
            "{}: {r:?}",
            e.kind
        );
        // A sound double-precision inverse: residual at most ~ condition × 1e-16.
        assert!(
            r.residual < 1e-14 * r.condition.max(1.0),
            "{}: {r:?}",
            e.kind
        );
        let rec = &j["estimates"][e.kind.name()]["inversion"];
        assert_eq!(rec["condition"].as_f64(), Some(r.condition));
        assert_eq!(rec["residual"].as_f64(), Some(r.residual));
        assert!(
            t.contains(&format!("{} condition {:.3e}", e.kind, r.condition)),
            "{t}"
        );
        // Independently: the stiffness times the flexibility is the identity on the strain space.
        let h = e.flexibility.as_ref().unwrap();
        let prod = &e.stiffness.vd * &h.vd;
        let m = prod.nrows();
        let err = (0..m)
            .flat_map(|i| (0..m).map(move |k| (i, k)))
            .map(|(i, k)| (prod[(i, k)] - if i == k { 1.0 } else { 0.0 }).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-12 * r.condition, "{}: C H - I = {err:e}", e.kind);
    }
    let net = a.network.as_ref().unwrap();
    assert_eq!(net.residuals.len(), 6, "one residual per basis strain");
    assert!(
        net.residuals.iter().all(|r| *r < 1e-8),
        "{:?}",
        net.residuals
    );
    assert!(t.contains("residual"), "{t}");
    assert_eq!(j["network"]["residuals"].as_array().unwrap().len(), 6);
    // The condition number of the factored network matrix is reported.
    let k = net.condition.unwrap();
    assert!(k.is_finite() && k > 1.0, "{k}");
    assert!(t.contains(&format!("condition ~{k:.2e}")), "{t}");
    assert_eq!(j["network"]["condition"].as_f64(), Some(k));
}

#[test]
fn the_network_condition_is_a_property_of_the_matrix_alone() {
    // A dense frictional packing (no floppy modes, no shift): multiplying every contact
    // stiffness by 1e3 multiplies K by 1e3 and leaves its condition number as it was.
    let l = common::edge_for(400, Dim::Three, 1.0);
    let p = common::random_packing(9, 400, Dim::Three, [l; 3], (0.7, 0.8));
    let a = run(&p);
    let net = a.network.as_ref().unwrap();
    assert_eq!(net.shift, 0.0, "{}", net.solver);
    let k = net.condition.unwrap();
    assert!(k.is_finite() && k > 1.0 && k < 1e12, "{k}");
    assert!(
        !a.notes.iter().any(|n| n.contains("ill-conditioned")),
        "{:?}",
        a.notes
    );
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let mut o = common::linear_options(0.4, common::paper_estimates(true));
    if let granmod::contact::ContactLaw::Linear { kn, .. } = &mut o.law {
        *kn *= 1e3;
    }
    let stiffer = analyze(&p, &c, &o).unwrap();
    let k2 = stiffer.network.unwrap().condition.unwrap();
    assert!((k2 / k - 1.0).abs() < 1e-9, "{k} vs {k2}");
}

/// A slightly compressed FCC crystal under Hertz-Mindlin in which one particle is made of a
/// material 1e13 times softer: its contacts are 1e13 times softer (the softer material
/// dominates `E*`), so the network matrix has a condition number of at least about that ratio,
/// with no floppy mode (no shift), and the report warns; with one material it does not.
#[test]
fn an_ill_conditioned_network_is_reported() {
    use granmod::contact::law::Material;
    let mut p = common::crystal(Dim::Three, 2);
    for r in &mut p.radii {
        *r *= 1.0 + 1e-4;
    }
    p.types[5] = 2;
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert_eq!(c.len(), 6 * p.len());
    let hard = Material {
        youngs_modulus: 1e7,
        poisson_ratio: 0.3,
    };
    for (soft, warned) in [(1e-6, true), (1e7, false)] {
        let mut o = common::linear_options(0.0, common::paper_estimates(true));
        o.law = ContactLaw::HertzMindlin {
            materials: vec![
                hard,
                Material {
                    youngs_modulus: soft,
                    ..hard
                },
            ],
        };
        let a = analyze(&p, &c, &o).unwrap();
        let n = a.network.as_ref().unwrap();
        assert_eq!(n.shift, 0.0);
        let k = n.condition.unwrap();
        let note = a
            .notes
            .iter()
            .any(|s| s.contains("the factored stiffness matrix is ill-conditioned"));
        assert_eq!(note, warned, "condition {k:e}: {:?}", a.notes);
        if warned {
            assert!(k > 1e12, "{k:e}");
        } else {
            assert!(k < 1e6, "{k:e}");
        }
        for e in &a.estimates {
            assert!(
                e.moduli.bulk.is_finite() && e.moduli.shear.is_finite(),
                "{}",
                e.kind
            );
        }
    }
}
