//! Writing a motion to any export format, chosen by the output extension.

use std::path::Path;

use fingerwalk_core::Motion;

/// The export formats, by file extension (and `synth DIR --format`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Glb,
    Gltf,
    Bvh,
}

impl Format {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Self::Glb => "glb",
            Self::Gltf => "gltf",
            Self::Bvh => "bvh",
        }
    }

    /// The format a file name's extension says (any case), if any.
    pub fn from_extension(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "glb" => Some(Self::Glb),
            "gltf" => Some(Self::Gltf),
            "bvh" => Some(Self::Bvh),
            _ => None,
        }
    }

    /// The format of an output file, or an error naming it.
    pub fn from_path(path: &Path) -> anyhow::Result<Self> {
        Self::from_extension(path).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: unknown output format (expected .glb, .gltf or .bvh)",
                path.display()
            )
        })
    }
}

/// Writes `motion` to `path` (atomically: no partial file on failure),
/// resampled to `fps` when given (`--fps`). Returns the frames written.
pub fn write_motion(motion: &Motion, path: &Path, fps: Option<f32>) -> anyhow::Result<usize> {
    let format = Format::from_path(path)?;
    if motion.frame_count() == 0 {
        anyhow::bail!("clip '{}' has no frames: nothing to export", motion.name());
    }
    let resampled;
    let motion = match fps {
        Some(fps) => {
            resampled = fingerwalk_core::resample::resample(motion, fps)?;
            &resampled
        }
        None => motion,
    };
    match format {
        Format::Glb | Format::Gltf => fingerwalk_exporters::gltf_writer::write_file(motion, path)?,
        Format::Bvh => fingerwalk_core::bvh::write_file(motion, path)?,
    }
    Ok(motion.frame_count())
}

/// Parses `--fps`: a frame rate above 0 and at most
/// [`fingerwalk_core::resample::MAX_FPS`].
pub fn parse_fps(s: &str) -> Result<f32, String> {
    let max = fingerwalk_core::resample::MAX_FPS;
    match s.trim().parse::<f32>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= max => Ok(v),
        _ => Err(format!(
            "'{s}' is not a frame rate (a number above 0 and at most {max}, e.g. 24)"
        )),
    }
}

/// A typo such as `-o take.bvh` for the input `take.bvh` would replace the
/// user's only copy of the input: refused before anything is read.
pub fn refuse_overwriting_input(input: &Path, output: &Path) -> anyhow::Result<()> {
    if let (Ok(a), Ok(b)) = (input.canonicalize(), output.canonicalize())
        && a == b
    {
        anyhow::bail!(
            "{}: the output is the input file; refusing to overwrite it",
            output.display()
        );
    }
    Ok(())
}

/// Session outputs (`generate`, `session-from-bvh`) must be `.json`
/// (conventionally `.fwalk.json`): a session written over `take.bvh` or
/// `take.glb` would silently replace a file of another kind.
pub fn check_session_output(path: &Path) -> anyhow::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if !name.ends_with(".json") {
        anyhow::bail!(
            "{}: a session is written as {} (or .json)",
            path.display(),
            fingerwalk_core::session::FILE_EXTENSION
        );
    }
    Ok(())
}
