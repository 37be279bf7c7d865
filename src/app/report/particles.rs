//! Per-particle fields written for visual inspection: a VTK XML unstructured grid of vertex
//! cells for ParaView (through vtkio), and a LAMMPS dump with the fields as extra columns for
//! OVITO (which reads it like any other dump).

use crate::error::{Error, Result};
use crate::fields::Field;
use crate::packing::Packing;
use std::path::Path;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, IOBuffer, UnstructuredGridPiece,
    Version, VertexNumbers, Vtk,
};

/// The packing as a VTU: one vertex cell per particle at its centre, point data `id`, `type`,
/// `radius` and each field.
pub fn vtu(p: &Packing, fields: &[Field]) -> Vtk {
    let n = p.len();
    let points: Vec<f64> = p.positions.iter().flat_map(|x| x.iter().copied()).collect();
    let mut point = vec![
        Attribute::scalars("id", 1)
            .with_data(IOBuffer::F64(p.ids.iter().map(|&i| i as f64).collect())),
        Attribute::scalars("type", 1).with_data(IOBuffer::F64(
            p.types.iter().map(|&t| f64::from(t)).collect(),
        )),
        Attribute::scalars("radius", 1).with_data(IOBuffer::F64(p.radii.clone())),
    ];
    for f in fields {
        point
            .push(Attribute::scalars(f.name.clone(), 1).with_data(IOBuffer::F64(f.values.clone())));
    }
    Vtk {
        version: Version::new((1, 0)),
        title: format!("granmod particles, timestep {}", p.timestep),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: IOBuffer::F64(points),
            cells: Cells {
                cell_verts: VertexNumbers::XML {
                    connectivity: (0..n as u64).collect(),
                    offsets: (1..=n as u64).collect(),
                },
                types: vec![CellType::Vertex; n],
            },
            data: Attributes {
                point,
                cell: Vec::new(),
            },
        }),
    }
}

/// Write [`vtu`] to a file.
pub fn write_vtu(path: &Path, p: &Packing, fields: &[Field]) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|source| Error::Io {
        file: path.to_path_buf(),
        source,
    })?;
    vtu(p, fields)
        .write_xml(std::io::BufWriter::new(file))
        .map_err(|e| Error::Invalid(format!("{}: writing VTU: {e}", path.display())))
}

/// Write the packing as a LAMMPS dump with the fields as extra columns (`.gz` to compress).
pub fn write_dump(path: &Path, p: &Packing, fields: &[Field]) -> Result<()> {
    let extra: Vec<(&str, &[f64])> = fields
        .iter()
        .map(|f| (f.name.as_str(), f.values.as_slice()))
        .collect();
    crate::io::write::write_file(path, |w| crate::io::write::write_dump(w, p, &extra))
}
