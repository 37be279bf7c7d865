//! The walls of a packing: the box's non-periodic faces, or the planes, meshes and cylinders a
//! scene declares (`[[walls]]`), each with its contact law and where it came from.

use super::mesh::MeshWall;
use super::spec::{CylinderSpec, WallSpec};
use crate::error::{Error, Result};
use crate::packing::Packing;
use crate::vec3::{dot, norm};
use serde::{Serialize, Serializer};
use std::sync::Arc;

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

/// The shape of a wall.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// The plane through the wall's point with its normal.
    Plane,
    /// A triangle mesh.
    Mesh(Arc<MeshWall>),
    /// A cylinder around the line through the wall's point, the packing inside.
    Cylinder {
        /// Unit axis.
        axis: [f64; 3],
        /// Inner radius.
        radius: f64,
    },
}

impl Serialize for Shape {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        #[serde(rename_all = "snake_case")]
        enum Out<'a> {
            Plane,
            Mesh {
                file: &'a std::path::Path,
                triangles: usize,
                flat: bool,
            },
            Cylinder {
                axis: [f64; 3],
                radius: f64,
            },
        }
        match self {
            Shape::Plane => Out::Plane,
            Shape::Mesh(m) => Out::Mesh {
                file: &m.file,
                triangles: m.triangles(),
                flat: m.flat,
            },
            Shape::Cylinder { axis, radius } => Out::Cylinder {
                axis: *axis,
                radius: *radius,
            },
        }
        .serialize(s)
    }
}

/// One rigid wall.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Wall {
    /// A point of the plane (a mesh's centroid; a point of a cylinder's axis).
    pub point: [f64; 3],
    /// Unit normal into the packing (a flat mesh's, or the direction a mesh is probed along;
    /// zero for a cylinder).
    pub normal: [f64; 3],
    /// Its shape.
    pub shape: Shape,
    /// Its contact law.
    pub law: WallLaw,
    /// Where it came from.
    pub source: WallSource,
    /// Whether the probe moves it (the others stay).
    pub moves: bool,
}

impl Wall {
    /// Whether the wall is flat: a plane or a flat mesh (the probe's walls must be).
    pub fn flat(&self) -> bool {
        match &self.shape {
            Shape::Plane => true,
            Shape::Mesh(m) => m.flat,
            Shape::Cylinder { .. } => false,
        }
    }

    /// Signed distance of `x` from the plane (a mesh's mean plane), positive on the packing's
    /// side.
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
        let at = match (&self.shape, self.axis()) {
            (Shape::Cylinder { axis, radius }, _) => format!(
                "cylinder of radius {radius:.6} around the axis through {:?} along {axis:?}, the packing inside",
                self.point
            ),
            (Shape::Mesh(m), _) => format!(
                "mesh {} ({} triangles, {}{})",
                m.file.display(),
                m.triangles(),
                if m.flat { "flat" } else { "not flat" },
                match self.axis() {
                    Some(k) => format!(
                        ", normal {}{} at {} = {:.6}",
                        if self.normal[k] > 0.0 { '+' } else { '-' },
                        AXES[k],
                        AXES[k],
                        self.point[k]
                    ),
                    None => format!(", probed along {:?}", self.normal),
                }
            ),
            (Shape::Plane, Some(k)) => format!(
                "{} = {:.6} (normal {}{})",
                AXES[k],
                self.point[k],
                if self.normal[k] > 0.0 { '+' } else { '-' },
                AXES[k]
            ),
            (Shape::Plane, None) => {
                format!("through {:?} with normal {:?}", self.point, self.normal)
            }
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

/// The walls of a packing: the scene's `specs` when it declares some (a mesh without a
/// declared normal is probed along its mean normal turned towards the particles), else the two faces of
/// every axis that `periodic` leaves open (an orthogonal box; for a triclinic one only the
/// faces normal to z are planes of constant coordinate). The upper face of every open axis
/// is one a probe moves (one moving wall per pair); declared walls move where they say
/// `moves = true`, or else the first wall facing down each axis does.
pub fn build_walls(
    packing: &Packing,
    periodic: [bool; 3],
    specs: &[WallSpec],
) -> Result<Vec<Wall>> {
    if !specs.is_empty() {
        return declared(packing, specs);
    }
    let cell = &packing.cell;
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
            out.push(Wall {
                point,
                normal,
                shape: Shape::Plane,
                law: WallLaw::Pair,
                source: WallSource::BoxFace { axis: k, upper },
                moves: upper,
            });
        }
    }
    Ok(out)
}

fn declared(packing: &Packing, specs: &[WallSpec]) -> Result<Vec<Wall>> {
    let n = packing.positions.len().max(1) as f64;
    let centre: [f64; 3] =
        std::array::from_fn(|k| packing.positions.iter().map(|x| x[k]).sum::<f64>() / n);
    let mut out = Vec::with_capacity(specs.len());
    for (index, s) in specs.iter().enumerate() {
        let (point, normal, shape) = geometry(centre, index, s)?;
        out.push(Wall {
            point,
            normal,
            shape,
            law: law(index, s)?,
            source: WallSource::Scene { index },
            moves: s.moves.unwrap_or(false),
        });
    }
    if !out.iter().any(|p| p.moves) {
        // Per axis, the first wall whose inward normal points down it: the upper wall of
        // each pair.
        for k in 0..3 {
            if let Some(p) = out.iter_mut().find(|p| !p.moves && p.normal[k] < -0.5) {
                p.moves = true;
            }
        }
    }
    Ok(out)
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let l = norm(v);
    (finite(&v) && l > 0.0 && l.is_finite()).then(|| v.map(|x| x / l))
}

/// The point, inward normal and shape of a declared wall (one kind per entry).
fn geometry(centre: [f64; 3], index: usize, s: &WallSpec) -> Result<([f64; 3], [f64; 3], Shape)> {
    let bad = |what: String| Error::Invalid(format!("[[walls]] entry {}: {what}", index + 1));
    match (&s.mesh, &s.cylinder) {
        (Some(_), Some(_)) => Err(bad(
            "both mesh and cylinder: expected one shape per entry".into()
        )),
        (Some(file), None) => {
            if s.point.is_some() {
                return Err(bad(
                    "a mesh wall takes no point (its triangles place it)".into()
                ));
            }
            let mut stl = crate::io::stl::read_stl(file)?;
            if let Some(o) = s.offset {
                if !finite(&o) {
                    return Err(bad(format!("offset {o:?}: expected finite numbers")));
                }
                for t in &mut stl.triangles {
                    for v in &mut t.vertices {
                        for k in 0..3 {
                            v[k] += o[k];
                        }
                    }
                }
            }
            let mesh = MeshWall::from_stl(&stl, file)?;
            let normal = match s.normal {
                Some(n) => unit(n).ok_or_else(|| {
                    bad(format!("normal {n:?}: expected a finite non-zero vector"))
                })?,
                None => inward(centre, &mesh),
            };
            Ok((mesh.centroid, normal, Shape::Mesh(Arc::new(mesh))))
        }
        (None, Some(_)) | (None, None) if s.offset.is_some() => Err(bad(
            "offset moves a mesh: expected mesh = \"file.stl\" with it".into(),
        )),
        (None, Some(c)) => cylinder(index, s, c),
        (None, None) => {
            let (Some(point), Some(n)) = (s.point, s.normal) else {
                return Err(bad("expected point = [x, y, z] and normal = [nx, ny, nz] (a plane), mesh = \"file.stl\" or cylinder = { point, axis, radius }".into()));
            };
            match unit(n) {
                Some(normal) if finite(&point) => Ok((point, normal, Shape::Plane)),
                _ => Err(bad(format!(
                    "point {point:?}, normal {n:?}: expected finite numbers and a non-zero normal"
                ))),
            }
        }
    }
}

/// A mesh's mean normal, turned to point from the mesh towards the particles' centroid
/// (zero for a mesh without one, e.g. a closed surface).
fn inward(centre: [f64; 3], mesh: &MeshWall) -> [f64; 3] {
    let Some(n) = unit(mesh.mean_normal) else {
        return [0.0; 3];
    };
    let to = [0, 1, 2].map(|k| centre[k] - mesh.centroid[k]);
    if dot(to, n) < 0.0 { n.map(|v| -v) } else { n }
}

fn cylinder(index: usize, s: &WallSpec, c: &CylinderSpec) -> Result<([f64; 3], [f64; 3], Shape)> {
    let bad = |what: String| Error::Invalid(format!("[[walls]] entry {}: {what}", index + 1));
    if s.point.is_some() || s.normal.is_some() {
        return Err(bad(
            "a cylinder wall takes its point and axis inside cylinder = { ... }".into(),
        ));
    }
    let axis = unit(c.axis).ok_or_else(|| {
        bad(format!(
            "cylinder axis {:?}: expected a finite non-zero vector",
            c.axis
        ))
    })?;
    if !(finite(&c.point) && c.radius > 0.0 && c.radius.is_finite()) {
        return Err(bad(format!(
            "cylinder point {:?}, radius {}: expected finite numbers and a positive radius",
            c.point, c.radius
        )));
    }
    Ok((
        c.point,
        [0.0; 3],
        Shape::Cylinder {
            axis,
            radius: c.radius,
        },
    ))
}

fn law(index: usize, s: &WallSpec) -> Result<WallLaw> {
    match (s.kn, s.kt) {
        (None, None) => Ok(WallLaw::Pair),
        (Some(kn), kt) if kn.is_finite() && kn > 0.0 => {
            let kt = kt.unwrap_or(0.0);
            if !kt.is_finite() || kt < 0.0 {
                return Err(Error::Invalid(format!(
                    "[[walls]] entry {}: kt = {kt}: expected a finite non-negative number",
                    index + 1
                )));
            }
            Ok(WallLaw::Linear { kn, kt })
        }
        (kn, _) => Err(Error::Invalid(format!(
            "[[walls]] entry {}: kn = {kn:?}: expected a finite positive kn (kt alone is not a law)",
            index + 1
        ))),
    }
}
