//! What granmod shows a user: summaries of packings and analyses, as text tables and JSON.

pub mod analysis;
pub mod contacts;
pub mod info;
