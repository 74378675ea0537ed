//! Mapping the phone's clock onto the host's: the take is timed by the
//! phone's own touch timestamps (no network jitter in the steps), moved
//! onto the host clock by an offset measured with pings.
//!
//! The server sends a ping at host time `s`, the phone answers with its
//! clock `p`, the answer arrives at host time `r`. If the two legs take
//! equally long, `offset = (s + r) / 2 - p`, wrong by at most half the
//! round trip; so the sample with the shortest round trip among the
//! recent ones is the one used.

use std::collections::VecDeque;

/// Recent samples kept; the best of them gives the offset. Long enough to
/// ride out a few slow round trips, short enough to follow clock drift.
const SAMPLES: usize = 16;

#[derive(Clone, Copy, Debug)]
struct Sample {
    rtt_secs: f64,
    offset_secs: f64,
}

/// Offset estimate of one connection.
#[derive(Clone, Debug, Default)]
pub struct ClockSync {
    samples: VecDeque<Sample>,
    /// Before the first pong: the host time minus the phone time of the
    /// first event (the one-way trip counted as zero).
    provisional: Option<f64>,
}

impl ClockSync {
    /// A ping sent at host `sent_secs` was answered with phone time
    /// `phone_secs` and arrived at host `received_secs`.
    pub fn add(&mut self, sent_secs: f64, received_secs: f64, phone_secs: f64) {
        let rtt_secs = received_secs - sent_secs;
        if !(rtt_secs.is_finite() && rtt_secs >= 0.0 && phone_secs.is_finite()) {
            return;
        }
        if self.samples.len() == SAMPLES {
            self.samples.pop_front();
        }
        self.samples.push_back(Sample {
            rtt_secs,
            offset_secs: 0.5 * (sent_secs + received_secs) - phone_secs,
        });
    }

    fn best(&self) -> Option<Sample> {
        self.samples
            .iter()
            .copied()
            .min_by(|a, b| a.rtt_secs.total_cmp(&b.rtt_secs))
    }

    /// Host seconds minus phone seconds, if measured.
    pub fn offset_secs(&self) -> Option<f64> {
        self.best().map(|s| s.offset_secs)
    }

    /// The shortest recent round trip.
    pub fn best_rtt_secs(&self) -> Option<f64> {
        self.best().map(|s| s.rtt_secs)
    }

    /// The host time of a phone timestamp that arrived at host
    /// `received_secs`.
    pub fn host_time(&mut self, phone_secs: f64, received_secs: f64) -> f64 {
        let offset = match self.offset_secs() {
            Some(o) => o,
            None => *self.provisional.get_or_insert(received_secs - phone_secs),
        };
        phone_secs + offset
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shortest_round_trip_wins() {
        let mut c = ClockSync::default();
        // Phone clock = host clock - 100 s.
        c.add(10.0, 10.2, -89.95); // slow and lopsided: offset 100.05
        c.add(11.0, 11.002, -88.999); // fast: offset 100.0
        assert!((c.offset_secs().expect("offset") - 100.0).abs() < 1e-9);
        assert!((c.host_time(-88.0, 12.01) - 12.0).abs() < 1e-9);
        assert!((c.best_rtt_secs().expect("rtt") - 0.002).abs() < 1e-9);
    }

    #[test]
    fn before_any_pong_the_first_arrival_sets_the_offset() {
        let mut c = ClockSync::default();
        assert!((c.host_time(5.0, 105.0) - 105.0).abs() < 1e-9);
        // Later events keep the phone's spacing.
        assert!((c.host_time(5.5, 105.9) - 105.5).abs() < 1e-9);
    }
}
