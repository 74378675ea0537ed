//! Playback of the take as a plain struct advanced by `update(dt)` (as
//! bevy_animation does), so it is tested without a UI.

/// Where the playhead is and whether it moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playback {
    pub time_secs: f32,
    pub playing: bool,
    pub looping: bool,
}

impl Default for Playback {
    fn default() -> Self {
        Self {
            time_secs: 0.0,
            playing: false,
            looping: true,
        }
    }
}

impl Playback {
    /// Advances by `dt_secs` of wall time when playing. At the end of the
    /// take it wraps to the start when looping, or stops on the last frame.
    pub fn update(&mut self, dt_secs: f32, duration_secs: f32) {
        if !self.playing || !dt_secs.is_finite() || dt_secs <= 0.0 {
            return;
        }
        let d = duration_secs.max(0.0);
        if d <= 0.0 {
            self.time_secs = 0.0;
            self.playing = false;
            return;
        }
        let t = self.time_secs + dt_secs;
        if t > d {
            if self.looping {
                self.time_secs = t.rem_euclid(d);
            } else {
                self.time_secs = d;
                self.playing = false;
            }
        } else {
            self.time_secs = t;
        }
    }

    /// Moves the playhead to `time_secs`, clamped to the take.
    pub fn seek(&mut self, time_secs: f32, duration_secs: f32) {
        if time_secs.is_finite() {
            self.time_secs = time_secs.clamp(0.0, duration_secs.max(0.0));
        }
    }

    /// Pauses and moves by `frames` frames (negative = back), clamped.
    pub fn step_frames(&mut self, frames: i64, fps: f32, duration_secs: f32) {
        self.playing = false;
        let current = self.frame(fps) as i64;
        let last = (duration_secs.max(0.0) * fps).floor() as i64;
        let target = (current + frames).clamp(0, last.max(0));
        self.time_secs = target as f32 / fps;
    }

    /// Play/pause; playing from the end of a non-looping take restarts it.
    pub fn toggle(&mut self, duration_secs: f32) {
        if !self.playing && !self.looping && self.time_secs >= duration_secs {
            self.time_secs = 0.0;
        }
        self.playing = !self.playing;
    }

    /// Advances by `dt_secs` inside a loop region `start_secs..end_secs`
    /// (the walk-cycle preview): the playhead is first brought into the
    /// region, and wraps from its end to its start however `looping` is
    /// set. Returns how many times it wrapped (the repeats played).
    pub fn update_in_region(&mut self, dt_secs: f32, start_secs: f32, end_secs: f32) -> usize {
        let len = end_secs - start_secs;
        if !(len.is_finite() && len > 0.0) {
            return 0;
        }
        if !(start_secs..end_secs).contains(&self.time_secs) {
            self.time_secs = start_secs;
        }
        if !self.playing || !dt_secs.is_finite() || dt_secs <= 0.0 {
            return 0;
        }
        let into = self.time_secs - start_secs + dt_secs;
        let wraps = (into / len).floor().max(0.0) as usize;
        self.time_secs = start_secs + into.rem_euclid(len);
        wraps
    }

    /// The frame shown: the nearest frame to the playhead.
    pub fn frame(&self, fps: f32) -> usize {
        (self.time_secs * fps).round().max(0.0) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paused_does_not_move() {
        let mut p = Playback::default();
        p.update(0.5, 10.0);
        assert_eq!(p.time_secs, 0.0);
    }

    #[test]
    fn loops_or_stops_at_the_end() {
        let mut p = Playback {
            time_secs: 9.5,
            playing: true,
            looping: true,
        };
        p.update(1.0, 10.0);
        assert!((p.time_secs - 0.5).abs() < 1e-5 && p.playing);
        p.looping = false;
        p.time_secs = 9.5;
        p.update(1.0, 10.0);
        assert_eq!(p.time_secs, 10.0);
        assert!(!p.playing);
        p.toggle(10.0);
        assert_eq!(p.time_secs, 0.0);
        assert!(p.playing);
    }

    #[test]
    fn steps_and_seeks_are_clamped() {
        let mut p = Playback {
            playing: true,
            ..Default::default()
        };
        p.step_frames(3, 30.0, 1.0);
        assert!(!p.playing);
        assert_eq!(p.frame(30.0), 3);
        p.step_frames(-10, 30.0, 1.0);
        assert_eq!(p.frame(30.0), 0);
        p.step_frames(1000, 30.0, 1.0);
        assert_eq!(p.frame(30.0), 30);
        p.seek(-4.0, 1.0);
        assert_eq!(p.time_secs, 0.0);
        p.seek(f32::NAN, 1.0);
        assert_eq!(p.time_secs, 0.0);
        p.seek(7.0, 1.0);
        assert_eq!(p.time_secs, 1.0);
    }

    #[test]
    fn a_region_repeats_and_counts_its_wraps() {
        let mut p = Playback {
            time_secs: 0.0,
            playing: true,
            looping: false,
        };
        // Outside the region: it starts at the region's start.
        assert_eq!(p.update_in_region(0.25, 2.0, 3.0), 0);
        assert!((p.time_secs - 2.25).abs() < 1e-5);
        assert_eq!(p.update_in_region(1.0, 2.0, 3.0), 1);
        assert!((p.time_secs - 2.25).abs() < 1e-5);
        assert_eq!(p.update_in_region(2.8, 2.0, 3.0), 3);
        assert!((2.0..3.0).contains(&p.time_secs));
        assert_eq!(p.update_in_region(1.0, 2.0, 2.0), 0, "an empty region");
    }

    #[test]
    fn bad_dt_and_empty_takes_are_harmless() {
        let mut p = Playback {
            playing: true,
            ..Default::default()
        };
        p.update(f32::NAN, 5.0);
        p.update(-1.0, 5.0);
        assert_eq!(p.time_secs, 0.0);
        p.update(1.0, 0.0);
        assert!(!p.playing);
    }
}
