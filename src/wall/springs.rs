//! The stiffness of each sphere–wall contact under its wall's law: the pair law with the
//! wall as a particle of infinite radius (and, for Hertz–Mindlin, of the sphere's own
//! material), or the wall's own constant springs.
//!
//! The Hertz contact radius `R*` follows the engines, not the geometry: a plane, a mesh face,
//! edge or vertex is flat (`R* = R`, as LAMMPS's `fix wall/gran` planes and LIGGGHTS's mesh
//! walls take it); inside a cylinder of radius `Rc` LAMMPS (29 Sep 2021, `fix wall/gran
//! ... zcylinder` and `fix wall/gran/region` on a `cylinder` region alike) gives the wall the
//! radius `-2 Rc`, so `R* = R (-2Rc) / (R - 2Rc) = 2 Rc R / (2 Rc - R)` (measured:
//! `fixtures/lmp_hertz_cylinder_wall/`; the geometric concave radius would be
//! `Rc R / (Rc - R)`). Under LIGGGHTS's Hertz–Mindlin every wall is taken flat (its
//! primitive cylinder walls were not measured).

use super::{Shape, Wall, WallContact, WallLaw};
use crate::contact::ContactLaw;
use crate::contact::law::{Tangential, hertz_moduli, material_of_type};
use crate::error::{Error, Result};
use crate::packing::Packing;

/// `(kn, kt)` of one wall contact; `tangential = false` sets `kt = 0`.
pub fn wall_stiffness(
    law: &ContactLaw,
    plane: &Wall,
    c: &WallContact,
    packing: &Packing,
    tangential: bool,
) -> Result<(f64, f64)> {
    let r = packing.radii[c.particle];
    let a = |r_star: f64| (r_star * c.overlap.max(0.0)).sqrt();
    let (kn, kt) = match (plane.law, law) {
        (WallLaw::Linear { kn, kt }, _) => (kn, kt),
        (WallLaw::Pair, ContactLaw::Linear { kn, ks }) => (
            *kn,
            match ks {
                Tangential::Value(v) => *v,
                Tangential::Ratio(q) => q * kn,
            },
        ),
        (WallLaw::Pair, ContactLaw::HertzLammps { kn, kt }) => {
            let a = a(lammps_radius(plane, r));
            (1.5 * kn * a, kt * a)
        }
        (WallLaw::Pair, ContactLaw::HertzMindlin { materials }) => {
            let t = packing.types[c.particle] as usize;
            let m = material_of_type(materials, t).ok_or_else(|| {
                Error::Invalid(format!(
                    "particle type {t} has no material ({} given) for its wall contact",
                    materials.len()
                ))
            })?;
            let (e_star, g_star) = hertz_moduli(m, m);
            // LIGGGHTS's walls are taken flat (its cylinder rule is not checked here).
            (2.0 * e_star * a(r), 8.0 * g_star * a(r))
        }
    };
    Ok((kn, if tangential { kt } else { 0.0 }))
}

/// The Hertz contact radius `R*` of a sphere of radius `r` on `wall` as LAMMPS takes it (see
/// the module's note): `r` on flat walls, `2 Rc r / (2 Rc - r)` inside a cylinder.
pub fn lammps_radius(wall: &Wall, r: f64) -> f64 {
    match wall.shape {
        Shape::Cylinder { radius, .. } if 2.0 * radius > r => 2.0 * radius * r / (2.0 * radius - r),
        _ => r,
    }
}

/// The compressive normal force of a wall contact of stiffness `kn`.
pub fn wall_normal_force(law: &ContactLaw, plane: &Wall, kn: f64, overlap: f64) -> f64 {
    match plane.law {
        WallLaw::Linear { .. } => kn * overlap.max(0.0),
        WallLaw::Pair => law.normal_force(kn, overlap),
    }
}
