//! The stiffness of each sphere–wall contact under its wall's law: the pair law with the
//! wall as a particle of infinite radius (and, for Hertz–Mindlin, of the sphere's own
//! material), or the wall's own constant springs. (A mesh edge or a cylinder is taken as
//! flat for the Hertz contact radius: `R* = R`, as LIGGGHTS's mesh walls take it.)

use super::{Wall, WallContact, WallLaw};
use crate::contact::ContactLaw;
use crate::contact::law::{Tangential, hertz_moduli};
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
    // A partner of infinite radius: R* = R.
    let r_star = packing.radii[c.particle];
    let a = (r_star * c.overlap.max(0.0)).sqrt();
    let (kn, kt) = match (plane.law, law) {
        (WallLaw::Linear { kn, kt }, _) => (kn, kt),
        (WallLaw::Pair, ContactLaw::Linear { kn, ks }) => (
            *kn,
            match ks {
                Tangential::Value(v) => *v,
                Tangential::Ratio(q) => q * kn,
            },
        ),
        (WallLaw::Pair, ContactLaw::HertzLammps { kn, kt }) => (1.5 * kn * a, kt * a),
        (WallLaw::Pair, ContactLaw::HertzMindlin { materials }) => {
            let t = packing.types[c.particle] as usize;
            let m = if materials.len() == 1 {
                materials[0]
            } else {
                *materials.get(t.wrapping_sub(1)).ok_or_else(|| {
                    Error::Invalid(format!(
                        "particle type {t} has no material ({} given) for its wall contact",
                        materials.len()
                    ))
                })?
            };
            let (e_star, g_star) = hertz_moduli(m, m);
            (2.0 * e_star * a, 8.0 * g_star * a)
        }
    };
    Ok((kn, if tangential { kt } else { 0.0 }))
}

/// The compressive normal force of a wall contact of stiffness `kn`.
pub fn wall_normal_force(law: &ContactLaw, plane: &Wall, kn: f64, overlap: f64) -> f64 {
    match plane.law {
        WallLaw::Linear { .. } => kn * overlap.max(0.0),
        WallLaw::Pair => law.normal_force(kn, overlap),
    }
}
