//! The networks' inputs, assembled in one place: the synthesis stream
//! calls these every step, and `tests/tests/inputs_python.rs` compares
//! their numbers with the trainer's assembly (`training/train.py`,
//! `Trainer.movement_input` and `Trainer.pose_inputs`) on the same frames.
//!
//! | input    | layout                                                     |
//! | -------- | ---------------------------------------------------------- |
//! | contact  | `[c_l, c_r, pad_l.x, pad_l.y, pad_r.x, pad_r.y]`, pads 0 off contact |
//! | target   | `[sin, cos]` of the target facing relative to the current, clamped |
//! | movement | `root_delta_prev (3) ++ contact ++ target ++ style`        |
//! | gate     | `contact ++ style`                                         |
//! | pose     | `contact ++ target ++ state ++ style ++ root_delta (3)`    |

use super::model::CONTACT_DIM;
use crate::features::{InputFrame, wrap_angle};

/// The contact input of the frame being made.
pub fn contact_input(next: &InputFrame) -> [f32; CONTACT_DIM] {
    let mut contact = [0f32; CONTACT_DIM];
    for k in 0..2 {
        if next.contact[k] {
            contact[k] = 1.0;
            contact[2 + 2 * k] = next.pad[k].x;
            contact[3 + 2 * k] = next.pad[k].y;
        }
    }
    contact
}

/// The target facing relative to the current one, clamped to
/// `±max_turn_rad`, as `[sin, cos]`.
pub fn target_input(target_yaw: f32, current_yaw: f32, max_turn_rad: f32) -> [f32; 2] {
    let rel = wrap_angle(target_yaw - current_yaw).clamp(-max_turn_rad, max_turn_rad);
    [rel.sin(), rel.cos()]
}

/// The one-hot style of `count` entries (index 0 is "no style").
pub fn style_one_hot(count: usize, index: usize) -> Vec<f32> {
    let mut v = vec![0.0; count];
    if let Some(x) = v.get_mut(index) {
        *x = 1.0;
    }
    v
}

/// The movement network's input, written into `out` (a reused buffer).
pub fn movement_input(
    out: &mut Vec<f32>,
    root_delta_prev: &[f32; 3],
    contact: &[f32; CONTACT_DIM],
    target: &[f32; 2],
    style: &[f32],
) {
    out.clear();
    out.extend_from_slice(root_delta_prev);
    out.extend_from_slice(contact);
    out.extend_from_slice(target);
    out.extend_from_slice(style);
}

/// The pose network's gate and main inputs, written into reused buffers;
/// `root_delta` is the movement network's prediction for this step.
pub fn pose_inputs(
    gate: &mut Vec<f32>,
    pose: &mut Vec<f32>,
    contact: &[f32; CONTACT_DIM],
    target: &[f32; 2],
    state: &[f32],
    style: &[f32],
    root_delta: &[f32; 3],
) {
    gate.clear();
    gate.extend_from_slice(contact);
    gate.extend_from_slice(style);
    pose.clear();
    pose.extend_from_slice(contact);
    pose.extend_from_slice(target);
    pose.extend_from_slice(state);
    pose.extend_from_slice(style);
    pose.extend_from_slice(root_delta);
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use super::*;

    #[test]
    fn pads_count_only_in_contact_and_turns_are_clamped() {
        let f = InputFrame {
            contact: [false, true],
            pad: [Vec2::new(0.3, 0.4), Vec2::new(0.1, -0.2)],
            target_yaw: 0.0,
        };
        assert_eq!(contact_input(&f), [0.0, 1.0, 0.0, 0.0, 0.1, -0.2]);
        let [s, c] = target_input(3.0, 0.0, 0.5);
        assert!((s - 0.5f32.sin()).abs() < 1e-6 && (c - 0.5f32.cos()).abs() < 1e-6);
        // Across the +-pi seam the short way round.
        let [s, _] = target_input(-3.0, 3.0, 1.0);
        assert!(s > 0.0, "{s}");
        assert_eq!(style_one_hot(3, 2), vec![0.0, 0.0, 1.0]);
        assert_eq!(
            style_one_hot(2, 5),
            vec![0.0, 0.0],
            "an unknown index is no style"
        );
    }
}
