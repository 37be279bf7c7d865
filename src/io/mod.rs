//! Readers for the files DEM engines write: LAMMPS and LIGGGHTS text dumps (`dump atom`,
//! `dump custom`, plain or gzip, one frame or a trajectory) and contact lists (`dump local`).

pub mod boxbounds;
pub mod dump;
pub mod frame;
pub mod lines;
pub mod local;
pub mod write;

pub use dump::{DumpReader, FrameSelection, ReadOptions, read_packing};
pub use local::{ContactList, LocalLayout, read_contacts, read_contacts_from_reader};
