//! The simulation cell: an orthogonal or triclinic box, its periodic flags, and the geometry
//! that follows from them (volume, fractional coordinates, wrapping, minimum image), in 2D or 3D.
//!
//! A cell is an origin and three edge vectors `a`, `b`, `c` (the columns of `h`), as LAMMPS
//! defines them: `a = (lx, 0, 0)`, `b = (xy, ly, 0)`, `c = (xz, yz, lz)`. A general triclinic
//! cell (LAMMPS's `abc origin` form) may have any edge vectors. In 2D the `c` edge is ignored
//! except for display: areas and images use `a` and `b` only.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The number of spatial dimensions of a packing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Dim {
    /// Disks in a plane (LAMMPS `dimension 2`).
    Two,
    /// Spheres.
    Three,
}

impl Dim {
    /// 2 or 3.
    pub fn n(self) -> usize {
        match self {
            Dim::Two => 2,
            Dim::Three => 3,
        }
    }
}

/// One end of a box along one axis, as LAMMPS's boundary flags name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Boundary {
    /// `p`: periodic.
    Periodic,
    /// `f`: fixed, non-periodic.
    Fixed,
    /// `s`: shrink-wrapped to the particles.
    Shrink,
    /// `m`: shrink-wrapped with a minimum.
    ShrinkMin,
}

impl Boundary {
    /// Parse one flag letter.
    pub fn from_char(c: char) -> Option<Boundary> {
        match c {
            'p' => Some(Boundary::Periodic),
            'f' => Some(Boundary::Fixed),
            's' => Some(Boundary::Shrink),
            'm' => Some(Boundary::ShrinkMin),
            _ => None,
        }
    }

    /// Parse the flags of one axis, its low and high end (`pp`, `fs`, ...); `None` unless the
    /// word is exactly two flag letters.
    pub fn pair(word: &str) -> Option<[Boundary; 2]> {
        let mut chars = word.chars();
        let (Some(lo), Some(hi), None) = (chars.next(), chars.next(), chars.next()) else {
            return None;
        };
        Some([Boundary::from_char(lo)?, Boundary::from_char(hi)?])
    }

    /// The flag letter.
    pub fn as_char(self) -> char {
        match self {
            Boundary::Periodic => 'p',
            Boundary::Fixed => 'f',
            Boundary::Shrink => 's',
            Boundary::ShrinkMin => 'm',
        }
    }
}

/// A simulation cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The corner of the cell (`xlo ylo zlo`).
    pub origin: [f64; 3],
    /// Edge vectors `a`, `b`, `c`.
    pub edges: [[f64; 3]; 3],
    /// Boundary flags, `[axis][lo, hi]`.
    pub boundary: [[Boundary; 2]; 3],
    /// 2D or 3D.
    pub dim: Dim,
}

impl Cell {
    /// An orthogonal box from its bounds.
    pub fn orthogonal(lo: [f64; 3], hi: [f64; 3], periodic: [bool; 3], dim: Dim) -> Cell {
        Cell::triclinic(
            lo,
            [
                [hi[0] - lo[0], 0.0, 0.0],
                [0.0, hi[1] - lo[1], 0.0],
                [0.0, 0.0, hi[2] - lo[2]],
            ],
            periodic,
            dim,
        )
    }

    /// A cell from its origin and edge vectors; each axis either fully periodic or fixed.
    pub fn triclinic(
        origin: [f64; 3],
        edges: [[f64; 3]; 3],
        periodic: [bool; 3],
        dim: Dim,
    ) -> Cell {
        let flag = |p: bool| {
            if p {
                [Boundary::Periodic; 2]
            } else {
                [Boundary::Fixed; 2]
            }
        };
        Cell {
            origin,
            edges,
            boundary: [flag(periodic[0]), flag(periodic[1]), flag(periodic[2])],
            dim,
        }
    }

    /// The matrix whose columns are the edge vectors.
    pub fn h(&self) -> Matrix3<f64> {
        Matrix3::from_columns(&[
            Vector3::from(self.edges[0]),
            Vector3::from(self.edges[1]),
            Vector3::from(self.edges[2]),
        ])
    }

    /// The inverse of [`Cell::h`], or `None` for a degenerate cell.
    pub fn h_inv(&self) -> Option<Matrix3<f64>> {
        self.h().try_inverse()
    }

    /// Whether each axis is periodic (both ends `p`).
    pub fn periodic(&self) -> [bool; 3] {
        let p = |ax: usize| self.boundary[ax].iter().all(|b| *b == Boundary::Periodic);
        [p(0), p(1), p(2)]
    }

    /// Whether every in-plane axis (x, y, and z in 3D) is periodic.
    pub fn fully_periodic(&self) -> bool {
        self.periodic()[..self.dim.n()].iter().all(|p| *p)
    }

    /// Whether the edges are along the coordinate axes.
    pub fn is_orthogonal(&self) -> bool {
        let e = &self.edges;
        e[0][1] == 0.0
            && e[0][2] == 0.0
            && e[1][0] == 0.0
            && e[1][2] == 0.0
            && e[2][0] == 0.0
            && e[2][1] == 0.0
    }

    /// The LAMMPS tilt factors `xy, xz, yz` (zero for orthogonal boxes).
    pub fn tilt(&self) -> [f64; 3] {
        [self.edges[1][0], self.edges[2][0], self.edges[2][1]]
    }

    /// Volume in 3D, area in 2D (of the `a`, `b` parallelogram).
    pub fn volume(&self) -> f64 {
        let [a, b, c] = self.edges.map(Vector3::from);
        match self.dim {
            Dim::Three => a.cross(&b).dot(&c).abs(),
            Dim::Two => (a[0] * b[1] - a[1] * b[0]).abs(),
        }
    }

    /// The distance between opposite faces of the cell, per edge (in 2D the third is infinite).
    ///
    /// A sphere of radius less than half of every width touches at most one image of any
    /// other particle through each face; the contact search uses this to decide how many
    /// periodic images it needs.
    pub fn widths(&self) -> [f64; 3] {
        let [a, b, c] = self.edges.map(Vector3::from);
        match self.dim {
            Dim::Three => {
                let v = self.volume();
                [
                    v / b.cross(&c).norm(),
                    v / c.cross(&a).norm(),
                    v / a.cross(&b).norm(),
                ]
            }
            Dim::Two => {
                let area = self.volume();
                [area / b.xy().norm(), area / a.xy().norm(), f64::INFINITY]
            }
        }
    }

    /// The centre-to-centre shift of the periodic image with integer offsets `n`.
    pub fn image_shift(&self, n: [i32; 3]) -> [f64; 3] {
        let mut s = [0.0; 3];
        for (k, e) in self.edges.iter().enumerate() {
            for i in 0..3 {
                s[i] += f64::from(n[k]) * e[i];
            }
        }
        s
    }
}

/// A cell together with its cached inverse, for the hot paths of wrapping and minimum image.
#[derive(Debug, Clone)]
pub struct CellGeometry {
    h: Matrix3<f64>,
    h_inv: Matrix3<f64>,
    origin: Vector3<f64>,
    periodic: [bool; 3],
}

impl CellGeometry {
    /// Cache the geometry of a cell; `None` if the cell is degenerate.
    pub fn new(cell: &Cell) -> Option<CellGeometry> {
        let mut periodic = cell.periodic();
        if cell.dim == Dim::Two {
            periodic[2] = false;
        }
        let mut h = cell.h();
        if cell.dim == Dim::Two {
            // The z edge of a 2D cell is irrelevant: keep z as it is and the plane to itself.
            h[(0, 2)] = 0.0;
            h[(1, 2)] = 0.0;
            h[(2, 0)] = 0.0;
            h[(2, 1)] = 0.0;
            h[(2, 2)] = 1.0;
        }
        let h_inv = h.try_inverse()?;
        Some(CellGeometry {
            h,
            h_inv,
            origin: Vector3::from(cell.origin),
            periodic,
        })
    }

    /// Fractional coordinates of a point (0..1 inside the cell).
    pub fn to_fractional(&self, x: [f64; 3]) -> [f64; 3] {
        (self.h_inv * (Vector3::from(x) - self.origin)).into()
    }

    /// Cartesian coordinates of fractional ones.
    pub fn to_cartesian(&self, s: [f64; 3]) -> [f64; 3] {
        (self.h * Vector3::from(s) + self.origin).into()
    }

    /// Map a point into the primary cell along periodic axes; returns the wrapped point and the
    /// image offsets that were removed (`x = wrapped + shift(image)`).
    pub fn wrap(&self, x: [f64; 3]) -> ([f64; 3], [i32; 3]) {
        let s = self.to_fractional(x);
        let mut image = [0i32; 3];
        let mut n = Vector3::zeros();
        for k in 0..3 {
            if self.periodic[k] {
                let f = s[k].floor();
                image[k] = f as i32;
                n[k] = f;
            }
        }
        if image == [0, 0, 0] {
            return (x, image);
        }
        // Subtract whole cell vectors (exact for orthogonal cells), then fold a result that
        // rounding left on the upper face back to the lower one.
        let mut out: [f64; 3] = (Vector3::from(x) - self.h * n).into();
        let s2 = self.to_fractional(out);
        for k in 0..3 {
            if self.periodic[k] && s2[k] >= 1.0 {
                let e = self.h.column(k);
                for i in 0..3 {
                    out[i] -= e[i];
                }
                image[k] += 1;
            }
        }
        (out, image)
    }

    /// The shortest periodic image of a separation vector by rounding fractional components.
    ///
    /// This is the true minimum image whenever `|d|` is below half the smallest cell width;
    /// the contact search handles larger separations with explicit images.
    pub fn minimum_image(&self, d: [f64; 3]) -> [f64; 3] {
        let s = self.h_inv * Vector3::from(d);
        let mut n = Vector3::zeros();
        let mut changed = false;
        for k in 0..3 {
            if self.periodic[k] {
                n[k] = s[k].round();
                changed |= n[k] != 0.0;
            }
        }
        if changed {
            (Vector3::from(d) - self.h * n).into()
        } else {
            d
        }
    }

    /// Periodic flags as used for geometry (in 2D, z is never periodic).
    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> Cell {
        Cell::triclinic(
            [1.0, -2.0, 0.5],
            [[4.0, 0.0, 0.0], [1.0, 5.0, 0.0], [-0.5, 0.7, 6.0]],
            [true; 3],
            Dim::Three,
        )
    }

    #[test]
    fn volume_is_the_triple_product_and_widths_times_face_areas() {
        let c = tri();
        assert!((c.volume() - 4.0 * 5.0 * 6.0).abs() < 1e-12);
        let w = c.widths();
        // The z width of a LAMMPS triclinic cell is lz, the y width ly, the x width lx / sqrt(...)
        assert!((w[2] - 6.0).abs() < 1e-12);
        assert!(w[0] <= 4.0 && w[1] <= 5.0);
    }

    #[test]
    fn wrap_and_fractional_round_trip() {
        let c = tri();
        let g = CellGeometry::new(&c).unwrap();
        let x = [13.7, 9.1, -3.2];
        let (w, img) = g.wrap(x);
        let s = g.to_fractional(w);
        assert!(s.iter().all(|v| (0.0..1.0).contains(v)));
        let back = c.image_shift(img);
        for i in 0..3 {
            assert!((w[i] + back[i] - x[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn minimum_image_is_shorter_than_half_cell() {
        let c = Cell::orthogonal([0.0; 3], [10.0; 3], [true, true, false], Dim::Three);
        let g = CellGeometry::new(&c).unwrap();
        assert_eq!(g.minimum_image([9.0, -9.0, 9.0]), [-1.0, 1.0, 9.0]);
    }

    #[test]
    fn area_in_two_dimensions_ignores_z() {
        let c = Cell::orthogonal([0.0, 0.0, -0.5], [3.0, 2.0, 0.5], [true; 3], Dim::Two);
        assert_eq!(c.volume(), 6.0);
        assert!(!CellGeometry::new(&c).unwrap().periodic()[2]);
    }
}

/// Periodic axes as a command line writes them: one letter per axis, `p` (periodic) or `f`
/// (fixed), e.g. `ppf` for a slab between walls normal to z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PeriodicFlags(pub [bool; 3]);

impl std::str::FromStr for PeriodicFlags {
    type Err = crate::Error;
    fn from_str(f: &str) -> crate::Result<PeriodicFlags> {
        let bad = || {
            crate::Error::Invalid(format!(
                "periodic axes `{f}`: expected one letter p or f per axis, e.g. ppf"
            ))
        };
        let chars: Vec<char> = f.chars().collect();
        if !(2..=3).contains(&chars.len()) {
            return Err(bad());
        }
        let mut p = [false; 3];
        for (k, c) in chars.iter().enumerate() {
            p[k] = match c {
                'p' => true,
                'f' => false,
                _ => return Err(bad()),
            };
        }
        Ok(PeriodicFlags(p))
    }
}
