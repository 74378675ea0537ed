//! Stand hold, the clean-up step before the foot lock: where the session
//! says stand (both feet down for at least
//! [`crate::session::pauses::MIN_STAND_SECS`]), the body does not travel.
//!
//! The networks learned standing from a fifth of the training windows and
//! still move while standing: a glide of about 10 cm/s on the standing
//! validation takes, and a jolt in the first frames from the standing
//! pose. Neither is a person's sway (the upper body's gestures are
//! rotations and stay), so the hold removes the hips' horizontal motion,
//! with a weight that rises over [`RAMP_FRAMES`] after the stand starts
//! (the stop decelerates) and falls over as many before it ends (the start
//! accelerates); a stand at the start or the end of the take is held from
//! its first or to its last frame. The whole body moves with the hips (the
//! root joint's translation), and everything after a stand keeps the
//! offset, so the path has no jump.

use glam::Vec3;

use crate::features::{InputFrame, runs};
use crate::rig::Rig;
use crate::session::pauses::stands;
use crate::synth::travel::moved;
use crate::{Motion, Rigid};

/// Frames over which the hold engages after a stand starts and releases
/// before it ends (a third of a second at 30 fps).
pub const RAMP_FRAMES: usize = 10;

/// Smoothstep weight of the hold at `k` frames from the nearer end of a
/// stand (0 at the end, 1 from [`RAMP_FRAMES`] in).
fn weight(k: usize) -> f32 {
    crate::blend::smoothstep(k as f32 / RAMP_FRAMES as f32)
}

/// Returns `motion` held still through the stands of `inputs`
/// (the per-frame inputs it was synthesized from); a motion without stands
/// comes back unchanged.
pub fn stand_hold(motion: &Motion, rig: &Rig, inputs: &[InputFrame]) -> crate::Result<Motion> {
    moved(motion, &stand_offsets(motion, rig, inputs))
}

/// The horizontal offset [`stand_hold`] moves each frame's body by (zero
/// everywhere for a motion without stands).
pub fn stand_offsets(motion: &Motion, rig: &Rig, inputs: &[InputFrame]) -> Vec<Vec3> {
    let n = motion.frame_count();
    let stand = stands(&inputs[..inputs.len().min(n)], motion.fps());
    let spans = runs(&stand, true);
    if spans.is_empty() {
        return vec![Vec3::ZERO; n];
    }
    let mut world: Vec<Rigid> = Vec::new();
    let hips: Vec<Vec3> = (0..n)
        .map(|f| {
            motion.world_transforms(f, &mut world);
            world[rig.hips].translation * Vec3::new(1.0, 0.0, 1.0)
        })
        .collect();
    // The offset removed so far, per frame.
    let mut offset = vec![Vec3::ZERO; n];
    let mut removed = Vec3::ZERO;
    let mut next = 0;
    for (a, b) in spans {
        offset[next..a].iter_mut().for_each(|o| *o = removed);
        for t in a + 1..b {
            let step = hips[t] - hips[t - 1];
            // A stand at the start of the take has no stop to come out of,
            // one at its end no start to go into.
            let from_stop = if a == 0 { usize::MAX } else { t - a };
            let to_start = if b == n { usize::MAX } else { b - 1 - t };
            removed += step * weight(from_stop.min(to_start));
            offset[t] = removed;
        }
        offset[a] = offset[a.saturating_sub(1)];
        next = b;
    }
    offset[next..].iter_mut().for_each(|o| *o = removed);

    offset.iter().map(|o| -*o).collect()
}
