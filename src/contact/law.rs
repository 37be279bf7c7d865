//! Contact laws: the normal and tangential stiffness `kn, ks` of each contact, for the linear
//! response about the current state.
//!
//! How each maps onto the engines' own parameters, so that values can be copied from a deck:
//! - [`ContactLaw::Linear`]: LAMMPS `pair_style gran/hooke` and `gran/hooke/history`
//!   (`Kn Kt gamma_n gamma_t xmu dampflag`) write `F_n = Kn δ` and a tangential spring
//!   `F_t = Kt Δs`, so `kn = Kn`, `ks = Kt` (LAMMPS's default `Kt = 2/7 Kn`). For LIGGGHTS
//!   `model hooke`, which derives its constants from material data, pass the constants it
//!   reports.
//! - [`ContactLaw::HertzLammps`]: LAMMPS `gran/hertz/history` writes `F_n = Kn √(R* δ) δ`
//!   and `F_t = Kt √(R* δ) Δs` with `R* = r_a r_b / (r_a + r_b)`; the tangent stiffnesses are
//!   `kn = 3/2 Kn √(R* δ)` and `ks = Kt √(R* δ)`.
//! - [`ContactLaw::HertzMindlin`]: from Young's modulus `E` and Poisson ratio `ν` per particle
//!   type (LIGGGHTS's `youngsModulus` and `poissonsRatio` properties with `model hertz
//!   tangential history`): `kn = dF_n/dδ = 2 E* a`, `ks = 8 G* a`, `a = √(R* δ)`,
//!   `1/E* = (1-ν_a²)/E_a + (1-ν_b²)/E_b`, `1/G* = 2(2-ν_a)(1+ν_a)/E_a + 2(2-ν_b)(1+ν_b)/E_b`.
//!   LIGGGHTS itself writes `F_n = k_n δ` with `k_n = 4/3 E* a`, the SECANT stiffness (2/3 of
//!   the tangent); its tangential `k_t = 8 G* a` is already the tangent.
//!
//! Hertzian stiffnesses vanish at zero overlap; contacts found with a positive tolerance but no
//! overlap get `kn = ks = 0` under the Hertz laws, and the report counts them.

use super::detect::Contacts;
use crate::error::{Error, Result};
use crate::packing::Packing;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Young's modulus and Poisson ratio of one particle type.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus `E`.
    pub youngs_modulus: f64,
    /// Poisson ratio `ν`.
    pub poisson_ratio: f64,
}

/// The tangential stiffness of a linear law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Tangential {
    /// `ks` given directly.
    Value(f64),
    /// `ks = ratio · kn`.
    Ratio(f64),
}

/// A contact law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ContactLaw {
    /// Constant `kn` and `ks` for every contact.
    Linear {
        /// Normal stiffness.
        kn: f64,
        /// Tangential stiffness.
        ks: Tangential,
    },
    /// LAMMPS `gran/hertz/history` with its `Kn`, `Kt` (pressure units).
    HertzLammps {
        /// LAMMPS's `Kn`.
        kn: f64,
        /// LAMMPS's `Kt`.
        kt: f64,
    },
    /// Hertz-Mindlin from material data per particle type (`materials[t - 1]` for type `t`;
    /// a single entry applies to every type).
    HertzMindlin {
        /// Materials by type.
        materials: Vec<Material>,
    },
}

/// Per-contact stiffnesses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stiffness {
    /// Normal stiffness per contact.
    pub kn: Vec<f64>,
    /// Tangential stiffness per contact.
    pub ks: Vec<f64>,
    /// Contacts that got zero stiffness (a Hertz law at zero or negative overlap).
    pub zero_stiffness: usize,
}

impl Stiffness {
    /// Whether every contact has the same `kn` and the same `ks`.
    pub fn uniform(&self) -> Option<(f64, f64)> {
        let (kn0, ks0) = (*self.kn.first()?, *self.ks.first()?);
        (self.kn.iter().all(|k| *k == kn0) && self.ks.iter().all(|k| *k == ks0))
            .then_some((kn0, ks0))
    }
}

fn check(name: &str, v: f64, allow_zero: bool) -> Result<()> {
    if !v.is_finite() || v < 0.0 || (!allow_zero && v == 0.0) {
        return Err(Error::Invalid(format!(
            "{name} = {v}: expected a finite {} number",
            if allow_zero {
                "non-negative"
            } else {
                "positive"
            }
        )));
    }
    Ok(())
}

/// Hertz-Mindlin materials, one per particle type, as a command line writes them:
/// `E:nu[,E:nu...]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Materials(pub Vec<Material>);

impl std::str::FromStr for Materials {
    type Err = Error;
    fn from_str(spec: &str) -> Result<Materials> {
        parse_materials(spec).map(Materials)
    }
}

fn parse_materials(spec: &str) -> Result<Vec<Material>> {
    spec.split(',')
        .map(|part| {
            let (e, nu) = part
                .split_once(':')
                .ok_or_else(|| Error::Invalid(format!("material `{part}`: expected E:nu")))?;
            Ok(Material {
                youngs_modulus: number(e, "Young's modulus")?,
                poisson_ratio: number(nu, "Poisson ratio")?,
            })
        })
        .collect()
}

/// LAMMPS `gran/hertz/history` constants as a command line writes them: `Kn,Kt`.
pub fn parse_hertz_lammps(spec: &str) -> Result<ContactLaw> {
    let (kn, kt) = spec
        .split_once(',')
        .ok_or_else(|| Error::Invalid(format!("Hertz constants `{spec}`: expected Kn,Kt")))?;
    Ok(ContactLaw::HertzLammps {
        kn: number(kn, "Kn")?,
        kt: number(kt, "Kt")?,
    })
}

fn number(s: &str, what: &str) -> Result<f64> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| Error::Invalid(format!("{what}: `{s}` is not a number")))
}

impl ContactLaw {
    /// Whether the law gives contacts a tangential stiffness (decided before any data is
    /// read: a linear law with `ks = 0` does not).
    pub fn has_tangential(&self) -> bool {
        match self {
            ContactLaw::Linear {
                ks: Tangential::Value(v) | Tangential::Ratio(v),
                ..
            } => *v > 0.0,
            ContactLaw::HertzLammps { kt, .. } => *kt > 0.0,
            ContactLaw::HertzMindlin { .. } => true,
        }
    }

    /// A sentence for reports: the law and its parameters.
    pub fn describe(&self) -> String {
        match self {
            ContactLaw::Linear {
                kn,
                ks: Tangential::Value(ks),
            } => format!("linear, kn = {kn:e}, ks = {ks:e} (ks/kn = {:.4})", ks / kn),
            ContactLaw::Linear {
                kn,
                ks: Tangential::Ratio(r),
            } => format!("linear, kn = {kn:e}, ks = {r} kn"),
            ContactLaw::HertzLammps { kn, kt } => format!(
                "Hertz (LAMMPS gran/hertz/history Kn = {kn:e}, Kt = {kt:e}), tangent stiffness at the current overlap"
            ),
            ContactLaw::HertzMindlin { materials } => format!(
                "Hertz-Mindlin tangent stiffness, {}",
                materials
                    .iter()
                    .enumerate()
                    .map(|(k, m)| format!(
                        "type {}: E = {:e}, nu = {}",
                        k + 1,
                        m.youngs_modulus,
                        m.poisson_ratio
                    ))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<()> {
        match self {
            ContactLaw::Linear { kn, ks } => {
                check("kn", *kn, false)?;
                match ks {
                    Tangential::Value(v) => check("ks", *v, true),
                    Tangential::Ratio(r) => check("ks/kn", *r, true),
                }
            }
            ContactLaw::HertzLammps { kn, kt } => {
                check("Kn", *kn, false)?;
                check("Kt", *kt, true)
            }
            ContactLaw::HertzMindlin { materials } => {
                if materials.is_empty() {
                    return Err(Error::Invalid(
                        "Hertz-Mindlin needs at least one material".into(),
                    ));
                }
                for m in materials {
                    check("Young's modulus", m.youngs_modulus, false)?;
                    if !(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5) {
                        return Err(Error::Invalid(format!(
                            "Poisson ratio {}: expected -1 < ν < 0.5",
                            m.poisson_ratio
                        )));
                    }
                }
                Ok(())
            }
        }
    }

    /// `kn, ks` of every contact, on every core. An error names the first contact, in list
    /// order, whose particle type has no material.
    pub fn stiffness(&self, packing: &Packing, contacts: &Contacts) -> Result<Stiffness> {
        self.validate()?;
        let m = contacts.len();
        let (mut kn, mut ks) = (vec![0.0; m], vec![0.0; m]);
        const CHUNK: usize = 1 << 14;
        let firsts: Vec<Result<()>> = kn
            .par_chunks_mut(CHUNK)
            .zip(ks.par_chunks_mut(CHUNK))
            .zip(contacts.list.par_chunks(CHUNK))
            .map(|((kn, ks), cs)| {
                for ((n, s), c) in kn.iter_mut().zip(ks.iter_mut()).zip(cs) {
                    (*n, *s) = self.pair_stiffness(packing, c)?;
                }
                Ok(())
            })
            .collect();
        firsts.into_iter().collect::<Result<()>>()?;
        let zero_stiffness = kn.par_iter().filter(|&&n| n == 0.0).count();
        Ok(Stiffness {
            kn,
            ks,
            zero_stiffness,
        })
    }

    /// `(kn, ks)` of one contact.
    fn pair_stiffness(&self, packing: &Packing, c: &super::detect::Contact) -> Result<(f64, f64)> {
        let r = &packing.radii;
        let r_star = || r[c.a()] * r[c.b()] / (r[c.a()] + r[c.b()]);
        Ok(match self {
            ContactLaw::Linear { kn, ks } => (
                *kn,
                match ks {
                    Tangential::Value(v) => *v,
                    Tangential::Ratio(q) => q * kn,
                },
            ),
            ContactLaw::HertzLammps { kn, kt } => {
                let a = (r_star() * c.overlap.max(0.0)).sqrt();
                (1.5 * kn * a, kt * a)
            }
            ContactLaw::HertzMindlin { materials } => {
                let mat = |i: usize| -> Result<Material> {
                    let t = packing.types[i] as usize;
                    material_of_type(materials, t).ok_or_else(|| {
                        Error::Invalid(format!(
                            "particle type {t} has no material ({} given)",
                            materials.len()
                        ))
                    })
                };
                let (ma, mb) = (mat(c.a())?, mat(c.b())?);
                let (e_star, g_star) = hertz_moduli(ma, mb);
                let a = (r_star() * c.overlap.max(0.0)).sqrt();
                (2.0 * e_star * a, 8.0 * g_star * a)
            }
        })
    }
}

impl ContactLaw {
    /// The compressive normal force of a contact with tangent stiffness `kn` at `overlap`:
    /// `kn δ` for the linear law, `(2/3) kn δ` for the Hertz laws (`F ∝ δ^{3/2}`); zero for
    /// contacts that do not overlap.
    pub fn normal_force(&self, kn: f64, overlap: f64) -> f64 {
        let d = overlap.max(0.0);
        match self {
            ContactLaw::Linear { .. } => kn * d,
            ContactLaw::HertzLammps { .. } | ContactLaw::HertzMindlin { .. } => 2.0 / 3.0 * kn * d,
        }
    }
}

/// The material of particle type `t` (1-based, as dumps number them): the only one when one
/// is given for all, else the `t`-th; `None` when there is no `t`-th.
pub fn material_of_type(materials: &[Material], t: usize) -> Option<Material> {
    if materials.len() == 1 {
        Some(materials[0])
    } else {
        materials.get(t.wrapping_sub(1)).copied()
    }
}

/// The effective moduli `E*` and `G*` of a Hertz-Mindlin contact between two materials.
pub fn hertz_moduli(a: Material, b: Material) -> (f64, f64) {
    let inv_e = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus
        + (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus;
    let inv_g = 2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus
        + 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus;
    (1.0 / inv_e, 1.0 / inv_g)
}
