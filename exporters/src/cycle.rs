//! Writing a walk cycle ([`fingerwalk_core::cycle::Cycle`]) as a loop:
//!
//! - glTF (`.glb`, `.gltf` + `.bin`): the loop's N frames as N + 1 keys,
//!   key N equal to key 0 (in place; with root motion the same after the
//!   cycle's travel, carried by the root joint), so the clip's duration is
//!   exactly N / fps and a player that wraps at the duration (three.js,
//!   Babylon.js) shows no seam. The animation is named `<take>_loop`
//!   (Godot loops an imported animation whose name ends in "loop") and its
//!   `extras` say `loop`, `frames`, `fps` and `root_mode`
//!   ([`gltf_writer::LoopInfo`]);
//! - BVH: the N frames (BVH players repeat the frames they have).
//!
//! Atomic and deterministic, as every export. The export pipeline
//! ([`crate::export`], [`crate::export::ExportOptions::cycle`]) makes and
//! writes cycles through here.

use std::path::Path;

use fingerwalk_core::cycle::Cycle;
use fingerwalk_core::{FileKind, Motion, atomic, bvh};

use crate::export::Format;
use crate::gltf_writer::{self, LoopInfo};
use crate::{Error, Result};

/// The loop's `extras`.
pub fn loop_info(cycle: &Cycle) -> LoopInfo {
    LoopInfo {
        frames: cycle.frames(),
        fps: cycle.fps(),
        root_mode: cycle.root_mode.name(),
        travel_m: cycle.travel.translation.to_array(),
        turn_rad: cycle.travel.yaw,
    }
}

/// The loop's first N frames (BVH).
fn without_last_key(cycle: &Cycle) -> Result<Motion> {
    let m = &cycle.motion;
    let n = cycle.frames();
    let t = (0..n).flat_map(|f| m.translations(f).to_vec()).collect();
    let r = (0..n).flat_map(|f| m.rotations(f).to_vec()).collect();
    Ok(m.with_tracks(t, r)?)
}

/// Writes `cycle` to `path` as `kind`. Returns the frames (keys) written.
pub fn write_as(cycle: &Cycle, path: &Path, kind: FileKind) -> Result<usize> {
    let info = loop_info(cycle);
    match kind {
        FileKind::Bvh => {
            let motion = without_last_key(cycle)?;
            bvh::write_file(&motion, path)?;
            return Ok(motion.frame_count());
        }
        FileKind::Glb => {
            atomic::write(path, &gltf_writer::to_glb_with(&cycle.motion, Some(&info))?)?;
        }
        FileKind::Gltf => {
            let bin_path = path.with_extension("bin");
            let bin_name = bin_path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "buffer.bin".into());
            let (json, bin) = gltf_writer::to_gltf_with(&cycle.motion, &bin_name, Some(&info))?;
            atomic::write_files(&[(&bin_path, &bin), (path, json.as_bytes())])?;
        }
        _ => {
            return Err(Error::UnknownFormat {
                path: path.to_path_buf(),
            });
        }
    }
    Ok(cycle.motion.frame_count())
}

/// Writes `cycle` to `path` (`.glb`, `.gltf` with a `.bin` beside it, or
/// `.bvh`, by the extension). Returns the frames (keys) written.
pub fn write_cycle(cycle: &Cycle, path: &Path) -> Result<usize> {
    let kind = Format::motion_file_from_path(path)?
        .file_kind()
        .ok_or_else(|| Error::UnknownFormat {
            path: path.to_path_buf(),
        })?;
    write_as(cycle, path, kind)
}
