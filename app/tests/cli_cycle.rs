//! `fingerwalk cycle`: a seamless loop from a session or a BVH, what it
//! prints, the files it writes, and one-line errors with no file for a
//! take that has no loop in it.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::Path;
use std::process::Output;

use fingerwalk_tests::{scratch_dir, walking_bvh};

mod common;
use common::{assert_ok, assert_refused, fw, s, text};

/// Exit 1, one line on stderr with every needle, and no output file.
fn assert_no_loop(what: &str, o: &Output, out: &Path, needles: &[&str]) {
    let line = assert_refused(what, o, out, needles);
    assert!(line.starts_with("fingerwalk: error: "), "{what}: {line}");
}

fn glb_json(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

/// The number after `key` in `text` (e.g. "33 frames").
fn number_before(text: &str, unit: &str) -> f64 {
    let at = text
        .find(unit)
        .unwrap_or_else(|| panic!("no {unit:?} in {text}"));
    text[..at]
        .split_whitespace()
        .last()
        .and_then(|w| w.trim_end_matches(',').parse().ok())
        .unwrap_or_else(|| panic!("no number before {unit:?} in {text}"))
}

#[test]
fn cycle_of_the_sample_session_in_every_format() {
    let dir = scratch_dir("cli-cycle");
    let glb = dir.join("walk_loop.glb");
    let out = assert_ok(
        "in place",
        &fw(&["cycle", "samples/walk.fwalk.json", "-o", s(&glb)]),
    );
    for needle in [
        "window: frames",
        "seam score:",
        "seam before closing: gap",
        "seam after closing: gap",
        "steps/min",
        "in_place",
    ] {
        assert!(out.contains(needle), "{needle:?} not in:\n{out}");
    }
    let after = out.lines().find(|l| l.starts_with("seam after")).unwrap();
    assert!(number_before(after, "mm") <= 1.0, "{after}");
    let cycle = out.lines().find(|l| l.starts_with("cycle:")).unwrap();
    let speed = number_before(cycle, "m/s");
    let cadence = number_before(cycle, "steps/min");
    assert!((0.5..2.5).contains(&speed), "{cycle}");
    assert!((90.0..130.0).contains(&cadence), "{cycle}");
    let window = out.lines().find(|l| l.starts_with("window:")).unwrap();
    let frames = number_before(window, "frames,") as usize;
    let doc = glb_json(&glb);
    let anim = &doc["animations"][0];
    assert!(anim["name"].as_str().unwrap().ends_with("_loop"), "{anim}");
    assert_eq!(anim["extras"]["loop"], true);
    assert_eq!(anim["extras"]["frames"], frames);
    assert_eq!(anim["extras"]["root_mode"], "in_place");

    // Root motion as .gltf + .bin.
    let gltf = dir.join("walk_root.gltf");
    let out = assert_ok(
        "root motion",
        &fw(&[
            "cycle",
            "samples/walk.fwalk.json",
            "-o",
            s(&gltf),
            "--root-motion",
        ]),
    );
    assert!(out.contains("root_motion"), "{out}");
    assert!(gltf.is_file() && dir.join("walk_root.bin").is_file());
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&gltf).unwrap()).unwrap();
    assert_eq!(doc["animations"][0]["extras"]["root_mode"], "root_motion");

    // Two strides at a time, at 60 fps, as BVH: N frames.
    let bvh = dir.join("walk_two.bvh");
    let out = assert_ok(
        "two strides",
        &fw(&[
            "cycle",
            "samples/walk.fwalk.json",
            "-o",
            s(&bvh),
            "--strides",
            "2",
            "--at",
            "3.0",
            "--fps",
            "60",
        ]),
    );
    let window = out.lines().find(|l| l.starts_with("window:")).unwrap();
    assert!(window.contains("2 stride(s)"), "{window}");
    let frames = number_before(window, "frames,") as usize;
    // Two strides at 110 steps/min and 60 fps: about 131 frames.
    assert!((110..150).contains(&frames), "{window}");
    let m = fingerwalk_core::bvh::read_file(&bvh, Default::default()).unwrap();
    assert_eq!(m.frame_count(), frames);
    assert_eq!(m.fps(), 60.0);
}

#[test]
fn cycle_of_a_bvh_uses_its_detected_contacts() {
    let dir = scratch_dir("cli-cycle-bvh");
    // The sample walk synthesized to BVH: mocap as far as `cycle` knows.
    let take = dir.join("walk.bvh");
    assert_ok(
        "synth",
        &fw(&["synth", "samples/walk.fwalk.json", "-o", s(&take)]),
    );
    let glb = dir.join("walk_loop.glb");
    let out = assert_ok(
        "bvh",
        &fw(&["cycle", s(&take), "-o", s(&glb), "--root-motion"]),
    );
    assert!(out.contains("window: frames"), "{out}");
    let after = out.lines().find(|l| l.starts_with("seam after")).unwrap();
    assert!(number_before(after, "mm") <= 1.0, "{after}");
    let doc = glb_json(&glb);
    assert_eq!(doc["animations"][0]["name"], "walk_loop");
    assert_eq!(doc["animations"][0]["extras"]["root_mode"], "root_motion");
}

#[test]
fn takes_without_a_loop_are_one_line_errors_and_no_file() {
    let dir = scratch_dir("cli-cycle-bad");
    let out = dir.join("loop.glb");

    // Standing only: every frame of the walking fixture is its first.
    let walking = walking_bvh(60);
    let (head, motion) = walking.split_once("Frame Time: 0.0333333\r\n").unwrap();
    let first = motion.lines().next().unwrap();
    let standing = format!(
        "{head}Frame Time: 0.0333333\r\n{}",
        format!("{first}\r\n").repeat(60)
    );
    let stand = dir.join("stand.bvh");
    std::fs::write(&stand, standing).unwrap();
    assert_no_loop(
        "standing",
        &fw(&["cycle", s(&stand), "-o", s(&out)]),
        &out,
        &["stand.bvh", "standing-only"],
    );

    // A one-second walk: not a full stride.
    let short = dir.join("short.fwalk.json");
    assert_ok(
        "generate",
        &fw(&["generate", "-o", s(&short), "--seconds", "1"]),
    );
    assert_no_loop(
        "short",
        &fw(&["cycle", s(&short), "-o", s(&out)]),
        &out,
        &["short.fwalk.json", "no full stride"],
    );

    // A time outside the take, or no stride at it.
    assert_no_loop(
        "outside",
        &fw(&[
            "cycle",
            "samples/walk.fwalk.json",
            "-o",
            s(&out),
            "--at",
            "100",
        ]),
        &out,
        &["walk.fwalk.json", "outside the take"],
    );
    assert_no_loop(
        "negative",
        &fw(&[
            "cycle",
            "samples/walk.fwalk.json",
            "-o",
            s(&out),
            "--at",
            "-2",
        ]),
        &out,
        &["outside the take"],
    );
    assert_no_loop(
        "no stride at 0",
        &fw(&[
            "cycle",
            "samples/walk.fwalk.json",
            "-o",
            s(&out),
            "--at",
            "0",
        ]),
        &out,
        &["no full stride holds 0 s"],
    );
    assert_no_loop(
        "zero strides",
        &fw(&[
            "cycle",
            "samples/walk.fwalk.json",
            "-o",
            s(&out),
            "--strides",
            "0",
        ]),
        &out,
        &["--strides must be at least 1"],
    );
    let png = dir.join("loop.png");
    assert_no_loop(
        "output format",
        &fw(&["cycle", "samples/walk.fwalk.json", "-o", s(&png)]),
        &png,
        &["loop.png", "unknown output format"],
    );
    assert_no_loop(
        "missing input",
        &fw(&["cycle", s(&dir.join("nope.bvh")), "-o", s(&out)]),
        &out,
        &["nope.bvh"],
    );
    // Both root modes at once is a usage error (2), no file.
    let o = fw(&[
        "cycle",
        "samples/walk.fwalk.json",
        "-o",
        s(&out),
        "--in-place",
        "--root-motion",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(!out.exists());
}
