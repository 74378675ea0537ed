//! The clean-up after the networks, in order: the start ease (a take from
//! the standing pose), the facing fit, the travel fit, the stand hold and
//! the foot lock at the session's pads. Each step's module says why it is
//! there; `models/README.md` what each did to the validation figures.

use std::borrow::Cow;

use glam::Vec3;

use super::stream::SynthFrame;
use super::{
    Model, SynthError, eased_start, facing_fitted, foot_lock_to, motion_from_frames, stand_offsets,
    travel, travel_offsets,
};
use crate::Motion;
use crate::features::{InputFrame, character_frame, from_pad};

/// The cleaned motion of `frames` (the networks' output for `inputs`,
/// posed as `raw`); `from_standing`: the take starts from the model's
/// standing pose, so its first frames are eased in.
pub fn clean_up(
    model: &Model,
    frames: &[SynthFrame],
    inputs: &[InputFrame],
    raw: &Motion,
    from_standing: bool,
) -> Result<Motion, SynthError> {
    let name = raw.name();
    let contacts = crate::features::contact_flags(inputs);
    let eased: Cow<'_, [SynthFrame]> = if from_standing {
        Cow::Owned(eased_start(frames))
    } else {
        Cow::Borrowed(frames)
    };
    let eased_motion: Cow<'_, Motion> = if from_standing {
        Cow::Owned(motion_from_frames(model, &eased, name, model.meta.fps))
    } else {
        Cow::Borrowed(raw)
    };
    let turned = facing_fitted(&eased, &eased_motion, inputs).map_err(SynthError::FootLock)?;
    let posed = motion_from_frames(model, &turned, name, model.meta.fps);
    let travel = travel_offsets(&turned, inputs);
    let travelled = travel::moved(&posed, &travel).map_err(SynthError::FootLock)?;
    let hold = stand_offsets(&travelled, &model.rig, inputs);
    // Both steps move the body horizontally: one move by their sum.
    let shift: Vec<Vec3> = travel.iter().zip(&hold).map(|(a, b)| *a + *b).collect();
    let held = travel::moved(&posed, &shift).map_err(SynthError::FootLock)?;
    // Where the session's pads put the feet, through the body's final
    // character frames.
    let spots: [Vec<Vec3>; 2] = [0, 1].map(|k| {
        turned
            .iter()
            .zip(inputs)
            .zip(&shift)
            .map(|((f, i), s)| {
                character_frame(f.origin + *s, f.yaw).transform_point(from_pad(i.pad[k]))
            })
            .collect()
    });
    foot_lock_to(&held, &model.rig, &contacts, Some(&spots)).map_err(SynthError::FootLock)
}
