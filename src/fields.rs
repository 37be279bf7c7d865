//! Per-particle fields of an analysed frame, for looking at a packing particle by particle:
//! coordination, the rattler flag, the local volume `V^a`, the local fabric's eigenvalues and
//! status, and the local strain under a chosen loading (the best fit of each particle's own
//! contact displacements in the exact network response, eqn 21 read particle by particle),
//! and, when a prestressed stiffness has negative modes, the worst of them particle by particle.

use crate::analysis::AnalysisResult;
use crate::cell::Dim;
use crate::error::{Error, Result};
use crate::estimate::fabric::{LocalStatus, Mat3, apply};
pub use crate::packing::Field;
use crate::tensor::{sym_dim, vd_coords};

fn field(name: &str, values: Vec<f64>) -> Field {
    Field {
        name: name.into(),
        values,
    }
}

const AXES: [char; 3] = ['x', 'y', 'z'];

/// The fields of an analysis that kept its per-particle data (a plan with
/// [`crate::plan::Plan::particle_data`]). With `loading`, the local strain
/// under that (tensor) strain is added; it needs the network response.
pub fn particle_fields(a: &AnalysisResult, loading: Option<Mat3>) -> Result<Vec<Field>> {
    let data = a.particle_data.as_ref().ok_or_else(|| {
        Error::Invalid("per-particle fields need the analysis to keep its particle data".into())
    })?;
    let n = a.particles;
    let d = a.dimension;
    let mut out = vec![
        field(
            "coordination",
            a.coordination
                .per_particle
                .iter()
                .map(|&z| f64::from(z))
                .collect(),
        ),
        field(
            "rattler",
            a.coordination
                .rattler
                .iter()
                .map(|&r| f64::from(u8::from(r)))
                .collect(),
        ),
        field("local_volume", a.volumes.local.clone()),
    ];
    for k in 0..d {
        out.push(field(
            &format!("fabric_eigenvalue_{}", k + 1),
            data.local
                .fabrics
                .iter()
                .map(|f| f.eigenvalues[k])
                .collect(),
        ));
    }
    out.push(field(
        "fabric_status",
        data.local
            .fabrics
            .iter()
            .map(|f| match f.status {
                LocalStatus::Regular => 0.0,
                LocalStatus::NoContacts => 1.0,
                LocalStatus::Singular => 2.0,
                LocalStatus::IllConditioned => 3.0,
                LocalStatus::NonFinite => 4.0,
            })
            .collect(),
    ));
    out.extend(unstable_mode_fields(a, d));
    if let Some(eps) = loading {
        let fluct = data.fluctuations.as_ref().ok_or_else(|| {
            Error::Invalid(
                "the local strain field needs the network response: turn estimates.network on"
                    .into(),
            )
        })?;
        let strain = local_strain(a, eps, fluct)?;
        for i in 0..d {
            for j in i..d {
                out.push(field(
                    &format!("local_strain_{}{}", AXES[i], AXES[j]),
                    strain.iter().map(|e| e[i][j]).collect(),
                ));
            }
        }
    }
    debug_assert!(out.iter().all(|f| f.values.len() == n));
    Ok(out)
}

/// The worst unstable mode of a prestressed network (translation and arc-length rotation of
/// each particle, the mode normalised to unit length) and its squared amplitude per particle,
/// so that a viewer colours where the mode lives; nothing when the stiffness had no negative
/// mode. 2D packings have one rotation (about z).
fn unstable_mode_fields(a: &AnalysisResult, d: usize) -> Vec<Field> {
    let Some(u) = a.network.as_ref().and_then(|r| r.unstable.as_ref()) else {
        return Vec::new();
    };
    if u.mode.len() != a.particles {
        return Vec::new();
    }
    let rotations: &[usize] = if d == 2 { &[5] } else { &[3, 4, 5] };
    let names = ["ux", "uy", "uz", "rx", "ry", "rz"];
    let mut out: Vec<Field> = (0..d)
        .chain(rotations.iter().copied())
        .map(|k| {
            field(
                &format!("unstable_mode_{}", names[k]),
                u.mode.iter().map(|m| m[k]).collect(),
            )
        })
        .collect();
    out.push(field(
        "unstable_mode_amplitude",
        u.mode
            .iter()
            .map(|m| m.iter().map(|v| v * v).sum())
            .collect(),
    ));
    out
}

/// The symmetric local strain of every particle under the mean strain `eps`:
/// `ε^a = sym((1/(2V^a)) Σ_{c∈a} Δ^c ⊗ A^a l^c)`, with `Δ = ε·l + ũ_b - ũ_a` the relative
/// displacement of the centres in the network response. A particle whose contacts deform
/// affinely gets `ε^a = ε` exactly (`F^a A^a = I`); particles left out by the local-fabric
/// policy, and those without contacts, get zero.
fn local_strain(a: &AnalysisResult, eps: Mat3, fluct: &[Vec<[f64; 3]>]) -> Result<Vec<Mat3>> {
    let data = a
        .particle_data
        .as_ref()
        .ok_or_else(|| Error::Invalid("no particle data".into()))?;
    let dim = if a.dimension == 2 {
        Dim::Two
    } else {
        Dim::Three
    };
    let d = a.dimension;
    let m = sym_dim(dim);
    if fluct.len() != m {
        return Err(Error::Invalid(format!(
            "{} fluctuation fields for {m} basis strains",
            fluct.len()
        )));
    }
    // Coordinates of eps in the orthonormal basis of symmetric tensors.
    let mut c = vec![0.0; m];
    let mut u = [0.0; 6];
    for i in 0..d {
        for j in 0..d {
            let mut ei = [0.0; 3];
            let mut ej = [0.0; 3];
            ei[i] = 1.0;
            ej[j] = 1.0;
            vd_coords(dim, ei, ej, &mut u);
            for k in 0..m {
                c[k] += eps[i][j] * u[k];
            }
        }
    }
    let n = a.particles;
    let mut disp = vec![[0.0; 3]; n];
    for (k, f) in fluct.iter().enumerate() {
        for (p, v) in disp.iter_mut().zip(f) {
            for x in 0..3 {
                p[x] += c[k] * v[x];
            }
        }
    }
    let mut out = vec![[[0.0; 3]; 3]; n];
    for ct in &data.contacts {
        let mut delta = [0.0; 3];
        for i in 0..d {
            delta[i] = (0..d).map(|j| eps[i][j] * ct.l[j]).sum::<f64>() + disp[ct.b()][i]
                - disp[ct.a()][i];
        }
        // Seen from b, both Δ and l change sign: the product does not.
        for p in [ct.a(), ct.b()] {
            if !data.local.included[p] {
                continue;
            }
            let g = apply(&data.local.fabrics[p].a, ct.l);
            let w = 1.0 / (2.0 * a.volumes.local[p]);
            for i in 0..d {
                for j in 0..d {
                    out[p][i][j] += w * delta[i] * g[j];
                }
            }
        }
    }
    for e in &mut out {
        for i in 0..d {
            for j in i + 1..d {
                let s = 0.5 * (e[i][j] + e[j][i]);
                e[i][j] = s;
                e[j][i] = s;
            }
        }
    }
    Ok(out)
}
