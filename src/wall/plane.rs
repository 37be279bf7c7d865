//! The wall planes of a packing: from the box's non-periodic faces, or as a scene declares
//! them (`[[walls]]`: a point, an inward normal, optionally the wall's own `kn`, `kt`).

use crate::cell::Cell;
use crate::error::{Error, Result};
use crate::vec3::{dot, norm};
use serde::{Deserialize, Serialize};

/// A wall as a scene declares it (`[[walls]]`).
///
/// ```toml
/// [[walls]]
/// point = [0.0, 0.0, 9.77]
/// normal = [0.0, 0.0, -1.0]   # into the packing
/// kn = 1e5                     # optional: the pair law's by default
/// kt = 28571.428571428572
/// moves = true                 # the wall the probe moves (default: the upper one)
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// A point of the plane.
    pub point: [f64; 3],
    /// The plane's normal, pointing into the packing (normalised on use).
    pub normal: [f64; 3],
    /// The wall's own normal stiffness (a linear wall law); the pair law's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// The wall's own tangential stiffness (with `kn`); `kn`'s share of the pair law when
    /// absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt: Option<f64>,
    /// Whether this is the wall the probe moves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moves: Option<bool>,
}

/// Where a wall came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WallSource {
    /// A non-periodic face of the box (`axis` 0, 1, 2; `upper` for the `hi` face).
    BoxFace {
        /// The axis.
        axis: usize,
        /// The `hi` face.
        upper: bool,
    },
    /// The scene's `[[walls]]`, entry `index` (from 0).
    Scene {
        /// Entry in the scene's list.
        index: usize,
    },
}

/// The contact law of a wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WallLaw {
    /// The pair law, with the wall as a particle of infinite radius.
    Pair,
    /// Constant springs of the wall's own.
    Linear {
        /// Normal stiffness.
        kn: f64,
        /// Tangential stiffness.
        kt: f64,
    },
}

/// One rigid plane wall.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plane {
    /// A point of the plane.
    pub point: [f64; 3],
    /// Unit normal into the packing.
    pub normal: [f64; 3],
    /// Its contact law.
    pub law: WallLaw,
    /// Where it came from.
    pub source: WallSource,
    /// Whether the probe moves it (the others stay).
    pub moves: bool,
}

impl Plane {
    /// Signed distance of `x` from the plane, positive on the packing's side.
    pub fn distance(&self, x: [f64; 3]) -> f64 {
        let d = [
            x[0] - self.point[0],
            x[1] - self.point[1],
            x[2] - self.point[2],
        ];
        dot(d, self.normal)
    }

    /// The axis the plane is normal to, when it is normal to one (within 1e-12).
    pub fn axis(&self) -> Option<usize> {
        (0..3).find(|&k| (self.normal[k].abs() - 1.0).abs() < 1e-12)
    }

    /// A short description: `z = 9.77 (normal -z), the box's upper z face, pair law`.
    pub fn describe(&self) -> String {
        let at = match self.axis() {
            Some(k) => format!(
                "{} = {:.6} (normal {}{})",
                AXES[k],
                self.point[k],
                if self.normal[k] > 0.0 { '+' } else { '-' },
                AXES[k]
            ),
            None => format!("through {:?} with normal {:?}", self.point, self.normal),
        };
        let from = match self.source {
            WallSource::BoxFace { axis, upper } => format!(
                "the box's {} {} face",
                if upper { "upper" } else { "lower" },
                AXES[axis]
            ),
            WallSource::Scene { index } => format!("the scene's [[walls]] entry {}", index + 1),
        };
        let law = match self.law {
            WallLaw::Pair => "the pair law (wall = a particle of infinite radius)".to_string(),
            WallLaw::Linear { kn, kt } => format!("its own kn = {kn:e}, kt = {kt:e}"),
        };
        format!(
            "{at}, from {from}, {law}{}",
            if self.moves {
                ", moved by the probe"
            } else {
                ""
            }
        )
    }
}

const AXES: [char; 3] = ['x', 'y', 'z'];

/// The walls of a packing: the scene's `specs` when it declares some, else the two faces of
/// every axis that `periodic` leaves open (an orthogonal box; for a triclinic one only the
/// faces normal to z are planes of constant coordinate). The upper face of the last open
/// axis is the one a probe moves, unless a declared wall says `moves = true`.
pub fn planes(cell: &Cell, periodic: [bool; 3], specs: &[WallSpec]) -> Result<Vec<Plane>> {
    if !specs.is_empty() {
        return declared(specs);
    }
    let d = cell.dim.n();
    let open: Vec<usize> = (0..d).filter(|k| !periodic[*k]).collect();
    let mut out = Vec::new();
    for &k in &open {
        if k < 2 && !cell.is_orthogonal() {
            return Err(Error::Invalid(format!(
                "the {} faces of a triclinic box are not walls granmod can take from the box: declare the walls in the scene ([[walls]])",
                AXES[k]
            )));
        }
        let lo = cell.origin[k];
        let hi = lo + cell.edges[k][k];
        for (upper, at, sign) in [(false, lo, 1.0), (true, hi, -1.0)] {
            let mut point = [0.0; 3];
            point[k] = at;
            let mut normal = [0.0; 3];
            normal[k] = sign;
            out.push(Plane {
                point,
                normal,
                law: WallLaw::Pair,
                source: WallSource::BoxFace { axis: k, upper },
                moves: upper && Some(&k) == open.last(),
            });
        }
    }
    Ok(out)
}

fn declared(specs: &[WallSpec]) -> Result<Vec<Plane>> {
    let mut out = Vec::with_capacity(specs.len());
    for (index, s) in specs.iter().enumerate() {
        let len = norm(s.normal);
        let finite = s.point.iter().chain(&s.normal).all(|v| v.is_finite());
        if !finite || len == 0.0 || !len.is_finite() {
            return Err(Error::Invalid(format!(
                "[[walls]] entry {}: point {:?}, normal {:?}: expected finite numbers and a non-zero normal",
                index + 1,
                s.point,
                s.normal
            )));
        }
        let law = match (s.kn, s.kt) {
            (None, None) => WallLaw::Pair,
            (Some(kn), kt) if kn.is_finite() && kn > 0.0 => {
                let kt = kt.unwrap_or(0.0);
                if !kt.is_finite() || kt < 0.0 {
                    return Err(Error::Invalid(format!(
                        "[[walls]] entry {}: kt = {kt}: expected a finite non-negative number",
                        index + 1
                    )));
                }
                WallLaw::Linear { kn, kt }
            }
            (kn, _) => {
                return Err(Error::Invalid(format!(
                    "[[walls]] entry {}: kn = {kn:?}: expected a finite positive kn (kt alone is not a law)",
                    index + 1
                )));
            }
        };
        out.push(Plane {
            point: s.point,
            normal: s.normal.map(|v| v / len),
            law,
            source: WallSource::Scene { index },
            moves: s.moves.unwrap_or(false),
        });
    }
    if !out.iter().any(|p| p.moves) {
        // The upper wall of the first axis a wall is normal to: the one whose inward normal
        // points down that axis.
        if let Some(p) = out.iter_mut().find(|p| p.normal.iter().any(|v| *v < -0.5)) {
            p.moves = true;
        }
    }
    Ok(out)
}
