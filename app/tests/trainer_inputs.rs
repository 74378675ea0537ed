//! The network inputs are defined once, checked by value: the trainer's
//! assembly (`training/dump_inputs.py`, which calls the same
//! `Trainer.movement_input` and `Trainer.pose_inputs` as training) and the
//! synthesis stream's (`core::synth::inputs`) on the same frames of a
//! project-made clip, teacher forced, give the same numbers.
//!
//! Needs the trainer's venv; skips without it unless
//! `FINGERWALK_REQUIRE_TRAINER=1` (as in CI).

mod common;

use std::process::Command;

use fingerwalk_core::features;
use fingerwalk_core::pose::StateLayout;
use fingerwalk_core::rig::Rig;
use fingerwalk_core::synth::{Model, inputs};
use fingerwalk_tests::{scratch_dir, trainer_python, walking_bvh, workspace_root};

/// Python's float64 JSON numbers as f32.
fn f32s(v: &serde_json::Value) -> Vec<f32> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|x| x.as_f64())
                .map(|x| x as f32)
                .collect()
        })
        .unwrap_or_default()
}

fn assert_close(what: &str, step: usize, rust: &[f32], python: &[f32]) {
    assert_eq!(rust.len(), python.len(), "{what} at step {step}: lengths");
    for (i, (a, b)) in rust.iter().zip(python).enumerate() {
        assert!(
            (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
            "{what} at step {step}, value {i}: Rust {a}, trainer {b}"
        );
    }
}

#[test]
fn trainer_and_stream_assemble_the_same_inputs() {
    let Some(python) = trainer_python("trainer_and_stream_assemble_the_same_inputs") else {
        return;
    };
    let root = scratch_dir("trainer-inputs");
    let clips = root.join("clips");
    std::fs::create_dir_all(&clips).expect("dir");
    let clip = clips.join("dataset-2_walk_elderly_000.bvh");
    std::fs::write(&clip, walking_bvh(90)).expect("write clip");
    let data = root.join("one");
    common::make_dataset(&clips, &data, &[]);
    let dump = root.join("inputs.json");
    let o = Command::new(&python)
        .current_dir(workspace_root())
        .args(["-m", "training.dump_inputs", "--clip", "0", "--data"])
        .arg(data.with_extension("safetensors"))
        .arg("--out")
        .arg(&dump)
        .output()
        .expect("run training.dump_inputs");
    assert!(
        o.status.success(),
        "dump_inputs failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let py: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&dump).expect("read the dump")).expect("JSON");

    // The same clip as the synthesis sees it.
    let motion = fingerwalk_core::bvh::read_file(&clip, Default::default()).expect("BVH");
    let feats = features::compute(&motion).expect("features");
    let rig = Rig::detect(motion.skeleton()).expect("rig");
    let layout = StateLayout::new(motion.skeleton(), &rig);
    let dim = layout.dim();
    let states = layout.states(&motion, &feats);
    let frames = feats.inputs();
    let n = frames.len();
    assert_eq!(
        py["frames"].as_u64(),
        Some(n as u64),
        "the dataset holds the clip's frames"
    );
    let model = Model::builtin().expect("model");
    let lookahead = model.meta.lookahead_frames;
    assert_eq!(
        py["lookahead"].as_u64(),
        Some(lookahead as u64),
        "the trainer's LOOKAHEAD"
    );
    let styles: Vec<String> = py["styles"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|s| s.as_str().map(str::to_owned))
                .collect()
        })
        .unwrap_or_default();
    let style_index = styles
        .iter()
        .position(|s| s == "elderly")
        .map(|i| i + 1)
        .expect("the clip's style is in the dataset");
    assert_eq!(
        py["style"].as_u64(),
        Some(style_index as u64),
        "style index"
    );
    let style = inputs::style_one_hot(styles.len() + 1, style_index);

    let steps = py["steps"].as_array().expect("steps");
    assert_eq!(steps.len(), n - 1);
    let (mut x_move, mut x_gate, mut x_pose) = (Vec::new(), Vec::new(), Vec::new());
    for (t, step) in steps.iter().enumerate() {
        let contact = inputs::contact_input(&frames[t + 1]);
        let target_yaw = frames[(t + lookahead).min(n - 1)].target_yaw;
        let target = inputs::target_input(target_yaw, feats.yaw[t], model.meta.max_turn_rad);
        let rd_prev = feats.root_delta(t.saturating_sub(1));
        inputs::movement_input(&mut x_move, &rd_prev, &contact, &target, &style);
        let state = &states[t * dim..(t + 1) * dim];
        inputs::pose_inputs(
            &mut x_gate,
            &mut x_pose,
            &contact,
            &target,
            state,
            &style,
            &feats.root_delta(t),
        );
        assert_close("movement input", t, &x_move, &f32s(&step["x_move"]));
        assert_close("gate input", t, &x_gate, &f32s(&step["x_gate"]));
        assert_close("pose input", t, &x_pose, &f32s(&step["x_pose"]));
    }
    // The comparison covered both branches of the contact input: a foot
    // down (its pad counts) and a foot up (its pad is zeroed).
    let down = frames.iter().flat_map(|f| f.contact).filter(|&c| c).count();
    let up = 2 * n - down;
    assert!(down > 0 && up > 0, "{down} foot-frames down, {up} up");
}
