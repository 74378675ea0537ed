//! Retargeting a 60 s take (1800 frames) onto another rig, the synthesis
//! excluded: the target is 100 ms. The take is a walk with a turn
//! synthesized once with the built-in model; the target is the model's
//! skeleton renamed in Mixamo's style, 1.3 times as large, with its arms in
//! an A-pose; the whole of `retarget` (transfer and foot IK) is timed as the
//! median of several runs.

use std::time::Instant;

use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::retarget::bone_map::Convention;
use fingerwalk_core::retarget::{BoneMap, Character, RetargetOptions, retarget};
use fingerwalk_core::synth::{self, Model};
use fingerwalk_core::{Quat, Skeleton};

/// The budget for retargeting a 60 s take.
const TARGET_MS: f64 = 100.0;
const RUNS: usize = 11;

fn main() {
    let model = Model::builtin().expect("built-in model");
    let mut p = GeneratorParams::walk_with_turn();
    p.duration_secs = 60.0;
    let session = generate(&p);
    let s = synth::synthesize(&model, &synth::SynthRequest::new(&session)).expect("synth");
    let contacts: [Vec<bool>; 2] = s.contacts();
    let motion = s.cleaned;
    let source = Character::detect("model", motion.skeleton().clone()).expect("source rig");

    let own = BoneMap::from_convention(motion.skeleton(), Convention::Fingerwalk);
    let mut joints = motion.skeleton().joints().to_vec();
    let mut rest = vec![Quat::IDENTITY; joints.len()];
    for (bone, j) in own.iter() {
        joints[j].name = format!(
            "mixamorig:{}",
            Convention::Mixamo.name_of(bone).expect("a Mixamo name")
        );
        if bone == fingerwalk_core::retarget::Humanoid::LeftUpperArm {
            rest[j] = Quat::from_rotation_z(-45f32.to_radians());
        }
        if bone == fingerwalk_core::retarget::Humanoid::RightUpperArm {
            rest[j] = Quat::from_rotation_z(45f32.to_radians());
        }
    }
    for j in &mut joints {
        j.offset *= 1.3;
    }
    let sk = Skeleton::new(joints).expect("skeleton");
    let map = BoneMap::detect(&sk, "target").expect("target bones");
    let target = Character::new("target", sk, rest, map).expect("target rig");
    let options = RetargetOptions {
        foot_ik: true,
        contacts: Some(contacts),
    };

    let mut times = Vec::with_capacity(RUNS);
    for _ in 0..RUNS {
        let t = Instant::now();
        let out = retarget(&motion, &source, &target, &options).expect("retarget");
        times.push(t.elapsed().as_secs_f64() * 1e3);
        assert_eq!(out.frame_count(), motion.frame_count());
    }
    times.sort_by(f64::total_cmp);
    let median = times[RUNS / 2];
    println!(
        "retarget: {} frames x {} joints: median {median:.2} ms, min {:.2} ms, max {:.2} ms over {RUNS} runs (target <= {TARGET_MS} ms)",
        motion.frame_count(),
        motion.skeleton().len(),
        times[0],
        times[RUNS - 1],
    );
    if median > TARGET_MS {
        eprintln!("retarget: median {median:.2} ms is over the {TARGET_MS} ms target");
    }
}
