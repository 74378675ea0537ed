//! Start ease, the first clean-up step: the first frames blend from the
//! take's first pose into the networks' motion.
//!
//! From the standing pose the pose network's first step jumps to a walking
//! pose in one frame: on the validation takes the ankles' largest
//! acceleration near a contact change is at frame 1 in most of the takes
//! with the largest jumps, 3 to 6 times the mocap's largest. The ease
//! blends each frame's state (the body in the character frame; the root's
//! travel is left alone) from the first frame's toward the networks' with
//! a smoothstep over [`EASE_FRAMES`], so the change spreads over a third of
//! a second.

use crate::synth::stream::SynthFrame;

/// Frames over which the first pose blends into the networks' motion.
pub const EASE_FRAMES: usize = 10;

/// `frames` with the first [`EASE_FRAMES`] blended from frame 0's state.
pub fn eased_start(frames: &[SynthFrame]) -> Vec<SynthFrame> {
    let mut out = frames.to_vec();
    let Some(first) = frames.first() else {
        return out;
    };
    for (t, f) in out.iter_mut().enumerate().take(EASE_FRAMES).skip(1) {
        let w = crate::blend::smoothstep(t as f32 / EASE_FRAMES as f32);
        for (s, &s0) in f.state.iter_mut().zip(&first.state) {
            *s = s0 + (*s - s0) * w;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    #[test]
    fn the_first_frames_blend_into_the_networks_states() {
        let frames: Vec<SynthFrame> = (0..20)
            .map(|t| {
                SynthFrame::at(
                    Vec3::Z * t as f32,
                    0.0,
                    vec![if t == 0 { 0.0 } else { 1.0 }; 3],
                )
            })
            .collect();
        let eased = eased_start(&frames);
        assert_eq!(eased[0].state, vec![0.0; 3]);
        // Rising smoothly to the networks' value, reached at EASE_FRAMES.
        for t in 1..EASE_FRAMES {
            assert!(eased[t].state[0] > eased[t - 1].state[0]);
            assert!(eased[t].state[0] < 1.0);
        }
        assert!(eased[1].state[0] < 0.05, "{}", eased[1].state[0]);
        for f in &eased[EASE_FRAMES..] {
            assert_eq!(f.state, vec![1.0; 3]);
        }
        // The travel is the networks'.
        assert!(eased.iter().zip(&frames).all(|(a, b)| a.origin == b.origin));
    }
}
