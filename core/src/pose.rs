//! The character state the pose network reads and predicts: for every joint
//! of the hips' subtree, its rotation in the continuous 6D form, its
//! position and its velocity, all in the character frame (see
//! [`crate::features`]). The hips' rotation is relative to the character
//! frame; every other joint's is its local rotation.

use glam::{Quat, Vec3};

use crate::features::{MotionFeatures, rotation_from_6d, rotation_to_6d};
use crate::rig::Rig;
use crate::{Motion, Rigid, Skeleton};

/// Which joints the state holds and where each part sits in the vector.
#[derive(Clone, Debug, PartialEq)]
pub struct StateLayout {
    /// Skeleton indices of the state joints, hips first, parents before
    /// children.
    pub joints: Vec<usize>,
    /// Parent of each state joint as an index into `joints`.
    pub parents: Vec<Option<usize>>,
}

impl StateLayout {
    pub fn new(skeleton: &Skeleton, rig: &Rig) -> Self {
        let mut joints = vec![rig.hips];
        for j in rig.hips + 1..skeleton.len() {
            if skeleton.parent(j).is_some_and(|p| joints.contains(&p)) {
                joints.push(j);
            }
        }
        let parents = joints
            .iter()
            .map(|&j| {
                skeleton
                    .parent(j)
                    .and_then(|p| joints.iter().position(|&x| x == p))
            })
            .collect();
        Self { joints, parents }
    }

    pub fn joint_count(&self) -> usize {
        self.joints.len()
    }

    /// Length of the state vector: 6 + 3 + 3 per joint.
    pub fn dim(&self) -> usize {
        12 * self.joints.len()
    }

    pub fn rotations_offset(&self) -> usize {
        0
    }

    pub fn positions_offset(&self) -> usize {
        6 * self.joints.len()
    }

    pub fn velocities_offset(&self) -> usize {
        9 * self.joints.len()
    }

    /// Named segments `(name, offset, len)`, recorded in datasets and models.
    pub fn segments(&self) -> Vec<(&'static str, usize, usize)> {
        let n = self.joints.len();
        vec![
            ("rotation_6d", 0, 6 * n),
            ("position", 6 * n, 3 * n),
            ("velocity", 9 * n, 3 * n),
        ]
    }

    /// State vectors of every frame of a motion (frame-major).
    pub fn states(&self, motion: &Motion, feats: &MotionFeatures) -> Vec<f32> {
        let n = motion.frame_count();
        let mut out = Vec::with_capacity(n * self.dim());
        let mut world = Vec::new();
        let mut prev_world: Vec<Rigid> = Vec::new();
        let fps = motion.fps();
        for f in 0..n {
            motion.world_transforms(f, &mut world);
            let frame_inv = feats.frame(f).inverse();
            // Velocity by backward difference (forward at frame 0).
            let other = if f == 0 && n > 1 {
                let mut next = Vec::new();
                motion.world_transforms(1, &mut next);
                Some((next, -1.0))
            } else {
                None
            };
            let start = out.len();
            out.resize(start + self.dim(), 0.0);
            let s = &mut out[start..];
            let nj = self.joints.len();
            for (k, &j) in self.joints.iter().enumerate() {
                let q = if k == 0 {
                    frame_inv.rotation * world[j].rotation
                } else {
                    motion.rotations(f)[j]
                };
                s[6 * k..6 * k + 6].copy_from_slice(&rotation_to_6d(q));
                let p = frame_inv.transform_point(world[j].translation);
                s[6 * nj + 3 * k..6 * nj + 3 * k + 3].copy_from_slice(&p.to_array());
                let v = match (&other, f) {
                    (Some((next, sign)), _) => {
                        (world[j].translation - next[j].translation) * *sign * fps
                    }
                    (None, 0) => Vec3::ZERO,
                    (None, _) => (world[j].translation - prev_world[j].translation) * fps,
                };
                let v = frame_inv.rotation * v;
                s[9 * nj + 3 * k..9 * nj + 3 * k + 3].copy_from_slice(&v.to_array());
            }
            std::mem::swap(&mut prev_world, &mut world);
        }
        out
    }

    /// Local rotations of the state joints and the hips position, both in
    /// the character frame, decoded from a state vector.
    pub fn decode(&self, state: &[f32]) -> (Vec<Quat>, Vec3) {
        let nj = self.joints.len();
        let rotations = (0..nj)
            .map(|k| rotation_from_6d(&state[6 * k..6 * k + 6]))
            .collect();
        let hips = Vec3::from_slice(&state[6 * nj..6 * nj + 3]);
        (rotations, hips)
    }
}
