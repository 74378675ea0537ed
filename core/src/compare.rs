//! Comparing two motions frame by frame by evaluated joint positions and
//! rotations: what `fingerwalk diff` and the golden tests on exported
//! animations rely on. Joints are matched by name, so two exports of one
//! clip compare even if one format adds or reorders joints.

use crate::{Motion, Rigid};

/// The worst differences found.
#[derive(Clone, Debug, PartialEq)]
pub struct DiffReport {
    pub frames: usize,
    pub joints: usize,
    /// Largest world position difference (metres), and where.
    pub max_position_m: f32,
    pub max_position_at: (usize, String),
    /// Largest world rotation difference (radians), and where.
    pub max_rotation_rad: f32,
    pub max_rotation_at: (usize, String),
    pub mean_position_m: f32,
}

/// Why two motions cannot be compared at all.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CompareError {
    /// The motions have different numbers of frames.
    #[error("frame counts differ: {0} and {1}")]
    Frames(usize, usize),
    /// A joint of the first motion is not in the second (joints match by name).
    #[error("joint '{0}' of the first is missing from the second")]
    MissingJoint(String),
    /// The first motion has no joints.
    #[error("no joints to compare")]
    NoJoints,
}

pub fn compare(a: &Motion, b: &Motion) -> Result<DiffReport, CompareError> {
    if a.frame_count() != b.frame_count() {
        return Err(CompareError::Frames(a.frame_count(), b.frame_count()));
    }
    let pairs: Vec<(usize, usize)> = a
        .skeleton()
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            b.skeleton()
                .find(&j.name)
                .map(|k| (i, k))
                .ok_or_else(|| CompareError::MissingJoint(j.name.clone()))
        })
        .collect::<Result<_, _>>()?;
    if pairs.is_empty() {
        return Err(CompareError::NoJoints);
    }
    let (mut wa, mut wb): (Vec<Rigid>, Vec<Rigid>) = (Vec::new(), Vec::new());
    let mut r = DiffReport {
        frames: a.frame_count(),
        joints: pairs.len(),
        max_position_m: 0.0,
        max_position_at: (0, a.skeleton().joint(pairs[0].0).name.clone()),
        max_rotation_rad: 0.0,
        max_rotation_at: (0, a.skeleton().joint(pairs[0].0).name.clone()),
        mean_position_m: 0.0,
    };
    let mut sum = 0.0f64;
    for f in 0..a.frame_count() {
        a.world_transforms(f, &mut wa);
        b.world_transforms(f, &mut wb);
        for &(i, k) in &pairs {
            let d = wa[i].translation.distance(wb[k].translation);
            sum += d as f64;
            if d > r.max_position_m || d.is_nan() {
                r.max_position_m = d;
                r.max_position_at = (f, a.skeleton().joint(i).name.clone());
            }
            let rot = rotation_angle(wa[i].rotation, wb[k].rotation);
            if rot > r.max_rotation_rad || rot.is_nan() {
                r.max_rotation_rad = rot;
                r.max_rotation_at = (f, a.skeleton().joint(i).name.clone());
            }
        }
    }
    r.mean_position_m = (sum / (a.frame_count() * pairs.len()).max(1) as f64) as f32;
    Ok(r)
}

/// The angle (radians) of the rotation from `a` to `b`. glam's
/// `angle_between` takes the arc cosine of the dot product, which for equal
/// f32 quaternions (dot rounded to 0.99999994) reads about 1e-3 rad: a file
/// compared with itself showed a rotation difference. 2 atan2(|v|, |w|) of
/// the relative rotation is exact near zero and sign-blind (q and -q are
/// the same rotation).
fn rotation_angle(a: glam::Quat, b: glam::Quat) -> f32 {
    let d = a.conjugate() * b;
    2.0 * d.xyz().length().atan2(d.w.abs())
}

#[cfg(test)]
mod tests {
    use glam::{Quat, Vec3};

    use super::rotation_angle;

    #[test]
    fn equal_rotations_are_zero_apart_and_small_angles_are_exact() {
        let q = Quat::from_euler(glam::EulerRot::ZXY, 0.3, -1.1, 2.0);
        assert_eq!(rotation_angle(q, q), 0.0);
        assert_eq!(rotation_angle(q, -q), 0.0, "q and -q are one rotation");
        // glam's acos-based angle reads about 1e-3 for equal quaternions.
        for angle in [1e-5f32, 1e-3, 0.1, 3.0] {
            let r = q * Quat::from_axis_angle(Vec3::new(0.6, 0.0, 0.8), angle);
            let got = rotation_angle(q, r);
            assert!(
                (got - angle).abs() <= 1e-6 + angle * 1e-5,
                "{angle}: got {got}"
            );
        }
    }
}
