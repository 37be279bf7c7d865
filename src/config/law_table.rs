//! The `[law]` table: a [`ContactLaw`] written flat, as `kind` and that kind's keys, rather
//! than as a tagged enum, so that an unknown key or a wrong type is reported at its own line and
//! a law copies from a deck key by key. Reading it validates the law.

use crate::contact::ContactLaw;
use crate::contact::law::{Material, Tangential};
use serde::{Deserialize, Deserializer, Serialize, Serializer, de};

/// The kinds of contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum LawKind {
    /// Constant `kn`, `ks` (LAMMPS `gran/hooke`): `kn` and `ks` or `ks_ratio`.
    Linear,
    /// LAMMPS `gran/hertz/history` constants `kn` (its `Kn`) and `kt` (its `Kt`).
    HertzLammps,
    /// Hertz-Mindlin from Young's modulus and Poisson ratio per particle type: `materials`.
    HertzMindlin,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LawTable {
    kind: LawKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    kn: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ks: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ks_ratio: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    kt: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    materials: Option<Vec<Material>>,
}

impl LawTable {
    fn of(kind: LawKind) -> LawTable {
        LawTable {
            kind,
            kn: None,
            ks: None,
            ks_ratio: None,
            kt: None,
            materials: None,
        }
    }

    fn from_law(law: &ContactLaw) -> LawTable {
        match law {
            ContactLaw::Linear { kn, ks } => {
                let (ks, ks_ratio) = match ks {
                    Tangential::Value(v) => (Some(*v), None),
                    Tangential::Ratio(r) => (None, Some(*r)),
                };
                LawTable {
                    kn: Some(*kn),
                    ks,
                    ks_ratio,
                    ..LawTable::of(LawKind::Linear)
                }
            }
            ContactLaw::HertzLammps { kn, kt } => LawTable {
                kn: Some(*kn),
                kt: Some(*kt),
                ..LawTable::of(LawKind::HertzLammps)
            },
            ContactLaw::HertzMindlin { materials } => LawTable {
                materials: Some(materials.clone()),
                ..LawTable::of(LawKind::HertzMindlin)
            },
        }
    }

    /// The law, when the table has exactly its kind's keys.
    fn into_law(self) -> Result<ContactLaw, String> {
        let t = self;
        let law = match t.kind {
            LawKind::Linear => {
                if t.kt.is_some() || t.materials.is_some() {
                    return Err("takes kn and one of ks, ks_ratio only".into());
                }
                let kn = t.kn.ok_or("needs kn")?;
                let ks = match (t.ks, t.ks_ratio) {
                    (Some(v), None) => Tangential::Value(v),
                    (None, Some(r)) => Tangential::Ratio(r),
                    _ => return Err("needs exactly one of ks and ks_ratio".into()),
                };
                ContactLaw::Linear { kn, ks }
            }
            LawKind::HertzLammps => {
                if t.ks.is_some() || t.ks_ratio.is_some() || t.materials.is_some() {
                    return Err("takes kn and kt only".into());
                }
                match (t.kn, t.kt) {
                    (Some(kn), Some(kt)) => ContactLaw::HertzLammps { kn, kt },
                    _ => return Err("needs kn and kt".into()),
                }
            }
            LawKind::HertzMindlin => {
                if t.kn.is_some() || t.ks.is_some() || t.ks_ratio.is_some() || t.kt.is_some() {
                    return Err("takes materials only".into());
                }
                let materials = t
                    .materials
                    .ok_or("needs materials = [{ youngs_modulus = E, poisson_ratio = nu }, ...]")?;
                ContactLaw::HertzMindlin { materials }
            }
        };
        law.validate().map_err(|e| e.to_string())?;
        Ok(law)
    }
}

/// Write a law as its flat table.
pub fn serialize<S: Serializer>(law: &ContactLaw, s: S) -> Result<S::Ok, S::Error> {
    LawTable::from_law(law).serialize(s)
}

/// Read a flat table and validate the law it names.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<ContactLaw, D::Error> {
    let t = LawTable::deserialize(d)?;
    let kind = t.kind;
    t.into_law().map_err(|why| {
        let name = serde_json::to_value(kind)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        de::Error::custom(format!("law (kind = {name}): {why}"))
    })
}
