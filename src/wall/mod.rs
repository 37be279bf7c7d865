//! Walls as rigid bodies: the planes, triangle meshes and cylinders that hold a packing (the
//! box's own `f`/`s` faces by default, or the walls a scene declares in `[[walls]]`), each
//! with its contact law, the sphere–wall contacts found on them ([`detect`]), the checks
//! that the walls and the particles agree ([`checks`]), the stress a walled sample carries
//! ([`stress`]) and the moduli a wall probe measures ([`moduli`]).
//!
//! A wall is treated as LAMMPS's `fix wall/gran` treats it: a particle of infinite radius,
//! touching a sphere of radius `R` at the point of the wall nearest the centre, with the
//! sphere's full radius `R` as the moment arm of the tangential force.

pub mod checks;
pub mod cylinder;
pub mod detect;
pub mod explain;
pub mod file;
pub mod mesh;
pub mod moduli;
pub mod plane;
pub mod spec;
pub mod springs;
pub mod stage;
pub mod stress;

pub use detect::{Turn, WallContact, wall_contacts};
pub use moduli::WallModuli;
pub use plane::{Shape, Wall, WallLaw, WallSource, build_walls};
pub use spec::{CylinderSpec, WallSpec};
