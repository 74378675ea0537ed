//! Writing a motion to any export format, chosen by the output extension.

use std::path::Path;

use fingerwalk_core::Motion;

/// The export formats, by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Glb,
    Gltf,
    Bvh,
}

impl Format {
    pub fn from_path(path: &Path) -> anyhow::Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("glb") => Ok(Self::Glb),
            Some("gltf") => Ok(Self::Gltf),
            Some("bvh") => Ok(Self::Bvh),
            _ => anyhow::bail!(
                "{}: unknown output format (expected .glb, .gltf or .bvh)",
                path.display()
            ),
        }
    }
}

/// Writes `motion` to `path` (atomically: no partial file on failure).
pub fn write_motion(motion: &Motion, path: &Path) -> anyhow::Result<()> {
    let format = Format::from_path(path)?;
    if motion.frame_count() == 0 {
        anyhow::bail!("clip '{}' has no frames: nothing to export", motion.name());
    }
    match format {
        Format::Glb | Format::Gltf => fingerwalk_exporters::gltf_writer::write_file(motion, path)?,
        Format::Bvh => fingerwalk_core::bvh::write_file(motion, path)?,
    }
    Ok(())
}
