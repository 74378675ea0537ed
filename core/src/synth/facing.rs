//! Facing fit, the clean-up step after the start ease: the body faces where the session's
//! steering says. The movement network turns toward the target facing
//! loosely (it sees the target a few frames ahead, clamped), and its
//! facing lags or leads by about a degree on average on the validation
//! takes. The fit turns each frame's character frame about its origin by
//! the difference between the target and the posed body's facing
//! (smoothed facing of the hips and shoulders, as the features measure
//! it), averaged over [`FACING_SMOOTH_FRAMES`] so that the gait's own sway
//! stays. Measured on the validation takes (from the mocap start): facing
//! error 1.06 -> 0.45 degrees, run drift 8.6 -> 8.2 cm/m.

use crate::Motion;
use crate::features::{self, InputFrame, wrap_angle};
use crate::synth::stream::SynthFrame;
use crate::window::centred_mean;

/// Frames of the centred moving average over the facing error (half a
/// second at 30 fps).
pub const FACING_SMOOTH_FRAMES: usize = 15;

/// `frames` with each one's yaw turned toward the target facing of
/// `inputs`; `posed` is the motion posed from `frames` (the facing is
/// measured on it).
pub fn facing_fitted(
    frames: &[SynthFrame],
    posed: &Motion,
    inputs: &[InputFrame],
) -> crate::Result<Vec<SynthFrame>> {
    let feats = features::compute(posed)?;
    let n = frames.len().min(inputs.len()).min(feats.frame_count());
    let err: Vec<f32> = (0..n)
        .map(|t| wrap_angle(inputs[t].target_yaw - feats.yaw[t]))
        .collect();
    let turn = centred_mean(&err, FACING_SMOOTH_FRAMES / 2);
    let mut out = frames.to_vec();
    for (f, d) in out.iter_mut().zip(turn) {
        f.yaw += d;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::*;
    use crate::metrics::testing::{rest, still};

    fn frame(yaw: f32) -> SynthFrame {
        SynthFrame::at(Vec3::ZERO, yaw, Vec::new())
    }

    fn target(yaw: f32) -> InputFrame {
        InputFrame {
            contact: [true, true],
            pad: [Vec2::new(-0.1, 0.0), Vec2::new(0.1, 0.0)],
            target_yaw: yaw,
        }
    }

    #[test]
    fn the_body_is_turned_to_the_steering() {
        // The rest pose faces +Z (yaw 0); the steering asks for 0.2 rad.
        assert!(rest("UpperLeg_L").x > 0.0, "left is +X");
        let posed = still(40);
        let frames = vec![frame(0.0); 40];
        let inputs = vec![target(0.2); 40];
        let fitted = facing_fitted(&frames, &posed, &inputs).unwrap();
        for f in &fitted {
            assert!((f.yaw - 0.2).abs() < 1e-3, "{}", f.yaw);
        }
        // Already facing the target: unchanged.
        let inputs = vec![target(0.0); 40];
        let fitted = facing_fitted(&frames, &posed, &inputs).unwrap();
        assert!(fitted.iter().all(|f| f.yaw.abs() < 1e-4));
    }
}
