//! `fingerwalk retarget IN(.bvh|.glb|.gltf) --character CHAR(.glb|.gltf|.bvh)
//! [--map MAP.json] [--skin N] -o OUT(.glb|.gltf|.bvh) [--stats]`, and the
//! `--character` option of `synth` and `cycle`: a motion shown on the user's rig
//! ([`fingerwalk_core::retarget`]).

use std::path::Path;
use std::time::Instant;

use anyhow::bail;
use fingerwalk_core::cycle::Cycle;
use fingerwalk_core::retarget::{self, BoneMap, Character, RetargetOptions};
use fingerwalk_core::{FileKind, Motion, Quat, bvh};
use fingerwalk_exporters::character::{self, CharacterOptions};
use fingerwalk_exporters::character_glb;
use fingerwalk_exporters::cycle::loop_info;
use fingerwalk_exporters::export::{
    ExportOptions, Format, Take, Written, write_cycle as write_loop, write_motion,
};
use fingerwalk_exporters::gltf_reader;
use fingerwalk_exporters::gltf_writer::LoopInfo;

use super::{export, peak_memory};

/// The character options of the command line.
#[derive(Clone, Copy, Debug)]
pub struct Target<'a> {
    pub character: &'a Path,
    pub map: Option<&'a Path>,
    pub skin: Option<usize>,
    /// Keep the character's own animations in a .glb out (else they are
    /// removed with their data).
    pub keep_animations: bool,
}

impl Target<'_> {
    /// Whether an output keeps the character's own meshes, materials and
    /// textures: a .glb or .gltf character written as .glb (one file, the
    /// .gltf's buffers and textures embedded). Other outputs get its
    /// skeleton with fingerwalk's generated body (BVH: the skeleton only).
    pub fn keeps_meshes(&self, format: Format) -> bool {
        format == Format::Glb
            && (FileKind::Glb.matches(self.character) || FileKind::Gltf.matches(self.character))
    }

    /// Writes `motion` (on this character) to `output`: into a copy of the
    /// character's .glb when [`Self::keeps_meshes`], else through the export
    /// pipeline.
    pub fn write(
        &self,
        motion: &Motion,
        output: &Path,
        options: &ExportOptions,
    ) -> anyhow::Result<Written> {
        if !self.keeps_meshes(options.format) {
            return Ok(write_motion(&Take::new(motion), output, options)?);
        }
        let motion = match options.fps {
            Some(fps) => fingerwalk_core::resample::resample(motion, fps)?,
            None => motion.clone(),
        };
        self.write_glb(&motion, None, output, options)
    }

    /// Writes a walk cycle (on this character) to `output` as a loop: into
    /// a copy of the character's .glb when [`Self::keeps_meshes`], else as
    /// every cycle is written. The cycle is already at `options.fps`.
    pub fn write_cycle(
        &self,
        cycle: &Cycle,
        output: &Path,
        options: &ExportOptions,
    ) -> anyhow::Result<Written> {
        if !self.keeps_meshes(options.format) {
            return Ok(write_loop(cycle, output, options)?);
        }
        let info = loop_info(cycle);
        self.write_glb(&cycle.motion, Some(&info), output, options)
    }

    /// `motion` into a copy of the character's .glb.
    fn write_glb(
        &self,
        motion: &Motion,
        loop_info: Option<&LoopInfo>,
        output: &Path,
        options: &ExportOptions,
    ) -> anyhow::Result<Written> {
        let path = options.format.output_path(output);
        let write = character_glb::WriteOptions {
            keep_animations: self.keep_animations,
            loop_info,
        };
        character_glb::write_with_options(self.character, self.skin, motion, &write, &path)?;
        Ok(Written {
            frames: motion.frame_count(),
            fps: motion.fps(),
            path,
            first_frame_file: None,
        })
    }

    /// Reads the character; errors name its file (or the map file).
    pub fn load(&self) -> anyhow::Result<Character> {
        Ok(character::read_character(
            self.character,
            &CharacterOptions {
                map: self.map,
                skin: self.skin,
            },
        )?)
    }
}

pub struct Args<'a> {
    pub input: &'a Path,
    pub output: &'a Path,
    pub target: Target<'a>,
    pub stats: bool,
}

pub fn run(a: Args<'_>) -> anyhow::Result<()> {
    // Checked before reading, so a typo fails fast and nothing is written.
    let format = Format::motion_file_from_path(a.output)?;
    export::refuse_overwriting_input(a.input, a.output)?;
    export::refuse_overwriting_input(a.target.character, a.output)?;
    let motion = read_motion(a.input)?;
    let source = source_rig(a.input, &motion)?;
    let target = a.target.load()?;
    let start = Instant::now();
    let out = retarget::retarget(&motion, &source, &target, &RetargetOptions::default())?;
    let secs = start.elapsed().as_secs_f64();
    let options = ExportOptions {
        format,
        ..Default::default()
    };
    let written = a.target.write(&out, a.output, &options)?;
    if a.stats {
        println!(
            "frames {}  joints {} -> {}  retarget {:.1} ms  {}",
            motion.frame_count(),
            motion.skeleton().len(),
            out.skeleton().len(),
            secs * 1e3,
            peak_memory::describe()
        );
    }
    eprintln!(
        "wrote {written}, on {} ({} joints)",
        a.target.character.display(),
        out.skeleton().len()
    );
    Ok(())
}

/// A take to retarget: a BVH, or the first animation of a glTF.
fn read_motion(input: &Path) -> anyhow::Result<Motion> {
    let motion = match FileKind::from_path(input) {
        Some(FileKind::Bvh) => bvh::read_file(input, bvh::ReadOptions::default())?,
        Some(FileKind::Glb | FileKind::Gltf) => gltf_reader::read_file(input)?,
        _ => bail!(
            "{}: not a motion file (expected .bvh, .glb or .gltf)",
            input.display()
        ),
    };
    if motion.frame_count() == 0 {
        bail!("{}: the take has no frames", input.display());
    }
    Ok(motion)
}

/// The rig of the input take: its skeleton, its bones by name, and its rest
/// rotations (identity for BVH; a glTF's node rotations, by joint name).
fn source_rig(input: &Path, motion: &Motion) -> anyhow::Result<Character> {
    let sk = motion.skeleton().clone();
    let mut rest = vec![Quat::IDENTITY; sk.len()];
    if FileKind::from_path(input).is_some_and(|k| k != FileKind::Bvh)
        && let Ok((rig, rig_rest)) = character::gltf_skeleton(input, None)
    {
        for (j, joint) in sk.joints().iter().enumerate() {
            if let Some(k) = rig.find(&joint.name) {
                rest[j] = rig_rest[k];
            }
        }
    }
    let name = input.display().to_string();
    let map = BoneMap::detect(&sk, &name)?;
    Ok(Character::new(&name, sk, rest, map)?)
}

/// `motion` (on the synthesis model's skeleton) on the user's character,
/// its feet held through `contacts` (per foot, per frame).
pub fn onto_character(
    motion: &Motion,
    target: &Character,
    contacts: Option<[Vec<bool>; 2]>,
) -> anyhow::Result<Motion> {
    let source = Character::of_model(motion)?;
    let options = RetargetOptions {
        foot_ik: true,
        contacts,
    };
    Ok(retarget::retarget(motion, &source, target, &options)?)
}

/// A walk cycle (on the synthesis model's skeleton) on the user's
/// character, still a seamless loop ([`retarget::retarget_cycle`]).
pub fn cycle_onto_character(cycle: &Cycle, target: &Character) -> anyhow::Result<Cycle> {
    let source = Character::of_model(&cycle.motion)?;
    Ok(retarget::retarget_cycle(cycle, &source, target, true)?)
}
