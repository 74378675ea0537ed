//! Retargeting onto rigs made here from the project's own skeleton:
//! renamed (Mixamo, Unreal, Rigify, VRoid), rest pose changed (A-pose,
//! bones rolled, scaled, longer legs). Checks: identity, world bone
//! directions, bone lengths, planted feet, stride.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::bvh::{self, ReadOptions};
use fingerwalk_core::features::runs;
use fingerwalk_core::retarget::bone_map::Convention;
use fingerwalk_core::retarget::{
    BoneMap, Character, Humanoid, RetargetError, RetargetOptions, retarget,
};
use fingerwalk_core::synth::{self, Model, SynthRequest};
use fingerwalk_core::{Joint, Motion, Quat, Skeleton, Vec3};
use fingerwalk_tests::walking_bvh;

fn fixture() -> Motion {
    bvh::parse(&walking_bvh(90), "walk", ReadOptions::default()).unwrap()
}

/// A test rig: a skeleton and its rest rotations.
#[derive(Clone)]
struct Rig {
    joints: Vec<Joint>,
    rest: Vec<Quat>,
}

impl Rig {
    fn of(sk: &Skeleton) -> Self {
        Self {
            joints: sk.joints().to_vec(),
            rest: vec![Quat::IDENTITY; sk.len()],
        }
    }

    fn find(&self, name: &str) -> usize {
        self.joints.iter().position(|j| j.name == name).unwrap()
    }

    fn character(&self) -> Character {
        let sk = Skeleton::new(self.joints.clone()).unwrap();
        let map = BoneMap::detect(&sk, "test rig").unwrap();
        Character::new("test rig", sk, self.rest.clone(), map).unwrap()
    }

    /// Renames every joint the convention names (the others keep theirs).
    fn renamed(mut self, convention: Convention, prefix: &str) -> Self {
        let sk = Skeleton::new(self.joints.clone()).unwrap();
        let own = BoneMap::from_convention(&sk, Convention::Fingerwalk);
        for (bone, j) in own.iter() {
            self.joints[j].name = format!("{prefix}{}", convention.name_of(bone).unwrap());
        }
        self
    }

    /// Turns joint `j`'s rest frame by `r` without moving any joint: its
    /// children's offsets and rest rotations are turned back.
    fn reframe(&mut self, j: usize, r: Quat) {
        self.rest[j] = (self.rest[j] * r).normalize();
        for c in 0..self.joints.len() {
            if self.joints[c].parent == Some(j) {
                self.joints[c].offset = r.conjugate() * self.joints[c].offset;
                self.rest[c] = (r.conjugate() * self.rest[c]).normalize();
            }
        }
    }

    /// Every joint with a child rolled about its bone by +90 or -90 degrees
    /// (alternating).
    fn rolled(mut self) -> Self {
        for j in 0..self.joints.len() {
            let Some(c) = (0..self.joints.len()).find(|&c| self.joints[c].parent == Some(j)) else {
                continue;
            };
            let Some(axis) = self.joints[c].offset.try_normalize() else {
                continue;
            };
            let angle = if j % 2 == 0 { 90f32 } else { -90f32 };
            self.reframe(j, Quat::from_axis_angle(axis, angle.to_radians()));
        }
        self
    }

    /// Arms 45 degrees down from the T-pose (an A-pose), by rest rotations.
    fn a_pose(mut self) -> Self {
        for (name, sign) in [("UpperArm_L", -1.0f32), ("UpperArm_R", 1.0)] {
            let j = self.find(name);
            self.rest[j] = Quat::from_rotation_z(sign * 45f32.to_radians()) * self.rest[j];
        }
        self
    }

    /// The feet moved under the root joint, where they are at rest (an
    /// IK-control rig: the feet are no children of the legs).
    fn detached_feet(mut self) -> Self {
        let sk = Skeleton::new(self.joints.clone()).unwrap();
        let offsets: Vec<Vec3> = self.joints.iter().map(|j| j.offset).collect();
        let mut world = Vec::new();
        sk.world_from_local(&offsets, &self.rest, &mut world);
        for name in ["Foot_L", "Foot_R"] {
            let j = self.find(name);
            self.joints[j].parent = Some(0);
            self.joints[j].offset = world[0].inverse().transform_point(world[j].translation);
            self.rest[j] = (world[0].rotation.conjugate() * world[j].rotation).normalize();
        }
        self
    }

    fn scaled(mut self, s: f32) -> Self {
        for j in &mut self.joints {
            j.offset *= s;
        }
        self
    }

    /// Thigh and shin 1.3 times as long, the hips raised to match.
    fn longer_legs(mut self) -> Self {
        let mut extra = 0.0;
        for name in ["LowerLeg_L", "Foot_L", "LowerLeg_R", "Foot_R"] {
            let j = self.find(name);
            if name.ends_with("_L") {
                extra += self.joints[j].offset.length() * 0.3;
            }
            self.joints[j].offset *= 1.3;
        }
        let hips = self.find("Hips");
        self.joints[hips].offset.y += extra;
        self
    }
}

/// The bones with a direction, as pairs of humanoid bones.
const PAIRS: [(Humanoid, Humanoid); 15] = {
    use Humanoid::*;
    [
        (Hips, Spine),
        (Spine, Chest),
        (Chest, Neck),
        (Neck, Head),
        (LeftUpperArm, LeftLowerArm),
        (LeftLowerArm, LeftHand),
        (RightUpperArm, RightLowerArm),
        (RightLowerArm, RightHand),
        (LeftUpperLeg, LeftLowerLeg),
        (LeftLowerLeg, LeftFoot),
        (LeftFoot, LeftToes),
        (RightUpperLeg, RightLowerLeg),
        (RightLowerLeg, RightFoot),
        (RightFoot, RightToes),
        (LeftShoulder, LeftUpperArm),
    ]
};

/// The largest angle (degrees) between a source bone and its target bone
/// over every frame, skipping `skip` bones.
fn worst_direction_deg(
    src: &Motion,
    src_map: &BoneMap,
    out: &Motion,
    out_map: &BoneMap,
    skip: &[Humanoid],
) -> f32 {
    let (ps, pt) = (src.world_positions(), out.world_positions());
    let (ns, nt) = (src.skeleton().len(), out.skeleton().len());
    let mut worst = 0f32;
    let mut checked = 0;
    for f in 0..src.frame_count() {
        for (a, b) in PAIRS {
            if skip.contains(&a) {
                continue;
            }
            let (Some(sa), Some(sb), Some(ta), Some(tb)) = (
                src_map.get(a),
                src_map.get(b),
                out_map.get(a),
                out_map.get(b),
            ) else {
                continue;
            };
            let ds = (ps[f * ns + sb] - ps[f * ns + sa]).normalize();
            let dt = (pt[f * nt + tb] - pt[f * nt + ta]).normalize();
            worst = worst.max(ds.dot(dt).clamp(-1.0, 1.0).acos().to_degrees());
            checked += 1;
        }
    }
    assert!(checked >= 5 * src.frame_count(), "{checked} bone checks");
    worst
}

/// The largest change (metres) of any bone's length on any frame against
/// the target's rest: parent to child, and for a detached bone (an IK
/// control placed by the bone above it) that bone to it.
fn worst_length_change(out: &Motion, target: &Character) -> f32 {
    let sk = out.skeleton();
    let rest: Vec<Vec3> = target.rest_world().iter().map(|w| w.translation).collect();
    let p = out.world_positions();
    let nj = sk.len();
    // The joint that travels: the hips, or the joint that carries them.
    let hips = fingerwalk_core::retarget::transfer::travel_joint(target);
    let detached = fingerwalk_core::retarget::transfer::detached_bones(target);
    let mut worst = 0f32;
    for f in 0..out.frame_count() {
        for j in 0..nj {
            let above = match detached.iter().find(|d| d.joint == j) {
                Some(d) => d.above,
                None if j == hips => continue,
                None => match sk.parent(j) {
                    Some(parent) => parent,
                    None => continue,
                },
            };
            let now = p[f * nj + j].distance(p[f * nj + above]);
            worst = worst.max((now - rest[j].distance(rest[above])).abs());
        }
    }
    worst
}

fn no_ik() -> RetargetOptions {
    RetargetOptions {
        foot_ik: false,
        contacts: None,
    }
}

#[test]
fn onto_its_own_skeleton_is_the_identity() {
    let src = fixture();
    let rig = Character::detect("fixture", src.skeleton().clone()).unwrap();
    let out = retarget(&src, &rig, &rig, &no_ik()).unwrap();
    let (a, b) = (src.world_positions(), out.world_positions());
    let worst = a
        .iter()
        .zip(&b)
        .map(|(p, q)| p.distance(*q))
        .fold(0f32, f32::max);
    assert!(worst < 1e-6, "identity moved a joint by {worst} m");
    assert_eq!(out.frame_count(), src.frame_count());
    assert_eq!(out.fps(), src.fps());
}

#[test]
fn renamed_and_reposed_rigs_show_the_same_bone_directions() {
    let src = fixture();
    let source = Character::detect("fixture", src.skeleton().clone()).unwrap();
    let base = Rig::of(src.skeleton());
    let cases: Vec<(&str, Rig)> = vec![
        (
            "mixamo",
            base.clone().renamed(Convention::Mixamo, "mixamorig7:"),
        ),
        (
            "unreal a-pose",
            base.clone().a_pose().renamed(Convention::Unreal, ""),
        ),
        (
            "rigify rolled",
            base.clone().rolled().renamed(Convention::Rigify, ""),
        ),
        ("vroid", base.clone().renamed(Convention::Vroid, "")),
        ("scaled 0.5", base.clone().scaled(0.5).rolled()),
        ("scaled 1.3 a-pose", base.clone().scaled(1.3).a_pose()),
        (
            "longer legs",
            base.clone()
                .longer_legs()
                .renamed(Convention::Mixamo, "mixamorig:"),
        ),
        (
            "everything",
            base.clone().longer_legs().a_pose().rolled().scaled(1.3),
        ),
        ("detached feet", base.clone().detached_feet().rolled()),
    ];
    for (what, rig) in cases {
        let target = rig.character();
        let out = retarget(&src, &source, &target, &no_ik()).unwrap();
        let deg = worst_direction_deg(&src, source.map(), &out, target.map(), &[]);
        assert!(
            deg < 0.5,
            "{what}: a bone is {deg} degrees off the source's"
        );
        let dl = worst_length_change(&out, &target);
        assert!(dl < 1e-5, "{what}: a bone's length changed by {dl} m");
    }
}

#[test]
fn the_hips_travel_with_the_hip_height() {
    let src = fixture();
    let source = Character::detect("fixture", src.skeleton().clone()).unwrap();
    let target = Rig::of(src.skeleton()).scaled(0.5).character();
    let out = retarget(&src, &source, &target, &no_ik()).unwrap();
    let hips = source.map().get(Humanoid::Hips).unwrap();
    let (a, b) = (src.world_positions(), out.world_positions());
    let nj = src.skeleton().len();
    let last = src.frame_count() - 1;
    let travel = |p: &[Vec3]| p[last * nj + hips] - p[hips];
    let ratio = travel(&b).length() / travel(&a).length();
    assert!((ratio - 0.5).abs() < 1e-4, "travel ratio {ratio}");
}

#[test]
fn missing_bones_are_named() {
    let src = fixture();
    let mut rig = Rig::of(src.skeleton());
    let foot = rig.find("Foot_L");
    rig.joints[foot].name = "LeftAnkleThing".into();
    let sk = Skeleton::new(rig.joints).unwrap();
    let e = BoneMap::detect(&sk, "robot.glb").unwrap_err();
    assert!(matches!(e, RetargetError::MissingBones { .. }));
    let msg = e.to_string();
    assert!(
        msg.contains("robot.glb") && msg.contains("leftFoot"),
        "{msg}"
    );
    assert!(msg.contains("--map"), "{msg}");
    // A map file names it.
    let path = std::path::Path::new("robot.map.json");
    let map = BoneMap::with_map_json(&sk, r#"{"leftFoot": "LeftAnkleThing"}"#, path).unwrap();
    assert_eq!(map.get(Humanoid::LeftFoot), sk.find("LeftAnkleThing"));
    let e = BoneMap::with_map_json(&sk, r#"{"leftFoot": "Nope"}"#, path).unwrap_err();
    assert!(e.to_string().contains("Nope"), "{e}");
    let e = BoneMap::with_map_json(&sk, r#"{"leftFut": "Foot_R"}"#, path).unwrap_err();
    assert!(e.to_string().contains("leftFut"), "{e}");
    let e = BoneMap::with_map_json(&sk, "[1, 2]", path).unwrap_err();
    assert!(e.to_string().starts_with("robot.map.json: "), "{e}");
}

/// A synthesized walk from the sample session, and its contacts.
fn synthesized_walk() -> (Motion, [Vec<bool>; 2]) {
    let model = Model::builtin().unwrap();
    let root = fingerwalk_tests::workspace_root();
    let session =
        fingerwalk_core::session::Session::load(&root.join("samples/walk.fwalk.json")).unwrap();
    let r = synth::synthesize(&model, &SynthRequest::new(&session)).unwrap();
    let contacts = r.contacts();
    (r.cleaned, contacts)
}

/// Per foot: the mean ankle position over each contact (frames inside it,
/// past the fade), and the mean skate (metres per frame) over contacts.
fn plants(m: &Motion, ankles: [usize; 2], contacts: &[Vec<bool>; 2]) -> ([Vec<Vec3>; 2], f32) {
    let p = m.world_positions();
    let nj = m.skeleton().len();
    let mut skate = (0.0, 0);
    let means = [0, 1].map(|k| {
        runs(&contacts[k], true)
            .into_iter()
            .filter(|(a, b)| b - a >= 4)
            .map(|(a, b)| {
                for f in a..b - 1 {
                    let d = p[(f + 1) * nj + ankles[k]] - p[f * nj + ankles[k]];
                    skate.0 += Vec3::new(d.x, 0.0, d.z).length();
                    skate.1 += 1;
                }
                (a..b).map(|f| p[f * nj + ankles[k]]).sum::<Vec3>() / (b - a) as f32
            })
            .collect()
    });
    (means, skate.0 / skate.1.max(1) as f32)
}

#[test]
fn planted_feet_stay_planted_at_the_targets_ankle_height() {
    let (src, contacts) = synthesized_walk();
    let source = Character::detect("model", src.skeleton().clone()).unwrap();
    let feet = |c: &Character| Humanoid::FEET.map(|f| c.map().get(f).unwrap());
    let (src_plants, src_skate) = plants(&src, feet(&source), &contacts);
    // Targets that stand in their rest pose (the dataset's skeleton rests
    // with every bone along +X): the fixture's T-pose skeleton.
    let base = Rig::of(fixture().skeleton());
    let options = RetargetOptions {
        foot_ik: true,
        contacts: Some(contacts.clone()),
    };
    for (what, rig) in [
        ("scaled 0.5", base.clone().scaled(0.5).rolled()),
        ("scaled 1.3", base.clone().scaled(1.3).a_pose()),
        (
            "longer legs",
            base.clone().longer_legs().renamed(Convention::Unreal, ""),
        ),
        ("detached feet", base.clone().detached_feet().scaled(1.3)),
    ] {
        let target = rig.character();
        let out = retarget(&src, &source, &target, &options).unwrap();
        let ratio = target.hip_height() / source.hip_height();
        // Height: every contact frame's ankle at the rest ankle height.
        let p = out.world_positions();
        let nj = out.skeleton().len();
        let rest = target.rest_ankle_heights();
        let mut worst = 0f32;
        for k in 0..2 {
            for (f, &down) in contacts[k].iter().enumerate() {
                if down {
                    let y = p[f * nj + feet(&target)[k]].y;
                    worst = worst.max((y - rest[k]).abs());
                }
            }
        }
        assert!(
            worst < 0.005,
            "{what}: a planted ankle is {worst} m off its rest height"
        );
        // Upright: the head above the hips above both ankles, every frame;
        // the left foot on the character's left (+X at rest, facing +Z).
        let j = |b: Humanoid| target.map().get(b).unwrap();
        for f in 0..out.frame_count() {
            let y = |b| p[f * nj + j(b)].y;
            assert!(
                y(Humanoid::Head) > y(Humanoid::Hips) + 0.2 * ratio,
                "{what}: frame {f}"
            );
            for foot in Humanoid::FEET {
                assert!(
                    y(Humanoid::Hips) > y(foot) + 0.4 * ratio,
                    "{what}: frame {f}"
                );
            }
        }
        // Skate: no worse than the source's, scaled.
        let (out_plants, out_skate) = plants(&out, feet(&target), &contacts);
        assert!(
            out_skate <= src_skate * ratio + 1e-4,
            "{what}: skate {out_skate} m/frame, source {src_skate} (x {ratio})"
        );
        // Stride: successive plants of each foot, scaled with the hips.
        for k in 0..2 {
            assert!(src_plants[k].len() >= 3, "{} plants", src_plants[k].len());
            for i in 1..src_plants[k].len() {
                let flat = |v: Vec3| Vec3::new(v.x, 0.0, v.z);
                let s = flat(src_plants[k][i] - src_plants[k][i - 1]).length();
                let t = flat(out_plants[k][i] - out_plants[k][i - 1]).length();
                if s > 0.2 {
                    let r = t / s / ratio;
                    assert!(
                        (r - 1.0).abs() < 0.02,
                        "{what}: stride ratio {r} of the hip ratio"
                    );
                }
            }
        }
        // The upper body still follows the source exactly.
        let deg = worst_direction_deg(
            &src,
            source.map(),
            &out,
            target.map(),
            &[
                Humanoid::LeftUpperLeg,
                Humanoid::LeftLowerLeg,
                Humanoid::LeftFoot,
                Humanoid::RightUpperLeg,
                Humanoid::RightLowerLeg,
                Humanoid::RightFoot,
            ],
        );
        assert!(deg < 0.5, "{what}: an upper-body bone is {deg} degrees off");
        assert!(worst_length_change(&out, &target) < 1e-5, "{what}: lengths");
        // The knees do not swing: the largest per-frame move of a knee
        // against its hip, in thigh lengths, is within 1.4 times the
        // source's (the knee of a nearly straight leg used to flip
        // sideways: 0.40 m in a frame on the 1.3x A-pose rig, 3.4 times
        // the source's).
        let src_swing = knee_swing(&src, &source);
        let out_swing = knee_swing(&out, &target);
        eprintln!("{what}: knee swing {out_swing:.4} thighs/frame, source {src_swing:.4}");
        assert!(
            out_swing <= src_swing * 1.4,
            "{what}: a knee moves {out_swing:.3} thigh lengths in a frame against its hip (source {src_swing:.3})"
        );
    }
}

/// The largest per-frame move of either knee relative to its hip joint,
/// in thigh lengths (rigs of other proportions compare).
fn knee_swing(m: &Motion, c: &Character) -> f32 {
    let p = m.world_positions();
    let nj = m.skeleton().len();
    let j = |b: Humanoid| c.map().get(b).unwrap();
    let legs = [
        (Humanoid::LeftUpperLeg, Humanoid::LeftLowerLeg),
        (Humanoid::RightUpperLeg, Humanoid::RightLowerLeg),
    ];
    let mut worst = 0f32;
    for (hip, knee) in legs {
        let rel = |f: usize| p[f * nj + j(knee)] - p[f * nj + j(hip)];
        let thigh = rel(0).length();
        for f in 1..m.frame_count() {
            worst = worst.max(rel(f).distance(rel(f - 1)) / thigh);
        }
    }
    worst
}

#[test]
fn detected_contacts_on_a_synthesized_walk() {
    let (src, contacts) = synthesized_walk();
    let source = Character::detect("model", src.skeleton().clone()).unwrap();
    let detected = fingerwalk_core::retarget::foot_ik::detect_contacts(&src, &source);
    for k in 0..2 {
        let agree = detected[k]
            .iter()
            .zip(&contacts[k])
            .filter(|(a, b)| a == b)
            .count();
        let frac = agree as f32 / src.frame_count() as f32;
        assert!(
            frac > 0.8,
            "foot {k}: the detector agrees on {frac} of frames"
        );
    }
}

/// RobotExpressive and the character read from it with the shipped map
/// (skin 0); None (a skip) without the data.
fn robot_expressive(test: &str) -> Option<(std::path::PathBuf, Character)> {
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    let robot = fingerwalk_tests::robot_expressive(test)?;
    let map = fingerwalk_tests::workspace_root().join("samples/robot_expressive.map.json");
    let options = CharacterOptions {
        map: Some(&map),
        skin: Some(0),
    };
    let target = read_character(&robot, &options).unwrap();
    Some((robot, target))
}

/// RobotExpressive (CC0, its own bone names, feet that are IK controls
/// under the root bone) with the shipped map: a synthesized walk on it
/// stands upright, plants its feet at its rest ankle height and keeps its
/// upper body on the source's bone directions. Skips without the data.
#[test]
fn a_synthesized_walk_on_robot_expressive() {
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    let Some((robot, target)) = robot_expressive("a_synthesized_walk_on_robot_expressive") else {
        return;
    };
    // Not found by name alone: the map is needed.
    let no_map = read_character(
        &robot,
        &CharacterOptions {
            map: None,
            skin: Some(0),
        },
    );
    assert!(no_map.is_err());
    let (src, contacts) = synthesized_walk();
    let source = Character::detect("model", src.skeleton().clone()).unwrap();
    let out = retarget(
        &src,
        &source,
        &target,
        &RetargetOptions {
            foot_ik: true,
            contacts: Some(contacts.clone()),
        },
    )
    .unwrap();
    let ratio = target.hip_height() / source.hip_height();
    eprintln!(
        "RobotExpressive: hip height {:.3} m, rest ankles {:?}",
        target.hip_height(),
        target.rest_ankle_heights()
    );
    let (src_swing, out_swing) = (knee_swing(&src, &source), knee_swing(&out, &target));
    eprintln!("RobotExpressive: knee swing {out_swing:.4} thighs/frame, source {src_swing:.4}");
    assert!(
        out_swing <= src_swing * 1.4,
        "a knee moves {out_swing:.3} thigh lengths in a frame against its hip (source {src_swing:.3})"
    );
    let p = out.world_positions();
    let nj = out.skeleton().len();
    let j = |b: Humanoid| target.map().get(b).unwrap();
    let rest = target.rest_ankle_heights();
    for f in 0..out.frame_count() {
        let y = |b| p[f * nj + j(b)].y;
        assert!(
            y(Humanoid::Head) > y(Humanoid::Hips) + 0.1 * ratio,
            "frame {f}"
        );
        for (k, foot) in Humanoid::FEET.into_iter().enumerate() {
            assert!(y(Humanoid::Hips) > y(foot) + 0.3 * ratio, "frame {f}");
            if contacts[k][f] {
                let d = (y(foot) - rest[k]).abs();
                assert!(
                    d < 0.005,
                    "frame {f}: planted ankle {d} m off its rest height"
                );
            }
        }
    }
    let deg = worst_direction_deg(
        &src,
        source.map(),
        &out,
        target.map(),
        &[
            Humanoid::LeftUpperLeg,
            Humanoid::LeftLowerLeg,
            Humanoid::LeftFoot,
            Humanoid::RightUpperLeg,
            Humanoid::RightLowerLeg,
            Humanoid::RightFoot,
        ],
    );
    assert!(deg < 0.5, "an upper-body bone is {deg} degrees off");
    let dl = worst_length_change(&out, &target);
    assert!(dl < 1e-4, "a bone's length changed by {dl} m");
}

/// The fixture's skeleton as a `.gltf` of nodes named `bone_N` (no
/// convention), with VRM's humanoid map: 1.0 (`VRMC_vrm`, facing +Z) or
/// 0.x (`VRM`, facing -Z: every offset turned half a turn about +Y).
fn vrm_gltf(dir: &std::path::Path, version_1: bool) -> std::path::PathBuf {
    let src = fixture();
    let sk = src.skeleton();
    let own = BoneMap::from_convention(sk, Convention::Fingerwalk);
    let nodes: Vec<serde_json::Value> = (0..sk.len())
        .map(|j| {
            let mut o = sk.joint(j).offset;
            if !version_1 {
                o = Vec3::new(-o.x, o.y, -o.z);
            }
            let kids: Vec<usize> = sk.children(j).collect();
            let mut n =
                serde_json::json!({"name": format!("bone_{j}"), "translation": o.to_array()});
            if !kids.is_empty() {
                n["children"] = serde_json::json!(kids);
            }
            n
        })
        .collect();
    let ext = if version_1 {
        let bones: serde_json::Map<String, serde_json::Value> = own
            .iter()
            .map(|(b, j)| (b.name().to_owned(), serde_json::json!({"node": j})))
            .collect();
        serde_json::json!({"VRMC_vrm": {"specVersion": "1.0", "humanoid": {"humanBones": bones}}})
    } else {
        let bones: Vec<serde_json::Value> = own
            .iter()
            .map(|(b, j)| serde_json::json!({"bone": b.name(), "node": j}))
            .collect();
        serde_json::json!({"VRM": {"humanoid": {"humanBones": bones}}})
    };
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": [if version_1 { "VRMC_vrm" } else { "VRM" }],
        "extensions": ext,
        "nodes": nodes,
        "skins": [{"joints": (0..sk.len()).collect::<Vec<_>>()}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    });
    let path = dir.join(if version_1 { "vrm1.gltf" } else { "vrm0.gltf" });
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    path
}

#[test]
fn vrm_humanoid_maps_are_read_and_facing_does_not_matter() {
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    let dir = fingerwalk_tests::scratch_dir("retarget-vrm");
    let src = fixture();
    let source = Character::detect("fixture", src.skeleton().clone()).unwrap();
    for version_1 in [true, false] {
        let path = vrm_gltf(&dir, version_1);
        let target = read_character(&path, &CharacterOptions::default()).unwrap();
        assert_eq!(
            target.map().get(Humanoid::LeftFoot),
            target
                .skeleton()
                .find(&format!("bone_{}", src.skeleton().find("Foot_L").unwrap()))
        );
        let out = retarget(&src, &source, &target, &no_ik()).unwrap();
        let deg = worst_direction_deg(&src, source.map(), &out, target.map(), &[]);
        assert!(
            deg < 0.5,
            "VRM {}: a bone is {deg} degrees off",
            if version_1 { "1.0" } else { "0.x" }
        );
        assert!(worst_length_change(&out, &target) < 1e-5);
    }
}

/// `motion` (retargeted onto the character file `character`, skin `skin`)
/// written into a copy of it at `out`, then read back node by node: every
/// joint where fingerwalk's own FK puts it (1e-4 m), and each of `meshes`
/// (nodes that are no joints, or joints that the map leaves out) walking
/// along: over the take it travels as the hips do (within a third of the
/// hips' travel), so none is left behind at the start. `rigid`: meshes
/// that hang on the hips' carrier, whose distance to the hips must not
/// change (1 mm). Returns the hips' travel, metres.
fn meshes_walk_along(
    character: &std::path::Path,
    skin: Option<usize>,
    motion: &Motion,
    out: &std::path::Path,
    meshes: &[&str],
    rigid: &[&str],
) -> f32 {
    use fingerwalk_tests::character_rig::node_world_positions;
    fingerwalk_exporters::character_glb::write(character, skin, motion, out).unwrap();
    let n = motion.frame_count();
    let keys: Vec<usize> = (0..n).step_by(10).chain([n - 1]).collect();
    let nodes = node_world_positions(out, &keys);
    let nj = motion.skeleton().len();
    let own = motion.world_positions();
    let mut worst = 0f32;
    for (i, &k) in keys.iter().enumerate() {
        for (j, joint) in motion.skeleton().joints().iter().enumerate() {
            let d = own[k * nj + j].distance(nodes[i][&joint.name]);
            worst = worst.max(d);
        }
    }
    assert!(
        worst < 1e-4,
        "a joint node is {worst} m from fingerwalk's FK"
    );
    let hips = motion.skeleton().find("Hips").unwrap();
    let hips_name = &motion.skeleton().joints()[hips].name;
    let flat = |v: Vec3| Vec3::new(v.x, 0.0, v.z);
    let (first, last) = (&nodes[0], &nodes[keys.len() - 1]);
    let travel = flat(last[hips_name] - first[hips_name]);
    for name in meshes {
        let moved = flat(last[*name] - first[*name]);
        assert!(
            moved.distance(travel) < travel.length() / 3.0,
            "{name} moved {moved} over the take, the hips {travel}"
        );
    }
    for name in rigid {
        let d0 = first[*name].distance(first[hips_name]);
        for (i, frame) in nodes.iter().enumerate() {
            let d = frame[*name].distance(frame[hips_name]);
            assert!(
                (d - d0).abs() < 1e-3,
                "key {}: {name} is {d} m from the hips, {d0} m at the start",
                keys[i]
            );
        }
    }
    travel.length()
}

/// A rig with a `Body` joint between the root and the hips that carries
/// the legs and a mesh, a node between two joints that is no joint (turned,
/// moved, with a mesh) and a mesh on a group node below the head
/// (`character_rig::odd_rig`): read as a character (the node between the
/// joints is a joint of its skeleton, holding its rest pose), a synthesized
/// walk on it moves every mesh along and the Body with the hips.
#[test]
fn meshes_on_nodes_between_and_below_joints_walk_along() {
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    use fingerwalk_tests::character_rig::{ODD_RIG_MESHES, odd_rig};
    let dir = fingerwalk_tests::scratch_dir("retarget-odd-rig");
    let rig = odd_rig(&dir);
    let target = read_character(&rig, &CharacterOptions::default()).unwrap();
    let sk = target.skeleton();
    let so = sk.find("SpineOffset").expect("the node between joints");
    assert_eq!(sk.parent(so), sk.find("Spine"));
    assert_eq!(sk.parent(sk.find("Chest").unwrap()), Some(so));
    let (src, contacts) = synthesized_walk();
    let source = Character::detect("model", src.skeleton().clone()).unwrap();
    let options = RetargetOptions {
        foot_ik: true,
        contacts: Some(contacts),
    };
    let out = retarget(&src, &source, &target, &options).unwrap();
    let travel = meshes_walk_along(
        &rig,
        None,
        &out,
        &dir.join("walk_on_odd_rig.glb"),
        &ODD_RIG_MESHES,
        &["PelvisBox", "Body"],
    );
    assert!(travel > 2.0, "the hips travel only {travel} m");
    // fingerwalk reads its own output back, the node between joints too.
    let back =
        fingerwalk_exporters::gltf_reader::read_file(&dir.join("walk_on_odd_rig.glb")).unwrap();
    assert_eq!(back.frame_count(), out.frame_count());
    assert!(back.skeleton().find("SpineOffset").is_some());
}

/// RobotExpressive's torso meshes (`Torso_2`, `Torso_3`, on the node
/// `Torso` under the joint `Body`, which carries the hips and the legs)
/// walk with the rest of it; so does every other mesh of the file.
/// Skips without the data.
#[test]
fn robot_expressive_meshes_walk_along() {
    let Some((robot, target)) = robot_expressive("robot_expressive_meshes_walk_along") else {
        return;
    };
    let (src, contacts) = synthesized_walk();
    let source = Character::detect("model", src.skeleton().clone()).unwrap();
    let options = RetargetOptions {
        foot_ik: true,
        contacts: Some(contacts),
    };
    let out = retarget(&src, &source, &target, &options).unwrap();
    // Every node with a mesh that is not skinned (the hands' skinned
    // meshes sit on nodes outside the rig, which do not move).
    let (json, _) = fingerwalk_tests::character_rig::glb_chunks(&std::fs::read(&robot).unwrap());
    let meshes: Vec<String> = json["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|n| n.get("mesh").is_some() && n.get("skin").is_none())
        .filter_map(|n| n["name"].as_str().map(str::to_owned))
        .collect();
    assert!(meshes.iter().any(|m| m == "Torso_2"), "{meshes:?}");
    let meshes: Vec<&str> = meshes.iter().map(String::as_str).collect();
    let dir = fingerwalk_tests::scratch_dir("retarget-robot-meshes");
    let travel = meshes_walk_along(
        &robot,
        Some(0),
        &out,
        &dir.join("robot_walk.glb"),
        &meshes,
        &["Torso", "Torso_2", "Torso_3", "Body"],
    );
    assert!(travel > 2.0, "the hips travel only {travel} m");
}
