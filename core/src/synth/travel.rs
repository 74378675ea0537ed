//! Travel fit, the clean-up step after the facing fit: the body travels as far as the
//! session's planted feet say.
//!
//! A planted finger slides backwards on the pad as the body walks on (the
//! pad is the character frame), so every step in which a foot stays down
//! says how far the root moved: the foot is still in the world, so
//! `origin[t+1] = origin[t] + R(yaw[t]) pad[t] - R(yaw[t+1]) pad[t+1]`.
//! The movement network learned that relation (the L_ct loss) but follows
//! it loosely, and the error adds up along the path: from the standing
//! pose a run starts late and stays behind (about 23 cm of drift per metre
//! on the validation runs). The fit adds to each step the difference
//! between the travel the planted feet say and the network's, horizontally,
//! with the network's own facing; steps without a planted foot (a run's
//! flight) take the difference interpolated between the steps either side,
//! and a short moving average keeps the change of pace smooth. The body
//! moves as a whole (the root joints' translation), so the pose and the
//! feet's placement relative to the root are the network's.

use glam::Vec3;

use crate::Motion;
use crate::features::{InputFrame, from_pad};
use crate::synth::stream::SynthFrame;
use crate::window::centred_mean;

/// Steps of the centred moving average over the per-step corrections.
pub const SMOOTH_STEPS: usize = 5;
/// A step tells the travel only where the foot is down for this many
/// frames before and after it too: a contact a finger held a frame longer
/// (or began a frame early) repeats its pad position there, no slide, as
/// if the body had stopped. Measured on the validation takes: with pads
/// that followed the mocap's rolling mid-foot (feature version 1), run
/// drift 13.4 cm/m counting every step, 8.6 with one frame each side, 11.3
/// with two (too few steps left in a run's contact); with pads that hold
/// their contact's spot (version 2) and finger-like noise on the session
/// (contacts a frame longer or shorter), run drift 7.6 cm/m with one frame
/// each side against 23.5 with none (without the noise, 3.4 against 2.8).
pub const EDGE_FRAMES: usize = 1;

/// Per-step travel the session's planted feet imply, minus the network's:
/// None for steps without a foot planted (down from [`EDGE_FRAMES`] before
/// to [`EDGE_FRAMES`] after the step).
fn step_corrections(frames: &[SynthFrame], inputs: &[InputFrame]) -> Vec<Option<Vec3>> {
    let n = frames.len().min(inputs.len());
    (0..n.saturating_sub(1))
        .map(|t| {
            let (f0, f1) = (&frames[t], &frames[t + 1]);
            let (w0, w1) = (f0.world_from_character(), f1.world_from_character());
            let mut sum = Vec3::ZERO;
            let mut count = 0.0;
            for k in 0..2 {
                let planted = t
                    .checked_sub(EDGE_FRAMES)
                    .map(|first| first..=t + 1 + EDGE_FRAMES)
                    .filter(|frames| *frames.end() < n)
                    .is_some_and(|mut frames| frames.all(|i| inputs[i].contact[k]));
                if planted {
                    // The foot's world spot at t, minus where the frame t+1
                    // (the network's facing) holds it from its origin.
                    let spot = w0.rotation * from_pad(inputs[t].pad[k]);
                    let held = w1.rotation * from_pad(inputs[t + 1].pad[k]);
                    sum += spot - held;
                    count += 1.0;
                }
            }
            (count > 0.0).then(|| {
                let implied = sum / count;
                let net = f1.origin - f0.origin;
                Vec3::new(implied.x - net.x, 0.0, implied.z - net.z)
            })
        })
        .collect()
}

/// Fills the steps without a correction: linear between the known steps
/// either side, the nearest known one at the ends; all zero when none is
/// known (no foot ever down).
fn fill(c: &[Option<Vec3>]) -> Vec<Vec3> {
    let known: Vec<usize> = (0..c.len()).filter(|&i| c[i].is_some()).collect();
    let (Some(&first), Some(&last)) = (known.first(), known.last()) else {
        return vec![Vec3::ZERO; c.len()];
    };
    let mut out = vec![Vec3::ZERO; c.len()];
    let value = |i: usize| c[i].unwrap_or(Vec3::ZERO);
    out[..first].iter_mut().for_each(|o| *o = value(first));
    out[last..].iter_mut().for_each(|o| *o = value(last));
    for w in known.windows(2) {
        let (a, b) = (w[0], w[1]);
        for (i, o) in out.iter_mut().enumerate().take(b).skip(a) {
            let x = (i - a) as f32 / (b - a) as f32;
            *o = value(a).lerp(value(b), x);
        }
    }
    out
}

/// The horizontal offset to add to each frame's body (frame 0 keeps its
/// place) so that its travel is the one the session's planted feet imply.
pub fn travel_offsets(frames: &[SynthFrame], inputs: &[InputFrame]) -> Vec<Vec3> {
    let n = frames.len();
    let steps = centred_mean(&fill(&step_corrections(frames, inputs)), SMOOTH_STEPS / 2);
    let mut out = Vec::with_capacity(n);
    let mut at = Vec3::ZERO;
    for t in 0..n {
        out.push(at);
        if let Some(c) = steps.get(t) {
            at += *c;
        }
    }
    out
}

/// `motion` with each frame's body moved by `offsets[frame]` (the root
/// joints' translation, so that everything moves with them).
pub fn moved(motion: &Motion, offsets: &[Vec3]) -> crate::Result<Motion> {
    let sk = motion.skeleton();
    let roots: Vec<usize> = (0..sk.len()).filter(|&j| sk.parent(j).is_none()).collect();
    let n = motion.frame_count();
    let mut translations = Vec::with_capacity(n * sk.len());
    let mut rotations = Vec::with_capacity(n * sk.len());
    for f in 0..n {
        let start = translations.len();
        translations.extend_from_slice(motion.translations(f));
        let o = offsets.get(f).copied().unwrap_or(Vec3::ZERO);
        for &r in &roots {
            translations[start + r] += o;
        }
        rotations.extend_from_slice(motion.rotations(f));
    }
    motion.with_tracks(translations, rotations)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn frame(origin: Vec3, yaw: f32) -> SynthFrame {
        SynthFrame::at(origin, yaw, Vec::new())
    }

    /// `n` frames travelling `pace` metres a frame along +Z.
    fn straight(n: usize, pace: f32) -> Vec<SynthFrame> {
        (0..n)
            .map(|t| frame(Vec3::Z * pace * t as f32, 0.0))
            .collect()
    }

    fn input(left: Option<Vec2>, right: Option<Vec2>) -> InputFrame {
        InputFrame {
            contact: [left.is_some(), right.is_some()],
            pad: [left.unwrap_or(Vec2::ZERO), right.unwrap_or(Vec2::ZERO)],
            target_yaw: 0.0,
        }
    }

    /// A walk at 3 cm/frame along +Z (yaw 0: forward is +Z): each foot
    /// planted for 20 frames, sliding back 3 cm/frame on the pad, with a
    /// 4-frame flight between the feet's contacts.
    fn walk(n: usize) -> Vec<InputFrame> {
        (0..n)
            .map(|t| {
                let phase = t % 24;
                let slide = |start: usize| Vec2::new(0.0, 0.3 - 0.03 * (phase - start) as f32);
                if phase < 20 {
                    if (t / 24) % 2 == 0 {
                        input(Some(slide(0)), None)
                    } else {
                        input(None, Some(slide(0)))
                    }
                } else {
                    input(None, None)
                }
            })
            .collect()
    }

    #[test]
    fn a_network_that_lags_is_brought_to_the_session_s_pace() {
        let n = 96;
        let inputs = walk(n);
        // The network travels 2 cm/frame where the feet say 3.
        let off = travel_offsets(&straight(n, 0.02), &inputs);
        assert_eq!(off[0], Vec3::ZERO);
        for t in 1..n {
            let pace = (off[t] - off[t - 1]).z;
            assert!((pace - 0.01).abs() < 1e-5, "frame {t}: {pace}");
            assert!(off[t].x.abs() < 1e-6);
        }
    }

    #[test]
    fn a_network_on_the_session_s_pace_is_left_alone() {
        let n = 96;
        let inputs = walk(n);
        let off = travel_offsets(&straight(n, 0.03), &inputs);
        assert!(off.iter().all(|o| o.length() < 1e-5), "{:?}", off[n - 1]);
    }

    #[test]
    fn turning_frames_read_the_pads_in_their_own_facing() {
        // Standing still while turning: the planted feet stay put in the
        // world, so their pad positions turn the other way; the network
        // (origin fixed) is right, and nothing moves.
        let n = 30;
        let spot = Vec3::new(0.1, 0.0, 0.05);
        let frames: Vec<SynthFrame> = (0..n).map(|t| frame(Vec3::ZERO, 0.02 * t as f32)).collect();
        let inputs: Vec<InputFrame> = frames
            .iter()
            .map(|f| {
                let local = f.world_from_character().inverse().transform_point(spot);
                let p = crate::features::to_pad(local);
                input(Some(p), Some(p))
            })
            .collect();
        let off = travel_offsets(&frames, &inputs);
        assert!(off.iter().all(|o| o.length() < 1e-5), "{:?}", off[n - 1]);
    }

    #[test]
    fn no_planted_foot_means_no_correction() {
        let frames = straight(10, 1.0);
        let inputs = vec![input(None, None); 10];
        assert!(
            travel_offsets(&frames, &inputs)
                .iter()
                .all(|o| *o == Vec3::ZERO)
        );
    }
}
