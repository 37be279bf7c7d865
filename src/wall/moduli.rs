//! The moduli a set of walls can impose and measure. Each pair of parallel flat walls normal
//! to an axis `k` (a *walled axis*) has one moving wall; moving it normal to itself is a
//! uniaxial strain `ε_kk` with the other walls held, moving it along a periodic axis `j` a
//! simple shear `γ_jk`. From the response to those loads (one per normal, one per periodic
//! tangent, so the number of load cases follows the wall set):
//!
//! - `C_kkkk = dσ_kk/dε_kk` from the moving wall's normal traction (oedometric for one pair of
//!   walls, the diagonal of a triaxial cell's block);
//! - `C_iikk = dσ_ii/dε_kk` for every other axis `i`: from the traction on the moving wall of
//!   axis `i` when `i` is walled (so both `C_iikk` and `C_kkii` are measured, and agree when
//!   the stiffness is symmetric), from the change of the pair force sum over the volume when
//!   `i` is periodic (the wall contacts' arms run along their walls' axes and add nothing to
//!   `σ_ii` there);
//! - `C_jkjk = dσ_jk/dγ_jk` for every periodic axis `j` (tensor components: `G` of an
//!   isotropic solid; `γ` the engineering shear strain, the wall's displacement over the gap),
//!   from the moving wall's tangential traction. (Along a walled axis the side walls do not
//!   follow a simple shear: no shear is reported there.)
//!
//! Inside a cylinder along the walls' axis only the oedometric modulus is reported, over the
//! cylinder's section.

use crate::estimate::network::walled::WalledResponse;
use serde::{Serialize, Serializer};
use std::fmt;

/// A Cartesian axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// x (index 0).
    X,
    /// y (index 1).
    Y,
    /// z (index 2).
    Z,
}

impl Axis {
    /// The three axes in order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// The axis of index 0, 1, 2 (`None` otherwise).
    pub fn from_index(k: usize) -> Option<Axis> {
        Axis::ALL.get(k).copied()
    }

    /// Its index 0, 1, 2.
    pub fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        })
    }
}

impl Serialize for Axis {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The four tensor indices of a stiffness component `C_ijkl`; displayed (and serialised) as
/// `C_xxzz`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Component(pub [Axis; 4]);

impl Component {
    /// `C_iikk`.
    pub fn normal(i: Axis, k: Axis) -> Component {
        Component([i, i, k, k])
    }

    /// `C_jkjk`.
    pub fn shear(j: Axis, k: Axis) -> Component {
        Component([j, k, j, k])
    }
}

impl fmt::Display for Component {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c, d] = self.0;
        write!(f, "C_{a}{b}{c}{d}")
    }
}

impl std::str::FromStr for Component {
    type Err = String;

    /// `C_xxzz` (the form [`fmt::Display`] writes).
    fn from_str(s: &str) -> std::result::Result<Component, String> {
        let bad = || format!("{s:?}: expected C_ and four of x, y, z (C_xxzz)");
        let rest = s.strip_prefix("C_").ok_or_else(bad)?;
        let axes: Vec<Axis> = rest
            .chars()
            .map(|c| match c {
                'x' => Some(Axis::X),
                'y' => Some(Axis::Y),
                'z' => Some(Axis::Z),
                _ => None,
            })
            .collect::<Option<_>>()
            .ok_or_else(bad)?;
        let four: [Axis; 4] = axes.try_into().map_err(|_| bad())?;
        Ok(Component(four))
    }
}

impl Serialize for Component {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// How a wall modulus is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// The moving wall's normal traction per its normal strain.
    Normal,
    /// Inside a cylinder: the lid's normal traction over the cylinder's section.
    Confined,
    /// The normal traction on another walled axis's moving wall per a normal strain.
    Coupling,
    /// The pair force sum over the volume (a periodic axis) per a normal strain.
    Lateral,
    /// The moving wall's tangential traction per engineering shear strain.
    Shear,
}

impl fmt::Display for Measure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Measure::Normal => "normal wall traction per normal strain (the other walls held)",
            Measure::Confined => {
                "oedometric in the cylinder: normal wall traction over its cross-section per normal strain"
            }
            Measure::Coupling => "normal traction on the other axis's wall per normal strain",
            Measure::Lateral => "lateral: pair force sum over V per normal strain",
            Measure::Shear => "simple shear: tangential wall traction per engineering shear strain",
        })
    }
}

/// One modulus of a walled sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallModulus {
    /// `C_zzzz`, `C_xzxz`, ...
    #[serde(rename = "name")]
    pub component: Component,
    /// Its value.
    pub value: f64,
    /// How it is measured.
    pub measure: Measure,
}

/// One walled axis of a probe: the pair of parallel walls normal to it, the moving one of
/// which the solve loads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WalledAxis {
    /// The axis the walls are normal to.
    pub axis: Axis,
    /// The moving wall (its index in the wall list).
    pub wall: usize,
    /// Whether the moving wall is the upper one (inward normal `-e_k`).
    pub upper: bool,
    /// The gap between the walls, `H_k`.
    pub gap: f64,
    /// The moving wall's area (per periodic cell; the product of the extents along the other
    /// two axes, or a confining cylinder's section), `A_k`.
    pub area: f64,
    /// Inside a cylinder along the axis: only the normal modulus means anything.
    pub confined: bool,
}

/// One load case of the walled solve: the moving wall of `axes[axis]` displaced by a unit
/// along `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadCase {
    /// The walled axis (index into the probe's axes) whose moving wall moves.
    pub walled: usize,
    /// The direction it moves along.
    pub direction: Axis,
}

/// The load cases of a probe: for each walled axis its normal, then (unless confined) every
/// periodic axis along it.
pub fn load_cases(axes: &[WalledAxis], periodic: [bool; 3]) -> Vec<LoadCase> {
    let mut out = Vec::new();
    for (w, a) in axes.iter().enumerate() {
        out.push(LoadCase {
            walled: w,
            direction: a.axis,
        });
        if a.confined {
            continue;
        }
        for j in Axis::ALL {
            if j != a.axis && periodic[j.index()] {
                out.push(LoadCase {
                    walled: w,
                    direction: j,
                });
            }
        }
    }
    out
}

/// The moduli a walled sample means, with the geometry they were measured over.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallModuli {
    /// The walled axes.
    pub axes: Vec<WalledAxis>,
    /// The volume the pair force sum is taken over.
    pub volume: f64,
    /// The moduli: the normal ones first, then the couplings, then the shears.
    pub moduli: Vec<WallModulus>,
}

impl WallModuli {
    /// The moduli from the response `r` to the `loads` (as [`load_cases`] gives them; the
    /// response's forces indexed by wall), over the walled `axes`, with the pair force sum over
    /// `volume`.
    pub fn from_response(
        r: &WalledResponse,
        axes: &[WalledAxis],
        loads: &[LoadCase],
        volume: f64,
    ) -> WallModuli {
        let mut normal = Vec::new();
        let mut coupling = Vec::new();
        let mut shear = Vec::new();
        let sign = |a: &WalledAxis| if a.upper { 1.0 } else { -1.0 };
        for (l, load) in loads.iter().enumerate() {
            let a = &axes[load.walled];
            let (k, j) = (a.axis, load.direction);
            // A unit displacement d: strain s_k d / H_k (ε_kk or γ_jk); traction on wall
            // w of axis i: σ_ji = s_i F_j / A_i.
            let force = |w: usize, c: Axis| r.force[l].get(w).map_or(0.0, |f| f[c.index()]);
            if j != k {
                shear.push(WallModulus {
                    component: Component::shear(j, k),
                    value: force(a.wall, j) * a.gap / a.area,
                    measure: Measure::Shear,
                });
                continue;
            }
            normal.push(WallModulus {
                component: Component::normal(k, k),
                value: force(a.wall, k) * a.gap / a.area,
                measure: if a.confined {
                    Measure::Confined
                } else {
                    Measure::Normal
                },
            });
            if a.confined {
                continue;
            }
            for i in Axis::ALL.into_iter().filter(|i| *i != k) {
                let value = match axes.iter().find(|b| b.axis == i) {
                    Some(b) => sign(a) * sign(b) * force(b.wall, i) * a.gap / b.area,
                    None => sign(a) * r.pair_virial[l][i.index()][i.index()] * a.gap / volume,
                };
                coupling.push(WallModulus {
                    component: Component::normal(i, k),
                    value,
                    measure: if axes.iter().any(|b| b.axis == i) {
                        Measure::Coupling
                    } else {
                        Measure::Lateral
                    },
                });
            }
        }
        normal.extend(coupling);
        normal.extend(shear);
        WallModuli {
            axes: axes.to_vec(),
            volume,
            moduli: normal,
        }
    }

    /// The value of a component, when the walls measure it.
    pub fn get(&self, c: Component) -> Option<f64> {
        self.moduli
            .iter()
            .find(|m| m.component == c)
            .map(|m| m.value)
    }

    /// The walled axis `k`'s entry, when the probe has one.
    pub fn axis(&self, k: Axis) -> Option<&WalledAxis> {
        self.axes.iter().find(|a| a.axis == k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_display_their_four_indices() {
        assert_eq!(Component::normal(Axis::X, Axis::Z).to_string(), "C_xxzz");
        assert_eq!(Component::shear(Axis::Y, Axis::Z).to_string(), "C_yzyz");
        assert_eq!(Axis::from_index(1), Some(Axis::Y));
        assert_eq!(Axis::from_index(3), None);
        for c in ["C_zzzz", "C_xzxz", "C_yyxx"] {
            assert_eq!(c.parse::<Component>().unwrap().to_string(), c);
        }
        for bad in ["C_zzz", "C_zzzzz", "zzzz", "C_zzwz"] {
            assert!(bad.parse::<Component>().is_err(), "{bad}");
        }
        assert_eq!(
            serde_json::to_string(&Component::normal(Axis::Z, Axis::Z)).unwrap(),
            "\"C_zzzz\""
        );
    }

    #[test]
    fn load_cases_follow_the_wall_set() {
        let a = |axis, confined| WalledAxis {
            axis,
            wall: 0,
            upper: true,
            gap: 1.0,
            area: 1.0,
            confined,
        };
        // z walls, x y periodic: the normal and two shears.
        let z = load_cases(&[a(Axis::Z, false)], [true, true, false]);
        assert_eq!(
            z.iter().map(|l| l.direction).collect::<Vec<_>>(),
            [Axis::Z, Axis::X, Axis::Y]
        );
        // A triaxial cell: three normals, no shear.
        let t = load_cases(
            &[a(Axis::X, false), a(Axis::Y, false), a(Axis::Z, false)],
            [false; 3],
        );
        assert_eq!(t.len(), 3);
        assert!(t.iter().enumerate().all(|(w, l)| l.walled == w));
        // x and y walls, z periodic: each pair's normal and its shear along z.
        let s = load_cases(
            &[a(Axis::X, false), a(Axis::Y, false)],
            [false, false, true],
        );
        assert_eq!(
            s.iter().map(|l| l.direction).collect::<Vec<_>>(),
            [Axis::X, Axis::Z, Axis::Y, Axis::Z]
        );
        assert_eq!(
            load_cases(&[a(Axis::Z, true)], [true, true, false]).len(),
            1
        );
    }
}
