//! Tiling a periodic packing into a larger one: `n_x × n_y × n_z` copies of the cell, with ids
//! renumbered. Large realistic test packings come from tiling real fixtures.

use crate::cell::{Cell, Dim};
use crate::error::{Error, Result};
use crate::packing::{Field, Packing};

/// Copies along each edge as a command line writes them: `NXxNYxNZ` (`NXxNY` in 2D).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reps(Vec<usize>);

impl std::str::FromStr for Reps {
    type Err = Error;
    fn from_str(s: &str) -> Result<Reps> {
        let bad = || {
            Error::Invalid(format!(
                "reps `{s}`: expected NXxNYxNZ such as 4x4x4 (NXxNY in 2D)"
            ))
        };
        let counts: Vec<usize> = s
            .split('x')
            .map(|k| k.trim().parse().map_err(|_| bad()))
            .collect::<Result<_>>()?;
        if !(2..=3).contains(&counts.len()) {
            return Err(bad());
        }
        Ok(Reps(counts))
    }
}

impl Reps {
    /// The three counts for a packing of dimension `dim` (one count per in-plane axis).
    pub fn for_dim(&self, dim: Dim) -> Result<[usize; 3]> {
        if self.0.len() != dim.n() {
            return Err(Error::Invalid(format!(
                "{} tile counts for a {}D packing: give one per axis",
                self.0.len(),
                dim.n()
            )));
        }
        let mut r = [1; 3];
        r[..self.0.len()].copy_from_slice(&self.0);
        Ok(r)
    }
}

/// Repeat `p` `reps[k]` times along each edge. Every tiled axis must be periodic.
pub fn tile(p: &Packing, reps: [usize; 3]) -> Result<Packing> {
    let periodic = p.cell.periodic();
    let dims = p.dim().n();
    for k in 0..3 {
        if reps[k] == 0 {
            return Err(Error::Invalid("tile counts must be at least 1".into()));
        }
        if reps[k] > 1 && (!periodic[k] || k >= dims) {
            return Err(Error::Invalid(format!(
                "cannot tile along axis {}: it is not a periodic in-plane axis",
                ['x', 'y', 'z'][k]
            )));
        }
    }
    let copies = reps[0] * reps[1] * reps[2];
    let n = p.len();
    let total = n
        .checked_mul(copies)
        .ok_or_else(|| Error::Invalid("tiled packing too large".into()))?;
    let wrapped = p.wrapped();
    let max_id = p.ids.iter().copied().max().unwrap_or(0);
    // Copy c gets ids + c·max_id: they must stay within what a dump can hold exactly.
    if max_id
        .checked_mul(copies as u64)
        .is_none_or(|m| m > 1 << 53)
    {
        return Err(Error::Invalid(format!(
            "tiling {copies} copies of ids up to {max_id} would exceed 2^53: renumber the particles first"
        )));
    }
    let mut out = Packing {
        timestep: p.timestep,
        cell: Cell {
            edges: [0, 1, 2].map(|k| p.cell.edges[k].map(|v| v * reps[k] as f64)),
            ..p.cell.clone()
        },
        ids: Vec::with_capacity(total),
        types: Vec::with_capacity(total),
        positions: Vec::with_capacity(total),
        radii: Vec::with_capacity(total),
        images: None,
        warnings: p.warnings.clone(),
        fields: p
            .fields
            .iter()
            .map(|f| Field {
                name: f.name.clone(),
                values: Vec::with_capacity(total),
            })
            .collect(),
    };
    let mut copy = 0u64;
    for ix in 0..reps[0] {
        for iy in 0..reps[1] {
            for iz in 0..reps[2] {
                let s = p.cell.image_shift([ix as i32, iy as i32, iz as i32]);
                for i in 0..n {
                    out.ids.push(p.ids[i] + copy * max_id); // bounded above
                    out.types.push(p.types[i]);
                    let x = wrapped[i];
                    let z = if p.dim() == Dim::Two {
                        x[2]
                    } else {
                        x[2] + s[2]
                    };
                    out.positions.push([x[0] + s[0], x[1] + s[1], z]);
                    out.radii.push(p.radii[i]);
                }
                for (f, g) in out.fields.iter_mut().zip(&p.fields) {
                    f.values.extend_from_slice(&g.values);
                }
                copy += 1;
            }
        }
    }
    Ok(out)
}
