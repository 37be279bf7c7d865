//! A wall file: the `[[walls]]` entries of a scene on their own, for the command line
//! (`--wall-file FILE`). Mesh files are relative to the wall file.
//!
//! ```toml
//! [[walls]]
//! point = [0.0, 0.0, 0.0]
//! normal = [0.0, 0.0, 1.0]
//!
//! [[walls]]
//! mesh = "lid.stl"
//! ```

use super::WallSpec;
use crate::error::{Error, ParseErrorKind, Result};
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WallFile {
    walls: Vec<WallSpec>,
}

/// The walls of a wall file's text; `file` names it in errors (with the line).
pub fn parse_wall_file(text: &str, file: &Path) -> Result<Vec<WallSpec>> {
    let parsed: WallFile = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map_or(0, |s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        Error::Parse {
            file: file.to_path_buf(),
            line,
            kind: ParseErrorKind::Scene {
                message: format!(
                    "{} (expected [[walls]] entries with point = [x, y, z] and normal = [nx, ny, nz], or mesh = \"file.stl\", or cylinder = {{ point, axis, radius }}; optional kn, kt, moves)",
                    e.message().trim()
                ),
            },
        }
    })?;
    if parsed.walls.is_empty() {
        return Err(Error::Parse {
            file: file.to_path_buf(),
            line: 0,
            kind: ParseErrorKind::Scene {
                message: "no [[walls]] entry".into(),
            },
        });
    }
    Ok(parsed.walls)
}

/// Read a wall file; its mesh files are taken relative to its folder.
pub fn read_wall_file(path: &Path) -> Result<Vec<WallSpec>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        file: path.to_path_buf(),
        source,
    })?;
    Ok(super::spec::relative_to_file(
        parse_wall_file(&text, path)?,
        path,
    ))
}
