//! The paper's claims on generated data (Sec. 7.1, Figs 5-6), and the figure writer:
//! - hexagonal `N^a = 6` disk groups give piece-wise = best fit = eqn 45, to rounding, and the
//!   same `E` as the piece-wise estimate of a triangular-lattice packing through the packing
//!   path (an independent check of the groups' volume bookkeeping);
//! - the random groups obey their construction (touching, non-overlapping, isotropic);
//! - `E` falls with `N^a` at fixed `Ks/Kn` beyond the spread between independent sets, and so
//!   does the piece-wise over best-fit ratio (the local-fabric effect the paper names);
//! - on the DEM fixtures Voigt is above the exact network response and the piece-wise estimate
//!   below it, as tensors (for every strain), at every `Ks/Kn` tried;
//! - `granmod paper` writes SVGs that parse as XML and name their series, with CSVs that hold
//!   the plotted points.

mod common;

use granmod::EstimateKind;
use granmod::app::chart::{Chart, Legend, Series, Style, to_csv, to_svg};
use granmod::app::paper::fixtures::{Fixture, sweep};
use granmod::cell::{Cell, Dim};
use granmod::closed_form::{self, ClosedFormInput};
use granmod::contact::{DetectOptions, detect};
use granmod::estimate::fabric;
use granmod::groups::{GroupOptions, GroupSet, random_groups};
use granmod::packing::Packing;
use std::path::Path;

fn set(dim: Dim, n: usize, e: f64, seed: u64, groups: usize) -> GroupSet {
    random_groups(&GroupOptions::new(dim, n, 0.5, e, seed), groups).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn hexagonal_groups_give_piecewise_equal_to_best_fit_and_eqn_45() {
    let s = set(Dim::Two, 6, 0.25, 7, 300);
    // Six equal disks around one: every gap is exactly 60°.
    for g in &s.groups {
        for k in 0..6 {
            let (a, b) = (g[k], g[(k + 1) % 6]);
            assert!((a[0] * b[0] + a[1] * b[1] - 0.5).abs() < 1e-12, "{g:?}");
        }
    }
    for ratio in [1e-3, 0.05, 0.3, 1.0] {
        let e = s.estimates(1e5, ratio * 1e5, Default::default()).unwrap();
        let (pw, bf) = (e.piecewise.moduli, e.best_fit.moduli);
        assert!(rel(pw.youngs, bf.youngs) < 1e-12, "{ratio}: {pw:?} {bf:?}");
        assert!((pw.poisson - bf.poisson).abs() < 1e-12, "{ratio}");
        // The whole tensor, not only its isotropic part.
        let d = e.piecewise.stiffness.minus(&e.best_fit.stiffness);
        let top = e.best_fit.stiffness.eigenvalues().last().copied().unwrap();
        for v in d.eigenvalues() {
            assert!(v.abs() < 1e-12 * top, "{ratio}: {v}");
        }
        // The hexagon's moments are isotropic to 4th order: eqns 43 and 45 hold exactly.
        let x = ClosedFormInput {
            n_contacts: s.packing_contacts(),
            volume: s.volume(),
            kn: 1e5,
            ks: ratio * 1e5,
            r: 0.5,
        };
        let cf = closed_form::best_fit(Dim::Two, x);
        assert!(rel(pw.youngs, cf.youngs) < 1e-12, "{ratio}");
        assert!(rel(pw.bulk, cf.bulk) < 1e-12, "{ratio}");
        let cv = closed_form::voigt(Dim::Two, x);
        assert!(rel(e.voigt.moduli.youngs, cv.youngs) < 1e-12, "{ratio}");
        assert_eq!(e.centres.regular, 300);
    }
}

/// A periodic triangular lattice of unit disks, `nx` by `ny` (even) rows.
fn triangular_lattice(nx: usize, ny: usize) -> Packing {
    let h = 3f64.sqrt() / 2.0;
    let mut pos = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let shift = if j % 2 == 1 { 0.5 } else { 0.0 };
            pos.push([i as f64 + shift + 0.25, j as f64 * h + 0.1, 0.0]);
        }
    }
    let cell = Cell::orthogonal(
        [0.0, 0.0, -0.5],
        [nx as f64, ny as f64 * h, 0.5],
        [true; 3],
        Dim::Two,
    );
    let n = pos.len();
    Packing::new(cell, pos, vec![0.5; n])
}

#[test]
fn groups_agree_with_the_packing_path_on_a_triangular_lattice() {
    let p = triangular_lattice(12, 10);
    let c = detect(&p, &DetectOptions { tolerance: 1e-9 }).unwrap();
    assert_eq!(c.len(), 3 * p.len(), "six contacts per disk");
    let vols = granmod::volume::volumes(&p, Default::default()).unwrap();
    let s = set(Dim::Two, 6, vols.void_ratio, 3, 50);
    for ratio in [0.01, 0.4] {
        let opts = common::linear_options(
            ratio,
            granmod::config::Estimates::only(&[
                EstimateKind::Voigt,
                EstimateKind::BestFit,
                EstimateKind::Piecewise,
            ]),
        );
        let a = granmod::analysis::analyze(&p, &c, &opts).unwrap();
        let g = s.estimates(1e5, ratio * 1e5, Default::default()).unwrap();
        for (name, from_groups) in [
            (EstimateKind::Voigt, &g.voigt),
            (EstimateKind::BestFit, &g.best_fit),
            (EstimateKind::Piecewise, &g.piecewise),
        ] {
            let from_packing = common::get(&a, name);
            // Contacts of the lattice are at 1 ± 1e-16: agreement to a few 1e-15.
            assert!(
                rel(from_groups.moduli.youngs, from_packing.moduli.youngs) < 1e-12,
                "{name} at {ratio}: groups {:?} packing {:?}",
                from_groups.moduli,
                from_packing.moduli
            );
            assert!(rel(from_groups.moduli.bulk, from_packing.moduli.bulk) < 1e-12);
        }
    }
}

#[test]
fn random_groups_touch_without_overlap_and_are_isotropic() {
    for (dim, ns) in [(Dim::Two, 2..=6), (Dim::Three, 3..=12)] {
        for n in ns {
            let s = random_groups(
                &GroupOptions {
                    sweeps: 200,
                    ..GroupOptions::new(dim, n, 0.5, 0.5, 11)
                },
                400,
            )
            .unwrap();
            for g in &s.groups {
                assert_eq!(g.len(), n);
                for (j, a) in g.iter().enumerate() {
                    let len = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                    assert!((len - 1.0).abs() < 1e-12);
                    if dim == Dim::Two {
                        assert_eq!(a[2], 0.0);
                    }
                    for b in &g[j + 1..] {
                        let c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                        assert!(c <= 0.5 + 1e-12, "{dim:?} N^a={n}: overlap, cos {c}");
                    }
                }
            }
            // The overall fabric of 400 random groups is isotropic to sampling error: the
            // eigenvalues of F differ by a few 1/sqrt(400 N^a).
            let contacts = s.contacts();
            let k = vec![1.0; contacts.len()];
            let lv = vec![s.local_volume(); s.centres().len()];
            let net = granmod::estimate::FrameView {
                dim,
                volume: 2.0 * s.volume(),
                n_particles: lv.len(),
                contacts: &contacts,
                kn: &k,
                ks: &k,
                local_volume: &lv,
            };
            let f = fabric::global(&net).unwrap();
            let ev = &f.eigenvalues[..dim.n()];
            let spread = (ev[dim.n() - 1] - ev[0]) / ev[0];
            let bound = 8.0 / ((400 * n) as f64).sqrt();
            assert!(spread < bound, "{dim:?} N^a={n}: {ev:?}");
        }
    }
}

#[test]
fn group_generation_rejects_impossible_groups() {
    for (dim, n) in [
        (Dim::Two, 7),
        (Dim::Three, 13),
        (Dim::Three, 2),
        (Dim::Two, 1),
    ] {
        let err = random_groups(&GroupOptions::new(dim, n, 0.5, 0.5, 1), 10).unwrap_err();
        assert!(err.to_string().contains("neighbours"), "{err}");
    }
    assert!(random_groups(&GroupOptions::new(Dim::Two, 4, 0.5, -0.1, 1), 10).is_err());
    assert!(random_groups(&GroupOptions::new(Dim::Two, 4, 0.5, 0.5, 1), 0).is_err());
}

/// Mean and standard error over independent sets of the piece-wise `E` and of the piece-wise
/// over best-fit ratio.
fn replicate(dim: Dim, n: usize, ratio: f64, sets: u64, groups: usize) -> [(f64, f64); 2] {
    let (mut e, mut r) = (Vec::new(), Vec::new());
    for seed in 100..100 + sets {
        let est = set(dim, n, 0.5, seed, groups)
            .estimates(1.0, ratio, Default::default())
            .unwrap();
        e.push(est.piecewise.moduli.youngs);
        r.push(est.piecewise.moduli.youngs / est.best_fit.moduli.youngs);
    }
    let stats = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
        (m, (var / v.len() as f64).sqrt())
    };
    [stats(&e), stats(&r)]
}

/// `a` is below `b` by more than four combined standard errors.
fn clearly_below(a: (f64, f64), b: (f64, f64)) -> bool {
    b.0 - a.0 > 4.0 * (a.1 * a.1 + b.1 * b.1).sqrt()
}

#[test]
fn piecewise_modulus_falls_with_coordination_in_2d() {
    for ratio in [0.01, 0.3] {
        let rows: Vec<_> = (3..=6)
            .map(|n| replicate(Dim::Two, n, ratio, 8, 400))
            .collect();
        for w in rows.windows(2) {
            assert!(clearly_below(w[0][0], w[1][0]), "E at {ratio}: {w:?}");
            assert!(
                clearly_below(w[0][1], w[1][1]),
                "E_pw/E_bf at {ratio}: {w:?}"
            );
        }
        // Below the best fit for every random N^a < 6.
        for r in &rows[..3] {
            assert!(clearly_below(r[1], (1.0, 0.0)), "{r:?}");
        }
    }
}

#[test]
fn piecewise_modulus_falls_with_coordination_in_3d() {
    // N^a = 4..9: the ratio rises monotonically there. Near the kissing limit it does not
    // (docs/paper.md: N^a = 11 keeps one icosahedral hole and is less isotropic than 10).
    let rows: Vec<_> = (4..=9)
        .map(|n| replicate(Dim::Three, n, 0.1, 4, 150))
        .collect();
    for w in rows.windows(2) {
        assert!(clearly_below(w[0][0], w[1][0]), "E: {w:?}");
        assert!(clearly_below(w[0][1], w[1][1]), "E_pw/E_bf: {w:?}");
    }
}

fn fixture(name: &str) -> Fixture {
    Fixture::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fixtures")
            .join(name),
    )
    .unwrap()
}

#[test]
fn voigt_above_network_above_piecewise_on_the_fixtures() {
    for name in ["lmp_2d_disks", "lmp_hooke_history"] {
        let fx = fixture(name);
        let rows = sweep(&fx, &[1e-3, 0.1, 1.0]).unwrap();
        for r in &rows {
            // As tensors: C_voigt - C_network and C_network - C_piecewise are positive
            // definite (smallest eigenvalue relative to the largest of C_voigt).
            assert!(r.voigt_minus_network > 1e-3, "{name} {}: {r:?}", r.ratio);
            assert!(
                r.network_minus_piecewise > 1e-4,
                "{name} {}: {r:?}",
                r.ratio
            );
            assert!(r.voigt.youngs > r.network.youngs && r.network.youngs > r.piecewise.youngs);
        }
        // Figs 1-4 put these points on the closed forms: for Voigt an identity with
        // r² = mean |l|²/4 (the normalization the figures use).
        let r = fx.rms_half_branch();
        for w in &rows {
            let x = ClosedFormInput {
                n_contacts: fx.contacts.len() as f64,
                volume: fx.packing.cell.volume(),
                kn: granmod::app::paper::fixtures::KN,
                ks: w.ratio * granmod::app::paper::fixtures::KN,
                r,
            };
            let cf = closed_form::voigt(fx.dim(), x);
            assert!(rel(w.voigt.youngs, cf.youngs) < 1e-12, "{name} {}", w.ratio);
        }
        // The best fit is no bound: at Ks = Kn it equals Voigt for an isotropic fabric
        // (eqns 42-45 coincide), so it lies above the network there.
        let last = rows.last().unwrap();
        assert!(
            rel(last.best_fit.youngs, last.voigt.youngs) < 1e-2,
            "{name}"
        );
        assert!(last.best_fit.youngs > 1.5 * last.network.youngs, "{name}");
    }
}

/// The paper calls the piece-wise estimate a lower bound (Sec. 5.3, conclusion 3). On the
/// dense frictionless fixture (z = 6.5) it is not one at Ks = Kn: its shear modulus lies above
/// the exact response, so `C_network - C_piecewise` has a negative eigenvalue. At Ks/Kn = 0.1
/// the ordering holds.
#[test]
fn piecewise_is_not_a_lower_bound_on_the_dense_fixture_at_equal_stiffness() {
    let fx = fixture("lmp_hooke_frictionless");
    let rows = sweep(&fx, &[0.1, 1.0]).unwrap();
    assert!(rows[0].network_minus_piecewise > 1e-2, "{:?}", rows[0]);
    assert!(rows[1].network_minus_piecewise < -1e-2, "{:?}", rows[1]);
    assert!(
        rows[1].piecewise.shear > 1.02 * rows[1].network.shear,
        "{:?}",
        rows[1]
    );
    // Its Young's modulus alone still lies below: the violation is in shear only.
    assert!(rows[1].piecewise.youngs < rows[1].network.youngs);
    assert!(rows[1].voigt_minus_network > 1e-2);
}

#[test]
fn charts_render_and_their_csv_reads_back() {
    let chart = Chart {
        title: "t & <u>".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        x_log: true,
        y_log: true,
        series: vec![
            Series::new(
                "a,b",
                vec![(0.1, 1.0), (1.0, 10.0), (0.0, 5.0)],
                Style::Line,
            ),
            Series::new("m", vec![(0.5, 2.0), (2.0, -1.0)], Style::Markers),
            Series::new("bars", vec![(0.3, 3.0)], Style::Bars { width: 0.1 }),
        ],
        legend: Legend::UpperLeft,
    };
    let svg = to_svg(&chart).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
    for name in ["a,b", "m", "bars", "t & <u>"] {
        assert!(texts.iter().any(|t| t.contains(name)), "{name}: {texts:?}");
    }
    // CSV: every point, including those a log axis cannot draw, bit for bit.
    let csv = to_csv(&chart);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "series,x,y");
    assert_eq!(lines.len(), 1 + 6);
    assert_eq!(lines[1], "\"a,b\",1e-1,1e0");
    let last: Vec<&str> = lines[5].split(',').collect();
    assert_eq!(last[0], "m");
    assert_eq!(last[2].parse::<f64>().unwrap(), -1.0);
    // Nothing drawable is an error, not an empty picture.
    let empty = Chart {
        series: vec![Series::new("z", vec![(-1.0, 1.0)], Style::Line)],
        ..chart
    };
    assert!(to_svg(&empty).is_err());
}

#[test]
fn paper_command_writes_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_granmod"))
        .args([
            "paper",
            "--groups",
            "30",
            "--ratios-per-decade",
            "1",
            "--out",
        ])
        .arg(dir.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let listed = String::from_utf8_lossy(&out.stdout);
    let expect: [(&str, &[&str]); 7] = [
        (
            "fig1_spheres_E",
            &[
                "Voigt, eqn 42",
                "best fit, eqn 44",
                "Voigt on lmp_hooke_history",
            ],
        ),
        ("fig2_spheres_nu", &["Voigt, eqn 42", "best fit, eqn 44"]),
        (
            "fig3_disks_E",
            &[
                "Voigt, eqn 43",
                "best fit, eqn 45",
                "best fit on lmp_2d_disks",
            ],
        ),
        ("fig4_disks_nu", &["Voigt, eqn 43", "best fit, eqn 45"]),
        (
            "fig5_disks_groups_E",
            &[
                "piece-wise N^a=3",
                "piece-wise N^a=4",
                "piece-wise N^a=5",
                "piece-wise N^a=6",
            ],
        ),
        (
            "fig5_spheres_groups_E",
            &["piece-wise N^a=4", "piece-wise N^a=12", "Voigt N^a=12"],
        ),
        (
            "fig6_disks_fixture",
            &["Voigt", "network (exact)", "piece-wise", "best fit"],
        ),
    ];
    for (name, series) in expect {
        let svg_path = dir.path().join(format!("{name}.svg"));
        assert!(
            listed.contains(&*svg_path.to_string_lossy()),
            "{name} not listed"
        );
        let svg = std::fs::read_to_string(&svg_path).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
        let csv = std::fs::read_to_string(dir.path().join(format!("{name}.csv"))).unwrap();
        for s in series {
            assert!(
                texts.iter().any(|t| t.trim() == *s),
                "{name}: no legend `{s}`"
            );
            // 4 ratios per swept series (1e-3..1 at one per decade), 61 per closed form.
            let quoted = if s.contains(',') {
                format!("\"{s}\"")
            } else {
                s.to_string()
            };
            let rows = csv
                .lines()
                .filter(|l| l.starts_with(&format!("{quoted},")))
                .count();
            assert!(rows == 4 || rows == 61, "{name} `{s}`: {rows} rows");
        }
    }
    for name in [
        "fig6_spheres_fixture",
        "fig6_spheres_dense_fixture",
        "fig5b_disks_groups_relative",
    ] {
        assert!(dir.path().join(format!("{name}.svg")).exists(), "{name}");
    }
    let table = std::fs::read_to_string(dir.path().join("fig5_disks_table.csv")).unwrap();
    // N^a = 6 disks: piece-wise equals best fit in the written table too.
    for line in table.lines().skip(1).filter(|l| l.starts_with("6,")) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(rel(v[4], v[3]) < 1e-12, "{line}");
    }
}
