//! Writing a generated packing: a LAMMPS `dump custom` text frame (`id type x y z radius`,
//! floats in shortest round-trip form, so granmod, LAMMPS `read_dump` and OVITO read back the
//! exact values) and the protocol as a sidecar `<out>.json` (a LAMMPS dump has no comment
//! syntax, so the record cannot go into the dump itself). Each file is written to a temporary
//! name in the same folder and renamed into place (`io::atomic`): a failed run leaves no
//! half-written output.

use super::Generated;
use crate::error::{Error, Result};
use crate::io::write;
use std::path::{Path, PathBuf};

/// The sidecar of `out`: `<out>.json`.
pub fn sidecar(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".json");
    PathBuf::from(s)
}

/// Write the dump to `out` (gzipped if it ends in `.gz`) and the protocol to `<out>.json`;
/// returns the paths written.
pub fn write_outputs(g: &Generated, out: &Path) -> Result<Vec<PathBuf>> {
    let json = serde_json::to_string_pretty(&g.protocol)
        .map_err(|e| Error::Invalid(format!("protocol as JSON: {e}")))?;
    write::write_file(out, |w| write::write_dump(w, &g.packing, &[]))?;
    let side = sidecar(out);
    write::write_file(&side, |w| {
        std::io::Write::write_all(w, json.as_bytes())?;
        std::io::Write::write_all(w, b"\n")
    })?;
    Ok(vec![out.to_path_buf(), side])
}
