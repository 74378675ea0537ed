use glam::{Mat4, Quat, Vec3};

/// A rotation followed by a translation: the local or world transform of a
/// joint. Kept as a quaternion and a vector (not a matrix) so that composing
/// long chains stays orthonormal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid {
    pub rotation: Quat,
    pub translation: Vec3,
}

impl Default for Rigid {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Rigid {
    pub const IDENTITY: Self = Self {
        rotation: Quat::IDENTITY,
        translation: Vec3::ZERO,
    };

    pub fn new(rotation: Quat, translation: Vec3) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// `self * other`: `other` expressed in the space that `self` maps from.
    #[inline]
    pub fn mul(&self, other: &Rigid) -> Rigid {
        Rigid {
            rotation: (self.rotation * other.rotation).normalize(),
            translation: self.translation + self.rotation * other.translation,
        }
    }

    #[inline]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.translation + self.rotation * p
    }

    pub fn inverse(&self) -> Rigid {
        let r = self.rotation.conjugate();
        Rigid {
            rotation: r,
            translation: -(r * self.translation),
        }
    }

    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.rotation, self.translation)
    }
}
