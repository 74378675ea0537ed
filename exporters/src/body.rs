//! A body mesh generated from a skeleton: a tapered capsule around every
//! bone, skinned with smooth weights near the joints, so that a viewer such
//! as Blender shows a character rather than bare bones. The same mesh is
//! used by the glTF export and (later) by the renderer.

use fingerwalk_core::{Skeleton, Vec3};
use glam::Quat;

/// A triangle mesh in the bind pose, with up to four joint influences per
/// vertex (weights sum to 1).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodyMesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub joints: Vec<[u16; 4]>,
    pub weights: Vec<[f32; 4]>,
    pub indices: Vec<u32>,
}

/// Sides of each capsule and rings along its length.
const SIDES: usize = 10;
const RINGS: usize = 6;

/// Builds the body for a skeleton whose joints have world transforms
/// `bind_world` (the bind pose). Bones shorter than 1 cm get no capsule, nor
/// does the "floor to hips" bone of a root that has a single child (a
/// placeholder root such as the dataset's `joint_Root`).
pub fn build(skeleton: &Skeleton, bind_world: &[Vec3]) -> BodyMesh {
    let mut mesh = BodyMesh::default();
    let placeholder_root = skeleton.children(0).count() == 1;
    for (c, joint) in skeleton.joints().iter().enumerate() {
        let Some(p) = joint.parent else { continue };
        if p == 0 && placeholder_root {
            continue;
        }
        let grand = skeleton
            .parent(p)
            .filter(|&g| !(g == 0 && placeholder_root));
        add_bone(&mut mesh, bind_world[p], bind_world[c], p, Some(c), grand);
    }
    for (j, joint) in skeleton.joints().iter().enumerate() {
        if let Some(end) = joint.end_site {
            let parent = skeleton
                .parent(j)
                .filter(|&g| !(g == 0 && placeholder_root));
            // End-site offsets are in the joint's frame; in the bind pose
            // (no rotation) that is the world frame.
            add_bone(
                &mut mesh,
                bind_world[j],
                bind_world[j] + end,
                j,
                None,
                parent,
            );
        }
    }
    mesh
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// One capsule from `a` (joint `owner`) to `b` (joint `tip`, if a joint),
/// blending towards `tip` near `b` and towards `before` near `a`.
fn add_bone(
    mesh: &mut BodyMesh,
    a: Vec3,
    b: Vec3,
    owner: usize,
    tip: Option<usize>,
    before: Option<usize>,
) {
    let axis = b - a;
    let len = axis.length();
    if len < 0.01 {
        return;
    }
    let dir = axis / len;
    let radius = (len * 0.2).clamp(0.025, 0.065);
    let rot = Quat::from_rotation_arc(Vec3::Y, dir);
    let base = mesh.positions.len() as u32;
    let mut push = |p: Vec3, n: Vec3, s: f32| {
        let w_tip = if tip.is_some() {
            0.5 * smoothstep(0.6, 1.0, s)
        } else {
            0.0
        };
        let w_before = if before.is_some() {
            0.5 * (1.0 - smoothstep(0.0, 0.4, s))
        } else {
            0.0
        };
        let w_owner = 1.0 - w_tip - w_before;
        let mut joints = [owner as u16, 0, 0, 0];
        let mut weights = [w_owner, 0.0, 0.0, 0.0];
        let mut k = 1;
        if let (Some(t), true) = (tip, w_tip > 0.0) {
            joints[k] = t as u16;
            weights[k] = w_tip;
            k += 1;
        }
        if let (Some(g), true) = (before, w_before > 0.0) {
            joints[k] = g as u16;
            weights[k] = w_before;
        }
        mesh.positions.push(p);
        mesh.normals.push(n.normalize());
        mesh.joints.push(joints);
        mesh.weights.push(weights);
    };
    // Rings: the radius tapers slightly towards the tip and rounds off at
    // both ends so neighbouring capsules overlap smoothly at the joints.
    for r in 0..RINGS {
        let s = r as f32 / (RINGS - 1) as f32;
        let taper = 1.0 - 0.25 * s;
        let round = (1.0 - (2.0 * s - 1.0).powi(4)).max(0.0).sqrt().max(0.35);
        let rad = radius * taper * round;
        for k in 0..SIDES {
            let ang = k as f32 / SIDES as f32 * std::f32::consts::TAU;
            let radial = rot * Vec3::new(ang.cos(), 0.0, ang.sin());
            push(a + axis * s + radial * rad, radial, s);
        }
    }
    // Cap points beyond each end.
    push(a - dir * radius * 0.4, -dir, 0.0);
    push(b + dir * radius * 0.3, dir, 1.0);
    let ring = |r: usize, k: usize| base + (r * SIDES + k % SIDES) as u32;
    for r in 0..RINGS - 1 {
        for k in 0..SIDES {
            let (i0, i1, i2, i3) = (
                ring(r, k),
                ring(r, k + 1),
                ring(r + 1, k),
                ring(r + 1, k + 1),
            );
            mesh.indices.extend_from_slice(&[i0, i2, i1, i1, i2, i3]);
        }
    }
    let cap_a = base + (RINGS * SIDES) as u32;
    let cap_b = cap_a + 1;
    for k in 0..SIDES {
        mesh.indices
            .extend_from_slice(&[cap_a, ring(0, k), ring(0, k + 1)]);
        mesh.indices
            .extend_from_slice(&[cap_b, ring(RINGS - 1, k + 1), ring(RINGS - 1, k)]);
    }
}
