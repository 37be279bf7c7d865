//! Per-particle fields: the local strain of a crystal (whose network response is affine) is
//! the applied strain at every particle; the VTU and the LAMMPS dump read back with the same
//! fields and values.

mod common;

use granmod::app::scene::Loading;
use granmod::cell::Dim;
use granmod::config::AnalysisConfig;
use granmod::contact::{DetectOptions, detect};
use granmod::fields::particle_fields;
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use granmod::plan::{DataShape, Io, Plan};

fn kept(ratio: f64) -> AnalysisConfig {
    common::linear_options(ratio, common::paper_estimates(true))
}

/// Analyse as a run with a per-particle output does: the plan keeps the particle data.
fn analyze(
    p: &granmod::Packing,
    c: &granmod::Contacts,
    config: &AnalysisConfig,
) -> granmod::Result<granmod::AnalysisResult> {
    let io = Io {
        particle_fields: true,
        ..Io::in_memory()
    };
    granmod::execute(&Plan::new(config, &DataShape::of(p), &io), p, c)
}

/// In a perfect crystal every particle is a centre of symmetry: the network response is
/// affine (zero fluctuations), so the best fit of each particle's own contacts returns the
/// applied strain exactly (`F^a A^a = I`).
#[test]
fn a_crystal_strains_affinely_particle_by_particle() {
    for dim in [Dim::Three, Dim::Two] {
        let p = common::crystal(dim, 2);
        let c = detect(&p, &DetectOptions { tolerance: 1e-9 }).unwrap();
        let a = analyze(&p, &c, &kept(0.5)).unwrap();
        let d = dim.n();
        for loading in [Loading::Isotropic, Loading::Uniaxial, Loading::ShearXy] {
            let eps = loading.strain(d);
            let fields = particle_fields(&a, Some(eps)).unwrap();
            let axes = ['x', 'y', 'z'];
            for i in 0..d {
                for j in i..d {
                    let name = format!("local_strain_{}{}", axes[i], axes[j]);
                    let f = fields.iter().find(|f| f.name == name).unwrap();
                    for v in &f.values {
                        assert!(
                            (v - eps[i][j]).abs() < 1e-12,
                            "{dim:?} {name}: {v} vs {}",
                            eps[i][j]
                        );
                    }
                }
            }
        }
        let z = fields_named(&a, "coordination");
        assert!(
            z.iter().all(|&z| z == if d == 3 { 12.0 } else { 6.0 }),
            "{z:?}"
        );
    }
}

fn fields_named(a: &granmod::AnalysisResult, name: &str) -> Vec<f64> {
    particle_fields(a, None)
        .unwrap()
        .into_iter()
        .find(|f| f.name == name)
        .unwrap()
        .values
}

#[test]
fn fields_of_a_disordered_packing() {
    let p = read_packing(
        "fixtures/lmp_hooke_history/packing.dump.gz".as_ref(),
        FrameSelection::Last,
        &ReadOptions::default(),
    )
    .unwrap();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let a = analyze(&p, &c, &kept(2.0 / 7.0)).unwrap();
    let fields = particle_fields(&a, Some(Loading::ShearXy.strain(3))).unwrap();
    for f in &fields {
        assert_eq!(f.values.len(), p.len());
        assert!(f.values.iter().all(|v| v.is_finite()), "{}", f.name);
    }
    // Coordination sums to twice the contacts; local volumes sum to V.
    let z: f64 = fields_named(&a, "coordination").iter().sum();
    assert_eq!(z, 2.0 * c.len() as f64);
    let v: f64 = fields_named(&a, "local_volume").iter().sum();
    assert!((v - a.volumes.total).abs() < 1e-9 * a.volumes.total);
    // Disorder makes the response non-affine: the local shear strain varies from particle to
    // particle, around the applied 1/2.
    let exy = &fields
        .iter()
        .find(|f| f.name == "local_strain_xy")
        .unwrap()
        .values;
    let spread = exy.iter().fold(0.0f64, |m, v| m.max((v - 0.5).abs()));
    assert!(spread > 1e-3, "{spread}");
    // Rattler flags agree with the coordination report.
    let r: f64 = fields_named(&a, "rattler").iter().sum();
    assert_eq!(r as usize, a.coordination.rattlers);
    // Without the network response there is no strain field, and the error says why.
    let mut o = kept(2.0 / 7.0);
    o.estimates.network = granmod::Switch::Off;
    let a2 = analyze(&p, &c, &o).unwrap();
    let e = particle_fields(&a2, Some(Loading::ShearXy.strain(3))).unwrap_err();
    assert!(e.to_string().contains("network"), "{e}");
}

#[test]
fn vtu_and_dump_read_back() {
    let p = read_packing(
        "fixtures/lmp_2d_disks/packing.dump".as_ref(),
        FrameSelection::Last,
        &ReadOptions::default(),
    )
    .unwrap();
    let c = detect(&p, &DetectOptions::default()).unwrap();
    let a = analyze(&p, &c, &kept(2.0 / 7.0)).unwrap();
    let fields = particle_fields(&a, Some(Loading::Uniaxial.strain(2))).unwrap();
    let dir = tempfile::tempdir().unwrap();

    // The dump, read by granmod's own reader: the fields come back as extra columns.
    let dump = dir.path().join("particles.dump");
    granmod::app::report::particles::write_dump(&dump, &p, &fields).unwrap();
    let q = read_packing(&dump, FrameSelection::Last, &ReadOptions::default()).unwrap();
    assert_eq!(q.ids, p.ids);
    assert_eq!(q.positions, p.positions);
    for f in &fields {
        let col = q.fields.iter().find(|g| g.name == f.name).unwrap();
        assert_eq!(col.values, f.values, "{}", f.name);
    }

    // The VTU, read with a plain XML parser: the points and every field, value for value.
    let vtu = dir.path().join("particles.vtu");
    granmod::app::report::particles::write_vtu(&vtu, &p, &fields).unwrap();
    let text = std::fs::read_to_string(&vtu).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let piece = doc.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
    assert_eq!(
        piece.attribute("NumberOfPoints"),
        Some(p.len().to_string().as_str())
    );
    let array = |parent: &str, name: &str| -> Vec<f64> {
        let node = doc
            .descendants()
            .filter(|n| n.has_tag_name(parent))
            .flat_map(|n| n.children())
            .find(|n| n.has_tag_name("DataArray") && n.attribute("Name") == Some(name))
            .unwrap_or_else(|| panic!("{parent}/{name} missing"));
        assert_eq!(node.attribute("format"), Some("ascii"));
        node.text()
            .unwrap_or("")
            .split_ascii_whitespace()
            .map(|t| t.parse::<f64>().unwrap())
            .collect()
    };
    let flat: Vec<f64> = p.positions.iter().flat_map(|x| x.iter().copied()).collect();
    assert_eq!(array("Points", "Points"), flat);
    let ids: Vec<f64> = p.ids.iter().map(|&i| i as f64).collect();
    assert_eq!(array("PointData", "id"), ids);
    assert_eq!(array("PointData", "radius"), p.radii);
    let n = p.len() as f64;
    let conn = array("Cells", "connectivity");
    assert_eq!(conn, (0..p.len()).map(|i| i as f64).collect::<Vec<_>>());
    assert_eq!(array("Cells", "offsets").last().copied(), Some(n));
    assert!(
        array("Cells", "types").iter().all(|&t| t == 1.0),
        "vertex cells"
    );
    for f in &fields {
        assert_eq!(array("PointData", &f.name), f.values, "{}", f.name);
    }
}
