//! fingerwalk's exporters: glTF 2.0 (`.glb`, or `.gltf` + `.bin`) with a
//! skin, a generated body mesh and one animation per clip.

pub mod body;
pub mod cycle;
mod error;
pub mod export;
pub mod gltf_reader;
pub mod gltf_writer;
pub mod render;

pub use error::{Error, Result};
