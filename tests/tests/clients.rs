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
use fingerwalk_tests::clients::{find_program, run_client as run, run_client_ok, tail};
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
    let (_motion, glb, gltf) = export_fixture("clients-validator");
    // A .gltf's .bin is read from beside it; a missing one is an IO_ERROR.
    fingerwalk_tests::clients::assert_validator_clean("clients", &[&glb, &gltf]);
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

/// A synthesized walk on a user's character, written into a copy of the
/// character's `.glb` (meshes kept), as `synth --character` writes it.
struct CharacterOutput {
    glb: PathBuf,
    /// The retarget, on the character's skeleton: fingerwalk's own FK.
    motion: Motion,
    /// Nodes that are not joints but hang below one (meshes, groups).
    objects: Vec<String>,
    /// The meshes on them.
    meshes: Vec<String>,
    /// The node of the hips.
    hips: String,
}

/// The sample walk on the test-made odd rig (`character_rig::odd_rig`) and
/// on RobotExpressive (with its shipped map; when the data is there).
fn character_outputs(test: &str) -> Vec<CharacterOutput> {
    use fingerwalk_core::retarget::{Character, RetargetOptions, retarget};
    use fingerwalk_core::synth::{self, Model, SynthRequest};
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    let root = workspace_root();
    let dir = scratch_dir(test);
    let mut characters = vec![(
        fingerwalk_tests::character_rig::odd_rig(&dir),
        None,
        CharacterOptions::default(),
    )];
    let map = root.join("samples/robot_expressive.map.json");
    if let Some(robot) = fingerwalk_tests::robot_expressive(test) {
        let options = CharacterOptions {
            map: Some(&map),
            skin: Some(0),
        };
        characters.push((robot, Some(0), options));
    }
    // A .gltf with its .bin and textures beside it, written as one .glb.
    if let Some(hero) = fingerwalk_tests::character_file(
        test,
        "quaternius-superhero/gltf/Superhero_Male_FullBody.gltf",
    ) {
        characters.push((hero, None, CharacterOptions::default()));
    }
    let model = Model::builtin().expect("built-in model");
    let session = fingerwalk_core::session::Session::load(&root.join("samples/walk.fwalk.json"))
        .expect("sample session");
    let walk = synth::synthesize(&model, &SynthRequest::new(&session)).expect("synth");
    let source = Character::detect("model", walk.cleaned.skeleton().clone()).expect("source");
    let options = RetargetOptions {
        foot_ik: true,
        contacts: Some(walk.contacts()),
    };
    characters
        .into_iter()
        .map(|(path, skin, read)| {
            let target = read_character(&path, &read).expect("read the character");
            let motion = retarget(&walk.cleaned, &source, &target, &options).expect("retarget");
            let stem = path.file_stem().expect("stem").to_string_lossy();
            let glb = dir.join(format!("walk_on_{stem}.glb"));
            fingerwalk_exporters::character_glb::write(&path, skin, &motion, &glb)
                .expect("write the walk into the character");
            let bytes = std::fs::read(&path).expect("read");
            let json: serde_json::Value = if bytes.starts_with(b"glTF") {
                fingerwalk_tests::character_rig::glb_chunks(&bytes).0
            } else {
                serde_json::from_slice(&bytes).expect("glTF JSON")
            };
            let nodes = json["nodes"].as_array().expect("nodes");
            let joint = |n: &serde_json::Value| {
                n["name"]
                    .as_str()
                    .is_some_and(|s| motion.skeleton().find(s).is_some())
            };
            let mut parent = vec![None; nodes.len()];
            for (i, n) in nodes.iter().enumerate() {
                for c in n["children"].as_array().into_iter().flatten() {
                    parent[c.as_u64().expect("child") as usize] = Some(i);
                }
            }
            let below_a_joint = |mut i: usize| {
                while let Some(p) = parent[i] {
                    if joint(&nodes[p]) {
                        return true;
                    }
                    i = p;
                }
                false
            };
            let name = |n: &serde_json::Value| n["name"].as_str().map(str::to_owned);
            let objects = (0..nodes.len())
                .filter(|&i| !joint(&nodes[i]) && below_a_joint(i))
                .filter_map(|i| name(&nodes[i]))
                .collect();
            // Blender names a mesh on a bone's node after the mesh (the
            // bone has the node's name).
            let meshes = nodes
                .iter()
                .filter(|n| n.get("skin").is_none())
                .filter_map(|n| {
                    let mesh = &json["meshes"][n.get("mesh")?.as_u64()? as usize];
                    if joint(n) { name(mesh) } else { name(n) }
                })
                .collect();
            let hips = target
                .map()
                .get(fingerwalk_core::retarget::Humanoid::Hips)
                .map(|j| motion.skeleton().joint(j).name.clone())
                .expect("hips");
            CharacterOutput {
                glb,
                motion,
                objects,
                meshes,
                hips,
            }
        })
        .collect()
}

/// Keys the character checks compare: first, second, middle, last.
fn character_keys(motion: &Motion) -> Vec<usize> {
    let n = motion.frame_count();
    vec![0, 1, n / 2, n - 1]
}

/// Headless Blender imports the walk on each character with its meshes and
/// every joint as a bone, and at several frames each bone's head is where
/// fingerwalk's FK of the retargeted skeleton puts the joint, and each mesh
/// or group below a bone where fingerwalk's reading of the file puts it,
/// within 1 mm.
#[test]
fn blender_imports_the_walk_on_a_character() {
    let test = "blender_imports_the_walk_on_a_character";
    let Some(blender) = find_program("FINGERWALK_BLENDER", "blender") else {
        missing_client("blender not found on PATH or at FINGERWALK_BLENDER");
        return;
    };
    let script = workspace_root().join("tools/blender/check_gltf.py");
    for out in character_outputs(test) {
        let keys = character_keys(&out.motion);
        let nodes = fingerwalk_tests::character_rig::node_world_positions(&out.glb, &keys);
        let mut expected = expected_json(&out.motion);
        for (entry, frame) in expected["frames"]
            .as_array_mut()
            .expect("frames")
            .iter_mut()
            .zip(&nodes)
        {
            let objects: serde_json::Map<String, serde_json::Value> = out
                .objects
                .iter()
                .map(|o| {
                    let p = frame[o];
                    (o.clone(), serde_json::json!([p.x, p.y, p.z]))
                })
                .collect();
            entry["objects"] = serde_json::Value::Object(objects);
        }
        // What Blender is held to travels with the walk: no mesh is left
        // at the start (RobotExpressive's torso once was).
        let (first, last) = (&nodes[0], &nodes[nodes.len() - 1]);
        let flat = |v: fingerwalk_core::Vec3| fingerwalk_core::Vec3::new(v.x, 0.0, v.z);
        let travel = flat(last[&out.hips] - first[&out.hips]);
        assert!(travel.length() > 2.0, "the hips travel {travel}");
        for o in out.objects.iter().filter(|o| out.meshes.contains(o)) {
            let moved = flat(last[o] - first[o]);
            assert!(
                moved.distance(travel) < travel.length() / 3.0,
                "{o} moves {moved}, the hips {travel}"
            );
        }
        expected["meshes"] = serde_json::json!(out.meshes);
        let path = out.glb.with_extension("json");
        std::fs::write(&path, expected.to_string()).expect("write EXPECTED");
        check_in_blender(&blender, &script, &out.glb, &path);
    }
}

/// three.js (GLTFLoader, AnimationMixer, the clip played once) plays the
/// walk on each character: after advancing the mixer to a key's time (the
/// last key's too), every bone and every mesh or group below one is where
/// fingerwalk puts it, within 1 mm.
#[test]
fn three_js_plays_the_walk_on_a_character() {
    let test = "three_js_plays_the_walk_on_a_character";
    let Some((node, tools)) = fingerwalk_tests::clients::node_with(test, "three") else {
        return;
    };
    for out in character_outputs(test) {
        let keys = character_keys(&out.motion);
        let nodes = fingerwalk_tests::character_rig::node_world_positions(&out.glb, &keys);
        let fps = out.motion.fps();
        let mut cmd = Command::new(&node);
        cmd.arg(tools.join("sample_three.mjs"))
            .args(["--meshes", "--once"])
            .arg(&out.glb)
            .arg(out.motion.name())
            .args(
                keys.iter()
                    .map(|&k| format!("{:.9}", k as f64 / f64::from(fps))),
            );
        let run = run_client_ok(cmd, "three.js");
        let json: serde_json::Value = serde_json::from_str(
            run.output
                .lines()
                .find(|l| l.starts_with('{'))
                .expect("JSON line"),
        )
        .expect("three.js JSON");
        let samples = json["samples"].as_array().expect("samples");
        let world = out.motion.world_positions();
        let nj = out.motion.skeleton().len();
        let mut worst = 0f64;
        let mut compared = 0;
        for (i, &k) in keys.iter().enumerate() {
            let got = &samples[i]["positions"];
            let mut check = |name: &str, want: fingerwalk_core::Vec3| {
                let p = got
                    .get(name)
                    .unwrap_or_else(|| panic!("three.js has no node {name}"));
                let e = (0..3)
                    .map(|c| {
                        let d = p[c].as_f64().expect("number") - f64::from(want[c]);
                        d * d
                    })
                    .sum::<f64>()
                    .sqrt();
                worst = worst.max(e);
                compared += 1;
                assert!(
                    e <= TOLERANCE_M,
                    "{}: {name} at key {k}: {:.3} mm",
                    out.glb.display(),
                    e * 1000.0
                );
            };
            for (j, joint) in out.motion.skeleton().joints().iter().enumerate() {
                check(&joint.name, world[k * nj + j]);
            }
            for o in &out.objects {
                check(o, nodes[i][o]);
            }
        }
        eprintln!(
            "three.js {}: {compared} positions, worst {:.4} mm",
            out.glb.display(),
            worst * 1000.0
        );
    }
}

/// The Khronos glTF-Validator finds no error in the walk written into
/// each character's own .glb, and no warning but those of the character's
/// own file (RobotExpressive's skinned hands on nodes that are not roots,
/// `NODE_SKINNED_MESH_NON_ROOT`, kept as they are); the odd rig (a node
/// between joints, meshes on nodes) has none.
#[test]
fn gltf_validator_passes_the_walk_on_a_character() {
    let test = "gltf_validator_passes_the_walk_on_a_character";
    let Some(node) = find_program("FINGERWALK_NODE", "node") else {
        missing_client("node (Node.js) not found on PATH or at FINGERWALK_NODE");
        return;
    };
    let validator = workspace_root().join("tools/validator");
    if !validator.join("node_modules/gltf-validator").is_dir() {
        missing_client("gltf-validator not installed in tools/validator");
        return;
    }
    for out in character_outputs(test) {
        let mut cmd = Command::new(&node);
        cmd.arg(validator.join("validate.mjs")).arg(&out.glb);
        let run = run(cmd);
        eprintln!("{}", run.output);
        let summary = format!("{}: 0 errors, ", out.glb.display());
        assert!(
            run.output.contains(&summary),
            "glTF-Validator ({}):\n{}",
            run.status,
            tail(&run.output)
        );
        let warnings: Vec<&str> = run
            .output
            .lines()
            .filter(|l| l.trim_start().starts_with("warning:"))
            .collect();
        // Nothing the file carries is unused (the character's own
        // animations went with their data), but for vertex attributes of
        // the character's own meshes that its materials do not read (the
        // Quaternius characters ship UV sets 1 to 3 unused): those are
        // its data, kept as it ships them.
        let unused: Vec<&str> = run
            .output
            .lines()
            .filter(|l| l.contains("UNUSED_OBJECT"))
            .filter(|l| !(l.contains("/meshes/") && l.contains("/attributes/")))
            .collect();
        assert!(
            unused.is_empty(),
            "{}: unused data:\n{}",
            out.glb.display(),
            unused.join("\n")
        );
        let odd_rig = out.glb.ends_with("walk_on_odd_rig.glb");
        assert!(
            (odd_rig && warnings.is_empty() && run.success)
                || (!odd_rig
                    && warnings
                        .iter()
                        .all(|w| w.contains("NODE_SKINNED_MESH_NON_ROOT"))),
            "{}: {warnings:#?}",
            out.glb.display()
        );
    }
}
