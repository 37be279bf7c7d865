//! `granmod info`: a user's first look at a dump frame — particle count, dimension, cell and
//! periodicity, radius statistics, volume fraction and void ratio.

use crate::cell::{Boundary, Dim};
use crate::packing::{Packing, Stats};
use serde::Serialize;
use std::fmt;

/// The summary of one frame.
#[derive(Debug, Clone, Serialize)]
pub struct PackingInfo {
    /// The file.
    pub file: String,
    /// 0-based frame index in the file.
    pub frame: usize,
    /// Frames in the file, where the whole file was read.
    pub frames_in_file: Option<usize>,
    /// Timestep.
    pub timestep: u64,
    /// Particle count.
    pub particles: usize,
    /// 2 or 3.
    pub dimension: usize,
    /// Orthogonal or triclinic.
    pub triclinic: bool,
    /// LAMMPS boundary flags, e.g. `pp pp pp`.
    pub boundary: String,
    /// Cell origin.
    pub origin: [f64; 3],
    /// Cell edges.
    pub edges: [[f64; 3]; 3],
    /// Volume (area in 2D).
    pub volume: f64,
    /// Radius statistics.
    pub radius: Stats,
    /// Radius statistics per type.
    pub radius_by_type: Vec<(u32, Stats)>,
    /// Solid volume over cell volume, overlaps not subtracted.
    pub volume_fraction: f64,
    /// `(V - Σ v^a) / Σ v^a`.
    pub void_ratio: f64,
    /// The names of the other per-particle columns.
    pub extra_columns: Vec<String>,
    /// What the reader noticed.
    pub warnings: Vec<String>,
}

impl PackingInfo {
    /// Summarise `p`.
    pub fn new(
        file: &str,
        frame: usize,
        frames_in_file: Option<usize>,
        p: &Packing,
    ) -> PackingInfo {
        let boundary = p
            .cell
            .boundary
            .iter()
            .map(|b| b.iter().map(|x| Boundary::as_char(*x)).collect::<String>())
            .collect::<Vec<_>>()
            .join(" ");
        PackingInfo {
            file: file.to_string(),
            frame,
            frames_in_file,
            timestep: p.timestep,
            particles: p.len(),
            dimension: p.dim().n(),
            triclinic: !p.cell.is_orthogonal(),
            boundary,
            origin: p.cell.origin,
            edges: p.cell.edges,
            volume: p.cell.volume(),
            radius: p.radius_stats(),
            radius_by_type: p.radius_stats_by_type(),
            volume_fraction: p.volume_fraction(),
            void_ratio: p.void_ratio(),
            extra_columns: p.fields.iter().map(|f| f.name.clone()).collect(),
            warnings: p.warnings.clone(),
        }
    }
}

impl fmt::Display for PackingInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "file        {}", self.file)?;
        match self.frames_in_file {
            Some(n) => writeln!(
                f,
                "frame       {} of {} (timestep {})",
                self.frame, n, self.timestep
            )?,
            None => writeln!(f, "frame       {} (timestep {})", self.frame, self.timestep)?,
        }
        let what = if self.dimension == 2 {
            "disks"
        } else {
            "spheres"
        };
        writeln!(
            f,
            "particles   {} {what} ({}D)",
            self.particles, self.dimension
        )?;
        writeln!(
            f,
            "cell        {}, boundary {}",
            if self.triclinic {
                "triclinic"
            } else {
                "orthogonal"
            },
            self.boundary
        )?;
        writeln!(f, "  origin    {}", fmt3(self.origin))?;
        for (name, e) in ["a", "b", "c"].iter().zip(self.edges) {
            writeln!(f, "  {name}         {}", fmt3(e))?;
        }
        let vol = if self.dimension == 2 {
            "area"
        } else {
            "volume"
        };
        writeln!(f, "  {vol:<9} {:.10e}", self.volume)?;
        let r = &self.radius;
        writeln!(
            f,
            "radius      min {:.6e}  max {:.6e}  mean {:.6e}  std {:.3e}",
            r.min, r.max, r.mean, r.std
        )?;
        if self.radius_by_type.len() > 1 {
            for (t, s) in &self.radius_by_type {
                writeln!(
                    f,
                    "  type {t:<4}  n {:<8} mean radius {:.6e}  (min {:.6e}, max {:.6e})",
                    s.n, s.mean, s.min, s.max
                )?;
            }
        }
        let frac = if Dim::Two.n() == self.dimension {
            "area fraction"
        } else {
            "volume fraction"
        };
        writeln!(
            f,
            "{frac:<15} {:.6}  (overlaps not subtracted)",
            self.volume_fraction
        )?;
        writeln!(f, "void ratio      {:.6}", self.void_ratio)?;
        if !self.extra_columns.is_empty() {
            writeln!(f, "other columns   {}", self.extra_columns.join(" "))?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}

fn fmt3(v: [f64; 3]) -> String {
    format!("{:>16.10e} {:>16.10e} {:>16.10e}", v[0], v[1], v[2])
}
