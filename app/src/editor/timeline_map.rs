//! The timeline's time <-> pixel mapping, kept pure (no egui) so that it is
//! unit-tested without a UI, as rerun does for its time panel.
//!
//! | quantity     | unit                        | direction            |
//! | ------------ | --------------------------- | -------------------- |
//! | `time_secs`  | seconds of the take         | later = right        |
//! | `x_px`       | screen points (egui units)  | left edge = `left_px`|

/// The part of the take the timeline shows: the time at the left edge and
/// the zoom. This is what persists between frames; the screen placement
/// ([`TimelineMap::left_px`], [`TimelineMap::width_px`]) comes from the
/// layout every frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimelineView {
    pub start_secs: f32,
    pub px_per_sec: f32,
}

impl Default for TimelineView {
    fn default() -> Self {
        Self {
            start_secs: 0.0,
            px_per_sec: 80.0,
        }
    }
}

/// Zoom limits: 2 px per second shows an hour in 7200 px; 4000 px per
/// second spreads one 30 fps frame over 133 px.
pub const MIN_PX_PER_SEC: f32 = 2.0;
pub const MAX_PX_PER_SEC: f32 = 4000.0;

/// A [`TimelineView`] placed on the screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimelineMap {
    pub view: TimelineView,
    /// Screen x of the left edge of the track area.
    pub left_px: f32,
    /// Width of the track area.
    pub width_px: f32,
}

impl TimelineMap {
    pub fn new(view: TimelineView, left_px: f32, width_px: f32) -> Self {
        Self {
            view: sanitize(view),
            left_px,
            width_px: width_px.max(1.0),
        }
    }

    /// The view that shows the whole take (`duration_secs`) with a small
    /// margin on each side.
    pub fn fit(duration_secs: f32, left_px: f32, width_px: f32) -> Self {
        let width_px = width_px.max(1.0);
        let duration = if duration_secs.is_finite() && duration_secs > 0.0 {
            duration_secs
        } else {
            1.0
        };
        let margin_secs = duration * 0.02;
        let px_per_sec = width_px / (duration + 2.0 * margin_secs);
        Self::new(
            TimelineView {
                start_secs: -margin_secs,
                px_per_sec,
            },
            left_px,
            width_px,
        )
    }

    pub fn x_from_time(&self, time_secs: f32) -> f32 {
        self.left_px + (time_secs - self.view.start_secs) * self.view.px_per_sec
    }

    pub fn time_from_x(&self, x_px: f32) -> f32 {
        self.view.start_secs + (x_px - self.left_px) / self.view.px_per_sec
    }

    /// How many seconds a horizontal drag of `dx_px` points spans.
    pub fn secs_from_px(&self, dx_px: f32) -> f32 {
        dx_px / self.view.px_per_sec
    }

    /// Time at the right edge of the track area.
    pub fn end_secs(&self) -> f32 {
        self.time_from_x(self.left_px + self.width_px)
    }

    /// Zooms by `factor` (> 1 magnifies) keeping the time under `anchor_x_px`
    /// where it is on the screen, so the wheel zooms about the cursor.
    pub fn zoom_about(&mut self, factor: f32, anchor_x_px: f32) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let anchor_secs = self.time_from_x(anchor_x_px);
        let pps = (self.view.px_per_sec * factor).clamp(MIN_PX_PER_SEC, MAX_PX_PER_SEC);
        self.view.px_per_sec = pps;
        self.view.start_secs = anchor_secs - (anchor_x_px - self.left_px) / pps;
    }

    /// Moves the content right by `dx_px` points (so earlier times come
    /// into view), like dragging the paper.
    pub fn pan_px(&mut self, dx_px: f32) {
        if dx_px.is_finite() {
            self.view.start_secs -= dx_px / self.view.px_per_sec;
        }
    }

    /// Keeps some of the take on screen: the left edge stays within
    /// `[-visible/2, duration - visible/2]`.
    pub fn clamp_to(&mut self, duration_secs: f32) {
        let visible = self.width_px / self.view.px_per_sec;
        let lo = -visible * 0.5;
        let hi = (duration_secs - visible * 0.5).max(lo);
        self.view.start_secs = self.view.start_secs.clamp(lo, hi);
    }

    /// A "nice" tick spacing (1, 2 or 5 times a power of ten seconds) at
    /// least `min_px` points apart.
    pub fn tick_step_secs(&self, min_px: f32) -> f32 {
        let raw = (min_px / self.view.px_per_sec).max(1e-4);
        let pow = 10f32.powf(raw.log10().floor());
        for m in [1.0, 2.0, 5.0, 10.0] {
            if m * pow >= raw {
                return m * pow;
            }
        }
        10.0 * pow
    }

    /// The ticks (times) visible on screen at `step_secs` spacing.
    pub fn ticks(&self, step_secs: f32) -> impl Iterator<Item = f32> + use<> {
        let first = (self.view.start_secs / step_secs).ceil() as i64;
        let last = (self.end_secs() / step_secs).floor() as i64;
        (first..=last.max(first - 1)).map(move |i| i as f32 * step_secs)
    }
}

fn sanitize(mut view: TimelineView) -> TimelineView {
    if !(view.px_per_sec.is_finite() && view.px_per_sec > 0.0) {
        view.px_per_sec = TimelineView::default().px_per_sec;
    }
    view.px_per_sec = view.px_per_sec.clamp(MIN_PX_PER_SEC, MAX_PX_PER_SEC);
    if !view.start_secs.is_finite() {
        view.start_secs = 0.0;
    }
    view
}

/// `time_secs` rounded to the nearest frame at `fps` (timeline drags snap
/// to frames, so contacts start where the network inputs sample them).
pub fn snap_to_frame(time_secs: f32, fps: f32) -> f32 {
    if fps > 0.0 && fps.is_finite() {
        (time_secs * fps).round() / fps
    } else {
        time_secs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> TimelineMap {
        TimelineMap::new(
            TimelineView {
                start_secs: 1.0,
                px_per_sec: 100.0,
            },
            50.0,
            800.0,
        )
    }

    #[test]
    fn time_and_x_round_trip() {
        let m = map();
        assert_eq!(m.x_from_time(1.0), 50.0);
        assert_eq!(m.x_from_time(2.5), 200.0);
        for t in [-3.0, 0.0, 1.0, 4.25, 9.0] {
            assert!((m.time_from_x(m.x_from_time(t)) - t).abs() < 1e-5);
        }
        assert!((m.end_secs() - 9.0).abs() < 1e-5);
        assert!((m.secs_from_px(25.0) - 0.25).abs() < 1e-6);
    }

    #[test]
    fn zoom_keeps_the_anchor_fixed() {
        let mut m = map();
        let anchor = 370.0;
        let t = m.time_from_x(anchor);
        m.zoom_about(2.0, anchor);
        assert_eq!(m.view.px_per_sec, 200.0);
        assert!((m.x_from_time(t) - anchor).abs() < 1e-3);
        m.zoom_about(0.25, anchor);
        assert!((m.x_from_time(t) - anchor).abs() < 1e-3);
        // Limits and nonsense factors.
        m.zoom_about(1e9, anchor);
        assert_eq!(m.view.px_per_sec, MAX_PX_PER_SEC);
        m.zoom_about(f32::NAN, anchor);
        assert_eq!(m.view.px_per_sec, MAX_PX_PER_SEC);
        m.zoom_about(1e-9, anchor);
        assert_eq!(m.view.px_per_sec, MIN_PX_PER_SEC);
    }

    #[test]
    fn pan_moves_content_with_the_pointer() {
        let mut m = map();
        m.pan_px(100.0);
        // What was at x = 50 is now at x = 150.
        assert!((m.x_from_time(1.0) - 150.0).abs() < 1e-4);
        assert!((m.view.start_secs - 0.0).abs() < 1e-6);
    }

    #[test]
    fn fit_shows_the_whole_take() {
        let m = TimelineMap::fit(10.0, 0.0, 1000.0);
        assert!(m.x_from_time(0.0) > 0.0);
        assert!(m.x_from_time(10.0) < 1000.0);
        assert!(m.x_from_time(10.0) > 950.0);
        // A degenerate duration still gives a usable map.
        let d = TimelineMap::fit(f32::NAN, 0.0, 0.0);
        assert!(d.view.px_per_sec.is_finite() && d.view.px_per_sec > 0.0);
    }

    #[test]
    fn clamp_keeps_the_take_on_screen() {
        let mut m = map();
        m.view.start_secs = 500.0;
        m.clamp_to(10.0);
        assert!(m.view.start_secs <= 10.0 && m.x_from_time(10.0) >= m.left_px);
        m.view.start_secs = -500.0;
        m.clamp_to(10.0);
        assert!(m.x_from_time(0.0) <= m.left_px + m.width_px);
    }

    #[test]
    fn ticks_are_nice_and_visible() {
        let m = map();
        let step = m.tick_step_secs(60.0);
        assert_eq!(step, 1.0);
        let ticks: Vec<f32> = m.ticks(step).collect();
        assert_eq!(ticks.first().copied(), Some(1.0));
        assert_eq!(ticks.last().copied(), Some(9.0));
        let fine = TimelineMap::new(
            TimelineView {
                start_secs: 0.0,
                px_per_sec: 1000.0,
            },
            0.0,
            100.0,
        );
        assert!((fine.tick_step_secs(45.0) - 0.05).abs() < 1e-6);
    }

    #[test]
    fn snapping_rounds_to_frames() {
        assert!((snap_to_frame(0.51, 30.0) - 15.0 / 30.0).abs() < 1e-6);
        assert_eq!(snap_to_frame(0.51, 0.0), 0.51);
    }

    #[test]
    fn bad_views_are_repaired() {
        let m = TimelineMap::new(
            TimelineView {
                start_secs: f32::INFINITY,
                px_per_sec: -3.0,
            },
            0.0,
            100.0,
        );
        assert_eq!(m.view.start_secs, 0.0);
        assert!(m.view.px_per_sec > 0.0);
    }
}
