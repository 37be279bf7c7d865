//! The assembled network system written out as NumPy `.npy` files, so that other tools (the
//! scipy peers of `benches/peers/network.py`) solve exactly the matrix granmod solves:
//! `K_ff` on the solved unknowns (both triangles, compressed columns: `kff_indptr.npy`,
//! `kff_indices.npy`, `kff_data.npy`, and `kff_shape.npy`), the right-hand sides `K_fe`
//! (`kfe.npy`, `nfree × m`, row-major), `K_ee` (`kee.npy`, `m × m`) and the volume
//! (`volume.npy`) and the unit tensor's coordinates in the strain basis (`identity.npy`), with `C = (K_ee - K_feᵀ K_ff⁻¹ K_fe) / V`. The unknowns are those of the
//! direct solver (empty rows removed, one particle's translations pinned for the gauge).

use super::super::FrameView;
use super::element::{Layout, basis_tensors};
use super::{NetworkOptions, assembly};
use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Sizes of an exported system.
#[derive(Debug, Clone, Copy)]
pub struct ExportedSystem {
    /// Solved unknowns (rows of `K_ff`).
    pub nfree: usize,
    /// Stored entries of `K_ff` (both triangles).
    pub nonzeros: usize,
    /// Strain columns.
    pub columns: usize,
}

/// Assembles the network of `net` (no prestress) and writes it into the directory `dir`
/// (created if missing; existing files of these names are replaced, each written to a
/// temporary name first).
pub fn export_system(
    net: &FrameView,
    radii: &[f64],
    boundary: &[bool],
    opts: &NetworkOptions,
    dir: &Path,
) -> Result<ExportedSystem> {
    let rot = opts.rotations && net.ks.iter().any(|k| *k > 0.0);
    let lay = Layout::new(net.dim, rot);
    let basis = basis_tensors(net.dim);
    let asm = assembly::assemble(net, radii, boundary, &lay, &basis, None)?;
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
    let kff = asm.kff.as_ref();
    let (mut indptr, mut indices, mut data) = (vec![0i64], Vec::new(), Vec::new());
    for j in 0..asm.nfree {
        indices.extend(kff.row_idx_of_col_raw(j).iter().map(|r| *r as i64));
        data.extend_from_slice(kff.val_of_col(j));
        indptr.push(indices.len() as i64);
    }
    let m = lay.m;
    let kfe: Vec<f64> = (0..asm.nfree * m)
        .map(|k| asm.rhs[(k / m, k % m)])
        .collect();
    let kee: Vec<f64> = (0..m * m).map(|k| asm.kee[(k / m, k % m)]).collect();
    write_npy(
        &dir.join("kff_indptr.npy"),
        &Npy::I64(&indptr),
        &[indptr.len()],
    )?;
    write_npy(
        &dir.join("kff_indices.npy"),
        &Npy::I64(&indices),
        &[indices.len()],
    )?;
    write_npy(&dir.join("kff_data.npy"), &Npy::F64(&data), &[data.len()])?;
    let shape = [asm.nfree as i64, asm.nfree as i64];
    write_npy(&dir.join("kff_shape.npy"), &Npy::I64(&shape), &[2])?;
    write_npy(&dir.join("kfe.npy"), &Npy::F64(&kfe), &[asm.nfree, m])?;
    write_npy(&dir.join("kee.npy"), &Npy::F64(&kee), &[m, m])?;
    write_npy(&dir.join("volume.npy"), &Npy::F64(&[net.volume]), &[1])?;
    // The unit tensor's coordinates in the strain basis, for isotropic projections.
    let delta: Vec<f64> = basis
        .iter()
        .map(|t| (0..lay.d).map(|i| t[i][i]).sum())
        .collect();
    write_npy(&dir.join("identity.npy"), &Npy::F64(&delta), &[m])?;
    Ok(ExportedSystem {
        nfree: asm.nfree,
        nonzeros: data.len(),
        columns: m,
    })
}

/// The element type and data of one array.
enum Npy<'a> {
    I64(&'a [i64]),
    F64(&'a [f64]),
}

/// Writes a little-endian C-order `.npy` (format 1.0) to a temporary name, then renames it.
fn write_npy(path: &Path, data: &Npy, shape: &[usize]) -> Result<()> {
    let descr = match data {
        Npy::I64(_) => "<i8",
        Npy::F64(_) => "<f8",
    };
    let dims: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    let tuple = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {tuple}, }}");
    // Magic (6) + version (2) + length (2) + header + newline, padded to a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let tmp = path.with_extension("npy.part");
    let write = || -> std::io::Result<()> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        f.write_all(b"\x93NUMPY\x01\x00")?;
        f.write_all(&(header.len() as u16).to_le_bytes())?;
        f.write_all(header.as_bytes())?;
        match data {
            Npy::I64(v) => v.iter().try_for_each(|x| f.write_all(&x.to_le_bytes()))?,
            Npy::F64(v) => v.iter().try_for_each(|x| f.write_all(&x.to_le_bytes()))?,
        }
        f.flush()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io_error(path, e)
    })
}

fn io_error(path: &Path, e: std::io::Error) -> Error {
    Error::Write {
        file: path.to_path_buf(),
        source: e,
    }
}
