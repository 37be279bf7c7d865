//! Per-particle fields written for visual inspection: a VTK XML unstructured grid of vertex
//! cells for ParaView (granmod's own small writer, `io::vtu`), and a LAMMPS dump with the fields as extra columns for
//! OVITO (which reads it like any other dump).

use crate::error::Result;
use crate::fields::Field;
use crate::io::vtu::{ArrayValues, PointArray};
use crate::packing::Packing;
use std::path::Path;

/// The packing as VTU text: one vertex cell per particle at its centre, point data `id`,
/// `type`, `radius` and each field.
pub fn vtu(p: &Packing, fields: &[Field]) -> Result<String> {
    let mut arrays = vec![
        PointArray {
            name: "id",
            ncomp: 1,
            values: ArrayValues::I64(&p.ids),
        },
        PointArray {
            name: "type",
            ncomp: 1,
            values: ArrayValues::I32(&p.types),
        },
        PointArray {
            name: "radius",
            ncomp: 1,
            values: ArrayValues::F64(&p.radii),
        },
    ];
    for f in fields {
        arrays.push(PointArray {
            name: &f.name,
            ncomp: 1,
            values: ArrayValues::F64(&f.values),
        });
    }
    crate::io::vtu::vtu_text(
        &p.positions,
        &arrays,
        &format!("granmod particles, timestep {}", p.timestep),
    )
}

/// Write [`vtu`] to a file (through a temporary file renamed into place).
pub fn write_vtu(path: &Path, p: &Packing, fields: &[Field]) -> Result<()> {
    crate::io::vtu::write_atomically(path, &vtu(p, fields)?)
}

/// Write the packing as a LAMMPS dump with the fields as extra columns (`.gz` to compress).
pub fn write_dump(path: &Path, p: &Packing, fields: &[Field]) -> Result<()> {
    let extra: Vec<(&str, &[f64])> = fields
        .iter()
        .map(|f| (f.name.as_str(), f.values.as_slice()))
        .collect();
    crate::io::write::write_file(path, |w| crate::io::write::write_dump(w, p, &extra))
}
