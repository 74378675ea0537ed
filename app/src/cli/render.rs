//! `fingerwalk render SESSION|IN.bvh -o DIR [--width W --height H --camera ...] [--range a..b]`:
//! PNG frames `DIR/NAME_0001.png`... (Blender's image-sequence numbering),
//! rendered on every core with progress on stderr; with `--character CHAR
//! [--map M] [--skin N]`, the take retargeted onto the user's character and
//! drawn with its own meshes.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, bail};
use fingerwalk_core::session::Session;
use fingerwalk_core::synth;
use fingerwalk_core::{FileKind, Motion, resample, work_queue};
use fingerwalk_exporters::character::CharacterOptions;
use fingerwalk_exporters::character_mesh;
use fingerwalk_exporters::export::{
    ExportOptions, Format, FrameRange, Progress, Take, write_frames_on,
};
use fingerwalk_exporters::render::{Background, CameraPreset, CharacterLook, RenderOptions};

use super::model_arg;

pub struct Args<'a> {
    pub input: &'a Path,
    pub output: &'a Path,
    pub options: RenderOptions,
    pub range: Option<&'a str>,
    pub model: Option<&'a Path>,
    /// Frame rate of the frames (the motion resampled); None: the take's.
    pub fps: Option<f32>,
    /// Draw the take on this character.
    pub character: Option<super::retarget::Target<'a>>,
}

/// Parses `--camera`.
pub fn parse_camera(s: &str) -> Result<CameraPreset, String> {
    CameraPreset::parse(s).ok_or_else(|| {
        let names: Vec<&str> = CameraPreset::ALL.iter().map(|c| c.name()).collect();
        format!(
            "unknown camera '{s}' (expected one of: {}, fixed)",
            names.join(", ")
        )
    })
}

/// Parses `--background transparent|#rrggbb`.
pub fn parse_background(s: &str) -> Result<Background, String> {
    if s == "transparent" {
        return Ok(Background::Transparent);
    }
    let hex = s.strip_prefix('#').unwrap_or(s);
    if hex.len() == 6
        && let Ok(v) = u32::from_str_radix(hex, 16)
    {
        return Ok(Background::Solid([
            (v >> 16) as u8,
            (v >> 8) as u8,
            v as u8,
        ]));
    }
    Err(format!(
        "unknown background '{s}' (expected 'transparent' or a colour like #ececf0)"
    ))
}

/// Parses `a..b` (1-based, inclusive, as the file numbers) into 0-based
/// frame indices, checked against the take.
pub fn parse_range(s: &str, frames: usize) -> anyhow::Result<(usize, usize)> {
    let Some((a, b)) = s.split_once("..") else {
        bail!("--range '{s}' must look like 10..120 (first and last frame, from 1)");
    };
    let a: usize = if a.is_empty() {
        1
    } else {
        a.trim()
            .parse()
            .with_context(|| format!("--range '{s}': bad first frame"))?
    };
    let b: usize = if b.is_empty() {
        frames
    } else {
        b.trim()
            .parse()
            .with_context(|| format!("--range '{s}': bad last frame"))?
    };
    if a == 0 || a > b || a > frames {
        bail!(
            "--range '{s}' is empty for a take of {frames} frames (frames are numbered 1..{frames})"
        );
    }
    Ok((a - 1, b.min(frames) - 1))
}

/// The motion and contacts of a session (synthesized) or a BVH.
fn load(input: &Path, model: Option<&Path>) -> anyhow::Result<(Motion, Option<[Vec<bool>; 2]>)> {
    match FileKind::from_path(input) {
        Some(FileKind::Bvh) => {
            let m = fingerwalk_core::bvh::read_file(input, Default::default())?;
            Ok((m, None))
        }
        Some(FileKind::Session) => {
            let session = Session::load(input)?;
            let model = model_arg::load(model)?;
            let r = synth::synthesize(&model, &synth::SynthRequest::new(&session))
                .map_err(|e| anyhow::anyhow!("{}: {e}", input.display()))?;
            let contacts = r.contacts();
            Ok((r.cleaned, Some(contacts)))
        }
        _ => bail!(
            "{}: expected a session (.fwalk.json) or a .bvh",
            input.display()
        ),
    }
}

pub fn run(a: Args<'_>) -> anyhow::Result<()> {
    a.options.check()?;
    // The character is read first: a bad one fails fast.
    let character = a.character.map(|t| t.load()).transpose()?;
    let (motion, contacts) = load(a.input, a.model)?;
    let (motion, look) = match (&character, &a.character) {
        (Some(target), Some(t)) => {
            let mesh = character_mesh::read_meshes(
                t.character,
                &CharacterOptions {
                    map: t.map,
                    skin: t.skin,
                },
                target,
            )?;
            let moved = super::retarget::onto_character(&motion, target, contacts.clone())?;
            (moved, Some(CharacterLook::new(target, mesh)))
        }
        _ => (motion, None),
    };
    if motion.frame_count() == 0 {
        bail!("{}: the take has no frames", a.input.display());
    }
    // --range counts the frames as written (at --fps).
    let written_frames = match a.fps {
        Some(fps) => resample::frame_count(motion.frame_count(), motion.fps(), fps),
        None => motion.frame_count(),
    };
    let frames = match a.range {
        Some(r) => {
            let (first, last) = parse_range(r, written_frames)?;
            FrameRange::Written { first, last }
        }
        None => FrameRange::All,
    };
    let options = ExportOptions {
        format: Format::Png,
        fps: a.fps,
        frames,
        render: a.options,
        ..Default::default()
    };
    let start = Instant::now();
    let progress = |p: Progress| {
        if p.done == p.total || p.done.is_multiple_of(50) {
            eprintln!(
                "render: {}/{} frames ({:.1} s)",
                p.done,
                p.total,
                start.elapsed().as_secs_f32()
            );
        }
    };
    let take = Take {
        contacts: contacts.as_ref(),
        ..Take::new(&motion)
    };
    let written = write_frames_on(&take, look.as_ref(), a.output, &options, &progress)?;
    let secs = start.elapsed().as_secs_f64();
    let threads = work_queue::threads_for(written.frames, None);
    eprintln!(
        "wrote {} frames {}x{} to {} in {secs:.2} s ({:.1} frames/s, {threads} threads)",
        written.frames,
        a.options.width,
        a.options.height,
        written
            .first_frame_file
            .as_deref()
            .unwrap_or(a.output)
            .display(),
        written.frames as f64 / secs
    );
    Ok(())
}
