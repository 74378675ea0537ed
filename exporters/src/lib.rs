//! fingerwalk's exporters, with no UI:
//!
//! - [`export`], the one export pipeline every caller goes through: the
//!   output [`export::Format`] read from its name, [`export::ExportOptions`]
//!   (frames, frame rate, in place, raw or cleaned, walk cycles, render
//!   settings), [`export::write_motion`] and [`export::write_frames`];
//! - [`gltf_writer`]: glTF 2.0 (`.glb`, or `.gltf` + `.bin`) with a node per
//!   joint, a skin, the generated body mesh ([`body`]) and the animation;
//!   [`gltf_reader`] reads an animation back (for `diff` and the tests)
//!   and is the one loader of glTF files ([`gltf_reader::GltfFile`]);
//! - [`character`]: the user's character (`.glb`, `.gltf`, `.fbx`, `.bvh`)
//!   as a rig to retarget onto ([`fingerwalk_core::retarget`]; an FBX is
//!   converted to glTF in memory by [`character_fbx`]); [`character_mesh`]
//!   its meshes for the renderer; [`character_export`] the one character
//!   pipeline (loading a character, moving a take or a walk cycle onto it,
//!   which output keeps its meshes, the guard against writing over an
//!   input);
//! - [`render`]: the software renderer of the editor's viewport and of the
//!   PNG frames (body, footprints, root path; preset and orbit cameras).

pub mod body;
pub mod character;
pub mod character_export;
pub mod character_fbx;
pub mod character_glb;
pub mod character_mesh;
pub mod character_pack;
pub mod cycle;
mod error;
pub mod export;
mod fbx_threads;
pub mod gltf_reader;
pub mod gltf_writer;
pub mod locomotion_set;
pub mod render;
mod threads;

pub use error::{Error, Result};
