//! Real clients read fingerwalk's glTF exports: the Khronos glTF-Validator
//! (Node, `tools/validator`) and Blender's glTF importer
//! (`tools/blender/check_gltf.py`).
//!
//! `tools/install-clients.sh` installs both. Where one is missing these tests
//! print "SKIPPED: ..." and pass, unless `FINGERWALK_REQUIRE_CLIENTS=1` (as
//! `.ci/run` sets), where they fail.

use std::path::{Path, PathBuf};
use std::process::Command;

use fingerwalk_core::Motion;
use fingerwalk_core::bvh::{self, ReadOptions};
use fingerwalk_exporters::gltf_writer;
use fingerwalk_tests::clients::{find_program, run_client as run, tail};
use fingerwalk_tests::{scratch_dir, walking_bvh, workspace_root};

/// Fails when clients are required, otherwise reports why the test skips.
fn missing_client(what: &str) {
    fingerwalk_tests::clients::missing_client("clients", what);
}

/// Frames of the fixture: 1.5 s at 30 fps.
const FRAMES: usize = 45;
/// How close Blender's joint positions must be to fingerwalk's, in metres.
const TOLERANCE_M: f64 = 0.001;

/// The fixture motion, and where it was exported as `.glb` and `.gltf`.
fn export_fixture(test: &str) -> (Motion, PathBuf, PathBuf) {
    let motion = bvh::parse(&walking_bvh(FRAMES), "walk_fixture", ReadOptions::default())
        .expect("parse the walking fixture");
    let dir = scratch_dir(test);
    let glb = dir.join("walk_fixture.glb");
    let gltf = dir.join("walk_fixture.gltf");
    for path in [&glb, &gltf] {
        gltf_writer::write_file(&motion, path)
            .unwrap_or_else(|e| panic!("export {}: {e}", path.display()));
        assert!(
            path.is_file(),
            "gltf_writer::write_file wrote no file at {}",
            path.display()
        );
    }
    (motion, glb, gltf)
}

#[test]
fn gltf_validator_reports_no_error_or_warning() {
    let root = workspace_root();
    let Some(node) = find_program("FINGERWALK_NODE", "node") else {
        missing_client("node (Node.js) not found on PATH or at FINGERWALK_NODE");
        return;
    };
    let validator_dir = root.join("tools/validator");
    if !validator_dir.join("node_modules/gltf-validator").is_dir() {
        missing_client(&format!(
            "gltf-validator not installed in {}",
            validator_dir.display()
        ));
        return;
    }
    let (_motion, glb, gltf) = export_fixture("clients-validator");

    // A .gltf's .bin is read from beside it; a missing one is an IO_ERROR.
    let mut cmd = Command::new(node);
    cmd.arg(validator_dir.join("validate.mjs"))
        .arg(&glb)
        .arg(&gltf);
    let run = run(cmd);
    eprintln!("{}", run.output);
    assert!(
        run.success,
        "glTF-Validator found errors or warnings ({}):\n{}",
        run.status,
        tail(&run.output)
    );
    // Both files were reported on, each clean.
    for path in [&glb, &gltf] {
        let line = format!("{}: 0 errors, 0 warnings", path.display());
        assert!(
            run.output.contains(&line),
            "validator output lacks {line:?}:\n{}",
            tail(&run.output)
        );
    }
}

/// EXPECTED.json for `check_gltf.py`: the clip, its joints, and the world
/// positions (glTF space) of every joint at a few frames.
fn expected_json(motion: &Motion) -> serde_json::Value {
    let joints = motion.skeleton().joints();
    let n = joints.len();
    let frames = motion.frame_count();
    let world = motion.world_positions();
    // First, second (catches a time or frame-rate slip), middle and last.
    let mut picked: Vec<usize> = [0, 1, frames / 2, frames.saturating_sub(1)]
        .into_iter()
        .filter(|&f| f < frames)
        .collect();
    picked.sort_unstable();
    picked.dedup();
    let frames_json: Vec<serde_json::Value> = picked
        .iter()
        .map(|&f| {
            let positions: serde_json::Map<String, serde_json::Value> = joints
                .iter()
                .enumerate()
                .map(|(j, joint)| {
                    let p = world[f * n + j];
                    (
                        joint.name.clone(),
                        serde_json::json!([f64::from(p.x), f64::from(p.y), f64::from(p.z)]),
                    )
                })
                .collect();
            serde_json::json!({ "frame": f, "positions": positions })
        })
        .collect();
    serde_json::json!({
        "fps": f64::from(motion.fps()),
        "frame_count": frames,
        "clip": motion.name(),
        "joints": joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
        "tolerance_m": TOLERANCE_M,
        "frames": frames_json,
    })
}

fn check_in_blender(blender: &Path, script: &Path, file: &Path, expected: &Path) {
    let mut cmd = Command::new(blender);
    cmd.args([
        "-b",
        "--factory-startup",
        "--python-exit-code",
        "1",
        "--python",
    ])
    .arg(script)
    .arg("--")
    .arg(file)
    .arg(expected);
    let run = run(cmd);
    eprintln!("{}", run.output);
    assert!(
        run.success && run.output.contains("check_gltf: OK"),
        "Blender's check of {} failed ({}):\n{}",
        file.display(),
        run.status,
        tail(&run.output)
    );
}

#[test]
fn blender_imports_the_export_as_the_motion() {
    let Some(blender) = find_program("FINGERWALK_BLENDER", "blender") else {
        missing_client("blender not found on PATH or at FINGERWALK_BLENDER");
        return;
    };
    let script = workspace_root().join("tools/blender/check_gltf.py");
    let (motion, glb, gltf) = export_fixture("clients-blender");
    assert_eq!(motion.name(), "walk_fixture");
    let expected = glb.with_file_name("EXPECTED.json");
    let text = serde_json::to_string_pretty(&expected_json(&motion)).expect("expected json");
    std::fs::write(&expected, text).expect("write EXPECTED.json");

    check_in_blender(&blender, &script, &glb, &expected);
    check_in_blender(&blender, &script, &gltf, &expected);
}
