//! The inputs of `--prestress` for the network row: the contact forces (the engine's, from a
//! contact dump, or the law's from the overlaps) with their signs kept, and which terms of the
//! incremental stiffness they enter (`estimate::network::incremental`); and the notes the
//! report gives on what was assembled and on the stiffness's unstable modes.

use crate::contact::{Contact, ContactLaw};
use crate::error::{Error, Result};
use crate::estimate::network::{
    IncrementalTerms, MomentArms, NetworkReport, Prestress, StressRate,
};

/// The forces and terms of a prestressed network solve, owned.
#[derive(Debug, Clone)]
pub struct PrestressInput {
    /// Normal force per contact, compressive positive (tensile forces keep their sign).
    pub normal: Vec<f64>,
    /// Tangential force on `b` per contact, from the engine's forces.
    pub tangential: Option<Vec<[f64; 3]>>,
    /// The terms assembled.
    pub terms: IncrementalTerms,
}

impl PrestressInput {
    /// The borrowed view the network solve takes; the tangent is the contact virial's rate.
    pub fn view(&self) -> Prestress<'_> {
        Prestress {
            normal: &self.normal,
            tangential: self.tangential.as_deref(),
            terms: self.terms,
            rate: StressRate::Virial,
        }
    }
}

/// The forces of the kept contacts and the terms they enter. `engine` holds the engine's
/// force on `b` from `a` per contact of `contacts` (aligned with it), when a contact dump
/// gave one and no contact was removed; otherwise the law's normal force from the overlap.
pub fn prestress_input(
    law: &ContactLaw,
    kept: &[Contact],
    kn: &[f64],
    engine: Option<&[[f64; 3]]>,
    arms: MomentArms,
    notes: &mut Vec<String>,
) -> Result<PrestressInput> {
    let hertz = matches!(
        law,
        ContactLaw::HertzLammps { .. } | ContactLaw::HertzMindlin { .. }
    );
    let (normal, tangential) = match engine {
        Some(f) => {
            if f.len() != kept.len() {
                return Err(Error::Invalid(format!(
                    "{} contact forces for {} contacts: the force list must align with the contacts",
                    f.len(),
                    kept.len()
                )));
            }
            let mut normal = Vec::with_capacity(kept.len());
            let mut tangential = Vec::with_capacity(kept.len());
            for (c, f) in kept.iter().zip(f) {
                let n = c.n();
                let fnorm = f[0] * n[0] + f[1] * n[1] + f[2] * n[2];
                normal.push(fnorm);
                tangential.push([
                    f[0] - fnorm * n[0],
                    f[1] - fnorm * n[1],
                    f[2] - fnorm * n[2],
                ]);
            }
            let top = normal.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let has_t = tangential
                .iter()
                .any(|t| t.iter().any(|v| v.abs() > 1e-12 * top));
            let tensile = normal.iter().filter(|v| **v < 0.0).count();
            notes.push(format!(
                "network: prestress from the engine's contact forces{}{}",
                if has_t {
                    " (normal and tangential parts)"
                } else {
                    " (normal part only: the contact dump's force columns have no tangential part, so the tangential terms (b), (c) have nothing to act on)"
                },
                if tensile > 0 {
                    format!("; {tensile} tensile normal forces kept with their sign")
                } else {
                    String::new()
                }
            ));
            (normal, has_t.then_some(tangential))
        }
        None => {
            notes.push(
                "network: prestress from the overlaps and the contact law (normal forces only: the tangential forces live in the engine's history, give a contact dump with force columns for terms (b) and (c))".into(),
            );
            let normal = kept
                .iter()
                .zip(kn)
                .map(|(c, k)| law.normal_force(*k, c.overlap))
                .collect();
            (normal, None)
        }
    };
    let with_t = tangential.is_some();
    let terms = IncrementalTerms {
        normal_geometric: true,
        tangential_geometric: with_t,
        hertz_history: with_t && hertz,
        arms,
    };
    Ok(PrestressInput {
        normal,
        tangential,
        terms,
    })
}

/// The report's notes on a prestressed solve: the terms, the stress rate, the unstable modes.
pub fn prestress_notes(r: &NetworkReport, ids: &[u64]) -> Vec<String> {
    let mut notes = Vec::new();
    let Some(terms) = r.terms else {
        return notes;
    };
    notes.push(format!(
        "network: incremental stiffness with {}; {} stiffness; the tangent is the rate of the contact virial over the reference volume, (1/V0) d(sum f (x) l)/d eps (the Kirchhoff stress rate at zero spin, J(dsigma + sigma tr deps))",
        terms.describe(),
        if r.symmetric {
            "symmetric"
        } else {
            "non-symmetric"
        }
    ));
    if let Some(u) = &r.unstable {
        let shown: Vec<String> = u
            .particles_90
            .iter()
            .take(12)
            .map(|&p| ids.get(p).map_or(p.to_string(), |i| i.to_string()))
            .collect();
        notes.push(format!(
            "network: the stiffness's symmetric part has {} negative modes (the negative pivots of its symmetric indefinite factor); the most negative is {:.3e} of the median contact normal stiffness, carried 90% by {} particles (ids {}{}), {} (rotations carry {:.0}% of it); the load does not excite them (the solve converged)",
            u.count,
            u.lowest_relative,
            u.particles_90.len(),
            shown.join(" "),
            if u.particles_90.len() > shown.len() {
                " ..."
            } else {
                ""
            },
            if u.rolling {
                "a rolling mode"
            } else {
                "not a rolling mode"
            },
            100.0 * u.rotational_share
        ));
        notes.push(search_note(u));
    }
    notes
}

/// How the worst mode was found: the search's preconditioner and how far it converged.
fn search_note(u: &crate::estimate::network::UnstableModes) -> String {
    let preconditioner = match u.neighbourhood {
        Some(p) => format!(
            "the Cholesky factor of K_s + sigma I on the {p} particles around the most negative particle blocks, block Jacobi elsewhere"
        ),
        None => "the Cholesky factor of the whole K_s + sigma I".to_string(),
    };
    format!(
        "network: the worst mode was found by LOBPCG in {} block solves preconditioned by {preconditioner} (sigma {:.2e} of the median diagonal entry), residual |K_s x - lambda x|/|lambda| {:.1e}",
        u.solves, u.shift, u.residual
    )
}
