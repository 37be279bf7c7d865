//! `ITEM: BOX BOUNDS` in its three forms: orthogonal (`xlo xhi` per axis), LAMMPS's restricted
//! triclinic (`xy xz yz`, whose lo/hi are the BOUNDING box, not the cell), and the general
//! triclinic `abc origin` of LAMMPS 2024 and later; each with optional boundary flags.

use super::frame::shorten;
use super::lines::LineReader;
use crate::cell::{Boundary, Cell, Dim};
use crate::error::{ParseErrorKind, Result};
use crate::vec3::{cross, dot};

/// The box as a dump states it.
#[derive(Debug, Clone, PartialEq)]
pub enum BoxShape {
    /// `xlo xhi`, `ylo yhi`, `zlo zhi`.
    Orthogonal {
        /// Lower bounds.
        lo: [f64; 3],
        /// Upper bounds.
        hi: [f64; 3],
    },
    /// `xlo_bound xhi_bound xy`, `ylo_bound yhi_bound xz`, `zlo_bound zhi_bound yz`.
    Triclinic {
        /// Lower bounds of the bounding box.
        lo_bound: [f64; 3],
        /// Upper bounds of the bounding box.
        hi_bound: [f64; 3],
        /// `xy xz yz`.
        tilt: [f64; 3],
    },
    /// `ax ay az xlo`, `bx by bz ylo`, `cx cy cz zlo`.
    General {
        /// Edge vectors.
        edges: [[f64; 3]; 3],
        /// Origin.
        origin: [f64; 3],
    },
}

/// `ITEM: BOX BOUNDS` with its flags.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxBounds {
    /// The shape.
    pub shape: BoxShape,
    /// Boundary flags per axis and end; `pp pp pp` when the dump gives none (LAMMPS's default).
    pub boundary: [[Boundary; 2]; 3],
    /// Whether the dump gave boundary flags.
    pub flags_given: bool,
}

impl BoxBounds {
    /// Parse the rest of an `ITEM: BOX BOUNDS` line and the three lines after it.
    pub fn read(r: &mut LineReader, rest: &str) -> Result<BoxBounds> {
        let words: Vec<&str> = rest.split_whitespace().collect();
        let (form, flag_words) = match words.as_slice() {
            ["xy", "xz", "yz", f @ ..] => (BoundsForm::Triclinic, f),
            ["abc", "origin", f @ ..] => (BoundsForm::General, f),
            f => (BoundsForm::Orthogonal, f),
        };
        let boundary = parse_flags(flag_words).ok_or_else(|| {
            r.error(ParseErrorKind::UnknownBoxFormat {
                found: shorten(&format!("ITEM: BOX BOUNDS {rest}")),
            })
        })?;
        let rows = read_rows(r, form.columns(), rest)?;
        let b = BoxBounds {
            shape: form.shape(&rows),
            boundary,
            flags_given: !flag_words.is_empty(),
        };
        // Reject degenerate boxes here, where the line number is known.
        let cell = b.to_cell(Dim::Three).map_err(|kind| r.error(kind))?;
        let flat = |(k, e): (usize, &[f64; 3])| e[k] <= 0.0;
        if form != BoundsForm::General && cell.edges.iter().enumerate().any(flat) {
            return Err(r.error(ParseErrorKind::DegenerateBox {
                why: "an edge has zero or negative length (hi <= lo)".into(),
            }));
        }
        Ok(b)
    }

    /// For a general triclinic box (`abc origin`), the rotation that takes it into LAMMPS's
    /// restricted form (see [`general_rotation`]); `None` for the other forms.
    pub fn rotation(&self) -> Option<[[f64; 3]; 3]> {
        match &self.shape {
            BoxShape::General { edges, .. } => general_rotation(edges),
            _ => None,
        }
    }

    /// Turn a position given in a general triclinic box's own frame into the restricted
    /// frame, `origin + R (x - origin)`, as LAMMPS's `general_to_restricted_coords` does.
    pub fn to_restricted(&self, r: &[[f64; 3]; 3], x: [f64; 3]) -> [f64; 3] {
        let o = match &self.shape {
            BoxShape::General { origin, .. } => *origin,
            _ => [0.0; 3],
        };
        let d = rotate(r, [x[0] - o[0], x[1] - o[1], x[2] - o[2]]);
        [o[0] + d[0], o[1] + d[1], o[2] + d[2]]
    }

    /// The real cell. For the restricted triclinic form this undoes LAMMPS's bounding box:
    /// `xlo = xlo_bound - min(0, xy, xz, xy+xz)`, `xhi = xhi_bound - max(0, xy, xz, xy+xz)`,
    /// `ylo = ylo_bound - min(0, yz)`, `yhi = yhi_bound - max(0, yz)`. A general triclinic
    /// box is rotated into the restricted form (a along x, b in the xy plane, the origin kept);
    /// its particles must be rotated with [`BoxBounds::to_restricted`].
    pub fn to_cell(&self, dim: Dim) -> std::result::Result<Cell, ParseErrorKind> {
        let (origin, edges) = match &self.shape {
            BoxShape::Orthogonal { lo, hi } => (
                *lo,
                [
                    [hi[0] - lo[0], 0.0, 0.0],
                    [0.0, hi[1] - lo[1], 0.0],
                    [0.0, 0.0, hi[2] - lo[2]],
                ],
            ),
            BoxShape::Triclinic {
                lo_bound,
                hi_bound,
                tilt,
            } => {
                let [xy, xz, yz] = *tilt;
                let xlo = lo_bound[0] - 0f64.min(xy).min(xz).min(xy + xz);
                let xhi = hi_bound[0] - 0f64.max(xy).max(xz).max(xy + xz);
                let ylo = lo_bound[1] - 0f64.min(yz);
                let yhi = hi_bound[1] - 0f64.max(yz);
                let (zlo, zhi) = (lo_bound[2], hi_bound[2]);
                (
                    [xlo, ylo, zlo],
                    [
                        [xhi - xlo, 0.0, 0.0],
                        [xy, yhi - ylo, 0.0],
                        [xz, yz, zhi - zlo],
                    ],
                )
            }
            BoxShape::General { edges, origin } => {
                let r = general_rotation(edges).ok_or_else(|| ParseErrorKind::DegenerateBox {
                    why: "the general triclinic edges a, b, c are not right-handed (a × b · c <= 0), which LAMMPS does not allow".into(),
                })?;
                // As LAMMPS: exact zeros above the diagonal, not rounding residues of R·a, R·b.
                let [a, b, c] = edges.map(|e| rotate(&r, e));
                (*origin, [[a[0], 0.0, 0.0], [b[0], b[1], 0.0], c])
            }
        };
        let cell = Cell {
            origin,
            edges,
            boundary: self.boundary,
            dim,
        };
        let v = Cell {
            dim: Dim::Three,
            ..cell.clone()
        }
        .volume();
        if !(v > 0.0) || !v.is_finite() {
            return Err(ParseErrorKind::DegenerateBox {
                why: format!("the cell has volume {v}"),
            });
        }
        Ok(cell)
    }
}

/// The three forms of `ITEM: BOX BOUNDS`, by the words before the flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BoundsForm {
    /// No words: `lo hi` per axis.
    Orthogonal,
    /// `xy xz yz`: `lo_bound hi_bound tilt` per axis.
    Triclinic,
    /// `abc origin`: an edge vector and one origin component per line.
    General,
}

impl BoundsForm {
    /// The numbers on each of the three bounds lines.
    fn columns(self) -> usize {
        match self {
            BoundsForm::Orthogonal => 2,
            BoundsForm::Triclinic => 3,
            BoundsForm::General => 4,
        }
    }

    /// The shape from the three bounds lines (each padded to four numbers).
    fn shape(self, rows: &[[f64; 4]; 3]) -> BoxShape {
        let column = |k: usize| [rows[0][k], rows[1][k], rows[2][k]];
        match self {
            BoundsForm::Orthogonal => BoxShape::Orthogonal {
                lo: column(0),
                hi: column(1),
            },
            BoundsForm::Triclinic => BoxShape::Triclinic {
                lo_bound: column(0),
                hi_bound: column(1),
                tilt: column(2),
            },
            BoundsForm::General => BoxShape::General {
                edges: rows.map(|row| [row[0], row[1], row[2]]),
                origin: column(3),
            },
        }
    }
}

/// The boundary flags (`pp ff sm` ...), one word per axis; none means periodic everywhere
/// (LAMMPS's default); `None` where the words are not three flag pairs.
fn parse_flags(words: &[&str]) -> Option<[[Boundary; 2]; 3]> {
    let mut out = [[Boundary::Periodic; 2]; 3];
    match words {
        [] => {}
        [_, _, _] => {
            for (axis, w) in out.iter_mut().zip(words) {
                *axis = Boundary::pair(w)?;
            }
        }
        _ => return None,
    }
    Some(out)
}

/// The three bounds lines after `ITEM: BOX BOUNDS {rest}`, each of `columns` finite numbers
/// (padded with zeros to four).
fn read_rows(r: &mut LineReader, columns: usize, rest: &str) -> Result<[[f64; 4]; 3]> {
    let mut rows = [[0.0f64; 4]; 3];
    for row in rows.iter_mut() {
        let line = r.next_line()?.ok_or_else(|| {
            r.error_at(
                r.line_number() + 1,
                ParseErrorKind::Truncated {
                    expected: "three lines of box bounds".into(),
                },
            )
        })?;
        let toks: Vec<&str> = line.split_whitespace().collect();
        if toks.len() != columns {
            return Err(r.error(ParseErrorKind::UnknownBoxFormat {
                found: format!(
                    "a bounds line with {} values where `ITEM: BOX BOUNDS {rest}` needs {columns}",
                    toks.len()
                ),
            }));
        }
        for (x, t) in row.iter_mut().zip(&toks) {
            let v: f64 = t.parse().map_err(|_| {
                r.error(ParseErrorKind::NotANumber {
                    column: "BOX BOUNDS".into(),
                    token: shorten(t),
                })
            })?;
            if !v.is_finite() {
                return Err(r.error(ParseErrorKind::NonFinite {
                    column: "BOX BOUNDS".into(),
                }));
            }
            *x = v;
        }
    }
    Ok(rows)
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(a, a).sqrt();
    (n > 0.0 && n.is_finite()).then(|| a.map(|x| x / n))
}

/// `R v`, with `R` given by its rows.
pub fn rotate(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [dot(r[0], v), dot(r[1], v), dot(r[2], v)]
}

/// The rotation (rows) that takes general triclinic edges `a, b, c` into LAMMPS's restricted
/// form: its rows are `â`, `(a × b)^ × â` and `(a × b)^`, so `R a = (|a|, 0, 0)` and `R b` lies
/// in the xy plane with a positive y. `None` when the edges are degenerate or left-handed.
pub fn general_rotation(edges: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let [a, b, c] = *edges;
    let x = unit(a)?;
    let z = unit(cross(a, b))?;
    let y = cross(z, x);
    (dot(cross(a, b), c) > 0.0).then_some([x, y, z])
}

/// Rotate the vector columns of a general triclinic dump (`vx vy vz`, `fx fy fz`, `omegax
/// omegay omegaz`, ...: any three fields named `Px Py Pz`) into the restricted frame, as LAMMPS
/// rotates velocities, forces and the like with the box.
pub fn rotate_vector_fields(r: &[[f64; 3]; 3], fields: &mut [crate::packing::Field]) {
    let find =
        |fields: &[crate::packing::Field], name: &str| fields.iter().position(|f| f.name == name);
    let stems: Vec<String> = fields
        .iter()
        .filter_map(|f| f.name.strip_suffix('x').map(str::to_string))
        .collect();
    for stem in stems {
        let (Some(ix), Some(iy), Some(iz)) = (
            find(fields, &format!("{stem}x")),
            find(fields, &format!("{stem}y")),
            find(fields, &format!("{stem}z")),
        ) else {
            continue;
        };
        for i in 0..fields[ix].values.len() {
            let v = rotate(
                r,
                [
                    fields[ix].values[i],
                    fields[iy].values[i],
                    fields[iz].values[i],
                ],
            );
            fields[ix].values[i] = v[0];
            fields[iy].values[i] = v[1];
            fields[iz].values[i] = v[2];
        }
    }
}
