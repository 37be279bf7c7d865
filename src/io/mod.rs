//! Readers for the files DEM engines write: LAMMPS and LIGGGHTS text dumps (`dump atom`,
//! `dump custom`, plain, gzip or zstd, one frame or a trajectory), LAMMPS binary dumps,
//! LIGGGHTS VTK dumps, per-rank (`%`) and per-frame (`*`) file sets, and contact lists
//! (`dump local`, `dump local/gran/vtk`); STL meshes for mesh walls; and the writers of
//! granmod's own outputs.

pub mod atomic;
pub mod binary;
pub mod boxbounds;
pub mod dump;
pub mod fileset;
pub mod follow;
pub mod frame;
pub mod frame_index;
pub mod lines;
pub mod local;
mod rows;
pub mod source;
mod split;
pub mod stl;
mod streamed;
pub mod vtk;
mod vtk_legacy;
mod vtk_xml;
pub mod vtu;
pub mod write;

pub use dump::{DumpReader, FrameSelection, ReadOptions, read_packing};
pub use local::{ContactList, LocalLayout, read_contacts, read_contacts_from_reader};
pub use source::{DumpFormat, SourceOptions};
