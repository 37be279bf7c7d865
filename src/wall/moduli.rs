//! The moduli a pair of parallel walls can impose and measure: moving one wall normal to
//! itself is an oedometric strain, moving it along itself a simple shear. For walls normal
//! to z (the moving one at the top): `C_zzzz = dσ_zz/dε_zz`, `C_xzxz = dσ_xz/dγ_xz`,
//! `C_yzyz = dσ_yz/dγ_yz` (tensor components: `G` of an isotropic solid; `γ` the engineering
//! shear strain, the wall's displacement over the gap) from the wall traction, and the
//! lateral couplings `C_xxzz`, `C_yyzz` from the change of the pair force sum (the wall
//! contacts, with their arms along z, add nothing to σ_xx or σ_yy). Inside a cylinder along
//! the walls' axis only the oedometric modulus is reported, over the cylinder's section.

use crate::estimate::network::walled::WalledResponse;
use serde::Serialize;

/// One modulus of a walled sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallModulus {
    /// `C_zzzz`, `C_xzxz`, ...
    pub name: String,
    /// Its value.
    pub value: f64,
    /// How it is measured.
    pub measure: &'static str,
}

/// The moduli a walled sample means, with the geometry they were measured over.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallModuli {
    /// The axis the walls are normal to (0, 1, 2).
    pub axis: usize,
    /// The moving wall's area per periodic cell, `A`.
    pub area: f64,
    /// The gap between the walls, `H`.
    pub gap: f64,
    /// The moduli, oedometric first.
    pub moduli: Vec<WallModulus>,
}

const AXES: [char; 3] = ['x', 'y', 'z'];

impl WallModuli {
    /// The moduli from the response to unit displacements of the moving wall, whose inward
    /// normal is `-s e_k` (`s = +1` for the upper wall), over the area `A`, the gap `H` and
    /// the volume `V` (for the force sum).
    pub fn from_response(
        r: &WalledResponse,
        axis: usize,
        upper: bool,
        area: f64,
        gap: f64,
        volume: f64,
    ) -> WallModuli {
        let k = axis;
        let s = if upper { 1.0 } else { -1.0 };
        // Unit displacement d along axis j: strain s d / H (ε_kk or γ_jk); traction
        // σ_jk = s F_j / A; so C = F_j H / A for both signs of s.
        let traction = |j: usize| r.force[j][j] * gap / area;
        let (i1, i2) = match k {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let name4 = |a: usize, b: usize, c: usize, d: usize| {
            format!("C_{}{}{}{}", AXES[a], AXES[b], AXES[c], AXES[d])
        };
        let lateral = |i: usize| s * r.pair_virial[k][i][i] * gap / volume;
        let mut moduli = vec![WallModulus {
            name: name4(k, k, k, k),
            value: traction(k),
            measure: "oedometric: normal wall traction per normal strain",
        }];
        for i in [i1, i2] {
            moduli.push(WallModulus {
                name: name4(i, k, i, k),
                value: traction(i),
                measure: "simple shear: tangential wall traction per engineering shear strain",
            });
        }
        for i in [i1, i2] {
            moduli.push(WallModulus {
                name: name4(i, i, k, k),
                value: lateral(i),
                measure: "lateral: pair force sum over V per normal strain",
            });
        }
        WallModuli {
            axis,
            area,
            gap,
            moduli,
        }
    }

    /// Keep only the oedometric modulus: inside a cylinder, moving the lid sideways is no
    /// simple shear, and the lateral stress is the cylinder's, not the pair force sum's.
    pub fn confine(&mut self) {
        self.moduli.truncate(1);
        self.moduli[0].measure = "oedometric in the cylinder: normal wall traction over its cross-section per normal strain";
    }

    /// The modulus of this name.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.moduli.iter().find(|m| m.name == name).map(|m| m.value)
    }
}
