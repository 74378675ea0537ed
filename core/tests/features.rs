//! Features on synthetic motions with known answers: a foot planted then
//! lifted, and a root walking a circle.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::features::{self, from_pad, to_pad, wrap_angle};
use fingerwalk_core::pose::StateLayout;
use fingerwalk_core::rig::Rig;
use fingerwalk_core::{Joint, Motion, Quat, Skeleton, Vec3};

/// A small humanoid: hips at the root, legs with feet and toes, a spine
/// with arms and a head. The ankle rests 8 cm above the floor.
fn skeleton() -> Skeleton {
    let j = |name: &str, parent: Option<usize>, o: [f32; 3]| Joint {
        name: name.into(),
        parent,
        offset: Vec3::from(o),
        end_site: None,
    };
    Skeleton::new(vec![
        j("Hips", None, [0.0, 0.9, 0.0]),
        j("UpperLeg_L", Some(0), [0.1, 0.0, 0.0]),
        j("LowerLeg_L", Some(1), [0.0, -0.41, 0.0]),
        j("Foot_L", Some(2), [0.0, -0.41, 0.0]),
        j("Toes_L", Some(3), [0.0, -0.06, 0.12]),
        j("UpperLeg_R", Some(0), [-0.1, 0.0, 0.0]),
        j("LowerLeg_R", Some(5), [0.0, -0.41, 0.0]),
        j("Foot_R", Some(6), [0.0, -0.41, 0.0]),
        j("Toes_R", Some(7), [0.0, -0.06, 0.12]),
        j("Spine", Some(0), [0.0, 0.2, 0.0]),
        j("UpperArm_L", Some(9), [0.18, 0.25, 0.0]),
        j("UpperArm_R", Some(9), [-0.18, 0.25, 0.0]),
        j("Head", Some(9), [0.0, 0.4, 0.0]),
    ])
    .unwrap()
}

fn motion(frames: usize, pose: impl Fn(usize, &mut [Vec3], &mut [Quat])) -> Motion {
    let sk = skeleton();
    let mut t = Vec::new();
    let mut r = Vec::new();
    for f in 0..frames {
        let mut tf: Vec<Vec3> = sk.joints().iter().map(|j| j.offset).collect();
        let mut rf = vec![Quat::IDENTITY; sk.len()];
        pose(f, &mut tf, &mut rf);
        t.extend(tf);
        r.extend(rf);
    }
    Motion::new("synthetic", 30.0, sk, t, r).unwrap()
}

#[test]
fn planted_then_lifted_foot() {
    // Left foot on the floor for 30 frames, then the thigh swings up over
    // 10 frames and stays up; the right foot stays planted throughout.
    let m = motion(60, |f, _t, r| {
        let lift = ((f as f32 - 30.0) / 10.0).clamp(0.0, 1.0);
        r[1] = Quat::from_rotation_x(-0.9 * lift);
    });
    let feats = features::compute(&m).unwrap();
    let left = &feats.contacts[0];
    assert!(left[..30].iter().all(|&c| c), "planted: {left:?}");
    assert!(left[34..].iter().all(|&c| !c), "lifted: {left:?}");
    assert!(feats.contacts[1].iter().all(|&c| c), "right stays planted");
    // The planted left foot's pad position: 10 cm left of the hips on the
    // pad is x = -0.1; midway between ankle and toe is 6 cm forward.
    let p = feats.foot_pad[0][10];
    assert!((p - glam::Vec2::new(-0.1, 0.06)).length() < 1e-4, "{p}");
}

#[test]
fn planted_pad_holds_the_contact_spot() {
    // The whole body glides forward at 0.3 m/s, slow enough for both feet
    // to count as planted: each foot's ground point moves with the body
    // (its own pad stays put), but the pad input of a contact holds one
    // world spot, the mean of the ground points over the contact, and so
    // slides back on the pad exactly as far as the body travels.
    let (speed, fps, n) = (0.3f32, 30.0f32, 40);
    let m = motion(n, |f, t, _r| t[0].z = speed * f as f32 / fps);
    let feats = features::compute(&m).unwrap();
    for k in 0..2 {
        assert!(feats.contacts[k].iter().all(|&c| c), "foot {k} planted");
        let mean = feats.foot_world[k].iter().sum::<Vec3>() / n as f32;
        for f in 0..n {
            let world = feats
                .frame(f)
                .transform_point(from_pad(feats.contact_pad[k][f]));
            assert!(
                (world - mean).length() < 1e-4,
                "frame {f}: {world} held at {mean}"
            );
            assert!((feats.foot_pad[k][f] - feats.foot_pad[k][0]).length() < 1e-4);
        }
        let slide = feats.contact_pad[k][0].y - feats.contact_pad[k][n - 1].y;
        let travel = feats.origin[n - 1].z - feats.origin[0].z;
        assert!(
            (slide - travel).abs() < 1e-4,
            "slide {slide}, travel {travel}"
        );
    }
    // The network inputs carry the held spot.
    let inputs = feats.inputs();
    assert_eq!(inputs[5].pad[0], feats.contact_pad[0][5]);
}

#[test]
fn root_walking_a_circle() {
    // Hips go round a circle of radius 2 m at 0.5 rad/s, facing along it.
    let (radius, w, fps) = (2.0f32, 0.5f32, 30.0f32);
    let n = 150;
    let m = motion(n, |f, t, r| {
        let a = w * f as f32 / fps;
        // Counter-clockwise seen from above (+Y): position (R sin a, R cos a)
        // moves towards -x... use yaw = facing = a + pi/2 on the circle
        // centred at the origin: p = (R cos a, 0.9, -R sin a) moving with
        // velocity (-sin a, 0, -cos a), i.e. yaw = atan2(-sin a, -cos a).
        t[0] = Vec3::new(radius * a.cos(), 0.9, -radius * a.sin());
        let yaw = (-a.sin()).atan2(-a.cos());
        r[0] = Quat::from_rotation_y(yaw);
    });
    let feats = features::compute(&m).unwrap();
    for f in 20..n - 20 {
        let a = w * f as f32 / fps;
        let want = (-a.sin()).atan2(-a.cos());
        let err = wrap_angle(feats.yaw[f] - want).abs();
        assert!(err < 0.01, "frame {f}: yaw {} want {want}", feats.yaw[f]);
        let o = feats.origin[f];
        assert!((o - Vec3::new(radius * a.cos(), 0.0, -radius * a.sin())).length() < 1e-4);
        // Root motion to the next frame, in the character frame of this one:
        // forward by the arc length, turning by w / fps (to the left: +yaw).
        let [dx, dz, dyaw] = feats.root_delta(f);
        assert!((dz - radius * w / fps).abs() < 1e-3, "dz {dz}");
        assert!(dx.abs() < 2e-3, "dx {dx}");
        assert!(
            (dyaw - w / fps).abs() < 2e-3,
            "dyaw {dyaw} want {}",
            w / fps
        );
    }
    // The yaw is continuous (unwrapped) over the whole turn.
    for f in 1..n {
        assert!((feats.yaw[f] - feats.yaw[f - 1]).abs() < 0.1);
    }
}

#[test]
fn pad_coordinates_round_trip() {
    let v = Vec3::new(0.3, 0.0, -0.7);
    assert_eq!(from_pad(to_pad(v)), v);
    // Left of the character (+X in the character frame) is pad -x.
    assert!(to_pad(Vec3::X).x < 0.0);
}

#[test]
fn state_positions_are_in_the_character_frame() {
    let m = motion(10, |f, t, r| {
        t[0] = Vec3::new(5.0 + 0.05 * f as f32, 0.9, 3.0);
        r[0] = Quat::from_rotation_y(1.0);
    });
    let feats = features::compute(&m).unwrap();
    let rig = Rig::detect(m.skeleton()).unwrap();
    let layout = StateLayout::new(m.skeleton(), &rig);
    let states = layout.states(&m, &feats);
    let d = layout.dim();
    let s = &states[5 * d..6 * d];
    // Hips at the character origin, 0.9 m up; hips rotation relative to the
    // character frame is identity (6D = x axis, y axis).
    let hp = &s[layout.positions_offset()..layout.positions_offset() + 3];
    assert!(
        hp[0].abs() < 1e-4 && (hp[1] - 0.9).abs() < 1e-4 && hp[2].abs() < 1e-4,
        "{hp:?}"
    );
    let r6 = &s[..6];
    assert!(
        (r6[0] - 1.0).abs() < 1e-4 && (r6[4] - 1.0).abs() < 1e-4,
        "{r6:?}"
    );
    // Hips velocity: 1.5 m/s along world +X, seen in the character frame.
    let v = &s[layout.velocities_offset()..layout.velocities_offset() + 3];
    let want = Quat::from_rotation_y(-1.0) * Vec3::new(1.5, 0.0, 0.0);
    assert!(
        (Vec3::from_slice(v) - want).length() < 1e-3,
        "{v:?} vs {want}"
    );
    // 6D decodes back to the rotation.
    let (rots, hips) = layout.decode(s);
    assert!(rots[0].angle_between(Quat::IDENTITY) < 1e-4);
    assert!((hips - Vec3::new(0.0, 0.9, 0.0)).length() < 1e-4);
}
