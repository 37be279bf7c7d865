//! `granmod cost` on the small 2D fixture: every estimate and CG tolerance gets a time and an
//! error against the exact response; the errors behave as they must.

use granmod::app::cost::{CostOptions, ExactBy, Reference, cost};
use granmod::contact::law::Tangential;
use granmod::contact::{ContactLaw, DetectOptions, detect};
use granmod::estimate::network::Preconditioner;
use granmod::io::{FrameSelection, ReadOptions, read_packing};

/// The cost rows of the disk fixture with the deck's law, for these CG tolerances and subset
/// sizes.
fn disk_cost(tolerances: Vec<f64>, group_counts: Vec<usize>) -> Vec<granmod::app::cost::CostRow> {
    disk_cost_by(tolerances, group_counts, ExactBy::Direct)
}

/// [`disk_cost`] with the exact response computed by `exact_by`.
fn disk_cost_by(
    tolerances: Vec<f64>,
    group_counts: Vec<usize>,
    exact_by: ExactBy,
) -> Vec<granmod::app::cost::CostRow> {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/lmp_2d_disks/packing.dump");
    let p = read_packing(&path, FrameSelection::Last, &ReadOptions::default()).unwrap();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let opts = CostOptions {
        law: ContactLaw::Linear {
            kn: 1e5,
            ks: Tangential::Ratio(0.2857142857142857),
        },
        tolerances,
        preconditioners: vec![Preconditioner::BlockJacobi, Preconditioner::TwoLevel],
        group_counts,
        seed: 3,
        exact_by,
    };
    cost(&p, &c, &opts).unwrap()
}

#[test]
fn cost_table_on_the_disk_fixture() {
    let rows = disk_cost(vec![1e-2, 1e-4, 1e-6, 1e-8, 1e-10], vec![10, 100, 700]);
    let row = |m: &str| {
        rows.iter()
            .find(|r| r.method == m)
            .unwrap_or_else(|| panic!("no row {m}"))
    };
    assert!(
        rows.iter()
            .all(|r| r.seconds >= 0.0 && r.seconds.is_finite())
    );
    // The reference itself has no error; Voigt is an upper bound.
    assert_eq!(
        (
            row("network direct").error_bulk,
            row("network direct").error_shear
        ),
        (0.0, 0.0)
    );
    assert!(row("voigt").error_bulk > 0.0 && row("voigt").error_shear > 0.0);
    // CG's modulus error is quadratic in its residual (energy norm): tight tolerances are
    // exact to rounding, loose ones are not, and the error does not grow as the tolerance shrinks.
    let err = |t: &str| {
        let r = row(&format!("network cg tol {t}"));
        r.error_bulk.abs().max(r.error_shear.abs())
    };
    assert!(err("1e-10") < 1e-10, "{}", err("1e-10"));
    // The two-level preconditioner's rows meet the same bounds.
    let err2 = |t: &str| {
        let r = row(&format!("network cg two-level tol {t}"));
        r.error_bulk.abs().max(r.error_shear.abs())
    };
    assert!(err2("1e-10") < 1e-10, "{}", err2("1e-10"));
    assert!(err2("1e-8") < 1e-8);
    assert!(err2("1e-2") > err2("1e-8"));
    assert!(err("1e-8") < 1e-8);
    assert!(err("1e-2") > err("1e-6"));
    assert!(err("1e-6") >= err("1e-10") * 0.99 || err("1e-6") < 1e-12);
    // Subsets of particle groups are measured against the full piece-wise estimate.
    for m in [10, 100, 700] {
        assert_eq!(
            row(&format!("piecewise {m} groups")).reference,
            Reference::Piecewise
        );
    }
    let text = granmod::app::cost::table(&rows);
    assert_eq!(text.lines().count(), rows.len() + 1);
    assert_eq!(
        granmod::app::cost::csv(&rows).lines().count(),
        rows.len() + 1
    );
}

/// The cost charts: time against error holds every row measured against the exact response,
/// at its own time and error; the groups chart one point per subset size.
#[test]
fn cost_charts_hold_every_row() {
    let rows = disk_cost(vec![1e-2, 1e-6, 1e-10], vec![10, 100]);
    let [time_error, groups] = granmod::app::cost::charts(&rows);
    let points: usize = time_error
        .series
        .iter()
        .filter(|s| !s.name.ends_with("(tol 1e-2 ... 1e-10)"))
        .map(|s| s.points.len())
        .sum();
    assert_eq!(
        points,
        rows.iter()
            .filter(|r| r.reference == Reference::Exact)
            .count()
    );
    let voigt = rows.iter().find(|r| r.method == "voigt").unwrap();
    let s = time_error
        .series
        .iter()
        .find(|s| s.name == "voigt")
        .unwrap();
    assert_eq!(
        s.points,
        vec![(
            voigt.seconds,
            voigt.error_bulk.abs().max(voigt.error_shear.abs())
        )]
    );
    assert_eq!(groups.series[0].points.len(), 2);
    let svg = granmod::app::chart::to_svg(&time_error).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let texts: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(str::trim))
        .collect();
    for name in [
        "voigt",
        "best_fit",
        "network direct",
        "network, CG block Jacobi, points",
        "network, CG two-level, points",
    ] {
        assert!(texts.contains(&name), "{name} not in {texts:?}");
    }
}

/// Beyond the direct solve's limit the exact response is CG to 1e-12: on the disk fixture, where
/// both run, every row's error against it is its error against the direct solve, to far below
/// the errors the table compares (the two references differ by the CG's own error).
#[test]
fn the_tight_cg_reference_gives_the_direct_references_errors() {
    let tolerances = vec![1e-2, 1e-6];
    let direct = disk_cost_by(tolerances.clone(), vec![], ExactBy::Direct);
    let cg = disk_cost_by(tolerances, vec![], ExactBy::TightCg);
    assert_eq!(direct.len(), cg.len());
    let reference = |rows: &[granmod::app::cost::CostRow]| rows.last().unwrap().moduli;
    let (d, c) = (reference(&direct), reference(&cg));
    assert!((c.bulk - d.bulk).abs() < 1e-9 * d.bulk, "{c:?} vs {d:?}");
    assert!((c.shear - d.shear).abs() < 1e-9 * d.shear, "{c:?} vs {d:?}");
    assert_eq!(cg.last().unwrap().method, "network reference cg tol 1e-12");
    for (a, b) in direct.iter().zip(&cg) {
        assert_eq!(b.reference, Reference::Exact);
        assert!(
            (a.error_bulk - b.error_bulk).abs() < 1e-8,
            "{}: {a:?} vs {b:?}",
            a.method
        );
        assert!(
            (a.error_shear - b.error_shear).abs() < 1e-8,
            "{}: {a:?} vs {b:?}",
            a.method
        );
    }
}
