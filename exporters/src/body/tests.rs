//! The mannequin: closed, finite, outward shells; parts on the right
//! joints; the face on the skeleton's forward side.

use std::collections::HashMap;

use fingerwalk_core::{Joint, Quat, Skeleton, Vec3};
use glam::Mat4;

use super::*;

/// The dataset's layout (as the tests' `walking_bvh` fixture), metres,
/// every offset turned by `yaw` about +Y (0: facing +Z, left at +X).
fn humanoid(yaw: f32) -> Skeleton {
    let rot = Quat::from_rotation_y(yaw);
    let j = |name: &str, parent: Option<usize>, o: [f32; 3], end: Option<[f32; 3]>| Joint {
        name: name.into(),
        parent,
        offset: rot * Vec3::from(o) * 0.01,
        end_site: end.map(|e| rot * Vec3::from(e) * 0.01),
    };
    Skeleton::new(vec![
        j("joint_Root", None, [0.0, 0.0, 0.0], None),
        j("Hips", Some(0), [0.0, 93.0, 0.0], None),
        j("Spine", Some(1), [0.0, 15.0, 0.0], None),
        j("Chest", Some(2), [0.0, 18.0, 0.5], None),
        j("Neck", Some(3), [0.0, 16.0, 0.0], None),
        j("Head", Some(4), [0.0, 8.0, 1.0], Some([0.0, 16.0, 0.0])),
        j("UpperArm_L", Some(3), [17.0, 12.0, 0.0], None),
        j("LowerArm_L", Some(6), [26.0, 0.0, 0.0], None),
        j("Hand_L", Some(7), [24.0, 0.0, 0.0], Some([8.0, 0.0, 0.0])),
        j("UpperArm_R", Some(3), [-17.0, 12.0, 0.0], None),
        j("LowerArm_R", Some(9), [-26.0, 0.0, 0.0], None),
        j(
            "Hand_R",
            Some(10),
            [-24.0, 0.0, 0.0],
            Some([-8.0, 0.0, 0.0]),
        ),
        j("UpperLeg_L", Some(1), [9.0, -4.0, 0.0], None),
        j("LowerLeg_L", Some(12), [0.0, -42.0, 0.0], None),
        j("Foot_L", Some(13), [0.0, -41.0, 0.0], None),
        j("Toes_L", Some(14), [0.0, -6.0, 12.0], Some([0.0, 0.0, 6.0])),
        j("UpperLeg_R", Some(1), [-9.0, -4.0, 0.0], None),
        j("LowerLeg_R", Some(16), [0.0, -42.0, 0.0], None),
        j("Foot_R", Some(17), [0.0, -41.0, 0.0], None),
        j("Toes_R", Some(18), [0.0, -6.0, 12.0], Some([0.0, 0.0, 6.0])),
    ])
    .expect("skeleton")
}

fn bind(sk: &Skeleton) -> Vec<Vec3> {
    sk.rest_world().iter().map(|w| w.translation).collect()
}

/// Every directed edge has exactly one opposite: closed, consistently
/// wound shells with no hole.
fn assert_closed(m: &BodyMesh) {
    let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
    for t in m.indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *edges.entry((a, b)).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &edges {
        assert_eq!(n, 1, "edge {a}-{b} used {n} times in one direction");
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "edge {a}-{b} has no opposite: a hole"
        );
    }
}

fn assert_sound(m: &BodyMesh, joints: usize) {
    let n = m.positions.len();
    assert!(n > 0);
    assert_eq!(m.normals.len(), n);
    assert_eq!(m.joints.len(), n);
    assert_eq!(m.weights.len(), n);
    assert_eq!(m.colors.len(), n);
    assert_eq!(m.indices.len() % 3, 0);
    assert!(m.indices.iter().all(|&i| (i as usize) < n));
    for i in 0..n {
        assert!(m.positions[i].is_finite(), "vertex {i}");
        assert!((m.normals[i].length() - 1.0).abs() < 1e-4, "normal {i}");
        let sum: f32 = m.weights[i].iter().sum();
        assert!(
            (sum - 1.0).abs() < 1e-5,
            "weights of vertex {i} sum to {sum}"
        );
        for k in 0..4 {
            assert!(m.weights[i][k] >= 0.0);
            if m.weights[i][k] > 0.0 {
                assert!((m.joints[i][k] as usize) < joints);
            }
        }
    }
    assert_closed(m);
    // Outward winding: each shell's signed volume is positive; the whole
    // mesh's is about a body's (tens of litres).
    let vol: f32 = m
        .indices
        .chunks_exact(3)
        .map(|t| {
            let p = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            p[0].dot(p[1].cross(p[2])) / 6.0
        })
        .sum();
    assert!(vol > 0.03 && vol < 0.2, "volume {vol} m^3");
}

#[test]
fn the_mannequin_is_closed_finite_and_outward() {
    let sk = humanoid(0.0);
    let m = build(&sk, &bind(&sk));
    assert_sound(&m, sk.len());
    // Not the capsules any more: many parts, a few thousand triangles.
    let tris = m.indices.len() / 3;
    assert!((3000..9000).contains(&tris), "{tris} triangles");
    // Deterministic.
    assert_eq!(m, build(&sk, &bind(&sk)));
}

/// The vertices whose heaviest influence is `joint`.
fn owned_by(m: &BodyMesh, joint: usize) -> Vec<Vec3> {
    (0..m.positions.len())
        .filter(|&i| {
            let k = (0..4)
                .max_by(|&a, &b| m.weights[i][a].total_cmp(&m.weights[i][b]))
                .unwrap_or(0);
            m.joints[i][k] as usize == joint
        })
        .map(|i| m.positions[i])
        .collect()
}

#[test]
fn parts_are_attached_to_their_joints() {
    let sk = humanoid(0.0);
    let p = bind(&sk);
    let m = build(&sk, &p);
    let idx = |n: &str| sk.find(n).expect(n);
    // (joint, where its part's centre is: between the joint and this point)
    for (joint, towards) in [
        ("Head", p[idx("Head")] + Vec3::Y * 0.16),
        ("Hand_L", p[idx("Hand_L")] + Vec3::X * 0.16),
        ("Hand_R", p[idx("Hand_R")] - Vec3::X * 0.16),
        ("LowerArm_L", p[idx("Hand_L")]),
        ("UpperLeg_R", p[idx("LowerLeg_R")]),
        ("LowerLeg_L", p[idx("Foot_L")]),
        ("Foot_R", p[idx("Toes_R")]),
        ("Toes_L", p[idx("Toes_L")] + Vec3::Z * 0.06),
    ] {
        let j = idx(joint);
        let verts = owned_by(&m, j);
        assert!(verts.len() >= 30, "{joint}: {} vertices", verts.len());
        let centre = verts.iter().sum::<Vec3>() / verts.len() as f32;
        let bone_mid = (p[j] + towards) * 0.5;
        let off = (centre - bone_mid).length();
        assert!(off < 0.08, "{joint}: its part is {off} m from its bone");
    }
    // The pelvis is the hips', and nothing is left on the placeholder root.
    assert!(owned_by(&m, idx("Hips")).len() > 50);
    assert!(owned_by(&m, 0).is_empty());
    // The soles are flat on the floor of the bind pose (toes at y = 0).
    let lowest = m
        .positions
        .iter()
        .map(|v| v.y)
        .fold(f32::INFINITY, f32::min);
    assert!(lowest.abs() < 0.003, "the lowest point is at {lowest} m");
    // Moving a forearm moves the left hand and not the right.
    let mut world: Vec<Mat4> = sk.rest_world().iter().map(|w| w.to_mat4()).collect();
    let elbow = idx("LowerArm_L");
    let bend = Mat4::from_translation(p[elbow])
        * Mat4::from_rotation_z(1.0)
        * Mat4::from_translation(-p[elbow]);
    for (w, joint) in world.iter_mut().zip(sk.joints().iter().enumerate()) {
        let mut a = Some(joint.0);
        while let Some(x) = a {
            if x == elbow {
                *w = bend * *w;
                break;
            }
            a = sk.parent(x);
        }
    }
    let inv: Vec<Mat4> = sk
        .rest_world()
        .iter()
        .map(|w| w.to_mat4().inverse())
        .collect();
    let skinned = |i: usize| -> Vec3 {
        (0..4)
            .map(|k| {
                let j = m.joints[i][k] as usize;
                (world[j] * inv[j]).transform_point3(m.positions[i]) * m.weights[i][k]
            })
            .sum()
    };
    let moved = |joint: usize| {
        (0..m.positions.len())
            .filter(|&i| m.joints[i][0] as usize == joint && m.weights[i][0] > 0.99)
            .map(|i| (skinned(i) - m.positions[i]).length())
            .fold(0.0f32, f32::max)
    };
    assert!(moved(idx("Hand_L")) > 0.1);
    assert!(moved(idx("Hand_R")) < 1e-6);
}

/// The visor's centre relative to the head, horizontal, unit.
fn face_direction(sk: &Skeleton) -> Vec3 {
    let p = bind(sk);
    let m = build(sk, &p);
    let face: Vec<Vec3> = (0..m.positions.len())
        .filter(|&i| m.colors[i] == VISOR)
        .map(|i| m.positions[i])
        .collect();
    assert!(face.len() > 20, "no visor");
    let head = p[sk.find("Head").expect("head")];
    let c = face.iter().sum::<Vec3>() / face.len() as f32 - head;
    Vec3::new(c.x, 0.0, c.z).normalize()
}

#[test]
fn the_face_points_the_skeletons_forward() {
    for yaw in [0.0f32, 1.2, -2.5] {
        let sk = humanoid(yaw);
        let want = Quat::from_rotation_y(yaw) * Vec3::Z;
        let fwd = forward(&sk, &bind(&sk)).expect("forward");
        assert!(fwd.dot(want) > 0.9999, "yaw {yaw}: forward {fwd}");
        let face = face_direction(&sk);
        assert!(
            face.dot(want) > 0.999,
            "yaw {yaw}: the face looks along {face}, not {want}"
        );
        assert_sound(&build(&sk, &bind(&sk)), sk.len());
    }
}

#[test]
fn other_skeletons_get_a_tube_per_bone() {
    let j = |name: &str, parent: Option<usize>, o: [f32; 3]| Joint {
        name: name.into(),
        parent,
        offset: Vec3::from(o),
        end_site: None,
    };
    let sk = Skeleton::new(vec![
        j("base", None, [0.0, 0.0, 0.0]),
        j("a", Some(0), [0.0, 0.5, 0.0]),
        j("b", Some(1), [0.3, 0.3, 0.0]),
        j("c", Some(1), [-0.3, 0.3, 0.0]),
    ])
    .expect("skeleton");
    let m = build(&sk, &bind(&sk));
    assert_closed(&m);
    assert!(m.positions.iter().all(|p| p.is_finite()));
    assert!(m.colors.iter().all(|c| *c == BODY));
    assert!(!owned_by(&m, 1).is_empty());
}
