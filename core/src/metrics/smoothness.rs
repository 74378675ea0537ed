//! Pops and damping: the largest ankle acceleration around contact changes
//! (a foot that snaps when it lands or lifts), and the spread of joint
//! speeds in the character frame (a damped, floaty body moves its joints at
//! more uniform speeds than the mocap).

use glam::Vec3;

use crate::Rigid;

/// Frames either side of a contact change searched for a jump.
pub const JUMP_RADIUS_FRAMES: usize = 2;

/// The largest acceleration (cm/frame^2) of each foot's ankle within
/// [`JUMP_RADIUS_FRAMES`] of a change of that foot's input contact; None
/// when the input never changes.
///
/// `ankle_accel[k]` is [`super::series::accel_cm_per_frame2`] of ankle `k`
/// (element `i` is frame `i + 1`); `contacts[k][t]` the input contact of
/// foot `k` at frame `t`. A change at `t` is `contacts[t] != contacts[t - 1]`.
pub fn jump_near_contact_changes(ankle_accel: [&[f32]; 2], contacts: [&[bool]; 2]) -> Option<f32> {
    let mut best: Option<f32> = None;
    for k in 0..2 {
        let (acc, c) = (ankle_accel[k], contacts[k]);
        for t in 1..c.len() {
            if c[t] == c[t - 1] {
                continue;
            }
            let lo = t.saturating_sub(JUMP_RADIUS_FRAMES).max(1);
            let hi = t + JUMP_RADIUS_FRAMES;
            for f in lo..=hi {
                if let Some(&a) = acc.get(f - 1) {
                    best = Some(best.map_or(a, |b| b.max(a)));
                }
            }
        }
    }
    best
}

/// Per-frame speeds (cm/frame) of joints in the character frame: for each
/// track and each `t`, `|q[t+1] - q[t]|` with `q[t]` the joint's position
/// in the character frame of `t` (`world_from_character[t]`), so that the
/// body's travel does not count, only how the joints move about it.
pub fn character_speeds_cm(tracks: &[Vec<Vec3>], world_from_character: &[Rigid]) -> Vec<f32> {
    let inv: Vec<Rigid> = world_from_character.iter().map(Rigid::inverse).collect();
    let mut out = Vec::new();
    for track in tracks {
        let n = track.len().min(inv.len());
        let local: Vec<Vec3> = (0..n).map(|t| inv[t].transform_point(track[t])).collect();
        out.extend(local.windows(2).map(|w| (w[1] - w[0]).length() * 100.0));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    #[test]
    fn a_jump_counts_only_near_a_contact_change() {
        // 10 frames; the left ankle jumps at frame 5 (accel at frames 5, 6
        // via element 4, 5), the left contact ends at frame 4.
        let mut acc = vec![0.5f32; 8];
        acc[4] = 10.0;
        acc[5] = 10.0;
        let still = vec![0.1f32; 8];
        let mut c = vec![true; 10];
        (4..10).for_each(|t| c[t] = false);
        let never = vec![true; 10];
        let j = jump_near_contact_changes([&acc, &still], [&c, &never]).unwrap();
        assert_eq!(j, 10.0);
        // The same jump far from the change (contact ends at frame 1): the
        // window is frames 1..=3, elements 0..=2.
        let mut early = vec![true; 10];
        (1..10).for_each(|t| early[t] = false);
        let j = jump_near_contact_changes([&acc, &still], [&early, &never]).unwrap();
        assert_eq!(j, 0.5);
        // No change at all.
        assert_eq!(
            jump_near_contact_changes([&acc, &still], [&never, &never]),
            None
        );
    }

    #[test]
    fn character_speeds_ignore_the_travel() {
        // A joint carried along with the character at 5 cm/frame, and one
        // that also swings 2 cm/frame forward relative to it.
        let frames: Vec<Rigid> = (0..4)
            .map(|t| Rigid::new(Quat::IDENTITY, Vec3::Z * 0.05 * t as f32))
            .collect();
        let carried: Vec<Vec3> = frames.iter().map(|f| f.translation + Vec3::Y).collect();
        let swinging: Vec<Vec3> = frames
            .iter()
            .enumerate()
            .map(|(t, f)| f.translation + Vec3::Z * 0.02 * t as f32)
            .collect();
        let s = character_speeds_cm(&[carried, swinging], &frames);
        assert_eq!(s.len(), 6);
        assert!(s[..3].iter().all(|v| v.abs() < 1e-4), "{s:?}");
        assert!(s[3..].iter().all(|v| (v - 2.0).abs() < 1e-3), "{s:?}");
    }
}
