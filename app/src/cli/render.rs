//! `fingerwalk render SESSION|IN.bvh -o DIR [--width W --height H --camera ...] [--range a..b]`:
//! PNG frames `DIR/NAME_0001.png`... (Blender's image-sequence numbering),
//! rendered on every core with progress on stderr.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context as _, bail};
use fingerwalk_core::Motion;
use fingerwalk_core::resample;
use fingerwalk_core::session::Session;
use fingerwalk_core::synth::{self, SynthOptions};
use fingerwalk_exporters::render::{self, Background, CameraPreset, RenderOptions, Scene};

use super::{model_arg, work_queue};

pub struct Args<'a> {
    pub input: &'a Path,
    pub output: &'a Path,
    pub options: RenderOptions,
    pub range: Option<&'a str>,
    pub model: Option<&'a Path>,
    /// Frame rate of the frames (the motion resampled); None: the take's.
    pub fps: Option<f32>,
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
    let name = input.to_string_lossy().to_ascii_lowercase();
    if name.ends_with(".bvh") {
        let m = fingerwalk_core::bvh::read_file(input, Default::default())?;
        return Ok((m, None));
    }
    if !name.ends_with(".json") {
        bail!(
            "{}: expected a session (.fwalk.json) or a .bvh",
            input.display()
        );
    }
    let session = Session::load(input)?;
    let mut model = model_arg::load(model)?;
    let r = synth::synthesize(&mut model, &session, SynthOptions::default())
        .map_err(|e| anyhow::anyhow!("{}: {e}", input.display()))?;
    let contacts = [0, 1].map(|k| r.inputs.iter().map(|f| f.contact[k]).collect());
    Ok((r.cleaned, Some(contacts)))
}

pub fn run(a: Args<'_>) -> anyhow::Result<()> {
    a.options.check()?;
    let (motion, contacts) = load(a.input, a.model)?;
    if motion.frame_count() == 0 {
        bail!("{}: the take has no frames", a.input.display());
    }
    // Frames at another rate: the motion and its contacts resampled, the
    // range counted in the new frames.
    let (motion, contacts) = match a.fps {
        Some(fps) if fps != motion.fps() => {
            let flags =
                contacts.map(|c| c.map(|f| resample::resample_flags(&f, motion.fps(), fps)));
            (resample::resample(&motion, fps)?, flags)
        }
        _ => (motion, contacts),
    };
    let (first, last) = match a.range {
        Some(r) => parse_range(r, motion.frame_count())?,
        None => (0, motion.frame_count() - 1),
    };
    std::fs::create_dir_all(a.output)
        .with_context(|| format!("{}: cannot create the output folder", a.output.display()))?;
    let probe = a.output.join(".fingerwalk-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("{}: the output folder is not writable", a.output.display()))?;
    let _ = std::fs::remove_file(&probe);
    let scene = Scene::new(&motion, contacts.as_ref());
    let name = motion.name().to_string();
    let total = last - first + 1;
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    let threads = work_queue::threads_for(total, None);
    work_queue::run(
        total,
        threads,
        "render",
        || Ok(()),
        |_, i| {
            let f = first + i;
            let (w, h, px) = render::render_frame(&scene, &motion, f, &a.options)?;
            let png = render::encode_png(w, h, &px)?;
            let path = render::frame_path(a.output, &name, f);
            fingerwalk_core::atomic::write(&path, &png)?;
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            if d == total || d.is_multiple_of(50) {
                eprintln!(
                    "render: {d}/{total} frames ({:.1} s)",
                    start.elapsed().as_secs_f32()
                );
            }
            Ok(())
        },
    )?;
    let secs = start.elapsed().as_secs_f64();
    eprintln!(
        "wrote {total} frames {}x{} to {} in {secs:.2} s ({:.1} frames/s, {threads} threads)",
        a.options.width,
        a.options.height,
        render::frame_path(a.output, &name, first).display(),
        total as f64 / secs
    );
    Ok(())
}
