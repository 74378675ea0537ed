//! BVH write then read: the world position of every joint at every frame
//! comes back within 1e-5 m, on random rotations and near gimbal lock.
//!
//! The walking fixture of `fingerwalk-tests` is round-tripped in
//! `tests/tests/bvh_roundtrip.rs` (this crate cannot depend on it).

use fingerwalk_core::bvh::{self, ReadOptions};
use fingerwalk_core::{Joint, Motion, Quat, Skeleton, Vec3};

const TOLERANCE_M: f32 = 1e-5;

/// A small deterministic generator (xorshift64*), so that failures repeat.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// A uniformly distributed rotation (Shoemake's method).
    fn rotation(&mut self) -> Quat {
        let (u1, u2, u3) = (self.unit(), self.unit(), self.unit());
        let tau = std::f32::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        Quat::from_xyzw(
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
            b * (tau * u3).cos(),
        )
        .normalize()
    }
}

/// Name, parent, offset and End Site (metres) of a joint.
type JointSpec = (&'static str, Option<usize>, [f32; 3], Option<[f32; 3]>);

/// A branching skeleton of about human size, in metres: a root, a spine of
/// three, two arms of three and a leg of three, End Sites on some leaves.
fn skeleton() -> Skeleton {
    let spec: &[JointSpec] = &[
        ("Root", None, [0.0, 0.0, 0.0], None),
        ("Hips", Some(0), [0.0, 0.95, 0.0], None),
        ("Spine", Some(1), [0.0, 0.15, 0.01], None),
        ("Chest", Some(2), [0.0, 0.2, 0.0], None),
        ("Head", Some(3), [0.0, 0.25, 0.02], Some([0.0, 0.18, 0.0])),
        ("Arm_L", Some(3), [0.18, 0.12, 0.0], None),
        ("Forearm_L", Some(5), [0.28, 0.0, 0.0], None),
        ("Hand_L", Some(6), [0.25, 0.0, 0.0], Some([0.09, 0.0, 0.0])),
        ("Arm_R", Some(3), [-0.18, 0.12, 0.0], None),
        ("Forearm_R", Some(8), [-0.28, 0.0, 0.0], None),
        ("Hand_R", Some(9), [-0.25, 0.0, 0.0], None),
        ("Leg_L", Some(1), [0.09, -0.05, 0.0], None),
        ("Shin_L", Some(11), [0.0, -0.43, 0.0], None),
        (
            "Foot_L",
            Some(12),
            [0.0, -0.42, 0.05],
            Some([0.0, -0.05, 0.12]),
        ),
    ];
    let joints = spec
        .iter()
        .map(|&(name, parent, offset, end)| Joint {
            name: name.to_string(),
            parent,
            offset: Vec3::from(offset),
            end_site: end.map(Vec3::from),
        })
        .collect();
    Skeleton::new(joints).expect("valid skeleton")
}

/// A motion whose rotation for (frame, joint) is `rotation(rng, frame,
/// joint)`; the root moves, `Hips` moves at odd frames only (so it needs
/// position channels), every other joint stays at its offset.
fn motion(frames: usize, mut rotation: impl FnMut(&mut Rng, usize, usize) -> Quat) -> Motion {
    let sk = skeleton();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut translations = Vec::new();
    let mut rotations = Vec::new();
    for f in 0..frames {
        for (j, joint) in sk.joints().iter().enumerate() {
            let t = match j {
                0 => Vec3::new(
                    rng.range(-30.0, 30.0),
                    rng.range(0.0, 0.1),
                    rng.range(-30.0, 30.0),
                ),
                1 if f % 2 == 1 => joint.offset + Vec3::new(0.01, -0.02, 0.03),
                _ => joint.offset,
            };
            translations.push(t);
            rotations.push(rotation(&mut rng, f, j));
        }
    }
    Motion::new("roundtrip", 30.0, sk, translations, rotations).expect("valid motion")
}

fn roundtrip(m: &Motion) -> Motion {
    let text = bvh::to_string(m);
    bvh::parse(&text, m.name(), ReadOptions::default())
        .unwrap_or_else(|e| panic!("the writer's output does not read back: {e}\n{text}"))
}

/// Largest distance between the world positions of the two motions, with
/// where it is.
fn max_world_error(a: &Motion, b: &Motion) -> (f32, usize, usize) {
    assert_eq!(a.frame_count(), b.frame_count());
    assert_eq!(a.skeleton().len(), b.skeleton().len());
    let nj = a.skeleton().len();
    let (pa, pb) = (a.world_positions(), b.world_positions());
    let mut worst = (0.0f32, 0, 0);
    for (i, (x, y)) in pa.iter().zip(&pb).enumerate() {
        let d = x.distance(*y);
        assert!(d.is_finite(), "non-finite position at frame {}", i / nj);
        if d > worst.0 {
            worst = (d, i / nj, i % nj);
        }
    }
    worst
}

fn assert_world_close(a: &Motion, b: &Motion, what: &str) {
    let (d, f, j) = max_world_error(a, b);
    eprintln!("{what}: largest world position error {d:e} m");
    assert!(
        d <= TOLERANCE_M,
        "{what}: joint {} at frame {f} is {d:e} m away after the round trip (rotation {:?} became {:?})",
        a.skeleton().joint(j).name,
        a.rotations(f)[j],
        b.rotations(f)[j],
    );
}

/// Angle in radians between two rotations (sign of the quaternion ignored).
fn angle_between(a: Quat, b: Quat) -> f32 {
    // atan2 of the relative rotation's vector and scalar parts, in f64: an
    // acos of the dot product would lose everything below ~3e-4 rad in f32.
    let a = a.as_dquat().normalize();
    let b = b.as_dquat().normalize();
    let r = a.conjugate() * b;
    (2.0 * r.xyz().length().atan2(r.w.abs())) as f32
}

#[test]
fn skeleton_and_header_survive() {
    let m = motion(3, |rng, _, _| rng.rotation());
    let back = roundtrip(&m);
    assert_eq!(back.frame_count(), 3);
    assert_eq!(back.fps(), 30.0);
    assert_eq!(back.name(), "roundtrip");
    let (a, b) = (m.skeleton(), back.skeleton());
    assert_eq!(a.len(), b.len());
    for (ja, jb) in a.joints().iter().zip(b.joints()) {
        assert_eq!(ja.name, jb.name);
        assert_eq!(ja.parent, jb.parent);
        assert!(
            ja.offset.distance(jb.offset) < 1e-6,
            "offset of {}: {} became {}",
            ja.name,
            ja.offset,
            jb.offset
        );
        if let Some(e) = ja.end_site {
            let got = jb.end_site.expect("end site kept");
            assert!(e.distance(got) < 1e-6, "end site of {}", ja.name);
        }
    }
    // Local translations: the root and the moving Hips come back exactly
    // enough; the others stay at their offset.
    for f in 0..3 {
        for (ta, tb) in m.translations(f).iter().zip(back.translations(f)) {
            assert!(ta.distance(*tb) < 1e-5, "frame {f}: {ta} became {tb}");
        }
    }
}

#[test]
fn uniform_random_rotations() {
    let m = motion(200, |rng, _, _| rng.rotation());
    let back = roundtrip(&m);
    assert_world_close(&m, &back, "uniform random rotations");
    for f in 0..m.frame_count() {
        for (qa, qb) in m.rotations(f).iter().zip(back.rotations(f)) {
            let a = angle_between(*qa, *qb);
            assert!(a < 2e-5, "frame {f}: {qa:?} became {qb:?} ({a:e} rad)");
        }
    }
}

/// Rz(a) * Rx(x) * Ry(b), the writer's own order, with x at or near ±90°.
fn near_gimbal_lock(rng: &mut Rng, frame: usize) -> Quat {
    // Distances from the lock, in degrees: exactly on it and just off it.
    const EPS: [f32; 9] = [0.0, 1e-6, 1e-5, 1e-4, 1e-3, 0.01, 0.1, 0.5, 2.0];
    let eps = EPS[frame % EPS.len()];
    let sign = if (frame / EPS.len()).is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    let off = if rng.unit() < 0.5 { eps } else { -eps };
    let x = (sign * 90.0 + off).to_radians();
    let a = rng.range(-180.0, 180.0).to_radians();
    let b = rng.range(-180.0, 180.0).to_radians();
    Quat::from_rotation_z(a) * Quat::from_rotation_x(x) * Quat::from_rotation_y(b)
}

#[test]
fn rotations_near_gimbal_lock() {
    // Every joint near the lock at once: errors would add up along chains.
    let m = motion(180, |rng, f, _| near_gimbal_lock(rng, f));
    let back = roundtrip(&m);
    assert_world_close(&m, &back, "x rotation near ±90°");
    for f in 0..m.frame_count() {
        for (j, (qa, qb)) in m.rotations(f).iter().zip(back.rotations(f)).enumerate() {
            let a = angle_between(*qa, *qb);
            assert!(
                a < 2e-5,
                "frame {f} joint {j}: {qa:?} became {qb:?} ({a:e} rad)"
            );
        }
    }
}

#[test]
fn gimbal_lock_from_other_orders() {
    // Rotations that are in gimbal lock for Z X Y although built otherwise:
    // a quarter turn about X composed with arbitrary turns about Y and Z on
    // the "wrong" sides, and pure quarter and half turns.
    let m = motion(120, |rng, f, _| {
        let a = rng.range(-180.0, 180.0).to_radians();
        let b = rng.range(-180.0, 180.0).to_radians();
        let h = std::f32::consts::FRAC_PI_2;
        match f % 6 {
            0 => Quat::from_rotation_y(a) * Quat::from_rotation_x(h) * Quat::from_rotation_z(b),
            1 => Quat::from_rotation_x(-h) * Quat::from_rotation_y(a),
            2 => Quat::from_rotation_z(a) * Quat::from_rotation_x(h),
            3 => Quat::from_rotation_x(std::f32::consts::PI),
            4 => Quat::from_rotation_y(std::f32::consts::PI) * Quat::from_rotation_x(h),
            _ => Quat::from_xyzw(0.5, 0.5, 0.5, 0.5),
        }
    });
    let back = roundtrip(&m);
    assert_world_close(&m, &back, "gimbal lock from other orders");
}

#[test]
fn identity_and_small_rotations() {
    let m = motion(20, |rng, f, _| {
        if f == 0 {
            Quat::IDENTITY
        } else {
            let axis = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 1.0).normalize();
            Quat::from_axis_angle(axis, 1e-4 * f as f32)
        }
    });
    let back = roundtrip(&m);
    assert_world_close(&m, &back, "small rotations");
    // Frame 0 is the rest pose: the file says so with zeros.
    let text = bvh::to_string(&m);
    assert!(
        !text.contains("-0.000000"),
        "negative zeros in the output:\n{text}"
    );
}

#[test]
fn written_text_is_well_formed() {
    let m = motion(4, |rng, _, _| rng.rotation());
    let text = bvh::to_string(&m);
    assert!(text.starts_with("HIERARCHY\n"));
    assert!(text.contains("\nMOTION\nFrames: 4\nFrame Time: 0.0333"));
    // Root and Hips (which moves) have position channels; the rest do not.
    assert_eq!(text.matches("CHANNELS 6 ").count(), 2, "{text}");
    assert_eq!(
        text.matches("CHANNELS 3 Zrotation Xrotation Yrotation")
            .count(),
        m.skeleton().len() - 2
    );
    let values_per_frame = 6 * 2 + 3 * (m.skeleton().len() - 2);
    let frame_lines: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("Frame Time:"))
        .skip(1)
        .collect();
    assert_eq!(frame_lines.len(), 4);
    for l in frame_lines {
        assert_eq!(l.split_ascii_whitespace().count(), values_per_frame);
    }
}

#[test]
fn write_file_then_read_file() {
    let dir = std::env::temp_dir().join(format!("fingerwalk-bvh-roundtrip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join("clip.bvh");
    let m = motion(10, |rng, _, _| rng.rotation());
    bvh::write_file(&m, &path).expect("write");
    let back = bvh::read_file(&path, ReadOptions::default()).expect("read");
    assert_eq!(back.name(), "clip");
    assert_world_close(&m, &back, "file round trip");
    let _ = std::fs::remove_dir_all(&dir);
}
