//! What granmod shows a user: summaries of packings and analyses, as text tables and JSON.

pub mod info;
