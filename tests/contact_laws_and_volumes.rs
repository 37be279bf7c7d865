//! Contact laws against hand-computed values, volumes (cell and convex hull), and the contact
//! writers read back by the readers.

use granmod::cell::{Cell, Dim};
use granmod::contact::law::{Material, Tangential};
use granmod::contact::{ContactLaw, DetectOptions, detect};
use granmod::io::{LocalLayout, read_contacts, write};
use granmod::packing::Packing;
use granmod::volume::{VolumeMethod, volumes};

fn pair(ra: f64, rb: f64, overlap: f64, types: [u32; 2]) -> (Packing, granmod::contact::Contacts) {
    let cell = Cell::orthogonal([0.0; 3], [100.0; 3], [false; 3], Dim::Three);
    let mut p = Packing::new(
        cell,
        vec![[10.0, 10.0, 10.0], [10.0 + ra + rb - overlap, 10.0, 10.0]],
        vec![ra, rb],
    );
    p.types = types.to_vec();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    (p, c)
}

#[test]
fn hertz_mindlin_tangent_stiffness_by_hand() {
    // Steel-like sphere (type 1) on glass-like sphere (type 2), radii 2 mm and 3 mm, overlap 1 µm.
    let (ra, rb, d) = (2e-3, 3e-3, 1e-6);
    let (e1, n1, e2, n2) = (2.1e11, 0.29, 6.3e10, 0.22);
    let (p, c) = pair(ra, rb, d, [1, 2]);
    assert_eq!(c.len(), 1);
    let law = ContactLaw::HertzMindlin {
        materials: vec![
            Material {
                youngs_modulus: e1,
                poisson_ratio: n1,
            },
            Material {
                youngs_modulus: e2,
                poisson_ratio: n2,
            },
        ],
    };
    let k = law.stiffness(&p, &c).unwrap();
    // By hand: R* = 1.2e-3 m, a = sqrt(R* δ) = sqrt(1.2e-9) m.
    let r_star: f64 = 2e-3 * 3e-3 / 5e-3;
    let a = (r_star * d).sqrt();
    let e_star = 1.0 / ((1.0 - n1 * n1) / e1 + (1.0 - n2 * n2) / e2);
    let g_star = 1.0 / (2.0 * (2.0 - n1) * (1.0 + n1) / e1 + 2.0 * (2.0 - n2) * (1.0 + n2) / e2);
    let (kn, ks) = (2.0 * e_star * a, 8.0 * g_star * a);
    assert!(((k.kn[0] - kn) / kn).abs() < 1e-9, "kn {} vs {kn}", k.kn[0]);
    assert!(((k.ks[0] - ks) / ks).abs() < 1e-9, "ks {} vs {ks}", k.ks[0]);
    // The tangent is the derivative of F = 4/3 E* sqrt(R*) δ^{3/2}: check by finite difference.
    let f = |x: f64| 4.0 / 3.0 * e_star * r_star.sqrt() * x.powf(1.5);
    let h = 1e-12;
    let fd = (f(d + h) - f(d - h)) / (2.0 * h);
    assert!(((k.kn[0] - fd) / fd).abs() < 1e-5);
    // Worked by hand: E* = 5.1371e10 Pa, G* = 1.1118e10 Pa, a = 3.4641e-5 m, so
    // kn = 2 E* a = 3.5591e6 N/m and ks = 8 G* a = 3.0810e6 N/m.
    assert!((k.kn[0] / 3.5591e6 - 1.0).abs() < 1e-4, "{}", k.kn[0]);
    assert!((k.ks[0] / 3.0810e6 - 1.0).abs() < 1e-4, "{}", k.ks[0]);
}

#[test]
fn lammps_hertz_and_linear_laws() {
    let (p, c) = pair(0.5, 0.5, 1e-3, [1, 1]);
    let k = ContactLaw::HertzLammps { kn: 2e5, kt: 1e5 }
        .stiffness(&p, &c)
        .unwrap();
    let a = (0.25f64 * 1e-3).sqrt();
    assert!((k.kn[0] - 1.5 * 2e5 * a).abs() < 1e-9 * k.kn[0]);
    assert!((k.ks[0] - 1e5 * a).abs() < 1e-9 * k.ks[0]);
    let lin = ContactLaw::Linear {
        kn: 1e5,
        ks: Tangential::Ratio(0.4),
    }
    .stiffness(&p, &c)
    .unwrap();
    assert_eq!((lin.kn[0], lin.ks[0]), (1e5, 4e4));
    assert!(
        ContactLaw::Linear {
            kn: -1.0,
            ks: Tangential::Value(1.0)
        }
        .validate()
        .is_err()
    );
    assert!(
        ContactLaw::Linear {
            kn: f64::NAN,
            ks: Tangential::Value(1.0)
        }
        .validate()
        .is_err()
    );
}

#[test]
fn convex_hull_volume_of_a_block_of_spheres() {
    // A 4 × 4 × 4 grid of spheres of radius r at spacing s: the hull of the spheres is the box
    // of the centres grown by r with rounded edges and corners.
    let (r, s) = (0.5, 1.0);
    let mut pos = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                pos.push([5.0 + i as f64 * s, 5.0 + j as f64 * s, 5.0 + k as f64 * s]);
            }
        }
    }
    let cell = Cell::orthogonal([0.0; 3], [20.0; 3], [false; 3], Dim::Three);
    let p = Packing::new(cell, pos, vec![r; 64]);
    let v = volumes(&p, VolumeMethod::ConvexHull).unwrap();
    let a = 3.0 * s; // the centres' box edge
    let exact = a * a * a
        + 6.0 * a * a * r
        + 3.0 * std::f64::consts::PI * a * r * r
        + 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    // The sampled hull lies inside the true one, by at most r(1 - cos 35.3°) along the edges.
    assert!(
        v.total < exact && v.total > 0.97 * exact,
        "hull {} vs {exact}",
        v.total
    );
    let box_v = volumes(&p, VolumeMethod::Cell).unwrap().total;
    assert_eq!(box_v, 8000.0);
    assert!((v.local.iter().sum::<f64>() - v.total).abs() < 1e-12 * v.total);
    // A periodic packing has no hull.
    let mut q = p.clone();
    q.cell = Cell::orthogonal([0.0; 3], [20.0; 3], [true; 3], Dim::Three);
    assert!(volumes(&q, VolumeMethod::ConvexHull).is_err());
}

#[test]
fn written_contact_lists_read_back() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/lmp_hooke_history/packing.dump.gz");
    let p = granmod::io::read_packing(
        &path,
        granmod::io::FrameSelection::Last,
        &Default::default(),
    )
    .unwrap();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let local = dir.path().join("c.local.gz");
    write::write_file(&local, |w| write::write_contacts_local(w, &p, &c)).unwrap();
    let back = read_contacts(&local, None, &LocalLayout::Auto).unwrap();
    assert_eq!(back.len(), c.len());
    let idx = back.indices(&p, &local).unwrap();
    let again = granmod::contact::from_list(&p, &idx).unwrap();
    assert_eq!(again.len(), c.len());
    for (x, y) in again.list.iter().zip(&c.list) {
        assert_eq!((x.a(), x.b(), x.image), (y.a(), y.b(), y.image));
        assert!((x.overlap - y.overlap).abs() < 1e-14);
    }
    let dist = back.dist.unwrap();
    let ov = back.overlap.unwrap();
    for (k, y) in c.list.iter().enumerate() {
        assert_eq!(dist[k], y.length());
        assert_eq!(ov[k], y.overlap);
    }
    let csv = dir.path().join("c.csv");
    write::write_file(&csv, |w| write::write_contacts_csv(w, &p, &c)).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), c.len() + 1);
    // A tiled packing written as a dump reads back identically.
    let t = granmod::tile::tile(&p, [2, 1, 1]).unwrap();
    let dump = dir.path().join("t.dump");
    write::write_file(&dump, |w| write::write_dump(w, &t, &[])).unwrap();
    let r = granmod::io::read_packing(
        &dump,
        granmod::io::FrameSelection::First,
        &Default::default(),
    )
    .unwrap();
    assert_eq!(r.positions, t.positions);
    assert_eq!(r.radii, t.radii);
    assert_eq!(r.cell.edges, t.cell.edges);
}

/// A Hertz-Mindlin law whose materials miss some particle types fails on the first contact
/// in list order that touches one (the stiffness runs on every core in chunks; the error
/// must still be the serial loop's), here over a list of many chunks.
#[test]
fn a_missing_material_is_reported_at_the_first_contact_in_list_order() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/lmp_hooke_history/packing.dump.gz");
    let base = granmod::io::read_packing(
        &path,
        granmod::io::FrameSelection::Last,
        &granmod::io::ReadOptions::default(),
    )
    .unwrap();
    let mut p = granmod::tile::tile(&base, [4, 4, 4]).unwrap();
    p.types.iter_mut().for_each(|t| *t = 1);
    let c = detect(&p, &DetectOptions::default()).unwrap();
    assert!(c.len() > 100_000);
    // Type 3 on a particle of a late contact, type 4 on one of an earlier contact.
    let late = c.list[c.len() - 10].b();
    let early = c.list[c.len() / 3].a();
    p.types[late] = 3;
    p.types[early] = 4;
    let first = c
        .list
        .iter()
        .find(|k| [k.a(), k.b()].iter().any(|&i| i == late || i == early))
        .unwrap();
    let want = if first.a() == early || first.b() == early {
        4
    } else {
        3
    };
    let material = Material {
        youngs_modulus: 7e10,
        poisson_ratio: 0.3,
    };
    let law = ContactLaw::HertzMindlin {
        materials: vec![material, material],
    };
    let e = law.stiffness(&p, &c).unwrap_err().to_string();
    assert!(
        e.contains(&format!("particle type {want} has no material")),
        "{e}"
    );
}
