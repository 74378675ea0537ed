//! Standing, starting and stopping with the shipped model (issue #13): a
//! take with a wait before the first step, a stop in the middle and a wait
//! after the last step stands still through the pauses (the character used
//! to glide at about 3.5 m/s through them) and walks in between.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::Motion;
use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::rig::Rig;
use fingerwalk_core::session::{Contact, Session};
use fingerwalk_core::synth::{self, Model};

/// A 14 s walk with its contacts removed over [0, 2) s (the wait before the
/// first step), [6, 8.5) s (a stop) and from 12 s on (the wait at the end).
fn take_with_pauses() -> Session {
    let walk = generate(&GeneratorParams {
        duration_secs: 14.0,
        ..GeneratorParams::walk()
    });
    let mut parts = walk.into_parts();
    let pauses = [(0.0, 2.0), (6.0, 8.5), (12.0, 14.5)];
    let keep = |c: &Contact| {
        pauses
            .iter()
            .all(|&(a, b)| c.end_secs < a || c.start_secs >= b)
    };
    parts.contacts.left.retain(keep);
    parts.contacts.right.retain(keep);
    Session::from_parts(parts).unwrap()
}

/// Horizontal hips positions (world, metres) of every frame.
fn hips_track(motion: &Motion) -> Vec<glam::Vec2> {
    let rig = Rig::detect(motion.skeleton()).unwrap();
    let mut world = Vec::new();
    (0..motion.frame_count())
        .map(|f| {
            motion.world_transforms(f, &mut world);
            let p = world[rig.hips].translation;
            glam::Vec2::new(p.x, p.z)
        })
        .collect()
}

/// Mean horizontal hips speed (m/s) over the frames of [a, b) seconds.
fn mean_speed(track: &[glam::Vec2], fps: f32, a: f32, b: f32) -> f32 {
    let (fa, fb) = ((a * fps) as usize, (b * fps) as usize);
    let path: f32 = (fa..fb).map(|f| track[f + 1].distance(track[f])).sum();
    path * fps / (fb - fa) as f32
}

#[test]
fn pauses_stand_still_and_the_walk_goes_on_between_them() {
    let model = Model::builtin().unwrap();
    let session = take_with_pauses();
    let out = synth::synthesize(&model, &synth::SynthRequest::new(&session)).unwrap();
    let fps = session.fps();
    let track = hips_track(&out.cleaned);
    let lead_in = mean_speed(&track, fps, 0.0, 1.9);
    for k in 0..8 {
        eprintln!(
            "DBG {} {:.3}",
            k as f32 * 0.25,
            mean_speed(&track, fps, k as f32 * 0.25, k as f32 * 0.25 + 0.25)
        );
    }
    // A stop and the end reach a stand within a second.
    let stop = mean_speed(&track, fps, 7.0, 8.4);
    let end = mean_speed(&track, fps, 13.0, 13.9);
    let walking = mean_speed(&track, fps, 3.0, 5.5);
    eprintln!(
        "hips speed: lead-in {lead_in:.3} m/s, stop {stop:.3} m/s, end {end:.3} m/s, walking {walking:.3} m/s"
    );
    // The first model glided through such pauses at about 3.5 m/s, the
    // networks of the shipped one at 0.08-0.18 m/s; the stand hold of the
    // clean-up keeps the hips within issue #13's 2 cm/s.
    for (what, v, most) in [
        ("lead-in", lead_in, 0.02),
        ("stop", stop, 0.02),
        ("end", end, 0.02),
    ] {
        assert!(
            v <= most,
            "{what}: the hips move at {v:.3} m/s while standing (at most {most})"
        );
    }
    assert!(
        walking >= 0.8,
        "the walk between the pauses moves at {walking:.3} m/s"
    );
    // The walk after the stop is under way within a second of its first
    // step, and holding the stands made no jump in the path.
    let after = mean_speed(&track, fps, 9.5, 11.5);
    assert!(
        after >= 0.8,
        "the walk after the stop moves at {after:.3} m/s"
    );
    let jump = track
        .windows(2)
        .map(|w| w[1].distance(w[0]))
        .fold(0.0f32, f32::max);
    assert!(
        jump * fps < 2.5,
        "the hips move {jump:.3} m in one frame ({:.2} m/s)",
        jump * fps
    );
}
