//! How well the character stands where the input says stand (both feet in
//! contact for at least [`MIN_STAND_SECS`]): the hips should not travel,
//! the feet should not move, and the hands should hang below the chest
//! rather than be held up.

use glam::Vec3;

use super::series::{Mean, horizontal};
#[cfg(test)]
use crate::features::InputFrame;

/// The tracks the standing measures read (world metres, one per frame).
pub struct StandingTracks<'a> {
    pub hips: &'a [Vec3],
    pub chest: &'a [Vec3],
    pub ankles: [&'a [Vec3]; 2],
    pub hands: [&'a [Vec3]; 2],
}

/// Pooled standing measures of one motion (or many).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Standing {
    /// Horizontal hips speed (cm/s) between consecutive standing frames.
    pub hips_speed_cm_per_s: Mean,
    /// Horizontal ankle motion (cm/frame) between consecutive standing
    /// frames, both ankles.
    pub feet_move_cm_per_frame: Mean,
    /// 1 for a standing frame with both hands below the chest, else 0.
    pub hands_below_chest: Mean,
}

impl Standing {
    pub fn add(&mut self, o: &Standing) {
        self.hips_speed_cm_per_s.add(&o.hips_speed_cm_per_s);
        self.feet_move_cm_per_frame.add(&o.feet_move_cm_per_frame);
        self.hands_below_chest.add(&o.hands_below_chest);
    }

    /// Number of standing frames seen.
    pub fn frames(&self) -> usize {
        self.hands_below_chest.n as usize
    }
}

pub use crate::session::pauses::{MIN_STAND_SECS, stands};

pub fn standing(tracks: &StandingTracks<'_>, stand: &[bool], fps: f32) -> Standing {
    let mut s = Standing::default();
    let n = stand
        .len()
        .min(tracks.hips.len())
        .min(tracks.chest.len())
        .min(tracks.ankles.iter().map(|a| a.len()).min().unwrap_or(0))
        .min(tracks.hands.iter().map(|a| a.len()).min().unwrap_or(0));
    for t in 0..n {
        if !stand[t] {
            continue;
        }
        let chest = tracks.chest[t].y;
        let below = tracks.hands.iter().all(|h| h[t].y < chest);
        s.hands_below_chest.push(if below { 1.0 } else { 0.0 });
        if t + 1 < n && stand[t + 1] {
            let d = horizontal(tracks.hips[t + 1] - tracks.hips[t]).length();
            s.hips_speed_cm_per_s.push(d as f64 * 100.0 * fps as f64);
            for a in tracks.ankles {
                let d = horizontal(a[t + 1] - a[t]).length();
                s.feet_move_cm_per_frame.push(d as f64 * 100.0);
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(both: bool) -> InputFrame {
        InputFrame {
            contact: [true, both],
            ..Default::default()
        }
    }

    #[test]
    fn still_standing_is_zero_and_drift_is_measured() {
        let n = 10;
        let still = vec![Vec3::Y; n];
        let chest = vec![Vec3::Y * 1.3; n];
        let low = vec![Vec3::Y * 0.8; n];
        let ankle = vec![Vec3::ZERO; n];
        let stand = vec![true; n];
        let t = StandingTracks {
            hips: &still,
            chest: &chest,
            ankles: [&ankle, &ankle],
            hands: [&low, &low],
        };
        let s = standing(&t, &stand, 30.0);
        assert_eq!(s.hips_speed_cm_per_s.value(), Some(0.0));
        assert_eq!(s.feet_move_cm_per_frame.value(), Some(0.0));
        assert_eq!(s.hands_below_chest.value(), Some(1.0));
        assert_eq!(s.frames(), n);
        // Hips drifting 1 cm/frame sideways (and bobbing, which does not
        // count) at 30 fps: 30 cm/s; one foot sliding 0.5 cm/frame: 0.25 on
        // average; the left hand raised above the chest half of the time.
        let drifting: Vec<Vec3> = (0..n)
            .map(|t| Vec3::new(0.01 * t as f32, 1.0 + 0.01 * (t % 2) as f32, 0.0))
            .collect();
        let sliding: Vec<Vec3> = (0..n).map(|t| Vec3::Z * 0.005 * t as f32).collect();
        let raised: Vec<Vec3> = (0..n)
            .map(|t| Vec3::Y * if t % 2 == 0 { 1.5 } else { 0.8 })
            .collect();
        let t = StandingTracks {
            hips: &drifting,
            chest: &chest,
            ankles: [&sliding, &ankle],
            hands: [&raised, &low],
        };
        let s = standing(&t, &stand, 30.0);
        assert!((s.hips_speed_cm_per_s.value().unwrap() - 30.0).abs() < 1e-3);
        assert!((s.feet_move_cm_per_frame.value().unwrap() - 0.25).abs() < 1e-4);
        assert_eq!(s.hands_below_chest.value(), Some(0.5));
    }

    #[test]
    fn only_frames_with_both_feet_down_count() {
        // At 10 fps a stand is 5 frames or more: frames 0..5 stand, the
        // double support at 8..10 is too short.
        let inputs: Vec<InputFrame> = (0..12).map(|t| input(t < 5 || t == 8 || t == 9)).collect();
        let stand = stands(&inputs, 10.0);
        assert_eq!(stand.iter().filter(|&&s| s).count(), 5);
        assert!(stand[..5].iter().all(|&s| s));
        let inputs: Vec<InputFrame> = (0..12).map(|t| input(t < 4)).collect();
        assert!(stands(&inputs, 10.0).iter().all(|&s| !s));
        let n = 12;
        let stand = stands(&(0..n).map(|t| input(t < 5)).collect::<Vec<_>>(), 10.0);
        // The hips run off once the standing ends: not counted.
        let hips: Vec<Vec3> = (0..n)
            .map(|t| Vec3::X * if t < 5 { 0.0 } else { t as f32 })
            .collect();
        let zero = vec![Vec3::ZERO; n];
        let t = StandingTracks {
            hips: &hips,
            chest: &hips,
            ankles: [&zero, &zero],
            hands: [&zero, &zero],
        };
        let s = standing(&t, &stand, 10.0);
        assert_eq!(s.frames(), 5);
        assert_eq!(s.hips_speed_cm_per_s.n, 4.0);
        assert_eq!(s.hips_speed_cm_per_s.value(), Some(0.0));
        // No standing frame at all: nothing to report.
        let s = standing(&t, &[false; 12], 10.0);
        assert_eq!(s.hips_speed_cm_per_s.value(), None);
        assert_eq!(s.hands_below_chest.value(), None);
    }
}
