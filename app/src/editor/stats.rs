//! Editor frame times: how long each egui frame took on the UI thread
//! (panels, commands, the viewport render when it re-rendered), the whole
//! frame's CPU time as eframe measures it (the UI plus tessellation and
//! painting, without the vsync wait), and the live synthesis step time
//! while recording. Logged every few seconds
//! with `FINGERWALK_STATS=1`.

use std::time::{Duration, Instant};

/// Seconds between two log lines.
const REPORT_EVERY_SECS: f64 = 2.0;

#[derive(Default)]
pub struct FrameStats {
    window_ms: Vec<f32>,
    /// Wall time between the starts of consecutive frames (what the
    /// animator sees: UI work plus painting plus waiting).
    interval_ms: Vec<f32>,
    last_frame: Option<Instant>,
    render_ms: Vec<f32>,
    /// eframe's CPU time of the previous frame (UI + paint, no vsync).
    cpu_ms: Vec<f32>,
    last_renders: u64,
    last_report: Option<f64>,
    mean_ms: Option<f32>,
    /// Every frame time since start (for the smoke run's summary).
    pub all_ms: Vec<f32>,
    /// Every frame interval since start.
    pub all_interval_ms: Vec<f32>,
    /// Every frame's CPU time (UI + paint) since start.
    pub all_cpu_ms: Vec<f32>,
    /// (mean, max) of the live synthesis steps of the last recording.
    pub live_step_ms: Option<(f32, f32)>,
    /// Every re-synthesis since start: how long until the viewport showed
    /// it (posing, foot lock and the scenes included).
    pub edits: Vec<EditShown>,
}

/// One re-synthesis as the animator saw it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EditShown {
    /// From the request to the first take shown for it.
    pub shown_ms: f32,
    /// The first take shown was a preview (exact past the edit, the rest
    /// following), not yet the whole take.
    pub preview: bool,
    /// From the request to the whole take shown.
    pub done_ms: Option<f32>,
}

impl FrameStats {
    /// A take for the request made at `asked` was shown (a preview, or the
    /// whole take).
    pub fn take_shown(&mut self, asked: Instant, preview: bool, first: bool) {
        let ms = asked.elapsed().as_secs_f32() * 1000.0;
        if first {
            self.edits.push(EditShown {
                shown_ms: ms,
                preview,
                done_ms: None,
            });
        }
        if !preview && let Some(e) = self.edits.last_mut() {
            e.done_ms = Some(ms);
        }
    }
}

impl FrameStats {
    /// One frame: its UI time, the previous frame's CPU time as eframe
    /// reports it, and the viewport's render count and last render time.
    pub fn record(
        &mut self,
        frame: Duration,
        previous_cpu_secs: Option<f32>,
        last_render_ms: Option<f32>,
        renders: u64,
    ) {
        let now = Instant::now();
        if let Some(cpu) = previous_cpu_secs {
            let ms = cpu * 1000.0;
            self.cpu_ms.push(ms);
            if self.all_cpu_ms.len() < 100_000 {
                self.all_cpu_ms.push(ms);
            }
        }
        if let Some(prev) = self.last_frame {
            let gap = now.duration_since(prev).as_secs_f32() * 1000.0;
            self.interval_ms.push(gap);
            if self.all_interval_ms.len() < 100_000 {
                self.all_interval_ms.push(gap);
            }
        }
        self.last_frame = Some(now);
        let ms = frame.as_secs_f32() * 1000.0;
        self.window_ms.push(ms);
        if self.all_ms.len() < 100_000 {
            self.all_ms.push(ms);
        }
        if renders != self.last_renders {
            self.last_renders = renders;
            if let Some(r) = last_render_ms {
                self.render_ms.push(r);
            }
        }
    }

    /// Mean frame time of the last reported window.
    pub fn mean_ms(&self) -> Option<f32> {
        self.mean_ms
    }

    /// A log line every couple of seconds.
    pub fn report_if_due(&mut self, now: f64) -> Option<String> {
        let last = *self.last_report.get_or_insert(now);
        if now - last < REPORT_EVERY_SECS || self.window_ms.is_empty() {
            return None;
        }
        self.last_report = Some(now);
        let line = format!(
            "editor stats: {} frames, ui {}, frame cpu (ui + paint) {}, frame interval {}, viewport render {}{}{}",
            self.window_ms.len(),
            summary(&self.window_ms),
            if self.cpu_ms.is_empty() {
                "n/a".to_owned()
            } else {
                summary(&self.cpu_ms)
            },
            if self.interval_ms.is_empty() {
                "n/a".to_owned()
            } else {
                summary(&self.interval_ms)
            },
            if self.render_ms.is_empty() {
                "none".to_owned()
            } else {
                summary(&self.render_ms)
            },
            self.live_step_ms
                .map(|(m, x)| format!(", live synth step mean {m:.2} ms max {x:.2} ms"))
                .unwrap_or_default(),
            self.edits
                .last()
                .map(|e| format!(
                    ", last edit shown in {:.0} ms{}",
                    e.shown_ms,
                    e.done_ms
                        .filter(|_| e.preview)
                        .map(|d| format!(" (preview; whole take {d:.0} ms)"))
                        .unwrap_or_default()
                ))
                .unwrap_or_default()
        );
        self.mean_ms = Some(mean(&self.window_ms));
        self.window_ms.clear();
        self.interval_ms.clear();
        self.render_ms.clear();
        self.cpu_ms.clear();
        Some(line)
    }
}

fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len().max(1) as f32
}

/// `mean X ms, p95 Y ms, max Z ms`.
pub fn summary(v: &[f32]) -> String {
    let mut s = v.to_vec();
    s.sort_by(f32::total_cmp);
    let p95 = s
        .get(((s.len() as f32 * 0.95) as usize).min(s.len().saturating_sub(1)))
        .copied()
        .unwrap_or(0.0);
    let max = s.last().copied().unwrap_or(0.0);
    format!("mean {:.2} ms, p95 {p95:.2} ms, max {max:.2} ms", mean(&s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_every_few_seconds() {
        let mut s = FrameStats::default();
        assert!(s.report_if_due(0.0).is_none());
        for i in 0..10 {
            s.record(Duration::from_millis(i), Some(0.004), Some(3.0), i);
        }
        assert!(s.report_if_due(1.0).is_none());
        let line = s.report_if_due(2.5).unwrap_or_default();
        assert!(line.contains("10 frames"), "{line}");
        assert!(
            line.contains("frame cpu (ui + paint) mean 4.00 ms"),
            "{line}"
        );
        assert!(s.mean_ms().is_some_and(|m| (m - 4.5).abs() < 0.01));
    }
}
