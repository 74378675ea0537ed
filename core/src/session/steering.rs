//! The steering curve: the target facing the third finger sets, as keys
//! over time.

use serde::{Deserialize, Serialize};

/// How the curve goes from one key to the next. Each key carries the
/// interpolation of the segment that starts at it, so a curve can mix held
/// straight stretches with smooth turns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Straight line to the next key: a constant turn rate in between.
    Linear,
    /// Monotone cubic (PCHIP, Fritsch–Carlson): smooth like Catmull-Rom,
    /// but it never overshoots the keys, so a turn that stops at 90° does
    /// not swing to 95° and back, which the pose net would copy.
    #[default]
    Smooth,
}

/// One steering key: the target facing `yaw_rad` (world yaw about +Y,
/// radians, positive turns left, i.e. counter-clockwise seen from above)
/// at `time_secs`. Yaw is unwrapped: two full left turns end at 4π, so
/// interpolation never takes the short way round by mistake.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringKey {
    pub time_secs: f32,
    pub yaw_rad: f32,
    pub interpolation: Interpolation,
}

impl SteeringKey {
    pub fn new(time_secs: f32, yaw_rad: f32, interpolation: Interpolation) -> Self {
        Self {
            time_secs,
            yaw_rad,
            interpolation,
        }
    }
}

/// Keys in strictly increasing time order (an invariant of
/// [`super::Session`]; the curve is only built and changed there).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SteeringCurve {
    keys: Vec<SteeringKey>,
}

impl SteeringCurve {
    pub(crate) fn from_keys_unchecked(keys: Vec<SteeringKey>) -> Self {
        Self { keys }
    }

    pub(crate) fn into_keys(self) -> Vec<SteeringKey> {
        self.keys
    }

    pub(crate) fn keys_mut(&mut self) -> &mut Vec<SteeringKey> {
        &mut self.keys
    }

    pub fn keys(&self) -> &[SteeringKey] {
        &self.keys
    }

    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// Target facing at `t`: 0 with no keys, held before the first and after
    /// the last key.
    pub fn facing_at(&self, t: f32) -> f32 {
        facing_at_keys(&self.keys, t)
    }
}

/// [`SteeringCurve::facing_at`] on a plain key slice (sorted by time), for
/// code that builds keys before it has a session (the generator).
pub fn facing_at_keys(keys: &[SteeringKey], t: f32) -> f32 {
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return 0.0;
    };
    if t.is_nan() || t <= first.time_secs {
        return first.yaw_rad;
    }
    if t >= last.time_secs {
        return last.yaw_rad;
    }
    // keys[i] is the last key at or before t; i + 1 exists since t < last.
    let i = keys.partition_point(|k| k.time_secs <= t) - 1;
    let (a, b) = (keys[i], keys[i + 1]);
    let h = b.time_secs - a.time_secs;
    let s = (t - a.time_secs) / h;
    match a.interpolation {
        Interpolation::Linear => a.yaw_rad + (b.yaw_rad - a.yaw_rad) * s,
        Interpolation::Smooth => {
            let m0 = pchip_tangent(keys, i);
            let m1 = pchip_tangent(keys, i + 1);
            let (s2, s3) = (s * s, s * s * s);
            let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
            let h10 = s3 - 2.0 * s2 + s;
            let h01 = -2.0 * s3 + 3.0 * s2;
            let h11 = s3 - s2;
            h00 * a.yaw_rad + h10 * h * m0 + h01 * b.yaw_rad + h11 * h * m1
        }
    }
}

/// Fewer keys for the same curve: drops every key whose removal keeps the
/// curve within `tolerance_rad` of the original at every `step_secs` (a
/// frame) and at every original key. A held steering key or a slow swipe
/// records a key every few frames; this leaves the few a user would set
/// by hand, on the same smooth curve. The first and last keys stay.
pub fn thin_keys(keys: &[SteeringKey], tolerance_rad: f32, step_secs: f32) -> Vec<SteeringKey> {
    let mut out = keys.to_vec();
    if out.len() < 3 || step_secs.is_nan() || step_secs <= 0.0 {
        return out;
    }
    let mut j = 1;
    while j + 1 < out.len() {
        let mut without = out.clone();
        without.remove(j);
        // A key shapes the segments up to two keys either side (PCHIP
        // tangents use the neighbours): check that span.
        let from = out[j.saturating_sub(2)].time_secs;
        let to = out[(j + 2).min(out.len() - 1)].time_secs;
        let mut times: Vec<f32> = keys
            .iter()
            .map(|k| k.time_secs)
            .filter(|t| (from..=to).contains(t))
            .collect();
        let mut t = from;
        while t < to {
            times.push(t);
            t += step_secs;
        }
        let fits = times.iter().all(|&t| {
            (facing_at_keys(&without, t) - facing_at_keys(keys, t)).abs() <= tolerance_rad
        });
        if fits {
            out = without;
        } else {
            j += 1;
        }
    }
    out
}

/// Slope of the segment from key `i` to key `i + 1`.
fn secant(keys: &[SteeringKey], i: usize) -> f32 {
    let (a, b) = (keys[i], keys[i + 1]);
    (b.yaw_rad - a.yaw_rad) / (b.time_secs - a.time_secs)
}

/// The PCHIP tangent at key `i` (the weighted harmonic mean of the two
/// secants, zero at a local extremum), which keeps each segment monotone.
fn pchip_tangent(keys: &[SteeringKey], i: usize) -> f32 {
    let n = keys.len();
    if n < 2 {
        return 0.0;
    }
    if i == 0 {
        return secant(keys, 0);
    }
    if i == n - 1 {
        return secant(keys, n - 2);
    }
    let (d0, d1) = (secant(keys, i - 1), secant(keys, i));
    if d0 * d1 <= 0.0 {
        return 0.0;
    }
    let h0 = keys[i].time_secs - keys[i - 1].time_secs;
    let h1 = keys[i + 1].time_secs - keys[i].time_secs;
    let w1 = 2.0 * h1 + h0;
    let w2 = h1 + 2.0 * h0;
    (w1 + w2) / (w1 / d0 + w2 / d1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_curve_within_the_tolerance() {
        // A key every 3 frames of a smooth 60 degree turn over 2 s.
        let keys: Vec<SteeringKey> = (0..=20)
            .map(|i| {
                let t = i as f32 * 0.1;
                let u = t / 2.0;
                let yaw = (std::f32::consts::PI / 3.0) * (3.0 * u * u - 2.0 * u * u * u);
                SteeringKey::new(t, yaw, Interpolation::Smooth)
            })
            .collect();
        let tol = 0.5f32.to_radians();
        let thin = thin_keys(&keys, tol, 1.0 / 30.0);
        assert!(
            thin.len() <= 6,
            "{} keys left of {}",
            thin.len(),
            keys.len()
        );
        assert_eq!(thin.first(), keys.first());
        assert_eq!(thin.last(), keys.last());
        for i in 0..=200 {
            let t = i as f32 * 0.01;
            let d = (facing_at_keys(&thin, t) - facing_at_keys(&keys, t)).abs();
            assert!(d <= tol + 1e-4, "{d} rad off at {t} s");
        }
        // A sharp corner keeps its keys.
        let corner = [
            SteeringKey::new(0.0, 0.0, Interpolation::Linear),
            SteeringKey::new(1.0, 0.0, Interpolation::Linear),
            SteeringKey::new(1.1, 1.0, Interpolation::Linear),
        ];
        assert_eq!(thin_keys(&corner, tol, 1.0 / 30.0).len(), 3);
    }
}
