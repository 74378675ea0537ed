//! The character pipeline: a take shown and written on the user's own
//! character, once for every caller (`synth --character`, `retarget`,
//! `cycle --character`, `render --character` and the editor's export).
//!
//! - A [`CharacterTarget`] names the character: its file (`.glb`, `.gltf`,
//!   `.fbx` or `.bvh`), a bone map, a skin, and whether a `.glb` out keeps
//!   the file's own animations.
//! - [`read_character_file`] is the one place a character file is read
//!   (its rig, and its meshes to draw when asked): a glTF, or an FBX
//!   converted to one, is loaded once ([`crate::character::open_gltf`])
//!   and kept, and the `.glb` outputs are written into that copy.
//! - [`export`] moves a take onto the character
//!   ([`fingerwalk_core::retarget`]: from the synthesis model's skeleton
//!   with foot IK through the take's contacts, or from another rig) and
//!   writes it. Only the motion that is written is retargeted (the
//!   cleaned or the raw one); a walk cycle is cut on the take's own
//!   skeleton, then moved onto the character still a loop.
//! - The rule for keeping meshes ([`CharacterTarget::keeps_meshes`]): a
//!   `.glb`, `.gltf` or `.fbx` character written as `.glb` is written into
//!   a copy of its own file (an FBX's converted) ([`crate::character_glb`]), the frames sliced, put in
//!   place and resampled here as [`crate::export`] would; every other
//!   output goes through [`crate::export`] on the character's skeleton
//!   (PNG frames drawn with its meshes).
//! - The guard: no export writes over one of its inputs (the character's
//!   file, its map, the session or the take it was made from):
//!   [`refuse_overwriting`].

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use fingerwalk_core::cycle::Cycle;
use fingerwalk_core::retarget::{self, Character, RetargetOptions};
use fingerwalk_core::{Motion, resample};

use crate::character::{
    CharacterOptions, open_gltf, read_character, read_character_and_meshes, read_character_from,
    reads_as_gltf,
};
use crate::character_mesh::read_meshes;
use crate::export::{self, ExportOptions, Format, FrameRange, Progress, Take, Written};
use crate::gltf_reader::GltfFile;
use crate::render::CharacterLook;
use crate::{Error, Result, character_glb};

/// The user's character, as the command line's `--character CHAR [--map
/// MAP] [--skin N] [--keep-animations]` and the editor's Character menu
/// name it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CharacterTarget {
    /// The character file (`.glb`, `.gltf`, `.fbx` or `.bvh`).
    pub path: PathBuf,
    /// A bone map (JSON: humanoid bone -> node name) over the names found.
    pub map: Option<PathBuf>,
    /// Which skin of a glTF with several (its index).
    pub skin: Option<usize>,
    /// A `.glb` out keeps the character's own animations (after the new
    /// one), else they are removed with their data.
    pub keep_animations: bool,
}

impl CharacterTarget {
    /// Whether an output keeps the character's own meshes, materials and
    /// textures: a `.glb`, `.gltf` or `.fbx` character written as `.glb`
    /// (one file, a `.gltf`'s buffers and images embedded, an FBX
    /// converted). Other outputs get its skeleton with fingerwalk's
    /// generated body (BVH: the skeleton only).
    pub fn keeps_meshes(&self, format: Format) -> bool {
        format == Format::Glb && reads_as_gltf(&self.path)
    }

    /// The character's own files: its file and its map.
    fn files(&self) -> impl Iterator<Item = &Path> {
        std::iter::once(self.path.as_path()).chain(self.map.as_deref())
    }

    /// Refuses an `output` that is the character's file, its map or one of
    /// `inputs` ([`refuse_overwriting`]); checked by [`export`], and by a
    /// caller before it reads anything, so that a typo fails fast.
    pub fn refuse_overwriting(&self, output: &Path, inputs: &[&Path]) -> Result<()> {
        let files: Vec<&Path> = inputs.iter().copied().chain(self.files()).collect();
        refuse_overwriting(output, &files)
    }
}

/// A typo such as `-o robot.glb` for the character `robot.glb` would
/// replace the user's only copy of an input: an `output` that is one of
/// `inputs` (the same file, by its canonical path) is refused before
/// anything is written.
pub fn refuse_overwriting(output: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(out) = output.canonicalize() else {
        // Not there yet: it is no input.
        return Ok(());
    };
    if inputs
        .iter()
        .any(|i| i.canonicalize().is_ok_and(|i| i == out))
    {
        return Err(Error::OverwritesInput {
            path: output.to_path_buf(),
        });
    }
    Ok(())
}

/// Whether [`read_character_file`] reads the character's meshes too (to
/// draw it: PNG frames, the editor's viewport), or its rig only (motion
/// files).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Meshes {
    Read,
    Skip,
}

/// Reads the character file of `target` (by its extension): its rig, and
/// its meshes as the renderer draws them when `meshes` says. Errors name
/// the file (or the map file). Every character is read here: a glTF (an
/// FBX converted to one) once, kept in the [`LoadedCharacter`] for the
/// `.glb` outputs written on it.
pub fn read_character_file(
    target: &CharacterTarget,
    meshes: Meshes,
) -> Result<(LoadedCharacter, Option<CharacterLook>)> {
    let start = Instant::now();
    let options = CharacterOptions {
        map: target.map.as_deref(),
        skin: target.skin,
    };
    let (character, look, file) = if reads_as_gltf(&target.path) {
        let file = open_gltf(&target.path)?;
        let (character, look) = match meshes {
            Meshes::Read => {
                let (character, mesh) = read_character_and_meshes(&file, &options)?;
                let look = CharacterLook::new(&character, mesh?);
                (character, Some(look))
            }
            Meshes::Skip => (read_character_from(&file, &options)?, None),
        };
        (character, look, Some(file))
    } else {
        let character = read_character(&target.path, &options)?;
        let look = match meshes {
            Meshes::Read => {
                let mesh = read_meshes(&target.path, &options, &character)?;
                Some(CharacterLook::new(&character, mesh))
            }
            Meshes::Skip => None,
        };
        (character, look, None)
    };
    let loaded = LoadedCharacter {
        target: target.clone(),
        character,
        file,
        load_time: start.elapsed(),
    };
    Ok((loaded, look))
}

/// A character read and ready to retarget onto.
pub struct LoadedCharacter {
    pub target: CharacterTarget,
    pub character: Character,
    /// The character's glTF as it was read (an FBX's converted), which a
    /// `.glb` output is written into; None for a BVH.
    file: Option<GltfFile>,
    /// The time reading it took (an FBX's conversion included).
    load_time: Duration,
}

impl std::fmt::Debug for LoadedCharacter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadedCharacter")
            .field("target", &self.target)
            .field("character", &self.character)
            .field("load_time", &self.load_time)
            .finish_non_exhaustive()
    }
}

impl LoadedCharacter {
    /// Reads the character's rig ([`read_character_file`]).
    pub fn load(target: &CharacterTarget) -> Result<Self> {
        Ok(read_character_file(target, Meshes::Skip)?.0)
    }

    /// Reads the character's rig and its meshes, to draw it
    /// ([`read_character_file`]).
    pub fn load_with_look(target: &CharacterTarget) -> Result<(Self, CharacterLook)> {
        match read_character_file(target, Meshes::Read)? {
            (loaded, Some(look)) => Ok((loaded, look)),
            (_, None) => Err(Error::Character {
                path: target.path.clone(),
                message: "its meshes were not read".into(),
            }),
        }
    }

    /// How long reading the character took (for `--stats`: an FBX's
    /// conversion is most of it).
    pub fn load_time(&self) -> Duration {
        self.load_time
    }

    /// Several clips (on this character) into one copy of its file, each
    /// its own animation ([`character_glb::clips_into`]): the bytes of a
    /// `.glb`. A character that is no glTF (a BVH) has no file to copy.
    pub fn clips_to_glb(&self, clips: &[crate::gltf_writer::Clip<'_>]) -> Result<Vec<u8>> {
        let t = &self.target;
        let file = self.file.as_ref().ok_or_else(|| Error::Character {
            path: t.path.clone(),
            message: "not a glTF or FBX character: it has no meshes to write into".into(),
        })?;
        character_glb::clips_into(file, t.skin, clips, t.keep_animations)
    }

    /// The file name, for menus and messages.
    pub fn name(&self) -> String {
        let path = &self.target.path;
        path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    /// `motion` (on the synthesis model's skeleton) on this character, its
    /// feet held through `contacts` (per foot, per frame; None: detected).
    pub fn onto(&self, motion: &Motion, contacts: Option<&[Vec<bool>; 2]>) -> Result<Motion> {
        let source = Character::of_model(motion)?;
        self.onto_from(motion, &source, contacts)
    }

    /// `motion` (on the rig `source`) on this character, its feet held
    /// through `contacts` (None: detected on the source).
    fn onto_from(
        &self,
        motion: &Motion,
        source: &Character,
        contacts: Option<&[Vec<bool>; 2]>,
    ) -> Result<Motion> {
        let options = RetargetOptions {
            foot_ik: true,
            contacts: contacts.cloned(),
        };
        Ok(retarget::retarget(
            motion,
            source,
            &self.character,
            &options,
        )?)
    }

    /// One live pose on this character, without foot IK (the contacts
    /// ahead are not known while recording); `source` is the rig of the
    /// synthesis model's skeleton ([`Character::of_model`]), found once per
    /// recording.
    pub fn live_pose(&self, motion: &Motion, source: &Character) -> Result<Motion> {
        let options = RetargetOptions {
            foot_ik: false,
            contacts: None,
        };
        Ok(retarget::retarget(
            motion,
            source,
            &self.character,
            &options,
        )?)
    }

    /// A walk cycle cut on the rig `source`, on this character and still a
    /// loop (its feet held through the loop).
    fn cycle_onto(&self, cycle: &Cycle, source: &Character) -> Result<Cycle> {
        Ok(retarget::retarget_cycle(
            cycle,
            source,
            &self.character,
            true,
        )?)
    }

    /// `motion` (on this character) into a copy of its own file, marked as
    /// a loop when `loop_info` is given.
    fn write_glb(
        &self,
        motion: &Motion,
        loop_info: Option<&crate::gltf_writer::LoopInfo>,
        out: PathBuf,
    ) -> Result<Written> {
        let clip = crate::gltf_writer::Clip { motion, loop_info };
        let glb = self.clips_to_glb(&[clip])?;
        fingerwalk_core::atomic::write(&out, &glb)?;
        Ok(Written {
            frames: motion.frame_count(),
            fps: motion.fps(),
            path: out,
            first_frame_file: None,
        })
    }
}

/// The skeleton a take is on.
#[derive(Clone, Copy, Debug)]
pub enum Rig<'a> {
    /// The synthesis model's (the dataset's) skeleton, its bones found by
    /// name: a synthesized take, or mocap of the dataset.
    Model,
    /// Another rig (the `retarget` command's input take).
    Other(&'a Character),
}

impl<'a> Rig<'a> {
    /// The rig of `motion`, which is on this skeleton.
    fn of(self, motion: &Motion) -> Result<Cow<'a, Character>> {
        Ok(match self {
            Rig::Model => Cow::Owned(Character::of_model(motion)?),
            Rig::Other(rig) => Cow::Borrowed(rig),
        })
    }
}

/// One export, with or without a character.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    /// The take, on [`Self::rig`].
    pub take: Take<'a>,
    pub rig: Rig<'a>,
    /// The character the take is written on; None: the take as it is,
    /// through [`crate::export`].
    pub character: Option<&'a LoadedCharacter>,
    /// How the character is drawn on PNG frames (None: the built-in body
    /// on its skeleton).
    pub look: Option<&'a CharacterLook>,
    /// Files the output must not replace besides the character's own (the
    /// session, the input take).
    pub inputs: &'a [&'a Path],
    /// The take's file, which errors about the take (no loop in it) name.
    pub source_name: Option<&'a Path>,
}

/// What [`export`] wrote.
#[derive(Clone, Debug)]
pub struct Exported {
    pub written: Written,
    /// A walk cycle ([`ExportOptions::cycle`]): the loop written (on the
    /// character when there is one).
    pub cycle: Option<Cycle>,
    /// The joints of the motion written.
    pub joints: usize,
    /// The time spent retargeting.
    pub retarget_time: Duration,
}

/// Exports `job` to `path` as `options` say: the take (or a walk cycle cut
/// from it) on the character, or as it is without one. The output is
/// checked against the inputs first ([`CharacterTarget::refuse_overwriting`]).
pub fn export(
    job: &Job<'_>,
    path: &Path,
    options: &ExportOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Exported> {
    let out = options.format.output_path(path);
    match job.character {
        Some(c) => c.target.refuse_overwriting(&out, job.inputs)?,
        None => refuse_overwriting(&out, job.inputs)?,
    }
    let named = |e: Error| match job.source_name {
        Some(p) => Error::Take {
            path: p.to_path_buf(),
            source: Box::new(e),
        },
        None => e,
    };
    let cycle = options.format.is_motion_file() && options.cycle.is_some();
    let Some(character) = job.character else {
        if cycle {
            let cycle = export::make_cycle(&job.take, options).map_err(named)?;
            let written = export::write_cycle(&cycle, path, options)?;
            progress(Progress { done: 1, total: 1 });
            return Ok(Exported {
                joints: cycle.motion.skeleton().len(),
                written,
                cycle: Some(cycle),
                retarget_time: Duration::ZERO,
            });
        }
        let written = export::export(&job.take, path, options, progress)?;
        let joints = job.take.cleaned.skeleton().len();
        return Ok(Exported {
            written,
            cycle: None,
            joints,
            retarget_time: Duration::ZERO,
        });
    };
    if cycle {
        // The loop is cut on the take's own skeleton, then shown on the
        // character (its feet held through the loop's contacts).
        let cycle = export::make_cycle(&job.take, options).map_err(named)?;
        let start = Instant::now();
        let source = job.rig.of(&cycle.motion)?;
        let cycle = character.cycle_onto(&cycle, &source)?;
        let retarget_time = start.elapsed();
        let written = if character.target.keeps_meshes(options.format) {
            let info = crate::cycle::loop_info(&cycle);
            character.write_glb(&cycle.motion, Some(&info), out)?
        } else {
            export::write_cycle(&cycle, path, options)?
        };
        progress(Progress { done: 1, total: 1 });
        return Ok(Exported {
            joints: cycle.motion.skeleton().len(),
            written,
            cycle: Some(cycle),
            retarget_time,
        });
    }
    // Only the motion that is written goes onto the character.
    let motion = if options.raw {
        job.take.raw.ok_or(Error::NoRawMotion)?
    } else {
        job.take.cleaned
    };
    let start = Instant::now();
    let source = job.rig.of(motion)?;
    let moved = character.onto_from(motion, &source, job.take.contacts)?;
    let retarget_time = start.elapsed();
    let take = Take {
        contacts: job.take.contacts,
        ..Take::new(&moved)
    };
    let options = ExportOptions {
        raw: false,
        ..options.clone()
    };
    let written = write_on(character, job.look, &take, path, &options, progress)?;
    Ok(Exported {
        written,
        cycle: None,
        joints: moved.skeleton().len(),
        retarget_time,
    })
}

/// Writes `take` (on `character`): PNG frames drawn with its meshes, its
/// own file with the animation when [`CharacterTarget::keeps_meshes`],
/// other formats through the pipeline on its skeleton.
fn write_on(
    character: &LoadedCharacter,
    look: Option<&CharacterLook>,
    take: &Take<'_>,
    path: &Path,
    options: &ExportOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Written> {
    if options.format == Format::Png {
        return export::write_frames_on(take, look, path, options, progress);
    }
    if !character.target.keeps_meshes(options.format) {
        return export::export(take, path, options, progress);
    }
    // The frames, in place and rate of the options (as the pipeline's
    // steps 2 and 3), then the character's own file with the animation.
    let source = take.cleaned;
    let frames = source.frame_count();
    if frames == 0 {
        return Err(Error::EmptyClip(source.name().to_owned()));
    }
    let (first, last) = match options.frames {
        FrameRange::Take { first, last } if first > last || last >= frames => {
            return Err(Error::FrameRange {
                first: first + 1,
                last: last + 1,
                frames,
            });
        }
        FrameRange::Take { first, last } => (first, last),
        _ => (0, frames - 1),
    };
    let cut = first != 0 || last != frames - 1 || options.in_place;
    let mut motion = if cut {
        export::slice(source, first, last, options.in_place)?
    } else {
        source.clone()
    };
    if let Some(fps) = options.fps {
        motion = resample::resample(&motion, fps)?;
    }
    let written = character.write_glb(&motion, None, options.format.output_path(path))?;
    progress(Progress { done: 1, total: 1 });
    Ok(written)
}
