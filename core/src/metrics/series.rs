//! Per-frame series of joint positions and the small statistics the
//! measures share: second differences, percentiles, horizontal parts.

use glam::Vec3;

use crate::Motion;

/// World positions of each of `joints` at every frame: `out[i][frame]`.
pub fn world_tracks(motion: &Motion, joints: &[usize]) -> Vec<Vec<Vec3>> {
    let mut out = vec![Vec::with_capacity(motion.frame_count()); joints.len()];
    let mut world = Vec::new();
    for f in 0..motion.frame_count() {
        motion.world_transforms(f, &mut world);
        for (track, &j) in out.iter_mut().zip(joints) {
            track.push(world[j].translation);
        }
    }
    out
}

/// Acceleration magnitude `|p[t+1] - 2 p[t] + p[t-1]|` in cm/frame^2 at
/// every inner frame: element `i` is frame `i + 1`.
pub fn accel_cm_per_frame2(track: &[Vec3]) -> Vec<f32> {
    track
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).length() * 100.0)
        .collect()
}

/// The `q`-quantile (0..=1) of `values`, linearly interpolated between the
/// order statistics; None when there are no values.
pub fn quantile(values: &[f32], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f32::total_cmp);
    let pos = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    let frac = pos - lo as f64;
    Some(v[lo] as f64 * (1.0 - frac) + v[hi] as f64 * frac)
}

/// The ground-plane part of a vector (Y up).
pub fn horizontal(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

/// A pooled mean: sums and counts add across clips.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mean {
    pub sum: f64,
    pub n: f64,
}

impl Mean {
    pub fn push(&mut self, v: f64) {
        self.sum += v;
        self.n += 1.0;
    }

    pub fn add(&mut self, o: &Mean) {
        self.sum += o.sum;
        self.n += o.n;
    }

    /// None when nothing was pushed.
    pub fn value(&self) -> Option<f64> {
        (self.n > 0.0).then(|| self.sum / self.n)
    }
}

/// A pooled standard deviation (population), from sums of values and
/// squares.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spread {
    pub sum: f64,
    pub sum_sq: f64,
    pub n: f64,
}

impl Spread {
    pub fn push(&mut self, v: f64) {
        self.sum += v;
        self.sum_sq += v * v;
        self.n += 1.0;
    }

    pub fn add(&mut self, o: &Spread) {
        self.sum += o.sum;
        self.sum_sq += o.sum_sq;
        self.n += o.n;
    }

    pub fn std(&self) -> Option<f64> {
        (self.n > 0.0).then(|| {
            let mean = self.sum / self.n;
            (self.sum_sq / self.n - mean * mean).max(0.0).sqrt()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acceleration_of_a_jump_and_of_steady_motion() {
        // Steady 3 cm/frame: no acceleration.
        let steady: Vec<Vec3> = (0..5).map(|i| Vec3::X * 0.03 * i as f32).collect();
        assert!(accel_cm_per_frame2(&steady).iter().all(|a| a.abs() < 1e-4));
        // Still, then 10 cm in one frame, then still: +10 then -10.
        let jump = [Vec3::ZERO, Vec3::ZERO, Vec3::Y * 0.1, Vec3::Y * 0.1];
        let a = accel_cm_per_frame2(&jump);
        assert_eq!(a.len(), 2);
        assert!(
            (a[0] - 10.0).abs() < 1e-4 && (a[1] - 10.0).abs() < 1e-4,
            "{a:?}"
        );
        assert!(accel_cm_per_frame2(&jump[..2]).is_empty());
    }

    #[test]
    fn quantiles_interpolate() {
        let v: Vec<f32> = (0..=100).rev().map(|i| i as f32).collect();
        assert_eq!(quantile(&v, 0.99), Some(99.0));
        assert_eq!(quantile(&v, 0.0), Some(0.0));
        assert_eq!(quantile(&[1.0, 2.0], 0.5), Some(1.5));
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn pooled_mean_and_spread() {
        let (mut a, mut b) = (Spread::default(), Spread::default());
        [1.0, 3.0].iter().for_each(|&v| a.push(v));
        [1.0, 3.0].iter().for_each(|&v| b.push(v));
        a.add(&b);
        assert!((a.std().unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(Spread::default().std(), None);
        let mut m = Mean::default();
        m.push(2.0);
        m.push(4.0);
        assert_eq!(m.value(), Some(3.0));
        assert_eq!(Mean::default().value(), None);
    }
}
