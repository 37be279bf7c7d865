//! A wall as a scene (`[[walls]]`) or a wall file declares it: a plane (a point and an inward
//! normal), a triangle mesh (an STL file) or a cylinder holding the packing inside, with
//! optionally the wall's own springs and whether the probe moves it.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A wall as a scene declares it (`[[walls]]`).
///
/// ```toml
/// [[walls]]
/// point = [0.0, 0.0, 9.77]
/// normal = [0.0, 0.0, -1.0]   # into the packing
/// kn = 1e5                     # optional: the pair law's by default
/// kt = 28571.428571428572
/// moves = true                 # the wall the probe moves (default: the upper one)
///
/// [[walls]]
/// mesh = "floor.stl"           # ASCII or binary STL, relative to the scene file
///
/// [[walls]]
/// mesh = "lid.stl"
/// offset = [0.0, 0.0, 12.7]    # moved from the file's coordinates
///
/// [[walls]]
/// cylinder = { point = [5.0, 5.0, 0.0], axis = [0.0, 0.0, 1.0], radius = 4.5 }
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// A point of the plane (planes only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 3]>,
    /// The plane's normal, pointing into the packing (normalised on use). For a mesh, the
    /// direction the probe moves it along, when the mesh's own mean normal is not meant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    /// A triangle-mesh wall: the STL file (relative to the scene or wall file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<PathBuf>,
    /// A mesh's translation from the file's coordinates (as LIGGGHTS's `fix mesh/surface
    /// ... move` and a lid moved by `fix move/mesh`): where the engine's mesh stood.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<[f64; 3]>,
    /// A cylinder wall holding the packing inside it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cylinder: Option<CylinderSpec>,
    /// The wall's own normal stiffness (a linear wall law); the pair law's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// The wall's own tangential stiffness (with `kn`); 0 when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt: Option<f64>,
    /// Whether this is the wall the probe moves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moves: Option<bool>,
}

impl WallSpec {
    /// A plane through `point` with inward `normal`, the pair law, not moving unless chosen.
    pub fn plane(point: [f64; 3], normal: [f64; 3]) -> WallSpec {
        WallSpec {
            point: Some(point),
            normal: Some(normal),
            mesh: None,
            offset: None,
            cylinder: None,
            kn: None,
            kt: None,
            moves: None,
        }
    }

    /// A mesh wall read from `file`, with the pair law.
    pub fn mesh(file: PathBuf) -> WallSpec {
        WallSpec {
            mesh: Some(file),
            point: None,
            normal: None,
            ..WallSpec::plane([0.0; 3], [0.0; 3])
        }
    }

    /// The spec with its mesh file taken relative to `dir` (the scene's or the wall
    /// file's folder) when it is a relative path.
    pub fn relative_to(mut self, dir: &Path) -> WallSpec {
        self.mesh = self
            .mesh
            .map(|m| if m.is_relative() { dir.join(m) } else { m });
        self
    }
}

/// A cylinder wall: the packing inside a circular cylinder of radius `radius` around the
/// line through `point` along `axis` (infinite along the axis).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderSpec {
    /// A point of the axis.
    pub point: [f64; 3],
    /// The axis direction (normalised on use).
    pub axis: [f64; 3],
    /// The inner radius.
    pub radius: f64,
}

/// Mesh files of `specs` taken relative to the folder of `file` (a scene or wall file).
pub fn relative_to_file(specs: Vec<WallSpec>, file: &Path) -> Vec<WallSpec> {
    let dir = file.parent().unwrap_or(Path::new(""));
    specs.into_iter().map(|s| s.relative_to(dir)).collect()
}
