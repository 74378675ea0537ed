//! Rigid motions on the ground plane (a turn about +Y and a horizontal
//! translation): the travel and turn of one walk cycle, the path the
//! ground-level root follows through a cycle, and the alignment of two
//! point clouds that measures a seam (Kovar and Gleicher's motion graphs).

use glam::{DVec2, Quat, Vec3};

use crate::Rigid;

/// `p -> Ry(yaw) p + translation`, with `translation.y == 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planar {
    /// Radians about +Y (positive turns left, as the session's facing).
    pub yaw: f32,
    pub translation: Vec3,
}

impl Default for Planar {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// Below this turn (radians) a cycle's path is a straight line: the centre
/// of an arc this flat is kilometres away and not worth computing.
const STRAIGHT_RAD: f64 = 1e-6;

/// glam's `Ry(yaw)` on the ground coordinates `(x, z)`.
fn rotate(yaw: f64, p: DVec2) -> DVec2 {
    let (s, c) = yaw.sin_cos();
    DVec2::new(c * p.x + s * p.y, -s * p.x + c * p.y)
}

impl Planar {
    pub const IDENTITY: Self = Self {
        yaw: 0.0,
        translation: Vec3::ZERO,
    };

    pub fn new(yaw: f32, x: f32, z: f32) -> Self {
        Self {
            yaw,
            translation: Vec3::new(x, 0.0, z),
        }
    }

    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_y(self.yaw)
    }

    pub fn rigid(&self) -> Rigid {
        Rigid::new(self.rotation(), self.translation)
    }

    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.rotation() * p + self.translation
    }

    pub fn transform_vector(&self, v: Vec3) -> Vec3 {
        self.rotation() * v
    }

    /// `self * other`: first `other`, then `self`.
    pub fn then_after(&self, other: &Planar) -> Planar {
        Planar {
            yaw: self.yaw + other.yaw,
            translation: self.translation + self.rotation() * other.translation,
        }
    }

    pub fn inverse(&self) -> Planar {
        let r = Quat::from_rotation_y(-self.yaw);
        Planar {
            yaw: -self.yaw,
            translation: -(r * self.translation),
        }
    }

    /// `self` applied `k` times (identity for 0).
    pub fn power(&self, k: usize) -> Planar {
        (0..k).fold(Planar::IDENTITY, |acc, _| self.then_after(&acc))
    }

    /// The fraction `u` (0 to 1) of this motion along its constant-turn
    /// path: an arc about the motion's fixed point (a line when it does not
    /// turn), so that `fraction(0)` is the identity, `fraction(1)` is
    /// `self` exactly, and the speed and turn rate along it are constant.
    pub fn fraction(&self, u: f32) -> Planar {
        if u == 1.0 {
            return *self;
        }
        let (theta, u64_) = (f64::from(self.yaw), f64::from(u));
        let t = DVec2::new(f64::from(self.translation.x), f64::from(self.translation.z));
        let moved = if theta.abs() < STRAIGHT_RAD {
            t * u64_
        } else {
            // The fixed point c of p -> R p + t: (I - R) c = t.
            let (s, co) = theta.sin_cos();
            let det = 2.0 - 2.0 * co;
            let c = DVec2::new(
                ((1.0 - co) * t.x + s * t.y) / det,
                (-s * t.x + (1.0 - co) * t.y) / det,
            );
            c - rotate(theta * u64_, c)
        };
        Planar {
            yaw: (theta * u64_) as f32,
            translation: Vec3::new(moved.x as f32, 0.0, moved.y as f32),
        }
    }

    /// The planar motion that best maps the points `from` onto `to` (least
    /// squares over the ground coordinates; heights cannot be changed by a
    /// turn about +Y and are ignored): 2D Procrustes.
    pub fn align(from: &[Vec3], to: &[Vec3]) -> Planar {
        debug_assert_eq!(from.len(), to.len());
        if from.is_empty() {
            return Planar::IDENTITY;
        }
        let ground = |p: &Vec3| DVec2::new(f64::from(p.x), f64::from(p.z));
        let n = from.len() as f64;
        let ca = from.iter().map(ground).sum::<DVec2>() / n;
        let cb = to.iter().map(ground).sum::<DVec2>() / n;
        let (mut cos_sum, mut sin_sum) = (0.0, 0.0);
        for (a, b) in from.iter().zip(to) {
            let (a, b) = (ground(a) - ca, ground(b) - cb);
            // Maximise sum b . R(theta) a with R as `rotate`.
            cos_sum += a.x * b.x + a.y * b.y;
            sin_sum += a.y * b.x - a.x * b.y;
        }
        let theta = if cos_sum == 0.0 && sin_sum == 0.0 {
            0.0
        } else {
            sin_sum.atan2(cos_sum)
        };
        let t = cb - rotate(theta, ca);
        Planar {
            yaw: theta as f32,
            translation: Vec3::new(t.x as f32, 0.0, t.y as f32),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotate_is_glams_ry() {
        let p = Vec3::new(0.3, 0.0, -1.2);
        let q = Quat::from_rotation_y(0.7) * p;
        let r = rotate(0.7, DVec2::new(0.3, -1.2));
        assert!((q.x as f64 - r.x).abs() < 1e-6 && (q.z as f64 - r.y).abs() < 1e-6);
    }

    #[test]
    fn align_recovers_a_planar_motion() {
        let truth = Planar::new(0.4, 1.5, -0.25);
        let from: Vec<Vec3> = (0..20)
            .map(|i| {
                let f = i as f32;
                Vec3::new((f * 0.7).sin(), f * 0.05, (f * 1.3).cos() * 0.5)
            })
            .collect();
        let to: Vec<Vec3> = from.iter().map(|&p| truth.transform_point(p)).collect();
        let got = Planar::align(&from, &to);
        assert!((got.yaw - truth.yaw).abs() < 1e-5, "{got:?}");
        assert!(
            got.translation.distance(truth.translation) < 1e-5,
            "{got:?}"
        );
    }

    #[test]
    fn fraction_follows_an_arc_and_ends_exactly() {
        let c = Planar::new(0.5, 0.3, 1.2);
        assert_eq!(c.fraction(1.0), c);
        let zero = c.fraction(0.0);
        assert!(zero.yaw.abs() < 1e-7 && zero.translation.length() < 1e-6);
        // Two halves make the whole.
        let half = c.fraction(0.5);
        let whole = half.then_after(&half);
        assert!((whole.yaw - c.yaw).abs() < 1e-6);
        assert!(
            whole.translation.distance(c.translation) < 1e-5,
            "{whole:?}"
        );
        // A straight one is a line.
        let s = Planar::new(0.0, 0.0, 1.4);
        assert!(
            s.fraction(0.25)
                .translation
                .distance(Vec3::new(0.0, 0.0, 0.35))
                < 1e-6
        );
    }

    #[test]
    fn inverse_and_power() {
        let c = Planar::new(-0.3, 0.2, 0.9);
        let id = c.then_after(&c.inverse());
        assert!(id.yaw.abs() < 1e-7 && id.translation.length() < 1e-6);
        let p3 = c.power(3);
        let direct = c.then_after(&c.then_after(&c));
        assert!(p3.translation.distance(direct.translation) < 1e-6);
        assert_eq!(c.power(0), Planar::IDENTITY);
    }
}
