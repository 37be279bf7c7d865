//! A mesh wall in a cell periodic along its plane is seen across the periodic faces: a
//! sphere touching the floor only through the mesh's periodic image gets the contact its
//! image gets from the mesh itself, and a sphere over the seam where the mesh meets its image
//! touches the floor once.

use granmod::wall::{WallSpec, build_walls, wall_contacts};
use granmod::{Cell, Dim, Packing};

/// A flat floor at z = 0 over x in [-1, 5], y in [0, 6] (two triangles), as an ASCII STL.
fn floor(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("floor.stl");
    let facet = |v: [[f64; 3]; 3]| {
        let mut s = String::from("facet normal 0 0 1\n outer loop\n");
        for p in v {
            s += &format!("  vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s + " endloop\nendfacet\n"
    };
    let text = format!(
        "solid floor\n{}{}endsolid floor\n",
        facet([[-1.0, 0.0, 0.0], [5.0, 0.0, 0.0], [5.0, 6.0, 0.0]]),
        facet([[-1.0, 0.0, 0.0], [5.0, 6.0, 0.0], [-1.0, 6.0, 0.0]])
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn contacts(
    x: [f64; 3],
    periodic: [bool; 3],
    file: &std::path::Path,
) -> Vec<granmod::wall::WallContact> {
    let cell = Cell::orthogonal([0.0; 3], [6.0, 6.0, 3.0], periodic, Dim::Three);
    let p = Packing::new(cell, vec![x], vec![0.5]);
    let walls = build_walls(&p, periodic, &[WallSpec::mesh(file.to_path_buf())]).unwrap();
    wall_contacts(&p, &walls, 0.0).unwrap()
}

#[test]
fn a_sphere_sees_the_mesh_s_periodic_image() {
    let tmp = tempfile::tempdir().unwrap();
    let file = floor(tmp.path());
    let ppf = [true, true, false];
    // At x = 5.8 the sphere is beyond the mesh's own extent, over its image shifted by +6.
    let across = contacts([5.8, 3.0, 0.499], ppf, &file);
    let direct = contacts([-0.2, 3.0, 0.499], ppf, &file);
    assert_eq!(
        (across.len(), direct.len()),
        (1, 1),
        "{across:?} {direct:?}"
    );
    let (a, d) = (across[0], direct[0]);
    assert!((a.overlap - d.overlap).abs() < 1e-12 && (a.overlap - 1e-3).abs() < 1e-12);
    assert!((0..3).all(|k| (a.normal[k] - d.normal[k]).abs() < 1e-12));
    assert!((a.point[0] - 6.0 - d.point[0]).abs() < 1e-12, "{a:?} {d:?}");
    assert!((a.point[1] - d.point[1]).abs() < 1e-12 && a.point[2].abs() < 1e-12);
    assert_eq!(a.turn, None, "a face of the image, not an edge");
    // Without periodicity along x the image is not there.
    assert!(contacts([5.8, 3.0, 0.499], [false, true, false], &file).is_empty());
    // Just past the seam at x = 5 (the mesh's edge and its image's face): one contact, on the
    // image's face, straight down.
    let seam = contacts([5.0001, 3.0, 0.499], ppf, &file);
    assert_eq!(seam.len(), 1, "{seam:?}");
    assert!((seam[0].normal[2] - 1.0).abs() < 1e-12 && (seam[0].overlap - 1e-3).abs() < 1e-12);
}
