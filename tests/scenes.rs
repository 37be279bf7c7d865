//! Scenes and the planner: scenes round-trip, bad scenes give their line, every example scene
//! runs, and each effect's stage is skipped when the scene does not call for it, shown by
//! counting the work done (trees, periodic images, local fabrics, unknowns, prestress terms).

mod common;

use granmod::EstimateKind;
use granmod::ParseErrorKind;
use granmod::analysis::analyze;
use granmod::app::scene::Scene;
use granmod::app::scene::run::{RunOptions, RunResult, run};
use granmod::io::{DumpReader, FrameSelection, ReadOptions};
use granmod::plan::Stage;
use std::path::{Path, PathBuf};

fn scene(text: &str) -> Scene {
    match Scene::from_toml(text, Path::new("test.toml")) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

fn run_scene(s: &Scene) -> RunResult {
    match run(s, RunOptions::default()) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

const FRICTIONAL: &str = r#"
[input]
dump = "fixtures/lmp_hooke_history/packing.dump.gz"
[law]
kind = "linear"
kn = 1e5
ks = 28571.428571428572
"#;

fn with(extra: &str) -> Scene {
    scene(&format!("{FRICTIONAL}\n{extra}"))
}

fn example_scenes() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir("examples/scenes")
        .expect("examples/scenes")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn scenes_round_trip() {
    // Every example, and one with every key set.
    let full = r#"
[input]
dump = "a.dump"
frames = "every:3"
dim = 2
radius = 0.5
contacts = "c.dump"
contact_columns = "id1=2,id2=3"
contact_tol = 1e-9
[law]
kind = "hertz-mindlin"
materials = [{ youngs_modulus = 1e7, poisson_ratio = 0.3 }, { youngs_modulus = 2e7, poisson_ratio = 0.25 }]
[effects]
rotations = false
tangential = false
prestress = true
periodic = [true, false, true]
walls = "free"
[estimates]
voigt = false
best_fit = true
piecewise = false
piecewise_energy = true
network = "auto"
[network]
solver = "cg"
tol = 1e-7
max_iter = 500
precond = "two-level"
[policies]
local_fabric = "regularize:1e-3"
remove_rattlers = true
rattler_min = 3
volume = "convex-hull"
[output]
format = "quiet"
json = "o.json"
csv = "o.csv"
series = "s.json"
plots = "plots"
vtu = "p.vtu"
particles = "p.dump"
loading = "uniaxial"
progress = false
"#;
    let mut texts = vec![full.to_string()];
    for p in example_scenes() {
        texts.push(std::fs::read_to_string(p).unwrap());
    }
    assert!(texts.len() >= 5);
    for t in texts {
        let a = scene(&t);
        let printed = a.to_toml().unwrap();
        let b = scene(&printed);
        assert_eq!(a, b, "{printed}");
        assert_eq!(printed, b.to_toml().unwrap());
    }
}

#[test]
fn bad_scenes_name_their_line() {
    for (text, line, what) in [
        // Unknown key on line 6.
        (
            "[input]\ndump = \"a\"\n[law]\nkind = \"linear\"\nkn = 1.0\nkx = 2.0\n",
            6,
            "unknown field `kx`",
        ),
        // A string where a number belongs, line 5.
        (
            "[input]\ndump = \"a\"\n[law]\nkind = \"linear\"\nkn = \"stiff\"\n",
            5,
            "",
        ),
        // A wrong frame selection, line 3.
        (
            "[input]\ndump = \"a\"\nframes = \"sometimes\"\n[law]\nkind = \"linear\"\nkn = 1.0\nks = 1.0\n",
            3,
            "frame selection",
        ),
        // Unknown table, line 8.
        (
            "[input]\ndump = \"a\"\n[law]\nkind = \"linear\"\nkn = 1.0\nks = 1.0\n\n[physics]\ngravity = 1\n",
            8,
            "unknown field `physics`",
        ),
        // A switch that is neither a boolean nor "auto", line 8.
        (
            "[input]\ndump = \"a\"\n[law]\nkind = \"linear\"\nkn = 1.0\nks = 1.0\n[estimates]\nnetwork = \"maybe\"\n",
            8,
            "auto",
        ),
        // Not TOML at all, line 2.
        ("[input]\ndump = = \"a\"\n", 2, ""),
    ] {
        let e = Scene::from_toml(text, Path::new("bad.toml")).unwrap_err();
        assert!(
            matches!(e.parse_kind(), Some(ParseErrorKind::Scene { .. })),
            "{e}"
        );
        assert_eq!(e.line(), Some(line), "{e}");
        let msg = e.to_string();
        assert!(msg.starts_with(&format!("bad.toml:{line}:")), "{msg}");
        assert!(msg.contains(what), "{msg}");
    }
    // Valid TOML but an impossible combination: an error before any data is read.
    let e = Scene::from_toml(
        "[input]\ndump = \"a\"\n[law]\nkind = \"linear\"\nkn = 1.0\n",
        Path::new("bad.toml"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("ks"), "{e}");
    assert_eq!(e.line(), Some(3), "{e}");
}

/// Every example scene runs, with its output files redirected into a temporary directory.
#[test]
fn example_scenes_run() {
    let dir = tempfile::tempdir().unwrap();
    for path in example_scenes() {
        let mut s = Scene::read(&path).unwrap();
        let o = &mut s.output;
        for p in [
            &mut o.json,
            &mut o.csv,
            &mut o.series,
            &mut o.plots,
            &mut o.vtu,
            &mut o.particles,
        ]
        .into_iter()
        .flatten()
        {
            *p = dir.path().join(p.file_name().unwrap());
        }
        let r = run_scene(&s);
        let wrote = granmod::app::scene::outputs::write_files(&s, &r).unwrap();
        for w in &wrote {
            assert!(Path::new(w).exists(), "{}: {w}", path.display());
        }
        let text = granmod::app::scene::outputs::stdout_text(&s, &r).unwrap();
        assert!(
            text.is_empty() == (s.output.format == granmod::app::scene::Format::None),
            "{}",
            path.display()
        );
        // Finite moduli, non-negative to rounding (early trajectory frames are not yet
        // jammed: their network moduli are zero to about 1e-14 of Voigt).
        for row in &r.series {
            let scale = row.moduli[0].1.bulk.abs().max(1.0);
            for (name, m) in &row.moduli {
                assert!(
                    m.bulk.is_finite() && m.shear.is_finite() && m.bulk >= -1e-12 * scale,
                    "{}: {name} {m:?}",
                    path.display()
                );
            }
        }
    }
}

#[test]
fn voigt_only_builds_no_local_fabric() {
    let voigt = run_scene(&with(
        "[estimates]\nbest_fit = false\npiecewise = false\nnetwork = false\n",
    ));
    assert!(!voigt.plan.runs(Stage::LocalFabrics));
    assert!(!voigt.plan.runs(Stage::Network));
    assert_eq!(voigt.last.analysis.work.local_fabrics, 0);
    assert_eq!(voigt.last.analysis.work.network_dofs, 0);
    assert_eq!(voigt.last.analysis.estimates.len(), 1);
    let piecewise = run_scene(&with("[estimates]\nnetwork = false\n"));
    assert!(piecewise.plan.runs(Stage::LocalFabrics));
    assert_eq!(piecewise.last.analysis.work.local_fabrics, 2000);
}

#[test]
fn a_contact_dump_runs_no_search() {
    let listed = run_scene(&with("[estimates]\nnetwork = false\n"));
    assert!(listed.last.contact_work.trees > 0);
    let s = scene(&FRICTIONAL.replace(
        "[law]",
        "contacts = \"fixtures/lmp_hooke_history/contacts.dump.gz\"\n[law]",
    ));
    let r = run_scene(&s);
    assert!(!r.plan.runs(Stage::ContactSearch));
    assert!(r.plan.runs(Stage::ContactList));
    assert_eq!(r.last.contact_work.trees, 0);
    assert_eq!(r.last.contact_work.ghosts, 0);
    // The same contacts either way (fixtures.rs checks them pair by pair).
    assert_eq!(r.last.analysis.contacts, listed.last.analysis.contacts);
}

#[test]
fn a_network_without_rotations_has_d_unknowns_per_particle() {
    for (extra, per) in [
        ("", 6),
        ("[effects]\nrotations = false\n", 3),
        ("[effects]\ntangential = false\n", 3),
    ] {
        let r = run_scene(&with(&format!(
            "[estimates]\npiecewise = false\nnetwork = true\n{extra}"
        )));
        let plan = r.plan.network.unwrap();
        assert_eq!(plan.dof_per_particle, per, "{extra}");
        let w = r.last.analysis.work;
        assert_eq!(w.network_dof_per_particle, per, "{extra}");
        assert_eq!(w.network_dofs, per * 2000, "{extra}");
    }
    // In 2D: 2 translations, plus 1 rotation with friction.
    for (extra, per) in [("", 3), ("[effects]\nrotations = false\n", 2)] {
        let s = scene(&format!(
            "[input]\ndump = \"fixtures/lmp_2d_disks/packing.dump\"\n[law]\nkind = \"linear\"\nkn = 1e5\nks = 28571.428571428572\n[estimates]\npiecewise = false\nnetwork = true\n{extra}"
        ));
        let r = run_scene(&s);
        assert_eq!(r.plan.network.unwrap().dof_per_particle, per);
        assert_eq!(r.last.analysis.work.network_dof_per_particle, per);
    }
}

#[test]
fn a_non_periodic_scene_makes_no_periodic_images() {
    let periodic = run_scene(&with("[estimates]\npiecewise = false\nnetwork = false\n"));
    assert!(periodic.plan.periodic_images);
    assert!(periodic.last.contact_work.ghosts > 0);
    let open = run_scene(&with(
        "[estimates]\npiecewise = false\nnetwork = false\n[effects]\nperiodic = [false, false, false]\n",
    ));
    assert!(!open.plan.periodic_images);
    assert!(open.plan.runs(Stage::Periodicity));
    assert_eq!(open.last.contact_work.ghosts, 0);
    // Contacts across the faces are gone: fewer contacts than with the periodic images.
    assert!(open.last.analysis.contacts < periodic.last.analysis.contacts);
}

#[test]
fn prestress_and_walls_enter_only_when_called_for() {
    let base = "[estimates]\npiecewise = false\nnetwork = true\n";
    let plain = run_scene(&with(base));
    assert_eq!(plain.last.analysis.work.prestress_terms, 0);
    // Periodic box: no walls even though the scene's walls are affine.
    assert_eq!(plain.last.analysis.work.wall_particles, 0);
    assert!(!plain.plan.network.unwrap().walls);
    // Prestress on the frictionless fixture (a frictional packing under its own prestress is
    // unstable against rolling, which the solver reports as an error).
    let pre = run_scene(&scene(&format!(
        "{}{base}[effects]\nprestress = true\n",
        FRICTIONAL.replace("lmp_hooke_history", "lmp_hooke_frictionless")
    )));
    assert_eq!(
        pre.last.analysis.work.prestress_terms,
        pre.last.analysis.contacts
    );
    // A slab (z not periodic): the particles on the z faces are held on affine walls; with
    // free walls none are.
    let slab = run_scene(&with(&format!(
        "{base}[effects]\nperiodic = [true, true, false]\n"
    )));
    assert!(slab.plan.network.unwrap().walls);
    assert!(slab.last.analysis.work.wall_particles > 0);
    let free = run_scene(&with(&format!(
        "{base}[effects]\nperiodic = [true, true, false]\nwalls = \"free\"\n"
    )));
    assert_eq!(free.last.analysis.work.wall_particles, 0);
    // A free slab is softer than a walled one in every direction that involves z.
    let g = |r: &RunResult| {
        r.last
            .analysis
            .estimates
            .iter()
            .find(|e| e.kind == EstimateKind::Network)
            .unwrap()
            .moduli
            .bulk
    };
    assert!(g(&free) < g(&slab), "{} {}", g(&free), g(&slab));
}

/// The time series equals frame-by-frame single analyses of the same frames, bitwise.
#[test]
fn a_time_series_matches_single_frames() {
    let path = "fixtures/lmp_hooke_history/trajectory.dump.gz";
    let s = scene(&format!(
        "[input]\ndump = \"{path}\"\nframes = \"every:3\"\n[law]\nkind = \"linear\"\nkn = 1e5\nks = 28571.428571428572\n[estimates]\nnetwork = false\n"
    ));
    let r = run_scene(&s);
    let frames: Vec<usize> = r.series.iter().map(|row| row.frame).collect();
    assert_eq!(frames, vec![0, 3, 6, 9]);
    let opts = &s.config;
    for row in &r.series {
        let (_, p) = DumpReader::open(Path::new(path))
            .unwrap()
            .read_one(FrameSelection::Index(row.frame), &ReadOptions::default())
            .unwrap();
        assert_eq!(p.timestep, row.timestep);
        let c = granmod::contact::detect(&p, &Default::default()).unwrap();
        let a = analyze(&p, &c, opts).unwrap();
        assert_eq!(a.contacts, row.contacts);
        assert_eq!(a.volumes.void_ratio, row.void_ratio);
        for (e, (name, m)) in a.estimates.iter().zip(&row.moduli) {
            assert_eq!(&e.kind, name);
            assert_eq!(e.moduli, *m, "frame {}", row.frame);
        }
    }
    // One and two threads give the same series.
    let one = common::on_threads(1, || run_scene(&s).series);
    let two = common::on_threads(2, || run_scene(&s).series);
    assert_eq!(one, two);
    // CSV: a header and one line per frame, with the moduli columns of each estimate.
    let csv = granmod::app::report::series::csv(&r.series);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(lines[0].contains("voigt_E") && lines[0].contains("piecewise_nu"));
    let json = granmod::app::report::series::json(&r.series);
    assert_eq!(json["schema"], "granmod.series/1");
    assert_eq!(json["frames"].as_array().unwrap().len(), 4);
}

/// The plots are SVG documents holding their series (by legend name), and their CSVs hold the
/// plotted numbers: the packing's Voigt points lie on eqn 42 (an identity for uniform
/// stiffness with the rms half branch length), and each normal distribution integrates to 1.
#[test]
fn plots_hold_their_series() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(&format!(
        "[input]\ndump = \"fixtures/lmp_hooke_history/trajectory.dump.gz\"\nframes = \"every:5\"\n[law]\nkind = \"linear\"\nkn = 1e5\nks = 28571.428571428572\n[estimates]\npiecewise = false\n[output]\nplots = \"{}\"\n",
        dir.path().display()
    ));
    let r = run_scene(&s);
    let wrote = granmod::app::scene::outputs::write_files(&s, &r).unwrap();
    assert_eq!(wrote.len(), 8, "{wrote:?}");
    let texts = |name: &str| -> Vec<String> {
        let svg = std::fs::read_to_string(dir.path().join(format!("{name}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        doc.descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text().map(|t| t.trim().to_string()))
            .collect()
    };
    for (name, series) in [
        (
            "moduli_vs_ks_E",
            vec![
                "Voigt, closed form",
                "best fit, closed form",
                "Voigt, this packing",
                "best fit, this packing",
            ],
        ),
        ("moduli_series", vec!["voigt", "best_fit", "network"]),
        (
            "contact_normals",
            vec!["|n_x|", "|n_y|", "|n_z|", "isotropic"],
        ),
    ] {
        let t = texts(name);
        for s in series {
            assert!(t.iter().any(|x| x == s), "{name}: {s} not in {t:?}");
        }
    }
    let csv = |name: &str| -> Vec<(String, f64, f64)> {
        std::fs::read_to_string(dir.path().join(format!("{name}.csv")))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.rsplitn(3, ',').collect();
                (
                    f[2].trim_matches('"').to_string(),
                    f[1].parse().unwrap(),
                    f[0].parse().unwrap(),
                )
            })
            .collect()
    };
    // Voigt points on eqn 42.
    let c = &r.last.contacts;
    let rms =
        (c.list.iter().map(|k| k.length().powi(2) / 4.0).sum::<f64>() / c.len() as f64).sqrt();
    let points: Vec<_> = csv("moduli_vs_ks_E")
        .into_iter()
        .filter(|(s, _, _)| s == "Voigt, this packing")
        .collect();
    assert_eq!(
        points.len(),
        granmod::app::report::plots::SWEEP_RATIOS.len()
    );
    for (_, x, e) in points {
        let form = granmod::closed_form::voigt(
            granmod::Dim::Three,
            granmod::closed_form::ClosedFormInput {
                n_contacts: c.len() as f64,
                volume: r.last.analysis.volumes.total,
                kn: 1e5,
                ks: x * 1e5,
                r: rms,
            },
        );
        assert!(
            (e - form.youngs).abs() < 1e-10 * form.youngs,
            "{x}: {e} vs {}",
            form.youngs
        );
    }
    // Densities of |n_k| on [0, 1] integrate to 1.
    for axis in ["|n_x|", "|n_y|", "|n_z|"] {
        let pts: Vec<_> = csv("contact_normals")
            .into_iter()
            .filter(|(s, _, _)| s == axis)
            .collect();
        let bins = pts.len() as f64;
        let total: f64 = pts.iter().map(|(_, _, y)| y / bins).sum();
        assert!((total - 1.0).abs() < 1e-12, "{axis}: {total}");
    }
    // The moduli series has one point per frame and estimate.
    let series = csv("moduli_series");
    assert_eq!(series.len(), 3 * r.series.len());
}

/// The dump's other columns (velocities, forces, ...) are kept only when the particles dump
/// will write them back.
#[test]
fn other_columns_are_kept_only_for_the_particles_dump() {
    let quick = "[estimates]\nbest_fit = false\npiecewise = false\nnetwork = false\n";
    let dropped = run_scene(&with(quick));
    assert!(dropped.last_packing.fields.is_empty());
    let dir = tempfile::tempdir().unwrap();
    let kept = run_scene(&with(&format!(
        "{quick}[output]\nparticles = \"{}\"\n",
        dir.path().join("p.dump").display()
    )));
    let (_, full) = DumpReader::open(Path::new("fixtures/lmp_hooke_history/packing.dump.gz"))
        .unwrap()
        .read_one(FrameSelection::Last, &ReadOptions::default())
        .unwrap();
    assert!(!full.fields.is_empty());
    assert_eq!(kept.last_packing.fields, full.fields);
    // The estimates do not depend on the columns kept.
    assert_eq!(
        dropped.last.analysis.estimates[0].moduli,
        kept.last.analysis.estimates[0].moduli
    );
}

/// The plan that `--explain` prints is the plan that runs: for each effect a scene can turn
/// on or off, the stages the executor recorded on the frame are exactly the plan's per-frame
/// stages, in order, and the network set-up the plan printed is the one the solve reports.
#[test]
fn the_executed_stages_are_the_printed_plan() {
    let frictionless = FRICTIONAL.replace("lmp_hooke_history", "lmp_hooke_frictionless");
    let contact_list = FRICTIONAL.replace(
        "[law]",
        "contacts = \"fixtures/lmp_hooke_history/contacts.dump.gz\"\n[law]",
    );
    let dir = tempfile::tempdir().unwrap();
    let vtu = dir.path().join("p.vtu");
    let cases: Vec<(&str, Scene)> = vec![
        ("defaults", with("")),
        (
            "voigt only",
            with("[estimates]\nbest_fit = false\npiecewise = false\nnetwork = false\n"),
        ),
        (
            "energy piece-wise (stored fabrics)",
            with("[estimates]\npiecewise_energy = true\nnetwork = false\n"),
        ),
        (
            "network without rotations",
            with("[estimates]\npiecewise = false\nnetwork = true\n[effects]\nrotations = false\n"),
        ),
        (
            "no tangential springs",
            with("[estimates]\nnetwork = true\n[effects]\ntangential = false\n"),
        ),
        (
            "slab with affine walls",
            with("[estimates]\nnetwork = true\n[effects]\nperiodic = [true, true, false]\n"),
        ),
        (
            "slab with free walls",
            with(
                "[estimates]\nnetwork = true\n[effects]\nperiodic = [true, true, false]\nwalls = \"free\"\n",
            ),
        ),
        (
            "prestress",
            scene(&format!(
                "{frictionless}[estimates]\nnetwork = true\n[effects]\nprestress = true\n"
            )),
        ),
        (
            "rattlers removed",
            with("[policies]\nremove_rattlers = true\n"),
        ),
        ("contact dump", scene(&contact_list)),
        (
            "network off, no paper estimate",
            with(
                "[estimates]\nvoigt = false\nbest_fit = false\npiecewise = false\nnetwork = true\n",
            ),
        ),
        (
            "per-particle output",
            with(&format!(
                "[estimates]\nnetwork = true\n[output]\nformat = \"none\"\nvtu = \"{}\"\nloading = \"shear-xy\"\n",
                vtu.display()
            )),
        ),
    ];
    for (what, s) in cases {
        let r = run_scene(&s);
        let ran = r.last.analysis.stages();
        assert_eq!(ran, r.plan.analysis_stages(), "{what}:\n{}", r.plan);
        // Each estimate the plan names is in the result, and no other.
        for kind in EstimateKind::ALL {
            assert_eq!(
                r.plan.computes(kind),
                r.last.analysis.estimate(kind).is_some(),
                "{what}: {kind}"
            );
        }
        match (r.plan.network, &r.last.analysis.network) {
            (Some(np), Some(report)) => {
                assert_eq!(np.dof_per_particle, report.dof_per_particle, "{what}");
                assert_eq!(np.rotations, report.rotations, "{what}");
                assert_eq!(
                    np.prestress,
                    r.last.analysis.work.prestress_terms > 0,
                    "{what}"
                );
                assert_eq!(np.walls, r.last.analysis.work.wall_particles > 0, "{what}");
            }
            (None, None) => {}
            (p, n) => panic!("{what}: plan {p:?}, solve {n:?}"),
        }
        assert_eq!(
            r.plan.particle_data,
            r.last.analysis.particle_data.is_some(),
            "{what}"
        );
        assert_eq!(
            r.plan.runs(Stage::ContactSearch),
            r.last.contact_work.trees > 0,
            "{what}"
        );
    }
}
