//! `fingerwalk retarget` and `synth --character`: a take on a character
//! made here (the fixture's skeleton renamed in Mixamo's style, written as
//! a .glb by fingerwalk itself), and one-line errors with no output for
//! bad characters.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};

use fingerwalk_core::retarget::BoneMap;
use fingerwalk_core::retarget::bone_map::Convention;
use fingerwalk_core::{Joint, Motion, Skeleton, bvh};
use fingerwalk_exporters::{gltf_reader, gltf_writer};
use fingerwalk_tests::{scratch_dir, walking_bvh};

mod common;
use common::{assert_ok, assert_refused, fw, s};

fn glb_json(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

fn fixture() -> Motion {
    bvh::parse(&walking_bvh(60), "walk", bvh::ReadOptions::default()).unwrap()
}

/// The fixture's take on its skeleton renamed `mixamorig:...`, as a .glb.
fn mixamo_character(dir: &Path) -> PathBuf {
    let m = fixture();
    let own = BoneMap::from_convention(m.skeleton(), Convention::Fingerwalk);
    let mut joints: Vec<Joint> = m.skeleton().joints().to_vec();
    for (bone, j) in own.iter() {
        joints[j].name = format!("mixamorig:{}", Convention::Mixamo.name_of(bone).unwrap());
    }
    let frames = m.frame_count();
    let t = (0..frames)
        .flat_map(|f| m.translations(f).to_vec())
        .collect();
    let r = (0..frames).flat_map(|f| m.rotations(f).to_vec()).collect();
    let renamed = Motion::new("rig", m.fps(), Skeleton::new(joints).unwrap(), t, r).unwrap();
    let path = dir.join("mixamo_rig.glb");
    gltf_writer::write_glb_file(&renamed, &path).unwrap();
    path
}

#[test]
fn retargets_a_bvh_onto_a_glb_character() {
    let dir = scratch_dir("cli-retarget");
    let input = dir.join("walk.bvh");
    std::fs::write(&input, walking_bvh(60)).unwrap();
    let character = mixamo_character(&dir);
    let out = dir.join("on_rig.glb");
    let o = fw(&[
        "retarget",
        s(&input),
        "--character",
        s(&character),
        "-o",
        s(&out),
        "--stats",
    ]);
    let stdout = assert_ok("retarget", &o);
    assert!(
        stdout.contains("retarget") && stdout.contains("frames 60"),
        "{stdout}"
    );
    let back = gltf_reader::read_file(&out).unwrap();
    assert_eq!(back.frame_count(), 60);
    assert!(back.skeleton().find("mixamorig:LeftUpLeg").is_some());
    // The character's own file, kept: its mesh, skin and material, and one
    // animation.
    let (doc, orig) = (glb_json(&out), glb_json(&character));
    for key in ["meshes", "skins", "materials", "nodes"] {
        assert_eq!(doc[key], orig[key], "{key}");
    }
    assert_eq!(doc["animations"].as_array().unwrap().len(), 1);
    // The same motion as the skeleton-only output (.gltf).
    let out_gltf = dir.join("on_rig.gltf");
    let o = fw(&[
        "retarget",
        s(&input),
        "--character",
        s(&character),
        "-o",
        s(&out_gltf),
    ]);
    assert_ok("retarget to gltf", &o);
    let plain = gltf_reader::read_file(&out_gltf).unwrap();
    let (p, q) = (plain.world_positions(), back.world_positions());
    let worst = p
        .iter()
        .zip(&q)
        .map(|(a, b)| a.distance(*b))
        .fold(0f32, f32::max);
    assert!(worst < 1e-4, "the two outputs differ by {worst} m");
    // The same world motion as the fixture (the rig is the fixture's own,
    // renamed), but the feet held at the rig's rest ankle height.
    let src = fixture();
    let (a, b) = (src.world_positions(), back.world_positions());
    let head_s = src.skeleton().find("Head").unwrap();
    let head_t = back.skeleton().find("mixamorig:Head").unwrap();
    let nj = src.skeleton().len();
    for f in 0..60 {
        let d = a[f * nj + head_s].distance(b[f * nj + head_t]);
        assert!(d < 0.05, "frame {f}: the head is {d} m away");
    }
    // BVH out too.
    let out_bvh = dir.join("on_rig.bvh");
    let o = fw(&[
        "retarget",
        s(&input),
        "--character",
        s(&character),
        "-o",
        s(&out_bvh),
    ]);
    assert_ok("retarget to bvh", &o);
    let back = bvh::read_file(&out_bvh, bvh::ReadOptions::default()).unwrap();
    assert_eq!(back.frame_count(), 60);
}

#[test]
fn synth_onto_a_character() {
    let dir = scratch_dir("cli-synth-character");
    let character = mixamo_character(&dir);
    let out = dir.join("walk_on_rig.glb");
    let o = fw(&[
        "synth",
        "samples/walk.fwalk.json",
        "--character",
        s(&character),
        "-o",
        s(&out),
    ]);
    assert_ok("synth --character", &o);
    let back = gltf_reader::read_file(&out).unwrap();
    assert!(back.skeleton().find("mixamorig:Hips").is_some());
    assert!(back.frame_count() > 30);
}

#[test]
fn no_command_writes_over_the_character() {
    // `-o` naming the character itself would replace the user's only copy:
    // `synth`, `cycle` and `retarget` all refuse it before anything runs.
    let dir = scratch_dir("cli-character-overwrite");
    let character = mixamo_character(&dir);
    let before = std::fs::read(&character).unwrap();
    let input = dir.join("walk.bvh");
    std::fs::write(&input, walking_bvh(40)).unwrap();
    for (what, args) in [
        ("synth", vec!["synth", "samples/walk.fwalk.json"]),
        ("cycle", vec!["cycle", "samples/walk.fwalk.json"]),
        ("retarget", vec!["retarget", s(&input)]),
    ] {
        let mut args = args;
        args.extend(["--character", s(&character), "-o", s(&character)]);
        let o = fw(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{what}: {:?}: {err}", o.status);
        assert_eq!(err.trim().lines().count(), 1, "{what}: one line: {err}");
        assert!(err.contains("refusing to overwrite"), "{what}: {err}");
        assert!(
            std::fs::read(&character).unwrap() == before,
            "{what}: the character file changed"
        );
    }
}

/// A glTF of nodes only (no buffers): `skins` is a list of joint lists.
fn hand_gltf(dir: &Path, name: &str, names: &[&str], skins: &[&[usize]]) -> PathBuf {
    let nodes: Vec<serde_json::Value> = names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let mut node = serde_json::json!({"name": n, "translation": [0.0, 0.1, 0.0]});
            if i + 1 < names.len() {
                node["children"] = serde_json::json!([i + 1]);
            }
            node
        })
        .collect();
    let mut doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "nodes": nodes,
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    });
    if !skins.is_empty() {
        doc["skins"] = skins
            .iter()
            .enumerate()
            .map(|(k, j)| serde_json::json!({"name": format!("skin{k}"), "joints": j}))
            .collect();
    }
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    path
}

#[test]
fn bad_characters_are_one_line_errors_and_no_file() {
    let dir = scratch_dir("cli-retarget-bad");
    let input = dir.join("walk.bvh");
    std::fs::write(&input, walking_bvh(20)).unwrap();
    let out = dir.join("out.glb");
    let run = |character: &Path, extra: &[&str]| {
        let mut args = vec![
            "retarget",
            s(&input),
            "--character",
            s(character),
            "-o",
            s(&out),
        ];
        args.extend_from_slice(extra);
        fw(&args)
    };
    let names = ["Hips", "Spine", "Head"];
    let no_skin = hand_gltf(&dir, "no_skin.gltf", &names, &[]);
    assert_refused(
        "no skin",
        &run(&no_skin, &[]),
        &out,
        &["no_skin.gltf", "no skin"],
    );
    let two = hand_gltf(&dir, "two.gltf", &names, &[&[0, 1, 2], &[0, 1]]);
    assert_refused(
        "two skins",
        &run(&two, &[]),
        &out,
        &["two.gltf", "skin0", "skin1", "--skin"],
    );
    assert_refused(
        "no humanoid",
        &run(&two, &["--skin", "1"]),
        &out,
        &["two.gltf", "leftFoot", "--map"],
    );
    let broken = dir.join("broken.glb");
    std::fs::write(&broken, b"not a glb at all").unwrap();
    assert_refused("broken", &run(&broken, &[]), &out, &["broken.glb"]);
    // A BVH character whose foot has another name: a map file names it.
    let renamed = walking_bvh(20).replace("Foot_L", "LeftAnkleThing");
    let char_bvh = dir.join("odd.bvh");
    std::fs::write(&char_bvh, renamed).unwrap();
    assert_refused(
        "odd names",
        &run(&char_bvh, &[]),
        &out,
        &["odd.bvh", "leftFoot"],
    );
    let map = dir.join("odd.map.json");
    std::fs::write(&map, r#"{"leftFoot": "LeftAnkleThing"}"#).unwrap();
    assert_ok("with a map", &run(&char_bvh, &["--map", s(&map)]));
    assert!(out.exists());
    std::fs::remove_file(&out).unwrap();
    std::fs::write(&map, r#"{"leftFoot": "Nowhere"}"#).unwrap();
    assert_refused(
        "bad map",
        &run(&char_bvh, &["--map", s(&map)]),
        &out,
        &["odd.map.json", "Nowhere"],
    );
}

/// The Khronos glTF-Validator finds no error and no warning in a take
/// written into the character's own .glb. Skips without Node and the
/// validator (`tools/install-clients.sh`).
#[test]
fn the_output_passes_the_gltf_validator() {
    use fingerwalk_tests::clients::{find_program, missing_client, run_client, tail};
    let test = "the_output_passes_the_gltf_validator";
    let Some(node) = find_program("FINGERWALK_NODE", "node") else {
        missing_client(
            test,
            "node (Node.js) not found on PATH or at FINGERWALK_NODE",
        );
        return;
    };
    let validator = fingerwalk_tests::workspace_root().join("tools/validator");
    if !validator.join("node_modules/gltf-validator").is_dir() {
        missing_client(test, "gltf-validator not installed in tools/validator");
        return;
    }
    let dir = scratch_dir("cli-retarget-validator");
    let input = dir.join("walk.bvh");
    std::fs::write(&input, walking_bvh(60)).unwrap();
    let character = mixamo_character(&dir);
    let out = dir.join("on_rig.glb");
    let o = fw(&[
        "retarget",
        s(&input),
        "--character",
        s(&character),
        "-o",
        s(&out),
    ]);
    assert_ok("retarget", &o);
    let mut cmd = std::process::Command::new(node);
    cmd.arg(validator.join("validate.mjs")).arg(&out);
    let run = run_client(cmd);
    let line = format!("{}: 0 errors, 0 warnings", out.display());
    assert!(
        run.success && run.output.contains(&line),
        "glTF-Validator ({}):\n{}",
        run.status,
        tail(&run.output)
    );
}
