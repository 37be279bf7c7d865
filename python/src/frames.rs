//! `granmod.FrameIndex`: where each frame of a text dump starts (the library's
//! `io::frame_index`), small enough to send to every worker of a cluster, and the one task a
//! worker runs on it: read frame `k` by its byte offset and return its `--series` row.

use crate::analysis::{PyConfig, row_dict};
use crate::arrays;
use crate::errors::{self, Context, OrPy};
use crate::packing::{PyPacking, Source, in_memory_input};
use granmod::app::scene::one_frame::run_packing;
use granmod::app::scene::{InputSpec, Outputs, Scene};
use granmod::cell::Dim;
use granmod::io::frame_index::{FrameIndex, FrameOffset, index_frames, read_indexed};
use granmod::plan::DataShape;
use granmod::{FrameSelection, ReadOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::path::PathBuf;

/// The frames of a text dump (plain, gzip or zstd) and where each starts.
#[pyclass(name = "FrameIndex", module = "granmod", frozen)]
pub struct PyFrameIndex {
    inner: FrameIndex,
}

impl PyFrameIndex {
    fn entry(&self, py: Python<'_>, k: usize) -> PyResult<&FrameOffset> {
        self.inner.frames.get(k).ok_or_else(|| {
            errors::to_py(
                py,
                granmod::Error::Invalid(format!(
                    "{}: frame {k} does not exist ({} frames)",
                    self.inner.path.display(),
                    self.inner.frames.len()
                )),
                Context::Data,
            )
        })
    }

    /// The input of a series run over this file (what `analyze FILE --frame all` reads).
    fn series_input(&self) -> InputSpec {
        InputSpec {
            dump: self.inner.path.clone(),
            frames: FrameSelection::All,
            ..in_memory_input()
        }
    }
}

fn read_options(dim: Option<u8>, radius: Option<f64>) -> granmod::Result<ReadOptions> {
    let dim = match dim {
        None => None,
        Some(2) => Some(Dim::Two),
        Some(3) => Some(Dim::Three),
        Some(d) => {
            return Err(granmod::Error::Invalid(format!(
                "dim = {d}: expected 2 or 3"
            )));
        }
    };
    Ok(ReadOptions {
        dim,
        default_radius: radius,
        keep_other_columns: true,
    })
}

#[pymethods]
impl PyFrameIndex {
    /// Scan a text dump for the start of every frame (header lines only).
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<PyFrameIndex> {
        let inner = py.detach(|| index_frames(&path)).or_py(py, Context::Data)?;
        Ok(PyFrameIndex { inner })
    }

    /// An index as `to_json` wrote it (how it travels to other processes).
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<PyFrameIndex> {
        let inner = serde_json::from_str(text)
            .map_err(|e| errors::config(py, format!("frame index: {e}")))?;
        Ok(PyFrameIndex { inner })
    }

    /// The index as JSON.
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| errors::config(py, e.to_string()))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let from = py.get_type::<PyFrameIndex>().getattr("from_json")?;
        let text = slf.get().to_json(py)?;
        PyTuple::new(py, [from, PyTuple::new(py, [text])?.into_any()])
    }

    fn __len__(&self) -> usize {
        self.inner.frames.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "FrameIndex({} frames of {}{})",
            self.inner.frames.len(),
            self.inner.path.display(),
            if self.inner.compressed {
                ", compressed"
            } else {
                ""
            }
        )
    }

    /// The dump.
    #[getter]
    fn path(&self) -> String {
        self.inner.path.display().to_string()
    }

    /// Whether the file is compressed (reading frame k then decompresses the text before it).
    #[getter]
    fn compressed(&self) -> bool {
        self.inner.compressed
    }

    /// Timesteps, one per frame.
    #[getter]
    fn timesteps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<u64> = self.inner.frames.iter().map(|f| f.timestep).collect();
        arrays::shaped(py, v, &[self.inner.frames.len()])
    }

    /// Byte offsets of the frames in the (decompressed) text.
    #[getter]
    fn offsets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<u64> = self.inner.frames.iter().map(|f| f.offset).collect();
        arrays::shaped(py, v, &[self.inner.frames.len()])
    }

    /// Read frame `k` by its offset (`dim`, `radius`: the reader options).
    #[pyo3(signature = (k, *, dim=None, radius=None))]
    fn read(
        &self,
        py: Python<'_>,
        k: usize,
        dim: Option<u8>,
        radius: Option<f64>,
    ) -> PyResult<PyPacking> {
        let entry = *self.entry(py, k)?;
        let idx = &self.inner;
        let p = py
            .detach(|| read_indexed(idx, &entry, &read_options(dim, radius)?))
            .or_py(py, Context::Data)?;
        let input = InputSpec {
            dump: self.inner.path.clone(),
            frames: FrameSelection::Index(k),
            dim,
            radius,
            ..in_memory_input()
        };
        Ok(PyPacking {
            inner: p,
            source: Some(Source { input, index: k }),
        })
    }

    /// The shape the planner reads off a frame, `(dim, periodic, particles)`: a series is
    /// planned once, from its first frame, and every frame is analysed under that plan.
    #[pyo3(signature = (k, *, dim=None, radius=None))]
    fn shape(
        &self,
        py: Python<'_>,
        k: usize,
        dim: Option<u8>,
        radius: Option<f64>,
    ) -> PyResult<(usize, (bool, bool, bool), usize)> {
        let p = self.read(py, k, dim, radius)?;
        let s = DataShape::of(&p.inner);
        let per = s.periodic;
        Ok((s.dim.n(), (per[0], per[1], per[2]), s.particles))
    }

    /// Frame `k`'s row of `granmod analyze FILE --frame all --series` under `config`, planned
    /// for `shape` (from [`shape`](Self::shape) of the first frame of the series): the task of
    /// one worker.
    #[pyo3(signature = (k, config, shape, *, dim=None, radius=None))]
    fn series_row<'py>(
        &self,
        py: Python<'py>,
        k: usize,
        config: &PyConfig,
        shape: (usize, (bool, bool, bool), usize),
        dim: Option<u8>,
        radius: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let entry = *self.entry(py, k)?;
        let shape = DataShape {
            dim: if shape.0 == 2 { Dim::Two } else { Dim::Three },
            periodic: [shape.1.0, shape.1.1, shape.1.2],
            particles: shape.2,
        };
        let scene = Scene {
            input: InputSpec {
                dim,
                radius,
                ..self.series_input()
            },
            config: config.inner.clone(),
            output: Outputs::default(),
        };
        let idx = &self.inner;
        let run = py
            .detach(|| {
                let p = read_indexed(idx, &entry, &read_options(dim, radius)?)?;
                run_packing(&scene, scene.plan_for(&shape), k, p, None)
            })
            .or_py(py, Context::Data)?;
        row_dict(py, &run.series[0])
    }
}
