//! Triangle-mesh walls: the mesh of an STL file as parry3d's `TriMesh` (its BVH finds the
//! triangles near a sphere), and the sphere–mesh contacts: contact point, normal and overlap,
//! with the feature touched (a face, an edge or a vertex).
//!
//! A mesh is a surface, as LIGGGHTS takes it: a sphere touches the triangle points nearest
//! its centre, from either side, and the normal runs from the contact point to the centre.
//! Where the nearest point of a triangle is on its edge or vertex, that contact is kept only
//! if no contact already kept (faces first, then the nearest) holds the same point or has it
//! on its triangle (a neighbour sharing the edge or the vertex): a sphere on a flat mesh
//! touches it once, wherever the triangles' edges run, and a sphere on a ridge touches the
//! ridge once; a sphere in a valley touches both faces.

use crate::error::{Error, Result};
use crate::io::stl::StlMesh;
use crate::vec3::{cross, dot, norm};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{TriMesh, Triangle, TrianglePointLocation};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A rigid triangle-mesh wall.
#[derive(Debug, Clone)]
pub struct MeshWall {
    /// The file it was read from.
    pub file: PathBuf,
    mesh: TriMesh,
    /// The area-weighted centroid.
    pub centroid: [f64; 3],
    /// The area-weighted mean of the triangles' unit normals as the file orients them
    /// (zero for a closed surface).
    pub mean_normal: [f64; 3],
    /// Whether every triangle lies in one plane (within 1e-9 of the mesh's size).
    pub flat: bool,
}

impl PartialEq for MeshWall {
    fn eq(&self, other: &MeshWall) -> bool {
        self.file == other.file
            && self.mesh.vertices() == other.mesh.vertices()
            && self.mesh.indices() == other.mesh.indices()
    }
}

/// Which feature of a mesh a contact is on, and so how its normal turns when the sphere
/// moves: not at all on a face; about the edge on an edge; about the point on a vertex.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Feature {
    /// A face (or a plane): the normal is fixed.
    Face,
    /// An edge of unit direction `0`.
    Edge([f64; 3]),
    /// A vertex.
    Vertex,
}

/// One sphere–mesh contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshHit {
    /// The contact point on the mesh.
    pub point: [f64; 3],
    /// Unit normal from the contact point to the centre.
    pub normal: [f64; 3],
    /// The centre's distance from the contact point.
    pub distance: f64,
    /// The feature touched.
    pub feature: Feature,
    /// The triangle (in the file's order).
    pub triangle: usize,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn v3(p: [f64; 3]) -> Vector {
    Vector::new(p[0], p[1], p[2])
}

fn a3(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl MeshWall {
    /// The wall of an STL file's triangles (vertices that are bit-for-bit equal are merged).
    /// A triangle of zero area is an error naming the file and the triangle.
    pub fn from_stl(stl: &StlMesh, file: &Path) -> Result<MeshWall> {
        let bad = |what: String| Error::Invalid(format!("mesh {}: {what}", file.display()));
        if stl.triangles.is_empty() {
            return Err(bad("no triangles".into()));
        }
        let mut index: HashMap<[u64; 3], u32> = HashMap::new();
        let mut vertices = Vec::new();
        let mut indices = Vec::with_capacity(stl.triangles.len());
        let (mut area, mut centroid, mut normal) = (0.0, [0.0; 3], [0.0; 3]);
        for (t, tri) in stl.triangles.iter().enumerate() {
            let [a, b, c] = tri.vertices;
            let n2 = cross(sub(b, a), sub(c, a));
            let twice = norm(n2);
            let size = norm(sub(b, a)).max(norm(sub(c, a)));
            if !(twice > 1e-12 * size * size) {
                let at = if tri.line > 0 {
                    format!(" (line {})", tri.line)
                } else {
                    String::new()
                };
                return Err(bad(format!(
                    "triangle {}{at} has zero area (vertices {a:?}, {b:?}, {c:?}): expected three distinct, non-collinear points",
                    t + 1
                )));
            }
            let mut ids = [0u32; 3];
            for (k, v) in tri.vertices.iter().enumerate() {
                let key = v.map(f64::to_bits);
                ids[k] = *index.entry(key).or_insert_with(|| {
                    vertices.push(v3(*v));
                    (vertices.len() - 1) as u32
                });
            }
            indices.push(ids);
            area += 0.5 * twice;
            for k in 0..3 {
                centroid[k] += 0.5 * twice * (a[k] + b[k] + c[k]) / 3.0;
                normal[k] += 0.5 * n2[k];
            }
        }
        let centroid = centroid.map(|x| x / area);
        let mean_normal = normal.map(|x| x / area);
        let mesh = TriMesh::new(vertices, indices)
            .map_err(|e| bad(format!("parry3d cannot build the mesh: {e:?}")))?;
        let flat = is_flat(&mesh, centroid, mean_normal);
        Ok(MeshWall {
            file: file.to_path_buf(),
            mesh,
            centroid,
            mean_normal,
            flat,
        })
    }

    /// The number of triangles.
    pub fn triangles(&self) -> usize {
        self.mesh.num_triangles()
    }

    /// The contacts of a sphere of radius `r` at `x` whose overlap `r - distance` is above
    /// `-tolerance`, nearest first. A centre on the mesh itself (no normal) is an error.
    pub fn contacts(&self, x: [f64; 3], r: f64, tolerance: f64) -> Result<Vec<MeshHit>> {
        self.contacts_with_images(x, r, tolerance, &[[0.0; 3]])
    }

    /// The contacts of a sphere with the mesh and its periodic images `mesh + s` for each
    /// shift `s` (the zero shift for the mesh itself), as one surface: the images' hits
    /// (points in the sphere's frame) go through the same one-contact-per-point rule, so a
    /// sphere over the seam of a mesh that tiles the periodic cell touches it once.
    pub fn contacts_with_images(
        &self,
        x: [f64; 3],
        r: f64,
        tolerance: f64,
        shifts: &[[f64; 3]],
    ) -> Result<Vec<MeshHit>> {
        let mut hits = Vec::new();
        for s in shifts {
            for mut h in self.raw_hits(sub(x, *s), r, tolerance)? {
                h.point = [0, 1, 2].map(|k| h.point[k] + s[k]);
                hits.push((h, *s));
            }
        }
        // Faces first (a centre over a triangle's interior is always a contact), then edges
        // and vertices, nearest first within each.
        hits.sort_by(|(a, _), (b, _)| {
            (a.feature != Feature::Face)
                .cmp(&(b.feature != Feature::Face))
                .then(a.distance.total_cmp(&b.distance))
                .then(a.triangle.cmp(&b.triangle))
        });
        let eps = 1e-9 * r;
        let mut kept: Vec<(MeshHit, [f64; 3])> = Vec::with_capacity(hits.len());
        for (h, s) in hits {
            let shadowed = kept.iter().any(|(k, ks)| {
                norm(sub(h.point, k.point)) <= eps
                    || (h.feature != Feature::Face
                        && self.on_triangle(sub(h.point, *ks), k.triangle, eps))
            });
            if !shadowed {
                kept.push((h, s));
            }
        }
        Ok(kept.into_iter().map(|(h, _)| h).collect())
    }

    /// Every triangle's nearest point within reach of the sphere, unsorted.
    fn raw_hits(&self, x: [f64; 3], r: f64, tolerance: f64) -> Result<Vec<MeshHit>> {
        let reach = r + tolerance;
        let aabb = Aabb::new(v3(x.map(|c| c - reach)), v3(x.map(|c| c + reach)));
        let mut hits = Vec::new();
        for t in self.mesh.bvh().intersect_aabb(&aabb) {
            let tri = self.mesh.triangle(t);
            let (proj, loc) = tri.project_local_point_and_get_location(v3(x), false);
            let p = a3(proj.point);
            let d = norm(sub(x, p));
            if d > reach {
                continue;
            }
            if !(d > 1e-12 * r) {
                return Err(Error::Invalid(format!(
                    "mesh {}: a sphere centre {x:?} lies on triangle {}: the mesh cuts through the particle",
                    self.file.display(),
                    t + 1
                )));
            }
            hits.push(MeshHit {
                point: p,
                normal: sub(x, p).map(|v| v / d),
                distance: d,
                feature: feature(&tri, &loc),
                triangle: t as usize,
            });
        }
        Ok(hits)
    }

    fn on_triangle(&self, p: [f64; 3], t: usize, eps: f64) -> bool {
        let tri = self.mesh.triangle(t as u32);
        let (proj, _) = tri.project_local_point_and_get_location(v3(p), false);
        norm(sub(a3(proj.point), p)) <= eps
    }

    /// The distance of `x` from the mesh surface.
    pub fn distance(&self, x: [f64; 3]) -> f64 {
        use parry3d_f64::query::PointQuery;
        self.mesh.distance_to_local_point(v3(x), false)
    }
}

/// The feature of a projection's location; the edge's direction from its two vertices
/// (parry3d's edges 0, 1, 2 are AB, BC, AC).
fn feature(tri: &Triangle, loc: &TrianglePointLocation) -> Feature {
    match loc {
        TrianglePointLocation::OnVertex(_) => Feature::Vertex,
        TrianglePointLocation::OnEdge(i, _) => {
            let (p, q) = match i {
                0 => (tri.a, tri.b),
                1 => (tri.b, tri.c),
                _ => (tri.a, tri.c),
            };
            let e = a3(q - p);
            let l = norm(e);
            Feature::Edge(e.map(|v| v / l))
        }
        _ => Feature::Face,
    }
}

fn is_flat(mesh: &TriMesh, centroid: [f64; 3], mean_normal: [f64; 3]) -> bool {
    let l = norm(mean_normal);
    if !(l > 0.0) {
        return false;
    }
    let n = mean_normal.map(|v| v / l);
    let size = mesh
        .vertices()
        .iter()
        .map(|v| norm(sub(a3(*v), centroid)))
        .fold(0.0, f64::max);
    mesh.vertices()
        .iter()
        .all(|v| dot(sub(a3(*v), centroid), n).abs() <= 1e-9 * size)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::stl::StlTriangle;

    fn stl(tris: &[[[f64; 3]; 3]]) -> StlMesh {
        StlMesh {
            name: "t".into(),
            binary: false,
            triangles: tris
                .iter()
                .map(|v| StlTriangle {
                    normal: [0.0; 3],
                    vertices: *v,
                    line: 0,
                })
                .collect(),
        }
    }

    /// A flat square of two triangles split along its diagonal, and a roof: two faces meeting
    /// at a ridge along y at x = 0, z = 1, falling with slope 1 on both sides.
    fn square() -> MeshWall {
        let m = stl(&[
            [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 0.0]],
            [[0.0, 0.0, 0.0], [2.0, 2.0, 0.0], [0.0, 2.0, 0.0]],
        ]);
        MeshWall::from_stl(&m, Path::new("square.stl")).unwrap()
    }

    fn roof() -> MeshWall {
        let m = stl(&[
            [[0.0, 0.0, 1.0], [-2.0, 0.0, -1.0], [-2.0, 4.0, -1.0]],
            [[0.0, 0.0, 1.0], [-2.0, 4.0, -1.0], [0.0, 4.0, 1.0]],
            [[0.0, 0.0, 1.0], [0.0, 4.0, 1.0], [2.0, 4.0, -1.0]],
            [[0.0, 0.0, 1.0], [2.0, 4.0, -1.0], [2.0, 0.0, -1.0]],
        ]);
        MeshWall::from_stl(&m, Path::new("roof.stl")).unwrap()
    }

    #[test]
    fn a_sphere_on_the_shared_edge_of_a_flat_mesh_touches_it_once_along_its_normal() {
        let m = square();
        assert!(m.flat && m.triangles() == 2);
        assert!((m.mean_normal[2] - 1.0).abs() < 1e-12);
        // On the diagonal both triangles' nearest point is the same edge point.
        for x in [[1.0, 1.0, 0.499], [0.7, 1.3, 0.499], [1.5, 0.2, -0.499]] {
            let h = m.contacts(x, 0.5, 0.0).unwrap();
            assert_eq!(h.len(), 1, "{x:?}: {h:?}");
            assert!((h[0].distance - 0.499).abs() < 1e-12);
            assert!((h[0].normal[2].abs() - 1.0).abs() < 1e-12);
            assert!(
                (h[0].normal[2] - x[2].signum()).abs() < 1e-12,
                "from either side"
            );
        }
        assert!(m.contacts([1.0, 1.0, 0.501], 0.5, 0.0).unwrap().is_empty());
    }

    #[test]
    fn edge_and_vertex_contacts_have_the_normal_from_the_feature_to_the_centre() {
        let m = square();
        // Beyond the edge x = 2: the nearest point is on the edge, the normal tilted.
        let x = [2.3, 1.0, 0.3];
        let h = m.contacts(x, 0.5, 0.0).unwrap();
        assert_eq!(h.len(), 1, "{h:?}");
        let d = (0.3f64 * 0.3 + 0.3 * 0.3).sqrt();
        assert!((h[0].distance - d).abs() < 1e-12);
        assert!(
            (h[0].normal[0] - 0.3 / d).abs() < 1e-12 && (h[0].normal[2] - 0.3 / d).abs() < 1e-12
        );
        assert!(matches!(h[0].feature, Feature::Edge(e) if (e[1].abs() - 1.0).abs() < 1e-12));
        // Beyond the corner (2, 2, 0): a vertex contact.
        let x = [2.2, 2.1, 0.2];
        let h = m.contacts(x, 0.5, 0.0).unwrap();
        assert_eq!(h.len(), 1, "{h:?}");
        assert_eq!(h[0].feature, Feature::Vertex);
        assert!((h[0].distance - (0.04f64 + 0.01 + 0.04).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_ridge_is_touched_once_and_a_valley_twice() {
        let m = roof();
        assert!(!m.flat);
        // Above the ridge: its nearest point on both faces is the ridge line.
        let h = m.contacts([0.0, 2.0, 1.45], 0.5, 0.0).unwrap();
        assert_eq!(h.len(), 1, "{h:?}");
        assert!(matches!(h[0].feature, Feature::Edge(_)));
        assert!((h[0].normal[2] - 1.0).abs() < 1e-12);
        // Under the ridge, in the valley of the inverted roof: a contact with each face,
        // normals (±1, 0, -1)/√2.
        let s = 0.45 * 2f64.sqrt();
        let h = m.contacts([0.0, 2.0, 1.0 - s], 0.5, 0.0).unwrap();
        assert_eq!(h.len(), 2, "{h:?}");
        for k in &h {
            assert_eq!(k.feature, Feature::Face);
            assert!((k.distance - 0.45).abs() < 1e-12);
            assert!((k.normal[2] + 0.5f64.sqrt()).abs() < 1e-12);
        }
        assert!((h[0].normal[0] + h[1].normal[0]).abs() < 1e-12);
    }

    #[test]
    fn a_degenerate_triangle_is_an_error_naming_it() {
        let mut m = stl(&[
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 2.0, 0.0]],
        ]);
        m.triangles[1].line = 9;
        let e = MeshWall::from_stl(&m, Path::new("flat.stl")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("flat.stl") && msg.contains("triangle 2 (line 9)"),
            "{msg}"
        );
        assert!(MeshWall::from_stl(&stl(&[]), Path::new("e.stl")).is_err());
    }
}
