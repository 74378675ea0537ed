//! BVH (Biovision Hierarchy) reading and writing.
//!
//! The reader takes any channel order, 0 to 6 channels on any joint (the
//! Bandai Namco takes have 6 on every joint), End Sites, CRLF, tabs or spaces.
//! Position channels replace the joint's OFFSET for that frame. Lengths are
//! multiplied by [`ReadOptions::scale`] (centimetres to metres by default).

mod read;
mod write;

pub use read::{ReadOptions, parse, read_file};
pub use write::{to_string, write_file};

/// The BVH files of the dataset are in centimetres; fingerwalk works in metres.
pub const CENTIMETRES_TO_METRES: f32 = 0.01;
