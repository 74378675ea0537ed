//! The trainer's smoke test: a tiny dataset made by `fingerwalk dataset`
//! from project-made clips, a few training steps, ONNX export, then the
//! exported networks loaded with tract from Rust: outputs equal PyTorch's
//! within 1e-4, and a short session synthesizes.
//!
//! Needs the trainer's venv (`tools/install-trainer.sh`, path in
//! `FINGERWALK_VENV`); skips with a message without it, unless
//! `FINGERWALK_REQUIRE_TRAINER=1` (as in CI) makes that a failure.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

mod common;

use std::path::Path;
use std::process::Command;

use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::synth::{self, Model};
use fingerwalk_tests::{scratch_dir, walking_bvh, workspace_root};

fn f32s(v: &serde_json::Value) -> Vec<f32> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number") as f32)
        .collect()
}

/// Runs the trainer on the tiny dataset `data` (.safetensors beside it)
/// with a tiny network into `out`: (success, stdout and stderr).
fn train(python: &Path, data: &Path, out: &Path, extra: &[&str]) -> (bool, String) {
    let o = Command::new(python)
        .current_dir(workspace_root())
        .args(["-m", "training.train", "--data"])
        .arg(data.with_extension("safetensors"))
        .arg("--out")
        .arg(out)
        .args([
            "--batch",
            "4",
            "--window",
            "12",
            "--warmup-frames",
            "2",
            "--val-every",
            "2",
            "--threads",
            "1",
            "--hidden",
            "32",
            "--experts",
            "4",
        ])
        .args(extra)
        .output()
        .expect("run the trainer");
    let log = format!(
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    (o.status.success(), log)
}

/// The tiny dataset `root`/`name` (.safetensors beside it) of four walking
/// clips, clip `i` `frames(i)` frames long, in the same four styles (the
/// networks' input size depends on how many there are).
fn tiny_dataset(root: &Path, name: &str, frames: impl Fn(usize) -> usize) -> std::path::PathBuf {
    let clips = root.join(format!("{name}-clips"));
    std::fs::create_dir_all(&clips).expect("dir");
    for (i, style) in ["normal", "elderly", "active", "normal"].iter().enumerate() {
        let clip = format!("dataset-2_walk_{style}_{i:03}.bvh");
        std::fs::write(clips.join(clip), walking_bvh(frames(i))).expect("write clip");
    }
    let data = root.join(name);
    common::make_dataset(&clips, &data, &["--val-fraction", "0.5"]);
    data
}

#[test]
fn trainer_smoke_test() {
    let Some(python) = fingerwalk_tests::trainer_python("trainer_smoke_test") else {
        return;
    };
    let root = scratch_dir("trainer-smoke");
    let data = tiny_dataset(&root, "tiny", |i| 70 + 10 * i);
    let out = root.join("model");
    let (ok, log) = train(&python, &data, &out, &["--max-steps", "3"]);
    assert!(ok, "trainer failed:\n{log}");
    assert!(log.contains("ONNX vs PyTorch"), "{log}");

    // tract from Rust against the PyTorch outputs recorded by the export.
    let model = Model::from_dir(&out).expect("exported model loads in tract");
    let check: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("check.json")).expect("check.json"))
            .expect("json");
    let mut worst = 0f32;
    let mut nets = model.raw_networks().expect("run states");
    for fr in check["frames"].as_array().expect("frames") {
        let (mv, p) = (&fr["movement"], &fr["pose"]);
        let (rd, h) = nets
            .run_movement(&f32s(&mv["x"]), &f32s(&mv["h"]))
            .expect("movement");
        let want_m = [f32s(&mv["root_delta"]), f32s(&mv["h_out"])].concat();
        let [s, hg, w] = nets
            .run_pose(&f32s(&p["x_gate"]), &f32s(&p["h"]), &f32s(&p["x"]))
            .expect("pose");
        let want_p = [f32s(&p["state"]), f32s(&p["h_out"]), f32s(&p["weights"])].concat();
        let got = rd.iter().chain(&h).chain(&s).chain(&hg).chain(&w);
        for (a, b) in got.zip(want_m.iter().chain(&want_p)) {
            worst = worst.max((a - b).abs());
        }
    }
    eprintln!("trainer smoke: tract vs PyTorch max abs difference {worst:.3e}");
    assert!(worst < 1e-4, "tract differs from PyTorch by {worst}");

    // A warm start from the exported ONNX files (the way a finished run
    // whose checkpoint is gone continues): the weights read back must
    // reproduce onnxruntime's outputs (the trainer checks, to 1e-4). It
    // runs stage 2's settings: windows from the standing pose, the arms'
    // amplitude loss.
    let out2 = root.join("model-continued");
    let init = out.to_string_lossy().into_owned();
    let (ok, log) = train(
        &python,
        &data,
        &out2,
        &[
            "--max-steps",
            "2",
            "--init-onnx",
            &init,
            "--teacher-fraction",
            "0",
            "--arms-weight",
            "3",
            "--lr",
            "3e-4",
            "--standing-start-fraction",
            "0.5",
            "--arms-amp-weight",
            "1",
        ],
    );
    assert!(ok, "warm start failed:\n{log}");
    assert!(log.contains("init-onnx: weights of"), "{log}");
    // The arms' amplitude loss is computed and logged.
    assert!(log.contains(" amp="), "{log}");
    Model::from_dir(&out2).expect("the continued model loads in tract");

    // A warm start on other data (longer clips: other normalisers) stops
    // with a message naming the way out, and with it keeps the file's
    // normalisers, which the new model.json records.
    let other = tiny_dataset(&root, "tiny-other", |i| 133 + 17 * i);
    let warm = ["--max-steps", "1", "--init-onnx", &init];
    let (ok, log) = train(&python, &other, &root.join("model-other"), &warm);
    assert!(!ok, "a warm start on other data must stop:\n{log}");
    assert!(log.contains("--init-onnx-normalisers"), "{log}");
    let out3 = root.join("model-kept");
    let (ok, log) = train(
        &python,
        &other,
        &out3,
        &[&warm[..], &["--init-onnx-normalisers"]].concat(),
    );
    assert!(ok, "warm start keeping the normalisers failed:\n{log}");
    assert!(log.contains("kept the file's normaliser"), "{log}");
    let pad_std = |dir: &Path| {
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("model.json")).expect("model.json"))
                .expect("json");
        f32s(&v["normalisation"]["foot_pad_std"])
    };
    let (first, kept) = (pad_std(&out), pad_std(&out3));
    assert_eq!(first.len(), 4);
    for (a, b) in first.iter().zip(&kept) {
        assert!((a - b).abs() < 1e-6, "kept {kept:?}, the file's {first:?}");
    }
    Model::from_dir(&out3).expect("the model with kept normalisers loads in tract");

    let mut p = GeneratorParams::walk();
    p.duration_secs = 2.0;
    p.style = None;
    let r = synth::synthesize(&model, &synth::SynthRequest::new(&generate(&p))).expect("synth");
    assert!(r.raw.frame_count() > 50);
}
