//! The command line as a user meets it: each subcommand's success path, and
//! its bad inputs (missing file, wrong format, bad options, unwritable
//! output) giving exit status 1 and a one-line message naming the problem,
//! never a panic (101) and never a partial output file.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};
use std::process::Output;

use fingerwalk_tests::{dataset_train_dir, scratch_dir, walking_bvh, workspace_root};

mod common;
use common::{fw, s};

/// Exit status 1 with one line on stderr that contains `needle`.
fn assert_user_error(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "expected exit 1, got {:?}; stderr: {err}",
        o.status
    );
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {err}");
    assert!(lines[0].contains(needle), "'{needle}' not in: {}", lines[0]);
}

fn fixture(dir: &Path) -> PathBuf {
    let p = dir.join("walk.bvh");
    std::fs::write(&p, walking_bvh(40)).unwrap();
    p
}

#[test]
fn convert_writes_every_format() {
    let dir = scratch_dir("cli-convert");
    let bvh = fixture(&dir);
    for out in ["a.glb", "a.gltf", "a.bvh"] {
        let o = fw(&["convert", s(&bvh), "-o", s(&dir.join(out))]);
        assert!(
            o.status.success(),
            "{out}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(dir.join(out).exists());
    }
    assert!(dir.join("a.bin").exists(), ".gltf comes with its .bin");
    // Byte-identical on a second run.
    let first = std::fs::read(dir.join("a.glb")).unwrap();
    fw(&["convert", s(&bvh), "-o", s(&dir.join("a.glb"))]);
    assert_eq!(first, std::fs::read(dir.join("a.glb")).unwrap());
}

#[test]
fn convert_bad_inputs() {
    let dir = scratch_dir("cli-convert-bad");
    let bvh = fixture(&dir);
    assert_user_error(
        &fw(&[
            "convert",
            s(&dir.join("missing.bvh")),
            "-o",
            s(&dir.join("x.glb")),
        ]),
        "missing.bvh",
    );
    let bad = dir.join("bad.bvh");
    std::fs::write(&bad, "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 nan\n").unwrap();
    assert_user_error(
        &fw(&["convert", s(&bad), "-o", s(&dir.join("x.glb"))]),
        "bad.bvh:4",
    );
    assert_user_error(
        &fw(&["convert", s(&bvh), "-o", s(&dir.join("x.fbx"))]),
        "unknown output format",
    );
    assert_user_error(
        &fw(&["convert", s(&bvh), "-o", "/nonexistent-dir/x.glb"]),
        "/nonexistent-dir/x.glb",
    );
    // A directory is not a BVH.
    assert_user_error(
        &fw(&["convert", s(&dir), "-o", s(&dir.join("x.glb"))]),
        s(&dir),
    );
    // No partial output anywhere.
    assert!(!dir.join("x.glb").exists() && !dir.join("x.fbx").exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    // An unknown option is a usage error, not a panic.
    let o = fw(&["convert", s(&bvh), "--frobnicate"]);
    assert_eq!(o.status.code(), Some(2), "clap's usage error status");
}

#[test]
fn session_synth_render_diff_round() {
    let dir = scratch_dir("cli-round");
    let bvh = fixture(&dir);
    let session = dir.join("walk.fwalk.json");
    let o = fw(&["session-from-bvh", s(&bvh), "-o", s(&session)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let glb = dir.join("walk.glb");
    let o = fw(&["synth", "samples/walk.fwalk.json", "-o", s(&glb), "--stats"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stats = String::from_utf8_lossy(&o.stdout);
    assert!(
        stats.starts_with("frames 241") && stats.contains("us/frame"),
        "{stats}"
    );
    // diff: the same file is the same; the golden export of the sample is
    // within tolerance; a different take is not.
    let same = fw(&["diff", s(&glb), s(&glb)]);
    assert!(same.status.success());
    let golden = fw(&[
        "diff",
        s(&glb),
        "tests/golden/synth/walk.glb",
        "--tolerance",
        "1e-4",
    ]);
    assert!(
        golden.status.success(),
        "{}",
        String::from_utf8_lossy(&golden.stdout)
    );
    let other = dir.join("run.glb");
    fw(&["synth", "samples/run.fwalk.json", "-o", s(&other)]);
    let d = fw(&["diff", s(&glb), s(&other)]);
    assert_user_error(&d, "differ");
    // Render two frames with Blender's numbering.
    let frames = dir.join("frames");
    let o = fw(&[
        "render",
        "samples/walk.fwalk.json",
        "-o",
        s(&frames),
        "--width",
        "160",
        "--height",
        "90",
        "--range",
        "1..2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(frames.join("walk_0001.png").exists() && frames.join("walk_0002.png").exists());
    assert!(!frames.join("walk_0003.png").exists());
}

#[test]
fn bad_sessions_and_options() {
    let dir = scratch_dir("cli-bad-session");
    let nan = dir.join("nan.fwalk.json");
    let text = std::fs::read_to_string(workspace_root().join("samples/walk.fwalk.json")).unwrap();
    std::fs::write(
        &nan,
        text.replacen("\"duration_secs\": 8.0", "\"duration_secs\": NaN", 1),
    )
    .unwrap();
    assert_user_error(
        &fw(&["synth", s(&nan), "-o", s(&dir.join("x.glb"))]),
        "nan.fwalk.json",
    );
    // A version newer than this build's (2) is named as such.
    let v3 = dir.join("v3.fwalk.json");
    std::fs::write(&v3, text.replacen("\"version\": 1", "\"version\": 3", 1)).unwrap();
    assert_user_error(
        &fw(&["synth", s(&v3), "-o", s(&dir.join("x.glb"))]),
        "version 3",
    );
    assert_user_error(
        &fw(&[
            "synth",
            s(&dir.join("none.fwalk.json")),
            "-o",
            s(&dir.join("x.glb")),
        ]),
        "none.fwalk.json",
    );
    assert_user_error(
        &fw(&[
            "synth",
            "samples/walk.fwalk.json",
            "-o",
            s(&dir.join("x.glb")),
            "--model",
            s(&dir),
        ]),
        "model.json",
    );
    assert!(!dir.join("x.glb").exists());
    let r = |extra: &[&str]| {
        let mut a = vec!["render", "samples/walk.fwalk.json", "-o", s(&dir)];
        a.extend_from_slice(extra);
        fw(&a)
    };
    assert_user_error(&r(&["--width", "0"]), "image size");
    assert_eq!(
        r(&["--camera", "orbit"]).status.code(),
        Some(2),
        "unknown camera is a usage error"
    );
    assert_user_error(&r(&["--range", "300..400"]), "empty");
    assert_user_error(&r(&["--range", "5..2"]), "empty");
    let o = fw(&[
        "render",
        "samples/walk.fwalk.json",
        "-o",
        "/proc/fingerwalk-frames",
        "--range",
        "1..1",
    ]);
    assert_user_error(&o, "/proc/fingerwalk-frames");
    assert_user_error(
        &fw(&["diff", "samples/walk.fwalk.json", "samples/run.fwalk.json"]),
        "unknown format",
    );
    assert_user_error(
        &fw(&[
            "dataset",
            "--bvh",
            s(&dir.join("nothing")),
            "-o",
            s(&dir.join("d")),
        ]),
        "nothing",
    );
}

#[test]
fn eval_on_a_few_validation_takes() {
    let Some(data) = dataset_train_dir("eval_on_a_few_validation_takes") else {
        return;
    };
    let dir = scratch_dir("cli-eval");
    let json = dir.join("eval.json");
    let o = fw(&[
        "eval",
        "--bvh",
        s(&data),
        "--limit",
        "4",
        "--json",
        s(&json),
    ]);
    let table = String::from_utf8_lossy(&o.stdout);
    println!("{table}");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(table.contains("reference (mocap)") && table.contains("synth_raw"));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(v["clips"], 4);
    for row in ["synth", "synth_raw", "reference"] {
        for key in fingerwalk_core::metrics::KEYS {
            assert!(
                v[row][key].as_f64().is_some_and(f64::is_finite),
                "{row}.{key}"
            );
        }
    }
    assert_eq!(v["reference"]["mpjpe_cm"], 0.0);
}

#[test]
fn dataset_of_the_whole_training_folder() {
    let Some(data) = dataset_train_dir("dataset_of_the_whole_training_folder") else {
        return;
    };
    let dir = scratch_dir("cli-dataset");
    let out = dir.join("bandai");
    let start = std::time::Instant::now();
    let o = fw(&["dataset", "--bvh", s(&data), "-o", s(&out)]);
    let secs = start.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = std::fs::read_dir(&data)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "bvh"))
        })
        .count();
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.with_extension("json")).unwrap()).unwrap();
    let clips = meta["clips"].as_array().unwrap();
    assert_eq!(clips.len(), files, "one clip per take");
    let frames: u64 = clips.iter().map(|c| c["frames"].as_u64().unwrap()).sum();
    assert_eq!(meta["frames"].as_u64(), Some(frames));
    let val = clips.iter().filter(|c| c["split"] == "val").count();
    assert!(val > 0 && val < files / 5, "{val} validation takes");
    // Every float of every tensor is finite.
    let bytes = std::fs::read(out.with_extension("safetensors")).unwrap();
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    let mut floats = 0usize;
    for (name, t) in header.as_object().unwrap() {
        if name == "__metadata__" || t["dtype"] != "F32" {
            continue;
        }
        let a = t["data_offsets"][0].as_u64().unwrap() as usize + 8 + n;
        let b = t["data_offsets"][1].as_u64().unwrap() as usize + 8 + n;
        for c in bytes[a..b].chunks_exact(4) {
            let v = f32::from_le_bytes(c.try_into().unwrap());
            assert!(v.is_finite(), "{name} holds a non-finite value");
        }
        floats += (b - a) / 4;
    }
    assert_eq!(header["state"]["shape"][0].as_u64(), Some(frames));
    println!(
        "dataset: {files} clips, {frames} frames ({val} validation takes), {floats} floats, {secs:.1} s"
    );
}

#[test]
fn exports_and_frames_at_another_frame_rate() {
    let dir = scratch_dir("cli-fps");
    let bvh = fixture(&dir);
    let out = dir.join("at24.bvh");
    let o = fw(&["convert", s(&bvh), "-o", s(&out), "--fps", "24"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    // 40 frames at 30 fps last 1.3 s: 32 frames at 24 fps.
    assert!(
        text.contains("Frames: 32"),
        "{}",
        &text[text.find("MOTION").unwrap()..][..60]
    );
    assert!(text.contains("Frame Time: 0.04166"), "24 fps frame time");
    let glb = dir.join("walk60.glb");
    let o = fw(&[
        "synth",
        "samples/walk.fwalk.json",
        "-o",
        s(&glb),
        "--fps",
        "60",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("at 60 fps"), "{err}");
    let frames = dir.join("frames");
    let o = fw(&[
        "render",
        s(&bvh),
        "-o",
        s(&frames),
        "--fps",
        "15",
        "--width",
        "64",
        "--height",
        "36",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // 1.3 s at 15 fps: 20 frames.
    let count = std::fs::read_dir(&frames).unwrap().count();
    assert_eq!(count, 20);
    for bad in ["0", "-24", "nan", "fast", "100000"] {
        let o = fw(&[
            "convert",
            s(&bvh),
            "-o",
            s(&dir.join("x.bvh")),
            "--fps",
            bad,
        ]);
        assert_eq!(o.status.code(), Some(2), "--fps {bad} is a usage error");
        assert!(String::from_utf8_lossy(&o.stderr).contains("frame rate"));
    }
    assert!(!dir.join("x.bvh").exists());
}

/// `render --character`: frames of the take on a character made by the
/// project's own glTF writer (drawn with its skinned mesh, on its taller
/// skeleton: the image differs from the built-in body's); a bad character
/// is a one-line error and no frame.
#[test]
fn render_on_a_character() {
    let dir = scratch_dir("cli-render-character");
    let m = fingerwalk_core::bvh::parse(&walking_bvh(10), "rig", Default::default()).unwrap();
    let joints: Vec<fingerwalk_core::Joint> = m
        .skeleton()
        .joints()
        .iter()
        .map(|j| fingerwalk_core::Joint {
            offset: j.offset * 1.3,
            end_site: j.end_site.map(|e| e * 1.3),
            ..j.clone()
        })
        .collect();
    let sk = fingerwalk_core::Skeleton::new(joints).unwrap();
    let nj = sk.len();
    let t: Vec<_> = (0..10 * nj).map(|i| sk.joint(i % nj).offset).collect();
    let rig = fingerwalk_core::Motion::new("rig", 30.0, sk, t, vec![Default::default(); 10 * nj])
        .unwrap();
    let character = dir.join("rig.glb");
    fingerwalk_exporters::gltf_writer::write_glb_file(&rig, &character).unwrap();
    let render = |out: &Path, extra: &[&str]| {
        let mut a = vec![
            "render",
            "samples/walk.fwalk.json",
            "-o",
            s(out),
            "--width",
            "160",
            "--height",
            "120",
            "--range",
            "30..30",
        ];
        a.extend_from_slice(extra);
        fw(&a)
    };
    let (plain, on) = (dir.join("plain"), dir.join("on"));
    let o = render(&plain, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = render(&on, &["--character", s(&character)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = std::fs::read(plain.join("walk_0030.png")).unwrap();
    let b = std::fs::read(on.join("walk_0030.png")).unwrap();
    assert_ne!(a, b, "the character is drawn, not the built-in body");
    let bad = dir.join("bad.glb");
    std::fs::write(&bad, b"nope").unwrap();
    let none = dir.join("none");
    let o = render(&none, &["--character", s(&bad)]);
    assert_user_error(&o, "bad.glb");
    assert!(!none.join("walk_0030.png").exists());
}
