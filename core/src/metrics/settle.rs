//! How soon a take synthesized from the standing pose settles into the
//! mocap's pace: a user's take starts from a stand, the mocap's is already
//! walking or running, so the first second shows how the character starts.

use glam::Vec3;

use super::series::horizontal;

/// Frames over which a travel speed is averaged (half a second at 30 fps).
pub const SETTLE_WINDOW_FRAMES: usize = 15;
/// A speed within this fraction of the mocap's counts as the same pace...
pub const SETTLE_TOLERANCE: f64 = 0.15;
/// ...or within this many cm/s, for slow takes.
pub const SETTLE_MIN_CM_PER_S: f64 = 10.0;

/// Horizontal speed (cm/s) of `origin` over the window starting at `t`.
fn window_speed(origin: &[Vec3], t: usize, fps: f32) -> f64 {
    let d = horizontal(origin[t + SETTLE_WINDOW_FRAMES] - origin[t]).length();
    (d * 100.0 * fps) as f64 / SETTLE_WINDOW_FRAMES as f64
}

/// Seconds from the first frame until the output's travel speed (the
/// character origin's, over a half-second window) is within
/// [`SETTLE_TOLERANCE`] (or [`SETTLE_MIN_CM_PER_S`]) of the mocap's over
/// the same window and stays there for a second. A take that never
/// settles counts its whole length; None for a take too short to tell.
pub fn start_settle_secs(output: &[Vec3], mocap: &[Vec3], fps: f32) -> Option<f64> {
    let n = output.len().min(mocap.len());
    let hold = fps.round() as usize;
    if n < SETTLE_WINDOW_FRAMES + hold + 1 {
        return None;
    }
    let last = n - SETTLE_WINDOW_FRAMES;
    let ok: Vec<bool> = (0..last)
        .map(|t| {
            let (o, m) = (window_speed(output, t, fps), window_speed(mocap, t, fps));
            (o - m).abs() <= (m * SETTLE_TOLERANCE).max(SETTLE_MIN_CM_PER_S)
        })
        .collect();
    let settled = (0..last.saturating_sub(hold)).find(|&t| ok[t..t + hold].iter().all(|&b| b));
    Some(settled.unwrap_or(n) as f64 / fps as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(speeds: impl Fn(usize) -> f32, n: usize) -> Vec<Vec3> {
        let mut at = Vec3::ZERO;
        (0..n)
            .map(|t| {
                let p = at;
                at += Vec3::Z * speeds(t);
                p
            })
            .collect()
    }

    #[test]
    fn the_same_pace_settles_at_once() {
        let m = path(|_| 0.04, 120);
        assert_eq!(start_settle_secs(&m, &m, 30.0), Some(0.0));
    }

    #[test]
    fn a_start_that_lags_settles_when_it_reaches_the_pace() {
        // The mocap runs 4 cm/frame (120 cm/s); the output stands for 30
        // frames, then runs at the same pace.
        let m = path(|_| 0.04, 150);
        let o = path(|t| if t < 30 { 0.0 } else { 0.04 }, 150);
        let s = start_settle_secs(&o, &m, 30.0).unwrap();
        // Within tolerance once the window has at most 15 % of still
        // frames: from frame 28 on (2 of 15), so a little under a second.
        assert!((0.8..=1.0).contains(&s), "{s}");
    }

    #[test]
    fn a_take_that_never_settles_counts_its_length() {
        let m = path(|_| 0.04, 90);
        let o = path(|_| 0.02, 90);
        assert_eq!(start_settle_secs(&o, &m, 30.0), Some(3.0));
        assert_eq!(start_settle_secs(&o[..40], &m[..40], 30.0), None);
    }
}
