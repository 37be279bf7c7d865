//! The Hertz contact radius of sphere–wall contacts against LAMMPS
//! (`fixtures/lmp_hertz_cylinder_wall/`: one sphere pressed by 1e-3 into a cylinder wall of
//! radius 2 from inside, as `fix wall/gran ... zcylinder` and as `fix wall/gran/region` on a
//! cylinder region, and into a plane; `forces.txt` holds the wall's force). LAMMPS takes a
//! plane as flat (`R* = R`) and gives a cylinder the radius `-2 Rc` (`R* = 2 Rc R / (2 Rc -
//! R)`): the geometric concave radius `Rc R / (Rc - R)` would give 8% more force.

use granmod::wall::springs::{wall_normal_force, wall_stiffness};
use granmod::wall::{CylinderSpec, WallSpec, build_walls, wall_contacts};
use granmod::{Cell, ContactLaw, Dim, Packing};
use std::path::PathBuf;

fn engine_forces() -> Vec<(String, f64, f64)> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/lmp_hertz_cylinder_wall/forces.txt");
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let t: Vec<&str> = l.split_whitespace().collect();
            (
                t[0].to_string(),
                t[1].parse().unwrap(),
                t[2].parse().unwrap(),
            )
        })
        .collect()
}

/// The normal force granmod's wall law gives the one contact of the sphere with `spec`.
fn force(spec: WallSpec, d: f64) -> f64 {
    let cell = Cell::orthogonal([-3.0; 3], [6.0; 3], [false; 3], Dim::Three);
    let p = Packing::new(cell, vec![[1.5 + d, 0.0, 0.0]], vec![0.5]);
    let walls = build_walls(&p, [false; 3], &[spec]).unwrap();
    let c = wall_contacts(&p, &walls, 0.0).unwrap();
    assert_eq!(c.len(), 1);
    assert!((c[0].overlap - d).abs() < 1e-12);
    let law = ContactLaw::HertzLammps {
        kn: 1e5,
        kt: 28571.428571428572,
    };
    let (kn, _) = wall_stiffness(&law, &walls[0], &c[0], &p, true).unwrap();
    wall_normal_force(&law, &walls[0], kn, c[0].overlap)
}

#[test]
fn hertz_wall_forces_follow_lammps_s_contact_radius() {
    let forces = engine_forces();
    assert_eq!(forces.len(), 3);
    for (style, d, fx) in forces {
        let spec = if style == "plane" {
            WallSpec::plane([2.0, 0.0, 0.0], [-1.0, 0.0, 0.0])
        } else {
            let mut s = WallSpec::plane([0.0; 3], [0.0; 3]);
            (s.point, s.normal) = (None, None);
            s.cylinder = Some(CylinderSpec {
                point: [0.0; 3],
                axis: [0.0, 0.0, 1.0],
                radius: 2.0,
            });
            s
        };
        let mine = force(spec, d);
        // The engine's force pushes the sphere back (-x); granmod's is the compressive size.
        assert!(
            (mine + fx).abs() < 1e-12 * fx.abs(),
            "{style}: granmod {mine:.17e}, LAMMPS {:.17e}",
            -fx
        );
    }
}
