//! Hand-made motions for the measures' unit tests: a skeleton with the
//! dataset's joint names, every joint a direct child of the hips with no
//! rotation, so that a test writes world positions and gets them back.

use glam::{Quat, Vec3};

use crate::{Joint, Motion, Skeleton};

/// (name, rest world position in metres) of every joint below the hips.
const BODY: [(&str, [f32; 3]); 12] = [
    ("Chest", [0.0, 1.28, 0.0]),
    ("Head", [0.0, 1.53, 0.0]),
    ("UpperArm_L", [0.17, 1.38, 0.0]),
    ("UpperArm_R", [-0.17, 1.38, 0.0]),
    ("Hand_L", [0.2, 0.83, 0.0]),
    ("Hand_R", [-0.2, 0.83, 0.0]),
    ("UpperLeg_L", [0.09, 0.89, 0.0]),
    ("UpperLeg_R", [-0.09, 0.89, 0.0]),
    ("Foot_L", [0.09, 0.08, 0.0]),
    ("Toes_L", [0.09, 0.02, 0.12]),
    ("Foot_R", [-0.09, 0.08, 0.0]),
    ("Toes_R", [-0.09, 0.02, 0.12]),
];

const HIPS: [f32; 3] = [0.0, 0.93, 0.0];

pub fn skeleton() -> Skeleton {
    let hips = Vec3::from(HIPS);
    let mut joints = vec![
        Joint {
            name: "joint_Root".into(),
            parent: None,
            offset: Vec3::ZERO,
            end_site: None,
        },
        Joint {
            name: "Hips".into(),
            parent: Some(0),
            offset: hips,
            end_site: None,
        },
    ];
    joints.extend(BODY.iter().map(|(name, p)| Joint {
        name: (*name).into(),
        parent: Some(1),
        offset: Vec3::from(*p) - hips,
        end_site: None,
    }));
    Skeleton::new(joints).expect("test skeleton")
}

/// Rest world position of a joint (standing, facing +z).
pub fn rest(name: &str) -> Vec3 {
    if name == "Hips" {
        return Vec3::from(HIPS);
    }
    BODY.iter()
        .find(|(n, _)| *n == name)
        .map_or(Vec3::ZERO, |(_, p)| Vec3::from(*p))
}

/// A 30 fps motion whose joint `name` is at `world(frame, name)` (world
/// metres) at every frame.
pub fn motion(frames: usize, world: impl Fn(usize, &str) -> Vec3) -> Motion {
    let sk = skeleton();
    let mut t = Vec::new();
    for f in 0..frames {
        let hips = world(f, "Hips");
        t.push(Vec3::ZERO);
        t.push(hips);
        t.extend(BODY.iter().map(|(n, _)| world(f, n) - hips));
    }
    let r = vec![Quat::IDENTITY; t.len()];
    Motion::new("test", 30.0, sk, t, r).expect("test motion")
}

/// Standing still in the rest pose.
pub fn still(frames: usize) -> Motion {
    motion(frames, |_, n| rest(n))
}
