//! Synthesis with the shipped model: metadata, tract against PyTorch,
//! stability, stream = whole take, and clear errors for bad models.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::features::InputFrame;
use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::mocap_session::session_inputs;
use fingerwalk_core::synth::{self, Model, ModelFiles, Stream, SynthOptions, target_ahead};
use fingerwalk_tests::{scratch_dir, workspace_root};

fn model() -> Model {
    Model::builtin().expect("the built-in model loads")
}

#[test]
fn shipped_model_matches_the_code_layout() {
    let m = model();
    assert_eq!(
        m.meta.feature_version,
        fingerwalk_core::features::FEATURE_VERSION
    );
    assert_eq!(m.meta.state.dim, m.layout.dim());
    assert_eq!(m.meta.fps, 30.0);
    assert!(m.meta.styles.iter().any(|s| s == "normal"));
    assert_eq!(m.style_index(None), Some(0));
    assert_eq!(m.style_index(Some("no-such-style")), None);
}

#[test]
fn tract_matches_pytorch_on_the_recorded_frames() {
    let check: serde_json::Value = serde_json::from_slice(
        &std::fs::read(workspace_root().join("models/check.json")).expect("models/check.json"),
    )
    .expect("json");
    let m = model();
    let f32s = |v: &serde_json::Value| -> Vec<f32> {
        v.as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number") as f32)
            .collect()
    };
    let mut worst = 0f32;
    let mut nets = m.raw_networks().expect("run states");
    let frames = check["frames"].as_array().expect("frames");
    assert!(!frames.is_empty());
    for fr in frames {
        let mv = &fr["movement"];
        let (rd, h) = nets
            .run_movement(&f32s(&mv["x"]), &f32s(&mv["h"]))
            .expect("movement runs");
        for (a, b) in rd
            .iter()
            .chain(&h)
            .zip(f32s(&mv["root_delta"]).iter().chain(&f32s(&mv["h_out"])))
        {
            worst = worst.max((a - b).abs());
        }
        let p = &fr["pose"];
        let [s, h, w] = nets
            .run_pose(&f32s(&p["x_gate"]), &f32s(&p["h"]), &f32s(&p["x"]))
            .expect("pose runs");
        let want: Vec<f32> = [f32s(&p["state"]), f32s(&p["h_out"]), f32s(&p["weights"])].concat();
        for (a, b) in s.iter().chain(&h).chain(&w).zip(&want) {
            worst = worst.max((a - b).abs());
        }
    }
    eprintln!("tract vs PyTorch: max abs difference {worst:.3e}");
    assert!(worst < 1e-4, "tract differs from PyTorch by {worst}");
}

fn check_motion(motion: &fingerwalk_core::Motion, model: &Model) {
    let sk = motion.skeleton();
    let hips = model.rig.hips;
    let mut world = Vec::new();
    for f in 0..motion.frame_count() {
        motion.world_transforms(f, &mut world);
        let h = world[hips].translation.y;
        assert!((0.5..=1.2).contains(&h), "frame {f}: hips at {h} m");
        for (j, joint) in sk.joints().iter().enumerate() {
            assert!(
                world[j].translation.is_finite(),
                "frame {f} joint {}",
                joint.name
            );
            if let Some(p) = joint.parent
                && p != 0
                && j != hips
            {
                let len = world[j].translation.distance(world[p].translation);
                assert!(
                    (len - joint.offset.length()).abs() < 1e-4,
                    "bone {} length {len}",
                    joint.name
                );
            }
        }
    }
}

#[test]
fn a_thousand_frames_of_a_generated_walk_are_finite() {
    let m = model();
    let mut p = GeneratorParams::walk_with_turn();
    p.duration_secs = 1000.0 / 30.0;
    let session = generate(&p);
    let r = synth::synthesize(&m, &synth::SynthRequest::new(&session)).expect("synthesizes");
    assert!(r.raw.frame_count() >= 1000);
    check_motion(&r.raw, &m);
    check_motion(&r.cleaned, &m);
}

#[test]
fn ten_minute_take_stays_stable() {
    let m = model();
    let mut p = GeneratorParams::walk();
    p.duration_secs = 600.0;
    p.turns = vec![
        fingerwalk_core::generator::TurnSegment {
            start_secs: 60.0,
            end_secs: 90.0,
            rate_deg_per_s: 20.0,
        },
        fingerwalk_core::generator::TurnSegment {
            start_secs: 300.0,
            end_secs: 330.0,
            rate_deg_per_s: -25.0,
        },
    ];
    let session = generate(&p);
    let r = synth::synthesize(
        &m,
        &synth::SynthRequest::new(&session).options(SynthOptions { foot_lock: false }),
    )
    .expect("synthesizes");
    assert_eq!(r.raw.frame_count(), 18001);
    check_motion(&r.raw, &m);
}

#[test]
fn stream_and_whole_take_agree_frame_by_frame() {
    let m = model();
    let session = generate(&GeneratorParams::run());
    let style = m.session_style(&session).expect("style");
    let inputs: Vec<InputFrame> = session_inputs(&session);
    let whole = synth::synthesize(
        &m,
        &synth::SynthRequest::new(&session).options(SynthOptions { foot_lock: false }),
    )
    .expect("whole take")
    .raw;
    let la = m.meta.lookahead_frames;
    let mut frames = Vec::new();
    {
        let mut stream = Stream::new(&m, style, inputs[0].target_yaw).expect("stream");
        frames.push(stream.current().clone());
        for i in 0..inputs.len() - 1 {
            frames.push(
                stream
                    .step(&inputs[i + 1], target_ahead(&inputs, i, la))
                    .expect("step")
                    .clone(),
            );
        }
    }
    let streamed = synth::motion_from_frames(&m, &frames, whole.name(), 30.0);
    assert_eq!(whole, streamed, "stream and whole take differ");
}

fn model_copy(test: &str) -> std::path::PathBuf {
    let dir = scratch_dir(test);
    let files = synth::builtin_files();
    std::fs::write(dir.join("model.json"), &files.meta_json).unwrap();
    std::fs::write(dir.join("movement.onnx"), &files.movement_onnx).unwrap();
    std::fs::write(dir.join("pose.onnx"), &files.pose_onnx).unwrap();
    dir
}

#[test]
fn a_model_folder_loads() {
    let dir = model_copy("model-ok");
    Model::from_dir(&dir).expect("a copy of the shipped model loads");
}

#[test]
fn bad_models_are_refused_with_clear_messages() {
    // Wrong layout version.
    let dir = model_copy("model-version");
    let text = std::fs::read_to_string(dir.join("model.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["feature_version"] = serde_json::json!(99);
    std::fs::write(dir.join("model.json"), v.to_string()).unwrap();
    let e = Model::from_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("feature layout version 99"), "{e}");

    // Missing network file.
    let dir = model_copy("model-missing");
    std::fs::remove_file(dir.join("pose.onnx")).unwrap();
    let e = Model::from_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("pose.onnx"), "{e}");

    // Corrupt network file.
    let dir = model_copy("model-corrupt");
    std::fs::write(dir.join("movement.onnx"), b"this is not onnx").unwrap();
    let e = Model::from_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("movement.onnx") && e.contains("ONNX"), "{e}");

    // A network with the wrong input shapes (the two swapped).
    let dir = model_copy("model-swapped");
    let files = synth::builtin_files();
    std::fs::write(dir.join("movement.onnx"), &files.pose_onnx).unwrap();
    let e = Model::from_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("movement.onnx"), "{e}");

    // Mismatched metadata: a state of another size.
    let dir = model_copy("model-state");
    let mut v: serde_json::Value =
        serde_json::from_slice(&synth::builtin_files().meta_json).unwrap();
    v["state"]["dim"] = serde_json::json!(7);
    std::fs::write(dir.join("model.json"), v.to_string()).unwrap();
    let e = Model::from_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("state layout mismatch"), "{e}");

    // Not a model at all.
    let dir = model_copy("model-json");
    std::fs::write(dir.join("model.json"), b"{}").unwrap();
    assert!(Model::from_dir(&dir).is_err());
    let _ = ModelFiles::from_dir(&dir);
}

#[test]
fn unknown_style_is_a_clear_error() {
    let m = model();
    let mut p = GeneratorParams::walk();
    p.style = Some("moonwalk".into());
    let e = synth::synthesize(&m, &synth::SynthRequest::new(&generate(&p)))
        .unwrap_err()
        .to_string();
    assert!(e.contains("moonwalk") && e.contains("normal"), "{e}");
}

#[test]
fn a_start_state_that_does_not_fit_is_an_error() {
    let m = model();
    let session = generate(&GeneratorParams {
        duration_secs: 1.0,
        ..GeneratorParams::walk()
    });
    let dim = m.layout.dim();
    let good = synth::Start {
        state: m.meta.initial_state.clone(),
        root_delta: [0.0; 3],
    };
    assert!(synth::synthesize(&m, &synth::SynthRequest::new(&session).start(Some(&good))).is_ok());
    let short = synth::Start {
        state: vec![0.0; dim - 1],
        root_delta: [0.0; 3],
    };
    let e = synth::synthesize(&m, &synth::SynthRequest::new(&session).start(Some(&short)))
        .expect_err("a state one value short");
    assert!(
        matches!(e, synth::SynthError::StartState { expected, found, finite: true } if expected == dim && found == dim - 1),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains(&format!("(the model's state has {dim})")),
        "{e}"
    );
    let mut state = m.meta.initial_state.clone();
    state[0] = f32::NAN;
    let nan = synth::Start {
        state,
        root_delta: [0.0; 3],
    };
    let e = synth::synthesize(&m, &synth::SynthRequest::new(&session).start(Some(&nan)))
        .expect_err("a NaN in the state");
    assert!(e.to_string().ends_with("not all finite"), "{e}");
}
