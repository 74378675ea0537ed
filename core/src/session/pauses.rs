//! What a pause in a session means, decided once here.
//!
//! A finger-walker does not touch the pad all the time: the take may start
//! with a wait before the first step, end with a wait after the last one,
//! and stop in the middle. The dataset's locomotion takes never stand still
//! (they are cut from steady walking and running), so to the networks a
//! long time without contact looks like a run's flight phase, and they
//! glide. The rule:
//!
//! - a time without any contact no longer than [`MAX_FLIGHT_SECS`] is a
//!   flight phase (running): the feet are in the air, as the session says;
//! - a longer one is a stop: the character stands, both feet planted at the
//!   standing stance ([`STANCE_PAD`]), and walks on at the next contact.
//!   That covers the time before the first contact and after the last one
//!   (unless it is a flight phase's length, as in a mocap take cut
//!   mid-stride);
//! - both feet held down is standing too (the session says so already).
//!
//! The standing takes of the dataset are exactly this input (both feet in
//! contact at the stance, no travel), so the networks learn to decelerate
//! into it, stand still and start again. The rule works on the per-frame
//! inputs ([`stand_through_pauses`]), which every synthesis path uses.

use glam::Vec2;

use crate::features::{InputFrame, runs};

/// The longest time without contact that is still a flight phase.
///
/// From the data: in the 981 locomotion takes (30 fps, the contact detector
/// of `fingerwalk dataset`) there are 2,271 runs of frames with neither foot
/// in contact, all in running and dashing; the longest is 10 frames
/// (0.33 s), 99 % are 9 frames or shorter. The limit (12 frames at 30 fps)
/// sits just above the longest, so mocap sessions keep every flight phase,
/// and a finger-walker's pause of half a second is a stop.
pub const MAX_FLIGHT_SECS: f32 = 0.4;

/// Pad positions (x right, y forward, ground metres, character frame) of
/// the left and right foot while standing: the mean stance over the 47,369
/// frames of the dataset's 315 standing takes (both feet down in 99.8 % of
/// them; std about 5 cm per coordinate). The character origin (the hips on
/// the ground) sits a little nearer the right foot.
pub const STANCE_PAD: [Vec2; 2] = [Vec2::new(-0.110, -0.003), Vec2::new(0.075, -0.016)];

/// The longest flight phase in frames at `fps`.
fn max_flight_frames(fps: f32) -> usize {
    (MAX_FLIGHT_SECS * fps).floor() as usize
}

/// Turns every pause longer than [`MAX_FLIGHT_SECS`] into standing: both
/// feet in contact at [`STANCE_PAD`]. `fps` is the inputs' frame rate.
pub fn stand_through_pauses(inputs: &mut [InputFrame], fps: f32) {
    let max_flight = max_flight_frames(fps);
    let mut i = 0;
    while i < inputs.len() {
        if inputs[i].contact.iter().any(|&c| c) {
            i += 1;
            continue;
        }
        let start = i;
        while i < inputs.len() && !inputs[i].contact.iter().any(|&c| c) {
            i += 1;
        }
        if i - start > max_flight {
            for f in &mut inputs[start..i] {
                f.contact = [true, true];
                f.pad = STANCE_PAD;
            }
        }
    }
}

/// The same rule for live input, one frame at a time (the editor's live
/// preview while recording): a pause becomes standing once it has lasted
/// longer than a flight phase (the recorder cannot know in advance how long
/// it will last). The whole-take synthesis afterwards stands from the
/// pause's first frame.
#[derive(Clone, Debug, Default)]
pub struct LivePauses {
    airborne_frames: usize,
}

impl LivePauses {
    /// Applies the rule to the next frame's input, in place.
    pub fn apply(&mut self, frame: &mut InputFrame, fps: f32) {
        if frame.contact.iter().any(|&c| c) {
            self.airborne_frames = 0;
            return;
        }
        self.airborne_frames += 1;
        if self.airborne_frames > max_flight_frames(fps) {
            frame.contact = [true, true];
            frame.pad = STANCE_PAD;
        }
    }
}

/// True when frame `i` of `inputs` (after [`stand_through_pauses`]) is
/// standing time: both feet down at the stance.
pub fn is_standing(frame: &InputFrame) -> bool {
    frame.contact == [true, true] && frame.pad == STANCE_PAD
}

/// The shortest time with both feet in contact that counts as standing:
/// longer than a walk's double support (a tenth to a fifth of a second),
/// so that locomotion takes have few or no standing frames.
pub const MIN_STAND_SECS: f32 = 0.5;

/// True where the input has both feet in contact, in a stretch of at least
/// [`MIN_STAND_SECS`].
pub fn stands(inputs: &[InputFrame], fps: f32) -> Vec<bool> {
    let both: Vec<bool> = inputs
        .iter()
        .map(|f| f.contact[0] && f.contact[1])
        .collect();
    let min_frames = (MIN_STAND_SECS * fps).ceil().max(1.0) as usize;
    let mut out = vec![false; both.len()];
    for (a, b) in runs(&both, true) {
        if b - a >= min_frames {
            out[a..b].iter_mut().for_each(|x| *x = true);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(pattern: &str) -> Vec<InputFrame> {
        pattern
            .chars()
            .map(|c| {
                let mut f = InputFrame::default();
                match c {
                    'L' => f.contact = [true, false],
                    'R' => f.contact = [false, true],
                    'B' => f.contact = [true, true],
                    _ => {}
                }
                for k in 0..2 {
                    if f.contact[k] {
                        f.pad[k] = Vec2::new(0.3, 0.2);
                    }
                }
                f
            })
            .collect()
    }

    fn pattern(inputs: &[InputFrame]) -> String {
        inputs
            .iter()
            .map(|f| match f.contact {
                _ if is_standing(f) => 'S',
                [true, false] => 'L',
                [false, true] => 'R',
                [true, true] => 'B',
                [false, false] => '.',
            })
            .collect()
    }

    #[test]
    fn flight_phases_stay_in_the_air() {
        // 10 fps: flights of up to 4 frames (0.4 s) are kept.
        let mut f = frames("LL....RR...LLB");
        stand_through_pauses(&mut f, 10.0);
        assert_eq!(pattern(&f), "LL....RR...LLB");
    }

    #[test]
    fn long_pauses_lead_in_and_lead_out_are_standing() {
        let mut f = frames(".....LL.....RRBB......");
        stand_through_pauses(&mut f, 10.0);
        assert_eq!(pattern(&f), "SSSSSLLSSSSSRRBBSSSSSS");
    }

    #[test]
    fn the_limit_follows_the_frame_rate() {
        // Five frames are a flight at 30 fps (0.17 s) but a stop at 10 fps.
        let mut at30 = frames("L.....R");
        stand_through_pauses(&mut at30, 30.0);
        assert_eq!(pattern(&at30), "L.....R");
        let mut at10 = frames("L.....R");
        stand_through_pauses(&mut at10, 10.0);
        assert_eq!(pattern(&at10), "LSSSSSR");
    }

    #[test]
    fn live_pauses_stand_once_longer_than_a_flight() {
        let mut live = LivePauses::default();
        let mut f = frames("L......RR.......");
        for frame in &mut f {
            live.apply(frame, 10.0);
        }
        assert_eq!(pattern(&f), "L....SSRR....SSS");
    }

    #[test]
    fn a_take_without_contact_stands_throughout() {
        let mut f = frames("....................");
        stand_through_pauses(&mut f, 30.0);
        assert_eq!(pattern(&f), "S".repeat(20));
    }
}
