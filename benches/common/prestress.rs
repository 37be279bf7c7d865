//! The prestressed solves that the `prestress/*` bench and `examples/prestress_cost.rs` time:
//! the LIGGGHTS Hertz fixture (2000 spheres, tiled), its law, the normal forces of its
//! overlaps, synthetic tangential forces (a tiled packing has no engine history: 0.2 f_n along
//! the tangent nearest x; the work does not depend on their values), and the three variants
//! of the incremental stiffness.

use granmod::contact::law::Material;
use granmod::contact::{ContactLaw, Contacts};
use granmod::estimate::network::{IncrementalTerms, MomentArms, Prestress, StressRate};
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use granmod::{Packing, Result};

/// Which terms of the incremental stiffness a timed solve assembles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// No prestress: the symmetric spring network (Cholesky).
    None,
    /// Term (a), the normal force's geometric term, alone.
    Normal,
    /// Terms (a)-(d) with tangential forces: non-symmetric (GMRES on the factor of the symmetric part), and the unstable-mode search.
    All,
}

impl Variant {
    /// Every variant, in bench order.
    pub const ALL: [Variant; 3] = [Variant::None, Variant::Normal, Variant::All];

    /// The bench id and the example's argument.
    pub fn name(self) -> &'static str {
        match self {
            Variant::None => "none",
            Variant::Normal => "normal",
            Variant::All => "all",
        }
    }
}

/// The LIGGGHTS Hertz fixture tiled `k³` times.
pub fn hertz_packing(k: usize) -> Result<Packing> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/liggghts_hertz/packing.dump.gz");
    let base = read_packing(&path, FrameSelection::Last, &ReadOptions::default())?;
    granmod::tile::tile(&base, [k, k, k])
}

/// The fixture's law (LIGGGHTS `model hertz`, Young's modulus 1e7, Poisson's ratio 0.3).
pub fn hertz_law() -> ContactLaw {
    ContactLaw::HertzMindlin {
        materials: vec![Material {
            youngs_modulus: 1e7,
            poisson_ratio: 0.3,
        }],
    }
}

/// The law's normal force of every contact and the synthetic tangential forces.
pub fn forces(contacts: &Contacts, kn: &[f64], law: &ContactLaw) -> (Vec<f64>, Vec<[f64; 3]>) {
    let normal: Vec<f64> = contacts
        .list
        .iter()
        .zip(kn)
        .map(|(c, k)| law.normal_force(*k, c.overlap))
        .collect();
    let tangential = contacts
        .list
        .iter()
        .zip(&normal)
        .map(|(c, f)| {
            let n = c.n();
            let t = [1.0 - n[0] * n[0], -n[0] * n[1], -n[0] * n[2]];
            let tl = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt().max(1e-12);
            t.map(|x| 0.2 * f * x / tl)
        })
        .collect();
    (normal, tangential)
}

/// The prestress of a variant on those forces.
pub fn prestress<'a>(
    variant: Variant,
    normal: &'a [f64],
    tangential: &'a [[f64; 3]],
) -> Option<Prestress<'a>> {
    let (tangential, terms) = match variant {
        Variant::None => return None,
        Variant::Normal => (
            None,
            IncrementalTerms {
                normal_geometric: true,
                ..IncrementalTerms::default()
            },
        ),
        Variant::All => (
            Some(tangential),
            IncrementalTerms {
                normal_geometric: true,
                tangential_geometric: true,
                hertz_history: true,
                arms: MomentArms::Liggghts,
            },
        ),
    };
    Some(Prestress {
        normal,
        tangential,
        terms,
        rate: StressRate::Virial,
    })
}
