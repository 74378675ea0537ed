//! What the editor's status line shows about the phone: whether one is
//! connected, how many events arrive per second and how late they are.

use std::collections::VecDeque;

/// Latency samples kept for the percentiles (a few seconds of touch
/// messages at 120 Hz): bounded, so a long take keeps memory flat.
const LATENCY_SAMPLES: usize = 512;

/// A snapshot of the pad server's figures.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PadStats {
    /// A phone holds the pad now.
    pub connected: bool,
    /// Its address.
    pub peer: Option<String>,
    /// Phones that connected since the server started.
    pub connections: u64,
    /// Pad events handed out since the server started.
    pub events: u64,
    /// Pad events in the last second.
    pub events_per_sec: f32,
    /// Median and 95th percentile of the recent touch messages' latency:
    /// arrival on the host minus the phone's timestamp (on the host clock).
    pub latency_p50_ms: Option<f32>,
    pub latency_p95_ms: Option<f32>,
    /// The shortest recent ping round trip.
    pub rtt_ms: Option<f32>,
    /// Messages ignored as malformed (each was logged).
    pub ignored: u64,
    /// Connections refused or closed before they were served: no token,
    /// a foreign Host or Origin, no request in time, over a cap (logged
    /// at most once a second, with a count).
    pub refused: u64,
}

impl PadStats {
    /// One line for a status bar.
    pub fn summary(&self) -> String {
        if !self.connected {
            return format!(
                "phone pad: waiting for a phone ({} events so far)",
                self.events
            );
        }
        let ms = |v: Option<f32>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
        format!(
            "phone pad: {} connected, {:.0} events/s, latency {} ms (p95 {} ms), round trip {} ms",
            self.peer.as_deref().unwrap_or("phone"),
            self.events_per_sec,
            ms(self.latency_p50_ms),
            ms(self.latency_p95_ms),
            ms(self.rtt_ms),
        )
    }
}

/// The running figures behind [`PadStats`].
#[derive(Debug, Default)]
pub struct Counters {
    pub connected: bool,
    pub peer: Option<String>,
    pub connections: u64,
    pub events: u64,
    pub ignored: u64,
    pub refused: u64,
    pub rtt_secs: Option<f64>,
    /// Host times of the events of the last second.
    recent: VecDeque<f64>,
    latencies_ms: VecDeque<f32>,
}

impl Counters {
    pub fn event(&mut self, now_secs: f64) {
        self.events += 1;
        self.recent.push_back(now_secs);
        self.prune(now_secs);
    }

    pub fn latency(&mut self, secs: f64) {
        if self.latencies_ms.len() == LATENCY_SAMPLES {
            self.latencies_ms.pop_front();
        }
        self.latencies_ms.push_back((secs.max(0.0) * 1000.0) as f32);
    }

    fn prune(&mut self, now_secs: f64) {
        while self.recent.front().is_some_and(|&t| now_secs - t > 1.0) {
            self.recent.pop_front();
        }
    }

    pub fn snapshot(&mut self, now_secs: f64) -> PadStats {
        self.prune(now_secs);
        let mut sorted: Vec<f32> = self.latencies_ms.iter().copied().collect();
        sorted.sort_by(f32::total_cmp);
        PadStats {
            connected: self.connected,
            peer: self.peer.clone(),
            connections: self.connections,
            events: self.events,
            events_per_sec: self.recent.len() as f32,
            latency_p50_ms: percentile(&sorted, 0.5),
            latency_p95_ms: percentile(&sorted, 0.95),
            rtt_ms: self.rtt_secs.map(|s| (s * 1000.0) as f32),
            ignored: self.ignored,
            refused: self.refused,
        }
    }
}

/// The `q` quantile of sorted values (nearest rank).
pub fn percentile(sorted: &[f32], q: f32) -> Option<f32> {
    if sorted.is_empty() {
        return None;
    }
    let rank = ((q * sorted.len() as f32).ceil() as usize).clamp(1, sorted.len());
    Some(sorted[rank - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_and_percentiles() {
        let mut c = Counters::default();
        for i in 0..240 {
            c.event(i as f64 / 120.0);
        }
        for ms in 1..=100 {
            c.latency(f64::from(ms) / 1000.0);
        }
        let s = c.snapshot(2.0);
        assert_eq!(s.events, 240);
        assert!(
            (s.events_per_sec - 120.0).abs() <= 1.0,
            "{}",
            s.events_per_sec
        );
        assert_eq!(s.latency_p50_ms, Some(50.0));
        assert_eq!(s.latency_p95_ms, Some(95.0));
        assert_eq!(percentile(&[], 0.5), None);
    }
}
