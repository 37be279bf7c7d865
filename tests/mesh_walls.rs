//! Triangle-mesh and cylinder walls against LIGGGHTS (`fixtures/liggghts_mesh_walls/`: 500 frictional
//! Hookean spheres between a floor mesh and a lid mesh, 8 triangles each, x and y periodic,
//! the lid moved by ±1e-5 of the gap along z, x and y and relaxed to rest with friction high
//! enough that nothing slides; `moduli.json` holds the measured moduli), against planes
//! (a flat mesh is a plane, wherever its triangles' edges run), and the normal force's
//! geometric term on mesh edges and vertices against finite differences of the contact
//! geometry itself.

mod common;

use granmod::analysis::analyze;
use granmod::config::{AnalysisConfig, Estimates};
use granmod::contact::{Contacts, from_list};
use granmod::estimate::network::MomentArms;
use granmod::estimate::network::walled::WallSpring;
use granmod::io::{FrameSelection, LocalLayout, ReadOptions, read_contacts, read_packing};
use granmod::wall::{WallSpec, build_walls, wall_contacts};
use granmod::{Cell, ContactLaw, Dim, Packing, Tangential};
use std::path::PathBuf;

fn dir() -> PathBuf {
    common::engine::fixture_dir("liggghts_mesh_walls")
}

fn packing() -> Packing {
    common::engine::last_frame(&dir().join("packing.dump"))
}

/// The engine's contact list, with its force on `b` per contact.
fn engine_contacts(p: &Packing) -> Contacts {
    common::engine::engine_contacts(p, &dir().join("contacts.dump.gz"), "id1=7,id2=8", &[10])
}

const KN: f64 = 1e5;
const KT: f64 = 28571.428571428572;

/// The lid's height when the state was dumped (the deck's `state.txt`).
fn lid_z() -> f64 {
    let s = std::fs::read_to_string(dir().join("state.txt")).unwrap();
    let t: Vec<&str> = s.split_whitespace().collect();
    assert_eq!(t[1], "lid_z");
    t[2].parse().unwrap()
}

fn mesh_walls() -> Vec<WallSpec> {
    let floor = WallSpec::mesh(dir().join("floor.stl"));
    let mut lid = WallSpec::mesh(dir().join("lid.stl"));
    lid.offset = Some([0.0, 0.0, lid_z()]);
    vec![floor, lid]
}

fn config(prestress: bool, walls: Vec<WallSpec>) -> AnalysisConfig {
    let mut c = AnalysisConfig::new(ContactLaw::Linear {
        kn: KN,
        ks: Tangential::Value(KT),
    });
    c.estimates = Estimates::only(&[granmod::EstimateKind::Voigt, granmod::EstimateKind::Network]);
    c.effects.prestress = prestress;
    // LIGGGHTS's contact arms, R - δ/2 (surface_model_default.h).
    c.effects.moment_arms = MomentArms::Liggghts;
    c.walls = walls;
    c
}

fn probe() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir().join("moduli.json")).unwrap()).unwrap()
}

/// The mesh-walled network's C_zzzz, C_xzxz, C_yzyz against the lid probes: within 4% by
/// default and 1% with prestress (the targets of the plane walls against LAMMPS).
#[test]
fn network_meets_the_liggghts_mesh_lid_probes() {
    let p = packing();
    let dem = probe();
    let mut failed = Vec::new();
    for (prestress, tol) in [(false, 0.04), (true, 0.01)] {
        let a = analyze(&p, &engine_contacts(&p), &config(prestress, mesh_walls())).unwrap();
        let w = a.walls.as_ref().expect("declared mesh walls are bodies");
        assert_eq!(w.walls.len(), 2);
        assert!(w.walls[1].moves && !w.walls[0].moves, "the lid moves");
        let m = w.moduli.as_ref().expect("two flat meshes normal to z");
        assert_eq!(m.axes.len(), 1);
        let z = m.axes[0];
        assert_eq!(z.axis, granmod::wall::moduli::Axis::Z);
        assert!((z.gap - lid_z()).abs() < 1e-12 && (z.area - 36.0).abs() < 1e-12);
        for name in ["C_zzzz", "C_xzxz", "C_yzyz"] {
            let mine = m.get(name.parse().unwrap()).unwrap();
            let theirs = dem["moduli"][name]["C"].as_f64().unwrap();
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
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// The contacts found on the meshes are the engine's (wall/gran/local: mesh 0 = floor, 1 =
/// lid; particle id at 9, the normal force at 13-15, the overlap at 22), with its normal force
/// kn δ; at rest the lid's traction equals the full virial of pairs and walls.
#[test]
fn mesh_contacts_are_the_engine_s_and_the_rest_stress_agrees() {
    let p = packing();
    let walls = build_walls(&p, p.cell.periodic(), &mesh_walls()).unwrap();
    let mine = wall_contacts(&p, &walls, 0.0).unwrap();
    let path = dir().join("wall_contacts.dump");
    let list = read_contacts(&path, None, &LocalLayout::Spec("id1=8,id2=9".into())).unwrap();
    let col = |k: usize| &list.columns[k - 1].values;
    let n = col(1).len();
    assert!(n > 30, "{n} wall contacts");
    assert_eq!(mine.len(), n, "one contact per engine entry");
    let index: std::collections::HashMap<u64, usize> =
        p.ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
    for k in 0..n {
        let (mesh, particle) = (col(7)[k] as usize, index[&(col(9)[k] as u64)]);
        let c = mine
            .iter()
            .find(|c| c.particle == particle && c.wall == mesh)
            .unwrap_or_else(|| {
                panic!("engine contact {k} (mesh {mesh}, particle {particle}) not found")
            });
        let delta = col(22)[k];
        assert!(
            (c.overlap - delta).abs() < 1e-12,
            "overlap {} vs {delta}",
            c.overlap
        );
        let fnorm: f64 = (0..3).map(|x| col(13 + x)[k] * c.normal[x]).sum();
        // The engine's force also holds its normal damping of the residual velocities
        // (below 1e-6 at rest).
        assert!(
            (fnorm - KN * delta).abs() < 1e-8 * KN,
            "{fnorm} vs kn δ {}",
            KN * delta
        );
    }
    let a = analyze(&p, &engine_contacts(&p), &config(false, mesh_walls())).unwrap();
    let rest = a.walls.unwrap().rest.unwrap();
    println!("rest: {rest:?}");
    assert!(rest.engine_pair_forces && rest.traction[0].1[2] < 0.0);
    assert!(rest.normal_difference < 1e-5, "{rest:?}");
}

/// Flat meshes are planes: the floor and lid as meshes (8 triangles with interior edges and
/// vertices under the spheres) give the planes' moduli, prestress on or off: to 1e-6, where
/// the normals differ in the last bits (a mesh's from the projected point) and the nearly
/// floppy network amplifies that; a contact counted twice on a shared edge would change them
/// by percents.
#[test]
fn flat_meshes_give_the_moduli_of_planes() {
    let p = packing();
    let c = engine_contacts(&p);
    let h = lid_z();
    let planes = vec![
        WallSpec::plane([0.0; 3], [0.0, 0.0, 1.0]),
        WallSpec::plane([0.0, 0.0, h], [0.0, 0.0, -1.0]),
    ];
    for prestress in [false, true] {
        let m = analyze(&p, &c, &config(prestress, mesh_walls())).unwrap();
        let q = analyze(&p, &c, &config(prestress, planes.clone())).unwrap();
        let (m, q) = (m.walls.unwrap(), q.walls.unwrap());
        assert_eq!(m.contacts_per_wall, q.contacts_per_wall);
        let (mm, qm) = (m.moduli.unwrap(), q.moduli.unwrap());
        for (a, b) in mm.moduli.iter().zip(&qm.moduli) {
            assert_eq!(a.component, b.component);
            assert!(
                (a.value - b.value).abs() <= 1e-6 * qm.moduli[0].value,
                "{}: mesh {} plane {}",
                a.component,
                a.value,
                b.value
            );
        }
    }
}

/// A sphere pressed on a mesh's edge and on its vertex: the spring's translational block,
/// `kn n⊗n + kt (I - n⊗n) - f_n T`, against central differences of the force `kn δ n` (plus
/// the tangential spring's `-kt (I - n⊗n) u`) recomputed by the contact query at displaced
/// centres: the normal's turning is the geometry's, not the formula's.
#[test]
fn the_geometric_term_of_edge_and_vertex_contacts_is_the_contact_geometry_s_derivative() {
    let tmp = tempfile::tempdir().unwrap();
    let stl = tmp.path().join("square.stl");
    std::fs::write(
        &stl,
        "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 2 0 0\nvertex 2 2 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 2 2 0\nvertex 0 2 0\nendloop\nendfacet\nendsolid s\n",
    )
    .unwrap();
    let cell = Cell::orthogonal([-3.0; 3], [6.0; 3], [false; 3], Dim::Three);
    let spec = vec![WallSpec::mesh(stl)];
    let r = 0.5;
    // Beyond the edge x = 2, and beyond the corner (2, 2, 0).
    for (x0, vertex) in [([2.25, 1.0, 0.3], false), ([2.2, 2.15, 0.25], true)] {
        let at = |x: [f64; 3]| Packing::new(cell.clone(), vec![x], vec![r]);
        let p = at(x0);
        let walls = build_walls(&p, [false; 3], &spec).unwrap();
        let c = wall_contacts(&p, &walls, 0.0).unwrap();
        assert_eq!(c.len(), 1, "{c:?}");
        let turn = c[0].turn.expect("an edge or vertex contact turns");
        assert_eq!(turn.axis.is_none(), vertex);
        let f = KN * c[0].overlap;
        let spring = WallSpring {
            particle: 0,
            normal: c[0].normal,
            kn: KN,
            kt: KT,
            wall: 0,
            geometric: Some(turn.matrix(c[0].normal).map(|row| row.map(|v| -f * v))),
        };
        let block = spring.translation_block();
        // The force on the sphere at x0 + u: the normal spring along the current normal,
        // the tangential spring against the displacement's tangential part at rest.
        let n0 = c[0].normal;
        let force = |u: [f64; 3]| {
            let q = at([0, 1, 2].map(|k| x0[k] + u[k]));
            let c = wall_contacts(&q, &walls, 0.0).unwrap();
            let fnrm = KN * c[0].overlap;
            let un: f64 = (0..3).map(|k| u[k] * n0[k]).sum();
            [0, 1, 2].map(|k| fnrm * c[0].normal[k] - KT * (u[k] - un * n0[k]))
        };
        let h = 1e-6;
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = h;
            let (fp, fm) = (force(e), force(e.map(|v| -v)));
            for i in 0..3 {
                let fd = -(fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (fd - block[i][j]).abs() < 1e-5 * KN,
                    "vertex {vertex}: K[{i}][{j}] finite difference {fd}, block {}",
                    block[i][j]
                );
            }
        }
        // The geometric part is not negligible here: f_n / d against kn.
        assert!(f * turn.rate > 1e-3 * KN);
    }
}

/// STL files that do not parse name the file and the line (ASCII) or the triangle (binary).
#[test]
fn bad_stl_files_are_errors_naming_the_file_and_the_place() {
    let bad = |name: &str| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("tests/bad_inputs")
            .join(name)
    };
    let e = granmod::io::stl::read_stl(&bad("mesh_bad_vertex.stl")).unwrap_err();
    assert!(
        e.to_string().contains("mesh_bad_vertex.stl") && e.line() == Some(5),
        "{e}"
    );
    assert!(e.to_string().contains("vertex z"), "{e}");
    let e = granmod::io::stl::read_stl(&bad("mesh_nan_binary.stl")).unwrap_err();
    assert!(e.to_string().contains("binary STL triangle 2"), "{e}");
    // In a scene's walls, the error comes through the analysis with the file named.
    let p = packing();
    let mut walls = mesh_walls();
    walls[0].mesh = Some(bad("mesh_bad_vertex.stl"));
    let e = build_walls(&p, p.cell.periodic(), &walls).unwrap_err();
    assert!(e.to_string().contains("mesh_bad_vertex.stl"), "{e}");
}

/// A sphere pressed against the inside of a cylinder (declared as a scene declares it): the
/// contact from the closed form, and the spring's translational block against central
/// differences of the contact query's force, where the normal turns about the axis (`+f_n/ρ`
/// across it: a concave wall stiffens the contact).
#[test]
fn a_cylinder_contact_s_geometric_term_is_its_geometry_s_derivative() {
    let walls = granmod::wall::file::parse_wall_file(
        "[[walls]]\ncylinder = { point = [1.0, 1.0, 0.0], axis = [0.0, 0.0, 2.0], radius = 2.0 }\n",
        std::path::Path::new("cylinder.toml"),
    )
    .unwrap();
    let cell = Cell::orthogonal([-3.0; 3], [8.0; 3], [false, false, true], Dim::Three);
    let r = 0.5;
    let x0 = [1.0 + 1.6 * 0.6, 1.0 + 1.6 * 0.8, 0.7];
    let at = |x: [f64; 3]| Packing::new(cell.clone(), vec![x], vec![r]);
    let w = build_walls(&at(x0), [false, false, true], &walls).unwrap();
    let c = wall_contacts(&at(x0), &w, 0.0).unwrap();
    assert_eq!(c.len(), 1);
    assert!((c[0].overlap - 0.1).abs() < 1e-12);
    assert!((c[0].normal[0] + 0.6).abs() < 1e-12 && (c[0].normal[1] + 0.8).abs() < 1e-12);
    let turn = c[0].turn.unwrap();
    assert!((turn.rate + 1.0 / 1.6).abs() < 1e-12);
    let f = KN * c[0].overlap;
    let spring = WallSpring {
        particle: 0,
        normal: c[0].normal,
        kn: KN,
        kt: KT,
        wall: 0,
        geometric: Some(turn.matrix(c[0].normal).map(|row| row.map(|v| -f * v))),
    };
    let block = spring.translation_block();
    let n0 = c[0].normal;
    let force = |u: [f64; 3]| {
        let q = at([0, 1, 2].map(|k| x0[k] + u[k]));
        let c = wall_contacts(&q, &w, 0.0).unwrap();
        let un: f64 = (0..3).map(|k| u[k] * n0[k]).sum();
        [0, 1, 2].map(|k| KN * c[0].overlap * c[0].normal[k] - KT * (u[k] - un * n0[k]))
    };
    let h = 1e-6;
    for j in 0..3 {
        let mut e = [0.0; 3];
        e[j] = h;
        let (fp, fm) = (force(e), force(e.map(|v| -v)));
        for i in 0..3 {
            let fd = -(fp[i] - fm[i]) / (2.0 * h);
            assert!(
                (fd - block[i][j]).abs() < 1e-5 * KN,
                "K[{i}][{j}] finite difference {fd}, block {}",
                block[i][j]
            );
        }
    }
    // Across the axis (the tangent in the plane normal to it) the contact is stiffer by f/ρ.
    let t = [0.8, -0.6, 0.0];
    let ktt: f64 = (0..3)
        .map(|i| (0..3).map(|j| t[i] * block[i][j] * t[j]).sum::<f64>())
        .sum();
    assert!((ktt - (KT + f / 1.6)).abs() < 1e-9 * KN, "{ktt}");
}

/// One sphere between a floor and a lid inside a smooth cylinder that it presses (own kn,
/// kt = 0): the lid's springs act in series, the horizontal cylinder spring does not couple
/// into z, so `C_zzzz = (kn/2) H / (π Rc²)` over the cylinder's section, the only modulus a
/// lid in a cylinder reports; with prestress the cylinder's geometric term (across the axis)
/// leaves it unchanged.
#[test]
fn a_sphere_in_a_cylinder_between_floor_and_lid_has_the_closed_form_oedometric_modulus() {
    let (h, rc) = (0.998, 0.7);
    let cell = Cell::orthogonal([-1.0, -1.0, 0.0], [2.0, 2.0, h], [false; 3], Dim::Three);
    // Centre 0.201 from the axis: the sphere overlaps the cylinder by 1e-3.
    let p = Packing::new(cell, vec![[0.201, 0.0, 0.499]], vec![0.5]);
    let mut sleeve = WallSpec::plane([0.0; 3], [0.0; 3]);
    (sleeve.point, sleeve.normal) = (None, None);
    sleeve.cylinder = Some(granmod::wall::CylinderSpec {
        point: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        radius: rc,
    });
    (sleeve.kn, sleeve.kt) = (Some(KN), Some(0.0));
    let walls = vec![
        WallSpec::plane([0.0; 3], [0.0, 0.0, 1.0]),
        WallSpec::plane([0.0, 0.0, h], [0.0, 0.0, -1.0]),
        sleeve,
    ];
    let c = granmod::contact::detect(&p, &granmod::contact::DetectOptions::default()).unwrap();
    for prestress in [false, true] {
        let a = analyze(&p, &c, &config(prestress, walls.clone())).unwrap();
        let w = a.walls.unwrap();
        assert_eq!(w.contacts_per_wall, vec![1, 1, 1]);
        let m = w.moduli.expect("a lid inside a cylinder along z");
        assert_eq!(m.moduli.len(), 1);
        let want = 0.5 * KN * h / (std::f64::consts::PI * rc * rc);
        let got = m.get("C_zzzz".parse().unwrap()).unwrap();
        assert!(
            (got - want).abs() < 1e-9 * want,
            "prestress {prestress}: {got} vs {want}"
        );
    }
}

/// A mesh file in a scene or a wall file is relative to that file, and the scene's walls
/// run: the same moduli as the walls given in code.
#[test]
fn mesh_files_are_relative_to_the_scene_and_the_wall_file() {
    let tmp = tempfile::tempdir().unwrap();
    let sub = tmp.path().join("walls");
    std::fs::create_dir(&sub).unwrap();
    for f in ["floor.stl", "lid.stl"] {
        std::fs::copy(dir().join(f), sub.join(f)).unwrap();
    }
    let entries = format!(
        "[[walls]]\nmesh = \"walls/floor.stl\"\n\n[[walls]]\nmesh = \"walls/lid.stl\"\noffset = [0.0, 0.0, {}]\n",
        lid_z()
    );
    let wall_file = tmp.path().join("walls.toml");
    std::fs::write(&wall_file, &entries).unwrap();
    let specs = granmod::wall::file::read_wall_file(&wall_file).unwrap();
    assert_eq!(
        specs[0].mesh.as_deref(),
        Some(sub.join("floor.stl").as_path())
    );
    let scene = tmp.path().join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "[input]\ndump = \"{}\"\n\n[law]\nkind = \"linear\"\nkn = 1e5\nks = {KT}\n\n{entries}",
            dir().join("packing.dump").display()
        ),
    )
    .unwrap();
    let s = granmod::app::scene::Scene::read(&scene).unwrap();
    assert_eq!(s.config.walls, specs);
    // From another working directory the relative name alone does not resolve.
    let e = build_walls(
        &packing(),
        [true, true, false],
        &[WallSpec::mesh("walls/floor.stl".into())],
    );
    assert!(e.unwrap_err().to_string().contains("walls/floor.stl"));
    let p = packing();
    let c = engine_contacts(&p);
    let mut cfg = config(false, specs);
    let a = analyze(&p, &c, &cfg)
        .unwrap()
        .walls
        .unwrap()
        .moduli
        .unwrap();
    cfg.walls = mesh_walls();
    let b = analyze(&p, &c, &cfg)
        .unwrap()
        .walls
        .unwrap()
        .moduli
        .unwrap();
    assert_eq!(a, b);
}

/// LAMMPS fixture (k) `fixtures/lmp_cylinder/`: 400 frictionless spheres in a rigid cylinder
/// (`fix wall/gran ... zcylinder 3.5`) between a floor and a lid, all with the pair law (kn
/// 1e5, xmu 0); the lid moved by ±1e-6 of the gap and relaxed (`probes.txt`: ref, +d, back,
/// -d, back; F = the lid's force on the particles). The network's oedometric modulus over
/// the cylinder's section against the probe: within 1e-4 with prestress (the pairs' and the
/// cylinder's geometric terms, `+f_n/ρ` across the axis); without it the frictionless
/// packing comes out stiffer (by 9%: the geometric terms matter without friction, as in the
/// periodic frictionless packings). The gauge is the one rigid motion no spring resists, the
/// rotation about the axis (pinning a particle's three translations made it 14% too stiff).
#[test]
fn network_meets_the_lammps_cylinder_oedometer_probe() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/lmp_cylinder");
    let p = read_packing(
        &dir.join("packing.dump.gz"),
        FrameSelection::Last,
        &ReadOptions::default(),
    )
    .unwrap();
    let text = std::fs::read_to_string(dir.join("probes.txt")).unwrap();
    let head = text.lines().next().unwrap();
    let num = |key: &str| -> f64 {
        let t = head.split(key).nth(1).unwrap().split_whitespace().next();
        t.unwrap().parse().unwrap()
    };
    let (d, gap) = (num("d = "), num("gap = "));
    let fz: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().nth(8).unwrap().parse().unwrap())
        .collect();
    let (rc, area) = (3.5, std::f64::consts::PI * 3.5 * 3.5);
    let dem = (fz[1] - fz[3]) / area / (2.0 * d / gap);
    let drift = (fz[2] - fz[0]).abs().max((fz[4] - fz[0]).abs()) / (fz[1] - fz[3]).abs();
    assert!(drift < 1e-6, "the probe is reversible: {drift}");
    let path = dir.join("contacts.dump.gz");
    let list = read_contacts(&path, None, &LocalLayout::Spec("id1=2,id2=3".into())).unwrap();
    let c = from_list(&p, &list.indices(&p, &path).unwrap()).unwrap();
    let mut sleeve = WallSpec::plane([0.0; 3], [0.0; 3]);
    (sleeve.point, sleeve.normal) = (None, None);
    sleeve.cylinder = Some(granmod::wall::CylinderSpec {
        point: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        radius: rc,
    });
    let walls = vec![
        WallSpec::plane([0.0; 3], [0.0, 0.0, 1.0]),
        WallSpec::plane([0.0, 0.0, gap], [0.0, 0.0, -1.0]),
        sleeve,
    ];
    // The contacts on the cylinder are the engine's (its per-atom contact flag).
    let built = build_walls(&p, [false; 3], &walls).unwrap();
    let found = wall_contacts(&p, &built, 0.0).unwrap();
    for (w, name) in [(0, "f_wbot[1]"), (1, "f_wtop[1]"), (2, "f_wcyl[1]")] {
        let flags = p.field(name).unwrap();
        assert_eq!(
            found.iter().filter(|c| c.wall == w).count(),
            flags.iter().filter(|f| **f > 0.0).count(),
            "{name}"
        );
    }
    let mut rels = Vec::new();
    for prestress in [false, true] {
        let mut cfg = config(prestress, walls.clone());
        cfg.law = ContactLaw::Linear {
            kn: KN,
            ks: Tangential::Value(0.0),
        };
        let a = analyze(&p, &c, &cfg).unwrap();
        let w = a.walls.unwrap();
        // One gauge unknown: the rotation about the cylinder's axis.
        assert_eq!(w.report.dof_fixed, 1, "{:?}", w.report);
        let m = w.moduli.expect("the lid inside a cylinder along z");
        assert_eq!(
            m.moduli.len(),
            1,
            "only the oedometric modulus in a cylinder"
        );
        assert!((m.axes[0].area - area).abs() < 1e-12 && (m.axes[0].gap - gap).abs() < 1e-12);
        let mine = m.get("C_zzzz".parse().unwrap()).unwrap();
        let rel = (mine - dem) / dem;
        println!(
            "prestress {prestress}: C_zzzz network {mine:.6e} DEM {dem:.6e} ({rel:+.3e}); probe drift {drift:.2e}"
        );
        rels.push(rel);
    }
    assert!(rels[1].abs() < 1e-4, "with prestress: {rels:?}");
    assert!(
        rels[0] > 0.0 && rels[0] < 0.15,
        "without prestress, stiffer: {rels:?}"
    );
}
