//! What granmod shows a user: summaries of packings and analyses, as text tables and JSON;
//! time series; per-particle fields for ParaView (VTU) and OVITO (LAMMPS dump).

pub mod contacts;
pub mod info;
pub mod particles;
pub mod plots;
pub mod record;
pub mod series;
pub mod table;
pub mod walls;
