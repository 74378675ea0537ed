//! `fingerwalk cycle IN(.fwalk.json|.bvh) -o OUT(.glb|.gltf|.bvh)
//! [--strides N] [--at SECONDS] [--in-place|--root-motion] [--fps F]
//! [--character CHAR [--map MAP] [--skin N]]`: a seamless walk cycle cut
//! from a take (a session, synthesized, or mocap), written as a loop (see
//! `fingerwalk_core::cycle`), on the user's character as `synth
//! --character` shows a take (`fingerwalk_core::retarget::retarget_cycle`).
//!
//! Prints the window chosen, the seam before and after closing, the
//! cycle's speed and cadence. A take with no loop in it (standing only, no
//! full stride, a time outside the take) is a one-line error and no file.

use std::path::Path;

use fingerwalk_core::cycle::{Cycle, CycleOptions, RootMode, Selection};
use fingerwalk_core::session::Session;
use fingerwalk_core::synth;
use fingerwalk_core::{FileKind, bvh};
use fingerwalk_exporters::export::{ExportOptions, Format, Take, make_cycle, write_cycle};

use super::{export, model_arg};

pub struct Args<'a> {
    pub input: &'a Path,
    pub output: &'a Path,
    pub strides: usize,
    pub at_secs: Option<f32>,
    pub root_motion: bool,
    pub fps: Option<f32>,
    pub model: Option<&'a Path>,
    /// Show the loop on this character.
    pub character: Option<super::retarget::Target<'a>>,
}

pub fn run(a: Args<'_>) -> anyhow::Result<()> {
    // The output's format first, so that a typo fails before any work.
    let format = Format::motion_file_from_path(a.output)?;
    export::refuse_overwriting_input(a.input, a.output)?;
    if a.strides == 0 {
        anyhow::bail!("--strides must be at least 1 (a stride is a step of each foot)");
    }
    let options = ExportOptions {
        format,
        fps: a.fps,
        cycle: Some(CycleOptions {
            strides: a.strides,
            selection: a.at_secs.map_or(Selection::Best, Selection::At),
            root_mode: if a.root_motion {
                RootMode::RootMotion
            } else {
                RootMode::InPlace
            },
        }),
        ..Default::default()
    };
    // The character is read before the synthesis: a bad one fails fast.
    if let Some(t) = &a.character {
        export::refuse_overwriting_input(t.character, a.output)?;
    }
    let character = a.character.map(|t| t.load()).transpose()?;
    let named = |e: &dyn std::fmt::Display| anyhow::anyhow!("{}: {e}", a.input.display());
    // A BVH's contacts are detected on it; a session's are its own.
    let cycle = if FileKind::from_path(a.input) == Some(FileKind::Bvh) {
        let motion = bvh::read_file(a.input, bvh::ReadOptions::default())?;
        make_cycle(&Take::new(&motion), &options).map_err(|e| named(&e))?
    } else {
        let session = Session::load(a.input)?;
        let model = model_arg::load(a.model)?;
        let result = synth::synthesize(&model, &synth::SynthRequest::new(&session))
            .map_err(|e| named(&e))?;
        let contacts = result.contacts();
        let take = Take::synthesized(&result.raw, &result.cleaned, Some(&contacts));
        make_cycle(&take, &options).map_err(|e| named(&e))?
    };
    let (cycle, written) = match (&a.character, &character) {
        (Some(t), Some(rig)) => {
            // The loop is cut on the take's own skeleton, then shown on the
            // character (its feet held through the loop's contacts).
            let cycle = super::retarget::cycle_onto_character(&cycle, rig)?;
            let written = t.write_cycle(&cycle, a.output, &options)?;
            (cycle, written)
        }
        _ => {
            let written = write_cycle(&cycle, a.output, &options)?;
            (cycle, written)
        }
    };
    print_report(&cycle);
    eprintln!(
        "wrote {written}: a loop of {} frames, {:.3} s, {}",
        cycle.frames(),
        cycle.duration_secs(),
        cycle.root_mode.name()
    );
    Ok(())
}

fn print_report(c: &Cycle) {
    let fps = c.fps();
    let w = &c.window;
    println!(
        "window: frames {}..{} of the take ({:.3} s to {:.3} s), {} stride(s) from a {} foot contact onset: {} frames, {:.3} s",
        w.start_frame,
        w.end_frame,
        w.start_frame as f32 / fps,
        w.end_frame as f32 / fps,
        w.strides,
        match w.foot {
            fingerwalk_core::rig::Foot::Left => "left",
            fingerwalk_core::rig::Foot::Right => "right",
        },
        c.frames(),
        c.duration_secs()
    );
    println!(
        "seam score: pose {:.1} mm, velocity {:.3} m/s",
        c.score.pose_m * 1000.0,
        c.score.velocity_m_per_s
    );
    let sk = c.motion.skeleton();
    for (label, s) in [("before closing", &c.before), ("after closing", &c.after)] {
        println!(
            "seam {label}: gap {:.2} mm, velocity across the wrap {:.2}x the interior p95, acceleration {:.2}x the interior max, worst joint {} at {:.2}x its own p95",
            s.gap_m * 1000.0,
            s.velocity_ratio,
            s.acceleration_ratio,
            sk.joint(s.worst_joint).name,
            s.joint_acceleration_ratio
        );
    }
    println!(
        "cycle: {:.2} m/s, {:.1} steps/min, travel {:.3} m and turn {:.1} deg per cycle, {}",
        c.speed_m_per_s(),
        c.cadence_steps_per_min(),
        c.travel.translation.length(),
        c.travel.yaw.to_degrees(),
        c.root_mode.name()
    );
}
