//! Real clients read fingerwalk's glTF exports: the Khronos glTF-Validator
//! (Node, `tools/validator`) and Blender's glTF importer
//! (`tools/blender/check_gltf.py`).
//!
//! `tools/install-clients.sh` installs both. Where one is missing these tests
//! print "SKIPPED: ..." and pass, unless `FINGERWALK_REQUIRE_CLIENTS=1` (as
//! `.ci/run` sets), where they fail.

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fingerwalk_core::Motion;
use fingerwalk_core::bvh::{self, ReadOptions};
use fingerwalk_exporters::gltf_writer;
use fingerwalk_tests::{scratch_dir, walking_bvh, workspace_root};

/// Frames of the fixture: 1.5 s at 30 fps.
const FRAMES: usize = 45;
/// How close Blender's joint positions must be to fingerwalk's, in metres.
const TOLERANCE_M: f64 = 0.001;
/// Longest a client may run before the test gives up on it.
const CLIENT_TIMEOUT: Duration = Duration::from_secs(300);
/// Lines of a client's output kept in a failure message.
const TAIL_LINES: usize = 80;

/// Fails when clients are required (`FINGERWALK_REQUIRE_CLIENTS=1`),
/// otherwise reports why the test skips. Returns so that the caller can
/// `return` after it.
fn missing_client(what: &str) {
    fingerwalk_tests::skip(
        "clients",
        &format!("{what} (run tools/install-clients.sh to install it)"),
        Some("FINGERWALK_REQUIRE_CLIENTS"),
    );
}

/// `program` as named by the environment variable `var`, or found on PATH.
fn find_program(var: &str, program: &str) -> Option<PathBuf> {
    if let Some(p) = std::env::var_os(var) {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|dir| dir.join(program))
        .find(|p| p.is_file())
}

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

/// Output of a finished client: exit status and stdout + stderr.
struct Run {
    success: bool,
    status: String,
    output: String,
}

/// Runs `cmd` with no stdin, collecting its output, killing it after
/// [`CLIENT_TIMEOUT`].
fn run(mut cmd: Command) -> Run {
    let shown = format!("{cmd:?}");
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("start {shown}: {e}"));
    let mut out = child.stdout.take().expect("stdout piped");
    let mut err = child.stderr.take().expect("stderr piped");
    let out_reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = out.read_to_end(&mut s);
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err.read_to_end(&mut s);
        s
    });
    let start = Instant::now();
    let (status, timed_out) = loop {
        match child.try_wait().expect("wait for client") {
            Some(status) => break (status, false),
            None if start.elapsed() > CLIENT_TIMEOUT => {
                let _ = child.kill();
                break (child.wait().expect("wait for killed client"), true);
            }
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    };
    let mut output = String::from_utf8_lossy(&out_reader.join().unwrap_or_default()).into_owned();
    output.push_str(&String::from_utf8_lossy(
        &err_reader.join().unwrap_or_default(),
    ));
    Run {
        success: status.success() && !timed_out,
        status: if timed_out {
            format!("killed after {}s ({status})", CLIENT_TIMEOUT.as_secs())
        } else {
            status.to_string()
        },
        output,
    }
}

/// The last [`TAIL_LINES`] lines of `text`.
fn tail(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let from = lines.len().saturating_sub(TAIL_LINES);
    let mut s = String::new();
    if from > 0 {
        s.push_str(&format!("[... {from} lines left out ...]\n"));
    }
    s.push_str(&lines[from..].join("\n"));
    s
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
