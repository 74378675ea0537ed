//! The one export pipeline: every export (the command line's `convert`,
//! `synth` and `render`, the editor's export dialog) goes through here.
//!
//! A [`Take`] (the motion, with the raw network output and the input
//! contacts where it was synthesized) is written as the [`ExportOptions`]
//! say, in this order:
//!
//! 1. the motion: the cleaned one, or the raw one ([`ExportOptions::raw`]);
//! 2. a range of the take's frames ([`FrameRange::Take`]) and the
//!    horizontal root motion removed ([`ExportOptions::in_place`]);
//! 3. resampled to [`ExportOptions::fps`];
//! 4. a range of the written frames ([`FrameRange::Written`]);
//! 5. written: a motion file ([`write_motion`]: `.glb`, `.gltf` + `.bin`,
//!    `.bvh`) or a folder of PNG frames ([`write_frames`], rendered on
//!    every core). [`export`] picks by [`ExportOptions::format`].
//!
//! With [`ExportOptions::cycle`] a motion file is a walk cycle instead:
//! after steps 1 and 3 a seamless loop is cut from the take ([`make_cycle`])
//! and written as a loop ([`write_cycle`]).
//!
//! The format of an output is read from its name in one place,
//! [`Format::from_path`]. Every file is written atomically (no partial
//! output on failure) and deterministically.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use fingerwalk_core::cycle::{self, Cycle, CycleOptions};
use fingerwalk_core::features;
use fingerwalk_core::rig::Rig;
use fingerwalk_core::{FileKind, Motion, Quat, Rigid, Vec3, resample, work_queue};

use crate::render::{self, RenderOptions, Scene, camera::Orbit};
use crate::{Error, Result, gltf_writer};

/// What an export writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Format {
    /// One binary glTF file (`.glb`).
    #[default]
    Glb,
    /// A glTF JSON file with its buffer beside it (`.gltf` + `.bin`).
    Gltf,
    /// BVH mocap (`.bvh`).
    Bvh,
    /// A folder of PNG frames, `NAME_0001.png`... (Blender's
    /// image-sequence numbering).
    Png,
}

impl Format {
    /// Every format, in the order the editor offers them.
    pub const ALL: [Format; 4] = [Self::Glb, Self::Gltf, Self::Bvh, Self::Png];

    /// The formats written as one motion file (`convert`, `synth`).
    pub const MOTION_FILES: [Format; 3] = [Self::Glb, Self::Gltf, Self::Bvh];

    /// The file kind of a motion-file format (None for a frame folder).
    pub fn file_kind(self) -> Option<FileKind> {
        match self {
            Self::Glb => Some(FileKind::Glb),
            Self::Gltf => Some(FileKind::Gltf),
            Self::Bvh => Some(FileKind::Bvh),
            Self::Png => None,
        }
    }

    /// The name on the command line (`synth DIR --format`): the extension,
    /// or `png` for frames.
    pub fn name(self) -> &'static str {
        self.file_kind().map_or("png", FileKind::extension)
    }

    /// The format of a [`Self::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// What the editor's format menu shows.
    pub fn label(self) -> &'static str {
        match self {
            Self::Glb => "glTF binary (.glb)",
            Self::Gltf => "glTF (.gltf + .bin)",
            Self::Bvh => "BVH (.bvh)",
            Self::Png => "PNG frames (folder)",
        }
    }

    /// Whether the format is one motion file (not a folder of frames).
    pub fn is_motion_file(self) -> bool {
        self.file_kind().is_some()
    }

    /// The format of an output, read from its name: `.glb`, `.gltf` or
    /// `.bvh` in any case, or a folder of PNG frames for a name without an
    /// extension. The one place an output's extension is looked at.
    pub fn from_path(path: &Path) -> Result<Self> {
        match FileKind::from_path(path) {
            Some(kind) => Self::MOTION_FILES
                .into_iter()
                .find(|f| f.file_kind() == Some(kind))
                .ok_or_else(|| Error::UnknownFormat {
                    path: path.to_path_buf(),
                }),
            None if path.extension().is_none() => Ok(Self::Png),
            None => Err(Error::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    /// The format of a motion-file output (`convert`, `synth`): as
    /// [`Self::from_path`], but a name without an extension is an error,
    /// not a folder of frames (a forgotten extension must not start a
    /// render of every frame).
    pub fn motion_file_from_path(path: &Path) -> Result<Self> {
        Self::from_path(path)
            .ok()
            .filter(|f| f.is_motion_file())
            .ok_or_else(|| Error::UnknownFormat {
                path: path.to_path_buf(),
            })
    }

    /// The path an export to `path` writes: with this format's extension
    /// added when it is missing (`take` -> `take.glb`); a frame folder's
    /// name as it is.
    pub fn output_path(self, path: &Path) -> PathBuf {
        match self.file_kind() {
            Some(kind) => kind.with_extension(path),
            None => path.to_path_buf(),
        }
    }

    /// `path` renamed for this format when the user switches to it (the
    /// editor's format menu): `take.glb` -> `take.bvh`, `take.glb` ->
    /// `take_frames` (a folder), `take_frames` -> `take_frames.glb`.
    pub fn rename_for(self, path: &Path) -> PathBuf {
        match self.file_kind() {
            Some(kind) => path.with_extension(kind.extension()),
            None => {
                let mut s = path.with_extension("").into_os_string();
                s.push("_frames");
                s.into()
            }
        }
    }
}

/// Which frames are written. Frames are numbered from 0 here (the
/// command line and the editor show them from 1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FrameRange {
    /// Every frame.
    #[default]
    All,
    /// Frames `first..=last` of the take at its own rate (the editor's
    /// timeline), cut before resampling; the export starts at its frame 1.
    Take { first: usize, last: usize },
    /// Frames `first..=last` as written, at the export rate (`render
    /// --range`): PNG frames keep their numbers in the whole sequence.
    Written { first: usize, last: usize },
}

/// How to export. A plain struct with [`Default`]: set the fields you
/// need and take the rest from `..Default::default()`, so that new options
/// do not break callers.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// What is written.
    pub format: Format,
    /// Frame rate written (the motion resampled); None: the take's.
    pub fps: Option<f32>,
    /// Which frames are written.
    pub frames: FrameRange,
    /// Remove the horizontal root motion (the character walks on the
    /// spot), relative to the first exported frame.
    pub in_place: bool,
    /// Export the raw network output instead of the foot-locked motion.
    pub raw: bool,
    /// PNG frames: size, camera, background, anti-aliasing.
    pub render: RenderOptions,
    /// PNG frames: an orbit camera that follows the character (the
    /// editor's view), used instead of [`RenderOptions::camera`].
    pub orbit: Option<Orbit>,
    /// PNG frames: worker threads; None: one per core.
    pub threads: Option<usize>,
    /// A motion file of a seamless loop cut from the take (a walk cycle,
    /// [`fingerwalk_core::cycle`]) instead of its frames: made after steps
    /// 1 and 3 (motion, frame rate), so a loop at another rate is N frames
    /// at that rate; [`Self::frames`] and [`Self::in_place`] do not apply
    /// (the cycle's root mode says where the travel goes). See
    /// [`make_cycle`] and [`write_cycle`].
    pub cycle: Option<CycleOptions>,
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            format: Format::default(),
            fps: None,
            frames: FrameRange::All,
            in_place: false,
            raw: false,
            render: RenderOptions::default(),
            orbit: None,
            threads: None,
            cycle: None,
        }
    }
}

/// What is exported.
#[derive(Clone, Copy, Debug)]
pub struct Take<'a> {
    /// The motion exported by default: the foot-locked synthesis, or the
    /// mocap itself.
    pub cleaned: &'a Motion,
    /// The raw network output of a synthesized take ([`ExportOptions::raw`]).
    pub raw: Option<&'a Motion>,
    /// Per foot (left, right), per frame of the motion: whether the foot is
    /// down (a session's contacts), drawn as footprints on PNG frames;
    /// None: detected from the motion.
    pub contacts: Option<&'a [Vec<bool>; 2]>,
}

impl<'a> Take<'a> {
    /// A take of one motion (mocap), its contacts detected.
    pub fn new(motion: &'a Motion) -> Self {
        Self {
            cleaned: motion,
            raw: None,
            contacts: None,
        }
    }

    /// A synthesized take: both motions and the session's contacts.
    pub fn synthesized(
        raw: &'a Motion,
        cleaned: &'a Motion,
        contacts: Option<&'a [Vec<bool>; 2]>,
    ) -> Self {
        Self {
            cleaned,
            raw: Some(raw),
            contacts,
        }
    }
}

/// How far an export is: `done` of `total` frames (a motion file counts
/// as one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    pub done: usize,
    pub total: usize,
}

/// What an export wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    /// The file (its extension added when it was missing), or the folder.
    pub path: PathBuf,
    /// The frames written.
    pub frames: usize,
    /// Their frame rate.
    pub fps: f32,
    /// PNG frames: the first frame's file.
    pub first_frame_file: Option<PathBuf>,
}

/// `take.glb (120 frames at 30 fps)`, `frames (120 frames at 30 fps)`.
impl std::fmt::Display for Written {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({} frames at {} fps)",
            self.path.display(),
            self.frames,
            fps_text(self.fps)
        )
    }
}

/// `24`, `29.97`: a frame rate without trailing zeros.
pub fn fps_text(fps: f32) -> String {
    let t = format!("{fps:.3}");
    t.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// Exports `take` to `path` as `options.format` says: [`write_motion`] or
/// [`write_frames`].
pub fn export(
    take: &Take<'_>,
    path: &Path,
    options: &ExportOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Written> {
    if options.format.is_motion_file() {
        let written = write_motion(take, path, options)?;
        progress(Progress { done: 1, total: 1 });
        Ok(written)
    } else {
        write_frames(take, path, options, progress)
    }
}

/// Writes `take` as one motion file (`.glb`, `.gltf` + `.bin`, `.bvh`) at
/// `options.format.output_path(path)`.
pub fn write_motion(take: &Take<'_>, path: &Path, options: &ExportOptions) -> Result<Written> {
    let Some(kind) = options.format.file_kind() else {
        return Err(Error::UnknownFormat {
            path: path.to_path_buf(),
        });
    };
    if options.cycle.is_some() {
        let cycle = make_cycle(take, options)?;
        return write_cycle(&cycle, path, options);
    }
    let clip = prepare(take, options)?;
    let motion = match clip.written {
        Some((first, last)) => slice(&clip.motion, first, last, false)?,
        None => clip.motion,
    };
    let path = options.format.output_path(path);
    match kind {
        FileKind::Bvh => fingerwalk_core::bvh::write_file(&motion, &path)?,
        FileKind::Gltf => gltf_writer::write_gltf_file(&motion, &path)?,
        _ => gltf_writer::write_glb_file(&motion, &path)?,
    }
    Ok(Written {
        frames: motion.frame_count(),
        fps: motion.fps(),
        path,
        first_frame_file: None,
    })
}

/// The walk cycle [`ExportOptions::cycle`] asks for: the take's motion
/// (cleaned or raw) at the export rate, its contacts (the take's, or
/// detected on the motion for mocap), looped by
/// [`fingerwalk_core::cycle::make_cycle`]. A take with no loop in it is
/// [`Error::Cycle`], saying what is missing.
pub fn make_cycle(take: &Take<'_>, options: &ExportOptions) -> Result<Cycle> {
    let cycle_options = options.cycle.unwrap_or_default();
    let source = if options.raw {
        take.raw.ok_or(Error::NoRawMotion)?
    } else {
        take.cleaned
    };
    if source.frame_count() == 0 {
        return Err(Error::EmptyClip(source.name().to_owned()));
    }
    let fps = options.fps.unwrap_or(source.fps());
    let motion = resample::resample(source, fps)?;
    let contacts = match take.contacts {
        Some(c) => c
            .clone()
            .map(|flags| resample::resample_flags(&flags, source.fps(), fps)),
        None => features::compute(&motion)?.contacts,
    };
    Ok(cycle::make_cycle(&motion, &contacts, &cycle_options)?)
}

/// Writes a walk cycle as one motion file ([`crate::cycle`]: N + 1 keys in
/// glTF, N frames in BVH) at `options.format.output_path(path)`.
pub fn write_cycle(cycle: &Cycle, path: &Path, options: &ExportOptions) -> Result<Written> {
    let Some(kind) = options.format.file_kind() else {
        return Err(Error::UnknownFormat {
            path: path.to_path_buf(),
        });
    };
    let path = options.format.output_path(path);
    let frames = crate::cycle::write_as(cycle, &path, kind)?;
    Ok(Written {
        frames,
        fps: cycle.fps(),
        path,
        first_frame_file: None,
    })
}

/// Renders `take` to PNG frames in the folder `dir` (made when missing),
/// `NAME_0001.png`... with NAME the motion's name (file-safe), on
/// `options.threads` threads; `progress` is called after every frame.
pub fn write_frames(
    take: &Take<'_>,
    dir: &Path,
    options: &ExportOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Written> {
    write_frames_on(take, None, dir, options, progress)
}

/// [`write_frames`] of a take on a character (`take`'s motions on its
/// skeleton), drawn with its own meshes; None: the built-in body.
pub fn write_frames_on(
    take: &Take<'_>,
    character: Option<&render::CharacterLook>,
    dir: &Path,
    options: &ExportOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Written> {
    options.render.check()?;
    let clip = prepare(take, options)?;
    let (first, last) = clip.written.unwrap_or((0, clip.motion.frame_count() - 1));
    std::fs::create_dir_all(dir).map_err(|source| Error::Folder {
        path: dir.to_path_buf(),
        source,
    })?;
    // A folder that cannot take files fails now, not after the first
    // frame's render.
    let probe = dir.join(".fingerwalk-write-test");
    std::fs::write(&probe, b"").map_err(|source| Error::Folder {
        path: dir.to_path_buf(),
        source,
    })?;
    let _ = std::fs::remove_file(&probe);
    let motion = &clip.motion;
    let scene = match character {
        Some(look) => Scene::on_character(motion, clip.contacts.as_ref(), look),
        None => Scene::new(motion, clip.contacts.as_ref()),
    };
    let name = frame_file_stem(motion.name());
    let total = last - first + 1;
    let done = AtomicUsize::new(0);
    let threads = work_queue::threads_for(total, options.threads);
    work_queue::run(
        total,
        threads,
        "render",
        || Ok::<_, Error>(()),
        |_, i| {
            let f = first + i;
            let mut look = options.render;
            if let Some(orbit) = &options.orbit {
                look.camera_override = Some(orbit.camera_scaled(&scene.path, f, scene.size));
            }
            let (w, h, px) = render::render_frame(&scene, motion, f, &look)?;
            let png = render::encode_png(w, h, &px)?;
            fingerwalk_core::atomic::write(&render::frame_path(dir, &name, f), &png)?;
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(Progress { done: d, total });
            Ok(())
        },
    )?;
    Ok(Written {
        path: dir.to_path_buf(),
        frames: total,
        fps: motion.fps(),
        first_frame_file: Some(render::frame_path(dir, &name, first)),
    })
}

/// A motion's name as the stem of frame files: `take` when empty, and
/// anything but ASCII letters, digits, `-` and `_` replaced by `_` (a name
/// must not reach into another folder).
pub fn frame_file_stem(name: &str) -> String {
    if name.is_empty() {
        return "take".to_owned();
    }
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The take after steps 1 to 3 of the pipeline, and the range of step 4.
struct Clip {
    motion: Motion,
    contacts: Option<[Vec<bool>; 2]>,
    /// [`FrameRange::Written`], checked against `motion`.
    written: Option<(usize, usize)>,
}

fn prepare(take: &Take<'_>, options: &ExportOptions) -> Result<Clip> {
    let source = if options.raw {
        take.raw.ok_or(Error::NoRawMotion)?
    } else {
        take.cleaned
    };
    let frames = source.frame_count();
    if frames == 0 {
        return Err(Error::EmptyClip(source.name().to_owned()));
    }
    let (first, last) = match options.frames {
        FrameRange::Take { first, last } => checked_range(first, last, frames)?,
        _ => (0, frames - 1),
    };
    let cut = first != 0 || last != frames - 1 || options.in_place;
    let motion = if cut {
        slice(source, first, last, options.in_place)?
    } else {
        source.clone()
    };
    let contacts = take.contacts.map(|c| {
        c.clone().map(|flags| {
            let end = (last + 1).min(flags.len());
            flags.get(first.min(end)..end).unwrap_or_default().to_vec()
        })
    });
    let fps = options.fps.unwrap_or(source.fps());
    let (motion, contacts) = if fps == motion.fps() {
        (motion, contacts)
    } else {
        let contacts = contacts.map(|c| c.map(|f| resample::resample_flags(&f, motion.fps(), fps)));
        (resample::resample(&motion, fps)?, contacts)
    };
    let written = match options.frames {
        FrameRange::Written { first, last } => {
            Some(checked_range(first, last, motion.frame_count())?)
        }
        _ => None,
    };
    Ok(Clip {
        motion,
        contacts,
        written,
    })
}

/// `first..=last` if it is a range of a take of `frames` frames.
fn checked_range(first: usize, last: usize, frames: usize) -> Result<(usize, usize)> {
    if first > last || last >= frames {
        return Err(Error::FrameRange {
            first: first + 1,
            last: last + 1,
            frames,
        });
    }
    Ok((first, last))
}

/// Frames `first..=last` of `motion`, with the horizontal root motion
/// removed when `in_place` (the hips stay over where they are at
/// `first`).
pub fn slice(motion: &Motion, first: usize, last: usize, in_place: bool) -> Result<Motion> {
    let sk = motion.skeleton();
    let nj = sk.len();
    let mut translations = Vec::with_capacity((last - first + 1) * nj);
    let mut rotations = Vec::with_capacity((last - first + 1) * nj);
    let root = Rig::detect(sk).map(|r| r.hips).unwrap_or(0);
    let mut world: Vec<Rigid> = Vec::new();
    let mut start_pos = None;
    for f in first..=last {
        let mut t = motion.translations(f).to_vec();
        if in_place && root < nj {
            motion.world_transforms(f, &mut world);
            let p = world[root].translation;
            let p0 = *start_pos.get_or_insert(p);
            let offset_world = Vec3::new(p.x - p0.x, 0.0, p.z - p0.z);
            let parent_rot = sk
                .parent(root)
                .map_or(Quat::IDENTITY, |j| world[j].rotation);
            t[root] -= parent_rot.inverse() * offset_world;
        }
        translations.extend_from_slice(&t);
        rotations.extend_from_slice(motion.rotations(f));
    }
    Ok(motion.with_tracks(translations, rotations)?)
}

#[cfg(test)]
mod tests;
