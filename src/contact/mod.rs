//! The contact network: which particles touch ([`detect()`]), how stiff each contact is
//! ([`law`]), and what the network looks like as a graph ([`coordination`]: coordination
//! numbers and rattlers).

pub mod coordination;
pub mod detect;
mod grid;
mod grid_search;
pub mod law;

pub use coordination::{Coordination, RattlerCriterion};
pub use detect::{
    Contact, Contacts, DetectOptions, MAX_PARTICLES, Search, check_particle_count, detect,
    detect_with, from_list,
};
pub use law::{ContactLaw, Stiffness};
