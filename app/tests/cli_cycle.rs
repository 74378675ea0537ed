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

/// `v` (a part of the glTF document `doc`) with each accessor index (a
/// primitive's attributes and indices, a skin's inverse bind matrices)
/// replaced by what the accessor says of its data (type, component type,
/// count, bounds), so that documents whose accessors are numbered
/// differently compare.
fn with_accessors(doc: &serde_json::Value, v: &serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    let accessor = |i: &Value| {
        let mut a = i
            .as_u64()
            .map_or(Value::Null, |i| doc["accessors"][i as usize].clone());
        if let Some(o) = a.as_object_mut() {
            o.remove("bufferView");
            o.remove("byteOffset");
        }
        a
    };
    match v {
        Value::Object(map) => Value::Object(
            map.iter()
                .map(|(k, x)| {
                    let x = match (k.as_str(), x) {
                        ("attributes", Value::Object(a)) => {
                            Value::Object(a.iter().map(|(n, i)| (n.clone(), accessor(i))).collect())
                        }
                        ("indices" | "inverseBindMatrices", i) => accessor(i),
                        _ => with_accessors(doc, x),
                    };
                    (k.clone(), x)
                })
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(|x| with_accessors(doc, x)).collect()),
        _ => v.clone(),
    }
}

/// Equal JSON, numbers within 1e-12 (a JSON number read and written
/// again may move by its last digit).
fn json_close(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-12 * x.abs().max(1.0)
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| json_close(x, y))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| json_close(v, w)))
        }
        _ => a == b,
    }
}

/// `cycle --character`: the loop shown on a character made here
/// (`character_rig::odd_rig`: a Body joint carrying the hips, a node
/// between joints, meshes on nodes) written into a copy of its .glb (its
/// meshes, skins, materials and nodes kept), still a loop: N + 1 keys, key N
/// equal to key 0 in place and key 0 moved by the loop's travel with root
/// motion (the `extras` say so); as .bvh, its N frames on the character's
/// skeleton. RobotExpressive too, where the data is.
#[test]
fn cycle_onto_a_character() {
    use fingerwalk_exporters::gltf_reader;
    use fingerwalk_tests::character_rig::odd_rig;
    let dir = scratch_dir("cli-cycle-character");
    let rig = odd_rig(&dir);
    let mut characters = vec![(rig.clone(), vec![])];
    if let Some(robot) = fingerwalk_tests::robot_expressive("cycle_onto_a_character") {
        let map = fingerwalk_tests::workspace_root().join("samples/robot_expressive.map.json");
        characters.push((
            robot,
            vec![
                "--skin".to_string(),
                "0".into(),
                "--map".into(),
                s(&map).into(),
            ],
        ));
    }
    for (character, extra) in &characters {
        for mode in ["--in-place", "--root-motion"] {
            let out = dir.join(format!("loop{mode}.glb"));
            let mut args = vec![
                "cycle",
                "samples/walk.fwalk.json",
                mode,
                "--character",
                s(character),
                "-o",
                s(&out),
            ];
            args.extend(extra.iter().map(String::as_str));
            let report = assert_ok("cycle --character", &fw(&args));
            assert!(report.contains("seam after closing"), "{report}");
            let (doc, orig) = (glb_json(&out), glb_json(character));
            // Accessors are renumbered (the character's own animations
            // went with their data): meshes and skins compare through what
            // their accessors hold.
            for key in ["meshes", "skins", "materials", "nodes"] {
                let (a, b) = (
                    with_accessors(&doc, &doc[key]),
                    with_accessors(&orig, &orig[key]),
                );
                assert!(json_close(&a, &b), "{key} changed");
            }
            let anims = doc["animations"].as_array().unwrap();
            assert_eq!(anims.len(), 1);
            assert_eq!(anims[0]["name"], "walk_loop");
            let extras = &anims[0]["extras"];
            assert_eq!(extras["loop"], true, "{extras}");
            let n = extras["frames"].as_u64().unwrap() as usize;
            let back = gltf_reader::read_file(&out).unwrap();
            assert_eq!(back.frame_count(), n + 1);
            // Key N is key 0, moved by the travel per repeat.
            let turn = extras["turn_rad"].as_f64().unwrap() as f32;
            let travel: Vec<f32> = extras["travel_m"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap() as f32)
                .collect();
            let (rot, shift) = if mode == "--in-place" {
                assert_eq!(extras["root_mode"], "in_place");
                (fingerwalk_core::Quat::IDENTITY, fingerwalk_core::Vec3::ZERO)
            } else {
                assert_eq!(extras["root_mode"], "root_motion");
                let shift = fingerwalk_core::Vec3::from_slice(&travel);
                assert!(shift.length() > 0.3, "a repeat moves only {shift}");
                (fingerwalk_core::Quat::from_rotation_y(turn), shift)
            };
            // World positions in the file (the nodes above the rig too).
            // Joints that stand still (a root at the ground, pole targets)
            // stay; the others repeat moved.
            let keys: Vec<usize> = (0..=n).collect();
            let w = fingerwalk_tests::character_rig::node_world_positions(&out, &keys);
            let mut worst = 0f32;
            for joint in back.skeleton().joints() {
                let p = |k: usize| w[k][&joint.name];
                let still = (1..n).all(|k| p(k).distance(p(0)) < 1e-6);
                let want = if still { p(0) } else { rot * p(0) + shift };
                worst = worst.max(want.distance(p(n)));
            }
            assert!(worst < 1e-4, "{mode}: key N is {worst} m off key 0 moved");
            // No jump into key N: the seam's step is like the others.
            let step = |f: usize| {
                back.skeleton()
                    .joints()
                    .iter()
                    .map(|j| w[f][&j.name].distance(w[f + 1][&j.name]))
                    .fold(0f32, f32::max)
            };
            let interior = (0..n - 1).map(step).fold(0f32, f32::max);
            let seam = step(n - 1);
            assert!(
                seam <= 1.5 * interior,
                "{mode}: the step into key N is {seam} m, the largest other {interior} m"
            );
        }
        // BVH: the loop's N frames on the character's skeleton.
        let bvh = dir.join("loop.bvh");
        let mut args = vec![
            "cycle",
            "samples/walk.fwalk.json",
            "--character",
            s(character),
            "-o",
            s(&bvh),
        ];
        args.extend(extra.iter().map(String::as_str));
        assert_ok("cycle --character to bvh", &fw(&args));
        let m = fingerwalk_core::bvh::read_file(&bvh, Default::default()).unwrap();
        assert!(m.skeleton().find("Hips").is_some());
        if character == &rig {
            assert!(m.skeleton().find("SpineOffset").is_some());
        }
    }
    // --map needs --character.
    let out = dir.join("no.glb");
    let o = fw(&[
        "cycle",
        "samples/walk.fwalk.json",
        "--map",
        "x.json",
        "-o",
        s(&out),
    ]);
    assert!(!o.status.success() && !out.exists(), "{}", text(&o.stderr));
}
