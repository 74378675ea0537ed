//! FBX characters (`exporters::character_fbx`): the author's FBX files of
//! the Quaternius humanoids against the same characters as glTF, FBX files
//! that Blender's exporter writes here (the test-made rig and
//! RobotExpressive, with Mixamo-like settings and with Blender's defaults),
//! the walk retargeted onto each and written as a `.glb` that Blender
//! imports and the Khronos validator passes, the time a 10 MB file takes
//! to load, and bad files refused with a message.
//!
//! Tests that need the characters or Blender skip with a message where
//! they are absent.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use fingerwalk_core::retarget::bone_map::strip_namespace;
use fingerwalk_core::retarget::{Character, RetargetOptions, retarget};
use fingerwalk_core::synth::{self, Model, SynthRequest};
use fingerwalk_core::{Motion, Vec3};
use fingerwalk_exporters::character::{CharacterOptions, read_character};
use fingerwalk_exporters::character_export::{CharacterTarget, LoadedCharacter};
use fingerwalk_exporters::{character_fbx, character_glb, character_mesh};
use fingerwalk_tests::clients::{assert_validator_clean, run_client, tail};
use fingerwalk_tests::fbx::{FbxMode, SKINLESS_ASCII_FBX, blender, blender_fbx};
use fingerwalk_tests::{scratch_dir, workspace_root};

const MM: f32 = 1e-3;

/// The sample walk, synthesized once, and its rig.
fn walk() -> &'static (Motion, Character, RetargetOptions) {
    static WALK: OnceLock<(Motion, Character, RetargetOptions)> = OnceLock::new();
    WALK.get_or_init(|| {
        let model = Model::builtin().expect("built-in model");
        let session = fingerwalk_core::session::Session::load(
            &workspace_root().join("samples/walk_turn.fwalk.json"),
        )
        .expect("sample session");
        let walk = synth::synthesize(&model, &SynthRequest::new(&session)).expect("synth");
        let source = Character::detect("model", walk.cleaned.skeleton().clone()).expect("source");
        let options = RetargetOptions {
            foot_ik: true,
            contacts: Some(walk.contacts()),
        };
        (walk.cleaned.clone(), source, options)
    })
}

fn onto(target: &Character) -> Motion {
    let (motion, source, options) = walk();
    retarget(motion, source, target, options).expect("retarget")
}

/// Each joint's rest world position, by name without a namespace.
fn rest_positions(c: &Character) -> BTreeMap<String, Vec3> {
    c.skeleton()
        .joints()
        .iter()
        .zip(c.rest_world())
        .map(|(j, w)| (strip_namespace(&j.name).to_owned(), w.translation))
        .collect()
}

/// `c` without the sole points its meshes add (its joints' only): the
/// meshes' are taken evenly through a file's vertex order, which two
/// files of one character need not share.
fn rig_only(c: &Character) -> Character {
    Character::new(
        "rig",
        c.skeleton().clone(),
        c.rest_rotations().to_vec(),
        c.map().clone(),
    )
    .expect("the rig")
}

/// The worst distance between the joints both maps name, after `turn` on
/// `b`, and how many were compared.
fn worst(
    a: &BTreeMap<String, Vec3>,
    b: &BTreeMap<String, Vec3>,
    turn: impl Fn(Vec3) -> Vec3,
) -> (f32, String, usize) {
    let mut out = (0.0f32, String::new(), 0);
    for (name, p) in a {
        if let Some(q) = b.get(name) {
            let d = p.distance(turn(*q));
            out.2 += 1;
            if d > out.0 {
                out.0 = d;
                out.1 = name.clone();
            }
        }
    }
    out
}

/// Every joint's world position at every frame, by name without a
/// namespace.
fn world_by_name(m: &Motion) -> Vec<BTreeMap<String, Vec3>> {
    let world = m.world_positions();
    let n = m.skeleton().len();
    (0..m.frame_count())
        .map(|f| {
            m.skeleton()
                .joints()
                .iter()
                .enumerate()
                .map(|(j, joint)| (strip_namespace(&joint.name).to_owned(), world[f * n + j]))
                .collect()
        })
        .collect()
}

/// The worst joint distance over all frames between two motions (joints
/// both have, by name, but those `skipped`), relative to `relative_to`
/// when given.
fn worst_motion(
    a: &Motion,
    b: &Motion,
    relative_to: Option<&str>,
    skipped: &[&str],
) -> (f32, String) {
    let (wa, wb) = (world_by_name(a), world_by_name(b));
    assert_eq!(wa.len(), wb.len(), "frame counts");
    let mut out = (0.0f32, String::new());
    for (f, (fa, fb)) in wa.iter().zip(&wb).enumerate() {
        let (oa, ob) = match relative_to {
            Some(r) => (fa[r], fb[r]),
            None => (Vec3::ZERO, Vec3::ZERO),
        };
        for (name, p) in fa.iter().filter(|(n, _)| !skipped.contains(&n.as_str())) {
            if let Some(q) = fb.get(name) {
                let d = (*p - oa).distance(*q - ob);
                if d > out.0 {
                    out = (d, format!("{name} at frame {f}"));
                }
            }
        }
    }
    out
}

/// Blender imports `file` (`motion`, a walk on a character) with every
/// joint as a bone, each within 1 mm at a few frames
/// (`tools/blender/check_gltf.py`) of where `reference` has the joint of
/// its name (the namespace left out; `motion` itself for a joint
/// `reference` lacks), and its meshes.
fn check_in_blender(
    blender: &Path,
    file: &Path,
    motion: &Motion,
    reference: &Motion,
    meshes: &[String],
) {
    let joints = motion.skeleton().joints();
    let n = joints.len();
    let world = motion.world_positions();
    let by_name = world_by_name(reference);
    let frames = motion.frame_count();
    assert_eq!(reference.frame_count(), frames, "frame counts");
    let picked = [0, 1, frames / 2, frames - 1];
    let frames_json: Vec<serde_json::Value> = picked
        .iter()
        .map(|&f| {
            let positions: serde_json::Map<String, serde_json::Value> = joints
                .iter()
                .enumerate()
                .map(|(j, joint)| {
                    let p = by_name[f]
                        .get(strip_namespace(&joint.name))
                        .copied()
                        .unwrap_or(world[f * n + j]);
                    (joint.name.clone(), serde_json::json!([p.x, p.y, p.z]))
                })
                .collect();
            serde_json::json!({"frame": f, "positions": positions})
        })
        .collect();
    let expected = serde_json::json!({
        "fps": motion.fps(),
        "frame_count": frames,
        "clip": motion.name(),
        "joints": joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
        "tolerance_m": 0.001,
        "frames": frames_json,
        "meshes": meshes,
    });
    let path = file.with_extension("json");
    std::fs::write(&path, expected.to_string()).expect("write EXPECTED");
    let mut cmd = Command::new(blender);
    cmd.args([
        "-b",
        "--factory-startup",
        "--python-exit-code",
        "1",
        "--python",
    ])
    .arg(workspace_root().join("tools/blender/check_gltf.py"))
    .arg("--")
    .arg(file)
    .arg(&path);
    let run = run_client(cmd);
    assert!(
        run.success && run.output.contains("check_gltf: OK"),
        "Blender's check of {} failed ({}):\n{}",
        file.display(),
        run.status,
        tail(&run.output)
    );
}

/// `fbx` imported by Blender's FBX importer and exported as `glb` (its
/// armature's rest, no animation).
fn blender_glb_of_fbx(blender: &Path, fbx: &Path, glb: &Path) {
    let mut cmd = Command::new(blender);
    cmd.args(["-b", "--factory-startup", "--python-exit-code", "1", "--python-expr"])
        .arg(
            "import numpy, sys; numpy.bool = bool\nimport bpy\n\
             a = sys.argv[sys.argv.index('--') + 1:]\n\
             bpy.ops.wm.read_factory_settings(use_empty=True)\n\
             bpy.ops.import_scene.fbx(filepath=a[0])\n\
             bpy.ops.export_scene.gltf(filepath=a[1], export_format='GLB', export_animations=False)\n",
        )
        .arg("--")
        .arg(fbx)
        .arg(glb);
    let run = run_client(cmd);
    assert!(
        run.success && glb.is_file(),
        "Blender:\n{}",
        tail(&run.output)
    );
}

/// The Khronos validator finds no error and no warning in `file`; skips
/// without Node and the validator.
fn validate(test: &str, file: &Path) {
    assert_validator_clean(test, &[file]);
}

/// The mesh node names of a `.glb`.
fn mesh_nodes(glb: &Path) -> Vec<String> {
    let bytes = std::fs::read(glb).expect("read");
    let (json, _) = fingerwalk_tests::character_rig::glb_chunks(&bytes);
    json["nodes"]
        .as_array()
        .expect("nodes")
        .iter()
        .filter(|n| n.get("mesh").is_some())
        .filter_map(|n| n["name"].as_str().map(str::to_owned))
        .collect()
}

/// The author's FBX files and their glTF files are the same characters:
/// the same joints, at rest within 1 mm of each other once the FBX is
/// turned half round (its files face -Z, as Blender's own FBX importer
/// reads them too, the glTF files +Z), the same triangles, and the walk
/// on each rig the same pose within 1 mm (see [`rig_only`]; the joints
/// about the hips; the
/// hips' path differs by a constant, and the `root` joint above the hips
/// with it: the retargeting places the hips from the rig's root, which
/// the two files turn differently).
#[test]
fn the_authors_fbx_characters_match_their_gltf() {
    let test = "the_authors_fbx_characters_match_their_gltf";
    for name in ["Superhero_Male_FullBody", "Superhero_Female_FullBody"] {
        let Some(fbx) =
            fingerwalk_tests::character_file(test, &format!("quaternius-superhero/fbx/{name}.fbx"))
        else {
            return;
        };
        let Some(gltf) = fingerwalk_tests::character_file(
            test,
            &format!("quaternius-superhero/gltf/{name}.gltf"),
        ) else {
            return;
        };
        let options = CharacterOptions::default();
        let a = read_character(&fbx, &options).expect("read the FBX");
        let b = read_character(&gltf, &options).expect("read the glTF");
        let names = |c: &Character| -> Vec<String> {
            let mut v: Vec<String> = c
                .skeleton()
                .joints()
                .iter()
                .map(|j| j.name.clone())
                .collect();
            v.sort();
            v
        };
        assert_eq!(names(&a), names(&b), "{name}: joint names");
        let (ra, rb) = (rest_positions(&a), rest_positions(&b));
        let half_turn = |p: Vec3| Vec3::new(-p.x, p.y, -p.z);
        let (d, joint, n) = worst(&ra, &rb, half_turn);
        println!(
            "{name}: rest, worst joint {:.4} mm ({joint}), {n} joints",
            d * 1e3
        );
        assert_eq!(n, a.skeleton().len());
        assert!(d < MM, "{name}: {joint} is {:.2} mm off at rest", d * 1e3);
        // Not merely the same up to a turn: the FBX faces -Z.
        assert!(worst(&ra, &rb, |p| p).0 > 0.1, "{name}: the same facing");
        // The meshes, drawn: the same triangles.
        let ma = character_mesh::read_meshes(&fbx, &options, &a).expect("FBX meshes");
        let mb = character_mesh::read_meshes(&gltf, &options, &b).expect("glTF meshes");
        assert_eq!(
            ma.mesh.indices.len(),
            mb.mesh.indices.len(),
            "{name}: triangles"
        );
        // The walk on each: the same pose, and the same way.
        let (d, at) = worst_motion(&onto(&a), &onto(&b), Some("pelvis"), &["root"]);
        println!(
            "{name}: the walk about the hips with the meshes' sole points, worst {:.4} mm ({at})",
            d * 1e3
        );
        let (wa, wb) = (onto(&rig_only(&a)), onto(&rig_only(&b)));
        let (d, at) = worst_motion(&wa, &wb, Some("pelvis"), &["root"]);
        println!(
            "{name}: the walk about the hips on the rigs alone, worst {:.4} mm ({at})",
            d * 1e3
        );
        assert!(
            d < MM,
            "{name}: the walk's pose differs by {:.2} mm at {at}",
            d * 1e3
        );
        let (pa, pb) = (world_by_name(&wa), world_by_name(&wb));
        let offset = |f: usize| pa[f]["pelvis"] - pb[f]["pelvis"];
        let spread = (0..pa.len())
            .map(|f| offset(f).distance(offset(0)))
            .fold(0.0f32, f32::max);
        println!(
            "{name}: hips path offset {:.1} mm, varying by {:.4} mm",
            offset(0).length() * 1e3,
            spread * 1e3
        );
        assert!(spread < MM, "{name}: the hips paths differ by {spread} m");
    }
}

/// The walk written on each of the author's FBX characters as a `.glb`
/// (the FBX converted, with the animation) passes the Khronos validator
/// and imports in Blender with its meshes, every bone within 1 mm of
/// where fingerwalk puts it.
#[test]
fn the_walk_on_the_authors_fbx_is_a_clean_glb_that_blender_plays() {
    let test = "the_walk_on_the_authors_fbx_is_a_clean_glb_that_blender_plays";
    let dir = scratch_dir(test);
    for name in ["Superhero_Male_FullBody", "Superhero_Female_FullBody"] {
        let Some(fbx) =
            fingerwalk_tests::character_file(test, &format!("quaternius-superhero/fbx/{name}.fbx"))
        else {
            return;
        };
        let c = read_character(&fbx, &CharacterOptions::default()).expect("read the FBX");
        let motion = onto(&c);
        let out = dir.join(format!("walk_on_{name}.glb"));
        character_glb::write(&fbx, None, &motion, &out).expect("write the walk");
        validate(test, &out);
        let meshes = mesh_nodes(&out);
        assert!(!meshes.is_empty(), "{name}: no mesh written");
        let Some(blender) = blender(test) else {
            return;
        };
        check_in_blender(&blender, &out, &motion, &motion, &meshes);
    }
}

/// The author's FBX files name their textures but do not embed them:
/// beside the images (the glTF folder), the conversion embeds each in the
/// `.glb` as the material's base colour texture; alone, the materials keep
/// their base colours.
#[test]
fn textures_beside_an_fbx_are_embedded() {
    let test = "textures_beside_an_fbx_are_embedded";
    let name = "Superhero_Male_FullBody";
    let Some(fbx) =
        fingerwalk_tests::character_file(test, &format!("quaternius-superhero/fbx/{name}.fbx"))
    else {
        return;
    };
    let Some(gltf) =
        fingerwalk_tests::character_file(test, &format!("quaternius-superhero/gltf/{name}.gltf"))
    else {
        return;
    };
    let count = |glb: &[u8], key: &str| -> usize {
        let (json, _) = fingerwalk_tests::character_rig::glb_chunks(glb);
        json[key].as_array().map_or(0, Vec::len)
    };
    let alone = character_fbx::read(&fbx).expect("convert");
    assert!(count(alone.bytes(), "materials") > 0, "no material");
    assert_eq!(count(alone.bytes(), "images"), 0, "images from nowhere");
    let dir = scratch_dir(test);
    let images = dir.join("with_images");
    std::fs::create_dir_all(&images).expect("mkdir");
    let gltf_dir = gltf.parent().expect("folder");
    for entry in std::fs::read_dir(gltf_dir).expect("list") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "png") {
            std::fs::copy(&path, images.join(path.file_name().expect("name"))).expect("copy");
        }
    }
    let beside = images.join(format!("{name}.fbx"));
    std::fs::copy(&fbx, &beside).expect("copy");
    let with = character_fbx::read(&beside).expect("convert");
    let (json, _) = fingerwalk_tests::character_rig::glb_chunks(with.bytes());
    let textured = json["materials"]
        .as_array()
        .expect("materials")
        .iter()
        .filter(|m| m["pbrMetallicRoughness"]["baseColorTexture"].is_object())
        .count();
    println!(
        "{name}: {} images embedded, {textured} of {} materials textured",
        count(with.bytes(), "images"),
        count(with.bytes(), "materials")
    );
    assert!(
        count(with.bytes(), "images") > 0 && textured > 0,
        "no texture"
    );
    let c = read_character(&beside, &CharacterOptions::default()).expect("read");
    let out = dir.join("walk_textured.glb");
    character_glb::write(&beside, None, &onto(&c), &out).expect("write");
    validate(test, &out);
}

/// The walk on the author's FBX and on Blender's glTF of that same FBX
/// (imported, then exported as `.glb`) agrees within 1 mm at every joint
/// and frame on the rigs alone. With the meshes' sole points (vertices
/// taken evenly through each file's vertex order, which the two files
/// order differently) the feet are raised a little differently: that
/// difference is printed.
#[test]
fn the_walk_on_an_fbx_is_the_walk_on_blenders_gltf_of_it() {
    let test = "the_walk_on_an_fbx_is_the_walk_on_blenders_gltf_of_it";
    let Some(fbx) = fingerwalk_tests::character_file(
        test,
        "quaternius-superhero/fbx/Superhero_Male_FullBody.fbx",
    ) else {
        return;
    };
    let Some(blender) = blender(test) else {
        return;
    };
    let dir = scratch_dir(test);
    let glb = dir.join("blender.glb");
    blender_glb_of_fbx(&blender, &fbx, &glb);
    let options = CharacterOptions::default();
    let a = read_character(&fbx, &options).expect("read the FBX");
    let b = read_character(&glb, &options).expect("read Blender's glTF");
    let (d, joint, n) = worst(&rest_positions(&a), &rest_positions(&b), |p| p);
    println!("rest: worst {:.4} mm ({joint}), {n} joints", d * 1e3);
    assert!(d < MM, "{joint} is {:.2} mm off at rest", d * 1e3);
    let (d, at) = worst_motion(&onto(&a), &onto(&b), None, &[]);
    println!(
        "the walk with the meshes' sole points: worst {:.4} mm ({at})",
        d * 1e3
    );
    let (d, at) = worst_motion(&onto(&rig_only(&a)), &onto(&rig_only(&b)), None, &[]);
    println!("the walk on the rigs alone: worst {:.4} mm ({at})", d * 1e3);
    assert!(d < MM, "the walk differs by {:.2} mm at {at}", d * 1e3);
}

/// FBX files Blender writes from the test-made rig and from
/// RobotExpressive, with Mixamo-like settings (bones `mixamorig:NAME`, the
/// rig in centimetres under a 0.01 scale) and with Blender's defaults (a
/// centimetre file, a 100 scale above the armature) and as a Z-up file:
/// each reads as its
/// source's rig (every joint of the source at rest within 1 mm), the walk
/// on it is the walk on the source within 1 mm (Blender's default leaf
/// bones give the toes a tip the source lacks, so with the defaults that
/// difference is only printed), and the walk written into it as a `.glb`
/// passes the validator and imports in Blender with its meshes, every
/// bone within 1 mm of the same walk on the glTF source (with the
/// defaults, of where fingerwalk puts it). RobotExpressive's files are
/// the exception noted in the test: their differences from the glTF are
/// printed, and the walk on them checked by the validator and Blender.
#[test]
fn fbx_files_from_blenders_exporter_walk_as_their_source() {
    let test = "fbx_files_from_blenders_exporter_walk_as_their_source";
    let Some(blender) = blender(test) else {
        return;
    };
    let dir = scratch_dir(test);
    let robot_map = workspace_root().join("samples/robot_expressive.map.json");
    let mut sources = vec![(
        fingerwalk_tests::character_rig::odd_rig(&dir),
        None::<PathBuf>,
    )];
    if let Some(robot) = fingerwalk_tests::robot_expressive(test) {
        sources.push((robot, Some(robot_map.clone())));
    }
    for (source, map) in &sources {
        let stem = source
            .file_stem()
            .expect("stem")
            .to_string_lossy()
            .into_owned();
        let source_options = CharacterOptions {
            map: map.as_deref(),
            skin: Some(0),
        };
        let original = read_character(source, &source_options).expect("read the source");
        let walk_on_source = onto(&original);
        // RobotExpressive's glTF rests its arms (its node transforms) away
        // from its bind pose, and the FBX files Blender writes of it bind
        // its meshes in a pose that is no pose of its skeleton (the bones
        // longer than they are): fingerwalk reads them as Blender's FBX
        // importer does (the file's node transforms), which is not the
        // glTF's rest. On it the differences are printed; the walk written
        // on it must still validate and import in Blender as fingerwalk
        // shows it.
        let exact = map.is_none();
        for fbx_mode in [FbxMode::Default, FbxMode::Zup, FbxMode::Mixamo] {
            let mode = fbx_mode.name();
            let what = format!("{stem} ({mode})");
            let fbx = dir.join(format!("{stem}_{mode}.fbx"));
            blender_fbx(&blender, source, &fbx, fbx_mode);
            // The map file names the bones as the source does; renamed,
            // with the prefix.
            let renamed_map = map.as_ref().map(|m| {
                let text = std::fs::read_to_string(m).expect("map");
                let mut json: serde_json::Value = serde_json::from_str(&text).expect("map JSON");
                if mode == "mixamo"
                    && let Some(obj) = json.as_object_mut()
                {
                    for v in obj.values_mut() {
                        if let Some(s) = v.as_str() {
                            *v = serde_json::json!(format!("mixamorig:{s}"));
                        }
                    }
                }
                let path = dir.join(format!("{stem}_{mode}.map.json"));
                std::fs::write(&path, json.to_string()).expect("write map");
                path
            });
            let options = CharacterOptions {
                map: renamed_map.as_deref(),
                skin: None,
            };
            let c = read_character(&fbx, &options).unwrap_or_else(|e| panic!("{what}: {e}"));
            if mode == "mixamo" {
                assert!(
                    c.skeleton()
                        .joints()
                        .iter()
                        .all(|j| j.name.starts_with("mixamorig:")),
                    "{what}: names {:?}",
                    c.skeleton()
                        .joints()
                        .iter()
                        .map(|j| &j.name)
                        .collect::<Vec<_>>()
                );
            }
            let (d, joint, n) = worst(&rest_positions(&original), &rest_positions(&c), |p| p);
            println!(
                "{what}: rest, worst {:.4} mm ({joint}), {n} joints",
                d * 1e3
            );
            assert_eq!(n, original.skeleton().len(), "{what}: joints compared");
            if exact {
                assert!(d < MM, "{what}: {joint} is {:.2} mm off at rest", d * 1e3);
            }
            let motion = onto(&c);
            let (d, at) = worst_motion(&motion, &walk_on_source, None, &[]);
            println!("{what}: the walk, worst {:.4} mm ({at})", d * 1e3);
            // Blender's defaults add a leaf bone below each end bone, the
            // toes' included: a toe tip the source lacks, kept above the
            // ground, raises the feet differently.
            let leaf_bones = fbx_mode == FbxMode::Default;
            if exact && !leaf_bones {
                assert!(
                    d < MM,
                    "{what}: the walk differs by {:.2} mm at {at}",
                    d * 1e3
                );
            }
            let out = dir.join(format!("walk_on_{stem}_{mode}.glb"));
            character_glb::write(&fbx, None, &motion, &out).expect("write the walk");
            validate(test, &out);
            let meshes = mesh_nodes(&out);
            assert!(!meshes.is_empty(), "{what}: no mesh written");
            let reference = if exact && !leaf_bones {
                &walk_on_source
            } else {
                &motion
            };
            check_in_blender(&blender, &out, &motion, reference, &meshes);
        }
    }
}

/// Two FBX files of about 10 MB made by Blender from RobotExpressive, one
/// of a million vertices (its meshes subdivided) and one that is mostly
/// its embedded texture (as downloads often are), load, converted and
/// read as a character (its rig and its meshes, to draw), in the time
/// printed. The issue asks for 200 ms or less; the time is printed, not
/// asserted (the machine's load varies): `benches/fbx_load.rs` measures
/// it in a release build.
#[test]
fn a_10_mb_fbx_loads_in_the_time_printed() {
    let test = "a_10_mb_fbx_loads_in_the_time_printed";
    let Some(blender) = blender(test) else {
        return;
    };
    let Some(robot) = fingerwalk_tests::robot_expressive(test) else {
        return;
    };
    let dir = scratch_dir(test);
    for mode in [FbxMode::Big, FbxMode::Textured] {
        let fbx = dir.join(format!("{}.fbx", mode.name()));
        blender_fbx(&blender, &robot, &fbx, mode);
        let size = std::fs::metadata(&fbx).expect("size").len();
        assert!(size > 5_000_000, "{}: only {size} bytes", mode.name());
        let target = CharacterTarget {
            path: fbx.clone(),
            map: Some(workspace_root().join("samples/robot_expressive.map.json")),
            ..Default::default()
        };
        let mut best = [f64::INFINITY; 3];
        for _ in 0..3 {
            let start = std::time::Instant::now();
            let file = character_fbx::read(&fbx).expect("convert");
            let convert = start.elapsed().as_secs_f64();
            assert!(file.bytes().len() > 1_000_000);
            if mode == FbxMode::Textured {
                let (json, _) = fingerwalk_tests::character_rig::glb_chunks(file.bytes());
                let images = json["images"].as_array().map_or(0, Vec::len);
                assert!(images > 0, "the texture was not embedded");
            }
            let rig = LoadedCharacter::load(&target).expect("load");
            let (c, look) = LoadedCharacter::load_with_look(&target).expect("load with meshes");
            assert!(c.character.skeleton().len() > 10);
            if mode == FbxMode::Big {
                assert!(look.mesh.mesh.positions.len() > 1_000_000);
            }
            // The rig read alone (its feet's vertices only, in runs on
            // every core) has the sole points of the meshes drawn.
            let soles = c.character.sole_points();
            assert!(!soles[0].is_empty() && !soles[1].is_empty());
            assert_eq!(rig.character.sole_points(), soles, "{}", mode.name());
            let times = [
                convert,
                rig.load_time().as_secs_f64(),
                c.load_time().as_secs_f64(),
            ];
            for (b, t) in best.iter_mut().zip(times) {
                *b = b.min(t);
            }
        }
        println!(
            "FBX of {:.1} MB ({}): best of 3, conversion {:.0} ms, read as a character {:.0} ms, with its meshes (converted again) {:.0} ms",
            size as f64 / 1e6,
            mode.name(),
            best[0] * 1e3,
            best[1] * 1e3,
            best[2] * 1e3
        );
    }
}

/// Bad files are refused with a message naming the file and what is
/// wrong: bytes that are no FBX, a cut-off file, a file with no skin (a
/// mesh alone, written here as ASCII FBX), and two skinned characters with
/// none chosen (each then readable with `--skin`).
#[test]
fn bad_fbx_files_are_refused_with_a_message() {
    let test = "bad_fbx_files_are_refused_with_a_message";
    let dir = scratch_dir(test);
    let read = |path: &Path, skin: Option<usize>| {
        read_character(path, &CharacterOptions { map: None, skin })
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    let garbage = dir.join("garbage.fbx");
    std::fs::write(&garbage, b"this is not an FBX file at all\n\x00\x01\x02").expect("write");
    let e = read(&garbage, None).expect_err("garbage");
    assert!(e.contains("garbage.fbx") && e.contains("FBX"), "{e}");
    let empty = dir.join("empty.fbx");
    std::fs::write(&empty, b"").expect("write");
    let e = read(&empty, None).expect_err("empty");
    assert!(e.contains("empty.fbx"), "{e}");
    let skinless = dir.join("skinless.fbx");
    std::fs::write(&skinless, SKINLESS_ASCII_FBX).expect("write");
    assert!(
        character_fbx::to_glb(SKINLESS_ASCII_FBX.as_bytes(), None)
            .expect_err("no skin")
            .contains("no skin")
    );
    let e = read(&skinless, None).expect_err("skinless");
    assert!(e.contains("skinless.fbx") && e.contains("no skin"), "{e}");
    let Some(blender) = blender(test) else {
        return;
    };
    let rig = fingerwalk_tests::character_rig::odd_rig(&dir);
    let fbx = dir.join("rig.fbx");
    blender_fbx(&blender, &rig, &fbx, FbxMode::Default);
    read(&fbx, None).expect("the whole file reads");
    let bytes = std::fs::read(&fbx).expect("read");
    for cut in [bytes.len() / 2, bytes.len() - 200, 100] {
        let truncated = dir.join(format!("cut_{cut}.fbx"));
        std::fs::write(&truncated, &bytes[..cut]).expect("write");
        let e = read(&truncated, None).expect_err("truncated");
        assert!(e.contains(&format!("cut_{cut}.fbx")), "{e}");
        println!("cut at {cut}: {e}");
    }
    let two = dir.join("two.fbx");
    blender_fbx(&blender, &rig, &two, FbxMode::Two);
    let e = read(&two, None).expect_err("two skins");
    assert!(
        e.contains("two.fbx") && e.contains("several skins") && e.contains("--skin"),
        "{e}"
    );
    for skin in [0, 1] {
        read(&two, Some(skin)).unwrap_or_else(|e| panic!("--skin {skin}: {e}"));
    }
}
