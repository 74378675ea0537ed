//! glTF 2.0 writer. (being written)
use std::path::Path;

use fingerwalk_core::Motion;

use crate::Result;

/// Writes `motion` as `.glb`, or as `.gltf` with a `.bin` beside it, chosen
/// by the extension of `path`. Atomic; byte-identical for the same input.
pub fn write_file(motion: &Motion, path: &Path) -> Result<()> {
    let _ = (motion, path);
    Ok(())
}
