//! `granmod.Packing`: the particles of one frame, read from a dump (`read_dump`) or made from
//! numpy arrays, with the cell as a 3×3 matrix of edge vectors or freud's
//! `(Lx, Ly, Lz, xy, xz, yz)`.

use crate::arrays;
use crate::errors::{Context, OrPy};
use granmod::app::scene::InputSpec;
use granmod::cell::{Cell, Dim};
use granmod::{FrameSelection, Packing};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyInt};
use std::path::PathBuf;

/// Where a packing was read from: the input part of the scene that reads it again, and the
/// index of the frame it is.
#[derive(Debug, Clone)]
pub struct Source {
    /// The dump, the frame selection and the reader options, as a scene's `[input]`.
    pub input: InputSpec,
    /// The 0-based index of the frame read.
    pub index: usize,
}

/// The particles of one frame.
#[pyclass(name = "Packing", module = "granmod", frozen)]
pub struct PyPacking {
    /// The library's packing.
    pub inner: Packing,
    /// Where it was read from (`None` for arrays).
    pub source: Option<Source>,
}

/// The input of a packing made in memory: what its scene's `[input]` says.
pub fn in_memory_input() -> InputSpec {
    InputSpec {
        dump: PathBuf::from("in-memory packing"),
        frames: FrameSelection::Last,
        dim: None,
        radius: None,
        contacts: None,
        contact_columns: None,
        contact_tol: 0.0,
        columns: None,
        box_bounds: None,
    }
}

/// The edge vectors and origin of a cell given as a 3×3 matrix (rows = `a`, `b`, `c`) or as
/// freud's `(Lx, Ly, Lz, xy, xz, yz)` (tilt factors; the box centred on 0).
fn cell_edges(
    cell: &Bound<'_, PyAny>,
    origin: Option<&Bound<'_, PyAny>>,
    dim: Dim,
) -> PyResult<([[f64; 3]; 3], [f64; 3])> {
    let py = cell.py();
    let (shape, v) = arrays::f64_array(cell, "cell")?;
    let mut edges = match shape.as_slice() {
        [3, 3] => [[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]],
        [6] => {
            let [lx, ly, lz, xy, xz, yz] = [v[0], v[1], v[2], v[3], v[4], v[5]];
            [[lx, 0.0, 0.0], [xy * ly, ly, 0.0], [xz * lz, yz * lz, lz]]
        }
        _ => {
            return Err(granmod::Error::Invalid(format!(
                "cell: shape {shape:?}, expected a 3x3 matrix of edge vectors (rows a, b, c) or (Lx, Ly, Lz, xy, xz, yz)"
            )))
            .or_py(py, Context::Data);
        }
    };
    // A 2D box (freud writes Lz = 0) still needs a third edge for its geometry.
    if dim == Dim::Two && edges[2] == [0.0; 3] {
        edges[2] = [0.0, 0.0, 1.0];
    }
    let origin = match origin {
        Some(o) => {
            let o = arrays::vector(o, "origin", Some(3))?;
            [o[0], o[1], o[2]]
        }
        None if shape == [6] => {
            let mut o = [0.0; 3];
            for e in &edges[..dim.n()] {
                for k in 0..3 {
                    o[k] -= e[k] / 2.0;
                }
            }
            o
        }
        None => [0.0; 3],
    };
    Ok((edges, origin))
}

/// Check what the readers check of a frame: finite positions, positive radii, unique ids.
fn check(p: &Packing) -> granmod::Result<()> {
    let bad = |s: String| Err(granmod::Error::Invalid(s));
    if let Some(i) = p
        .positions
        .iter()
        .position(|x| x.iter().any(|v| !v.is_finite()))
    {
        return bad(format!("positions: row {i} is not finite"));
    }
    if let Some(i) = p.radii.iter().position(|r| !(*r > 0.0 && r.is_finite())) {
        return bad(format!(
            "radii: radius {} of row {i} is not positive",
            p.radii[i]
        ));
    }
    let mut seen = std::collections::HashSet::with_capacity(p.ids.len());
    if let Some(id) = p.ids.iter().find(|id| !seen.insert(**id)) {
        return bad(format!("ids: id {id} appears twice"));
    }
    if granmod::cell::CellGeometry::new(&p.cell).is_none() {
        return bad("cell: the edge vectors are degenerate".into());
    }
    Ok(())
}

#[pymethods]
impl PyPacking {
    /// Particles from arrays: `positions` (N, 3) or (N, 2), `radii` (N,), `cell` a 3x3 matrix
    /// whose rows are the edge vectors (origin 0 unless given) or freud's
    /// `(Lx, Ly, Lz, xy, xz, yz)` (tilt factors, box centred on 0); `periodic` per axis; ids
    /// `1..=N` and type 1 unless given; `dim` 2 or 3 (default: 2 for (N, 2) positions).
    #[new]
    #[pyo3(signature = (positions, radii, cell, origin=None, periodic=(true, true, true), ids=None, types=None, dim=None, timestep=0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        positions: &Bound<'_, PyAny>,
        radii: &Bound<'_, PyAny>,
        cell: &Bound<'_, PyAny>,
        origin: Option<&Bound<'_, PyAny>>,
        periodic: (bool, bool, bool),
        ids: Option<&Bound<'_, PyAny>>,
        types: Option<&Bound<'_, PyAny>>,
        dim: Option<u8>,
        timestep: u64,
    ) -> PyResult<PyPacking> {
        let (n, width, x) = arrays::rows(positions, "positions", &[2, 3])?;
        let dim = match (dim, width) {
            (Some(3), 3) | (None, 3) => Dim::Three,
            (Some(2), _) | (None, 2) => Dim::Two,
            (d, w) => {
                return Err(granmod::Error::Invalid(format!(
                    "dim = {d:?} with positions of width {w}: expected 2 or 3, and 2 for (N, 2) positions"
                )))
                .or_py(py, Context::Data);
            }
        };
        let positions: Vec<[f64; 3]> = x
            .chunks(width)
            .map(|r| [r[0], r[1], if width == 3 { r[2] } else { 0.0 }])
            .collect();
        let radii = arrays::vector(radii, "radii", Some(n))?;
        let (edges, origin) = cell_edges(cell, origin, dim)?;
        let per = [periodic.0, periodic.1, periodic.2];
        let mut p = Packing::new(Cell::triclinic(origin, edges, per, dim), positions, radii);
        p.timestep = timestep;
        if let Some(ids) = ids {
            p.ids = arrays::integers(ids, "ids", n)?;
        }
        if let Some(types) = types {
            p.types = arrays::integers(types, "types", n)?
                .into_iter()
                .map(|t| u32::try_from(t).unwrap_or(u32::MAX))
                .collect();
        }
        check(&p).or_py(py, Context::Data)?;
        Ok(PyPacking {
            inner: p,
            source: None,
        })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        let from = self.source.as_ref().map_or_else(String::new, |s| {
            format!(", frame {} of {}", s.index, s.input.dump.display())
        });
        format!(
            "Packing({} particles, {}D, timestep {}{from})",
            self.inner.len(),
            self.inner.dim().n(),
            self.inner.timestep
        )
    }

    /// Centres, (N, 3).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::rows3(py, &self.inner.positions)
    }

    /// Radii, (N,).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::shaped(py, self.inner.radii.clone(), &[self.inner.len()])
    }

    /// The edge vectors a, b, c as the rows of a 3x3 matrix.
    #[getter]
    fn cell<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::rows3(py, &self.inner.cell.edges)
    }

    /// The corner of the cell.
    #[getter]
    fn origin<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::shaped(py, self.inner.cell.origin.to_vec(), &[3])
    }

    /// Whether each axis is periodic.
    #[getter]
    fn periodic(&self) -> (bool, bool, bool) {
        let p = self.inner.cell.periodic();
        (p[0], p[1], p[2])
    }

    /// Particle ids, (N,).
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::shaped(py, self.inner.ids.clone(), &[self.inner.len()])
    }

    /// Particle types, (N,).
    #[getter]
    fn types<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::shaped(py, self.inner.types.clone(), &[self.inner.len()])
    }

    /// 2 or 3.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim().n()
    }

    /// The engine's timestep.
    #[getter]
    fn timestep(&self) -> u64 {
        self.inner.timestep
    }

    /// The cell's volume (area in 2D).
    #[getter]
    fn volume(&self) -> f64 {
        self.inner.cell.volume()
    }

    /// The dump's other columns by name, as arrays.
    #[getter]
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        arrays::field_dict(py, &self.inner.fields)
    }

    /// What the reader noticed (low printed precision, ...).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    /// `(path, frame index)` for a packing read from a file, else None.
    #[getter]
    fn source(&self) -> Option<(String, usize)> {
        self.source
            .as_ref()
            .map(|s| (s.input.dump.display().to_string(), s.index))
    }
}

/// A frame selection from Python: `"last"`, `"first"`, an index, or their text.
fn one_frame(py: Python<'_>, frame: &Bound<'_, PyAny>) -> PyResult<FrameSelection> {
    let text = if frame.is_instance_of::<PyInt>() {
        frame.extract::<usize>()?.to_string()
    } else {
        frame.extract::<String>()?
    };
    let sel: FrameSelection = text.parse().or_py(py, Context::Config)?;
    if sel.is_series() {
        return Err(granmod::Error::Invalid(format!(
            "read_dump reads one frame, not `{sel}`: use granmod.FrameIndex (or granmod.dask.analyze_frames) for a series"
        )))
        .or_py(py, Context::Config);
    }
    Ok(sel)
}

/// Read one frame of a dump (any format the command line reads): `frame` is `"last"`,
/// `"first"` or a 0-based index; `dim`, `radius`, `columns`, `box` are the command line's
/// reader options.
#[pyfunction]
#[pyo3(signature = (path, frame=None, *, dim=None, radius=None, columns=None, r#box=None))]
pub fn read_dump(
    py: Python<'_>,
    path: PathBuf,
    frame: Option<&Bound<'_, PyAny>>,
    dim: Option<u8>,
    radius: Option<f64>,
    columns: Option<String>,
    r#box: Option<String>,
) -> PyResult<PyPacking> {
    let frames = match frame {
        Some(f) => one_frame(py, f)?,
        None => FrameSelection::Last,
    };
    let input = InputSpec {
        dump: path,
        frames,
        dim,
        radius,
        columns,
        box_bounds: r#box,
        ..in_memory_input()
    };
    let (index, p) = py.detach(|| input.read_frame()).or_py(py, Context::Data)?;
    Ok(PyPacking {
        inner: p,
        source: Some(Source { input, index }),
    })
}
