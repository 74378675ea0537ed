//! The character pipeline (`exporters::character_export`): no output
//! replaces an input (the character, its map, the take read), only the motion written goes onto the character
//! (and it is the motion the retargeting gives), and a `.glb` character
//! written as `.glb` keeps its own file with the frames, place and rate
//! the options ask for.

use std::path::{Path, PathBuf};

use fingerwalk_core::session::Session;
use fingerwalk_core::synth::{self, Model, SynthRequest};
use fingerwalk_core::{Motion, bvh, resample};
use fingerwalk_exporters::character_export::{
    self, CharacterTarget, Exported, Job, LoadedCharacter, Rig,
};
use fingerwalk_exporters::export::{self, ExportOptions, Format, FrameRange, Take};
use fingerwalk_exporters::{Error, gltf_reader, gltf_writer};
use fingerwalk_tests::{scratch_dir, walking_bvh};

/// The fixture walk (the dataset's layout), as a character's skeleton.
fn fixture() -> Motion {
    bvh::parse(&walking_bvh(60), "walk", bvh::ReadOptions::default()).expect("the fixture")
}

/// The sample session synthesized: raw, cleaned, contacts.
fn synthesized() -> (Motion, Motion, [Vec<bool>; 2]) {
    let model = Model::builtin().expect("the built-in model");
    let root = fingerwalk_tests::workspace_root();
    let session = Session::load(&root.join("samples/walk.fwalk.json")).expect("the sample");
    let r = synth::synthesize(&model, &SynthRequest::new(&session)).expect("synthesis");
    let contacts = r.contacts();
    (r.raw, r.cleaned, contacts)
}

/// The fixture as a `.bvh` and as a `.glb` character in `dir`.
fn characters(dir: &Path) -> (PathBuf, PathBuf) {
    let bvh_path = dir.join("fixture.bvh");
    std::fs::write(&bvh_path, walking_bvh(60)).expect("write the .bvh character");
    let glb_path = dir.join("fixture.glb");
    gltf_writer::write_glb_file(&fixture(), &glb_path).expect("write the .glb character");
    (bvh_path, glb_path)
}

fn target(path: &Path) -> CharacterTarget {
    CharacterTarget {
        path: path.to_path_buf(),
        ..CharacterTarget::default()
    }
}

/// `take` (on the model's skeleton) exported on `character`.
fn export_on(
    character: &LoadedCharacter,
    take: Take<'_>,
    inputs: &[&Path],
    out: &Path,
    options: &ExportOptions,
) -> Result<Exported, Error> {
    let job = Job {
        take,
        rig: Rig::Model,
        character: Some(character),
        look: None,
        inputs,
        source_name: None,
    };
    character_export::export(&job, out, options, &|_| {})
}

#[test]
fn no_output_replaces_an_input() {
    let dir = scratch_dir("character_export_inputs");
    let (bvh_character, glb_character) = characters(&dir);
    // The take the export is made from (as `cycle walk.bvh` reads it).
    let input = dir.join("walk.bvh");
    std::fs::write(&input, walking_bvh(60)).expect("write the input take");
    let map = dir.join("map.json");
    std::fs::write(&map, b"{}").expect("write a map stand-in");
    let (raw, cleaned, contacts) = synthesized();
    let take = Take::synthesized(&raw, &cleaned, Some(&contacts));
    let loaded = LoadedCharacter::load(&target(&glb_character)).expect("the character");
    let before = std::fs::read(&glb_character).expect("read");
    let glb = ExportOptions {
        format: Format::Glb,
        ..ExportOptions::default()
    };
    let bvh_out = ExportOptions {
        format: Format::Bvh,
        ..ExportOptions::default()
    };
    let inputs: [&Path; 1] = [&input];
    for (what, out, options) in [
        ("the character", &glb_character, &glb),
        ("the input take", &input, &bvh_out),
    ] {
        let e = export_on(&loaded, take, &inputs, out, options).expect_err(what);
        assert!(
            matches!(&e, Error::OverwritesInput { path } if path == out),
            "{what}: {e}"
        );
        assert!(
            e.to_string().contains("refusing to overwrite"),
            "{what}: {e}"
        );
    }
    assert_eq!(std::fs::read(&glb_character).expect("read"), before);
    // The map file too (checked before the character is read).
    let with_map = CharacterTarget {
        map: Some(map.clone()),
        ..target(&bvh_character)
    };
    assert!(matches!(
        with_map.refuse_overwriting(&map, &[]),
        Err(Error::OverwritesInput { .. })
    ));
    // Without a character, the inputs are still guarded.
    let job = Job {
        take,
        rig: Rig::Model,
        character: None,
        look: None,
        inputs: &inputs,
        source_name: None,
    };
    let e = character_export::export(&job, &input, &bvh_out, &|_| {}).expect_err("the input");
    assert!(matches!(e, Error::OverwritesInput { .. }), "{e}");
    let input_before = walking_bvh(60).into_bytes();
    assert_eq!(std::fs::read(&input).expect("read"), input_before);
    // An output elsewhere is written.
    let fine = dir.join("fine.glb");
    export_on(&loaded, take, &inputs, &fine, &glb).expect("another file");
    assert!(fine.is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn only_the_motion_written_goes_onto_the_character() {
    let dir = scratch_dir("character_export_raw");
    let (bvh_character, _) = characters(&dir);
    let (raw, cleaned, contacts) = synthesized();
    let take = Take::synthesized(&raw, &cleaned, Some(&contacts));
    let loaded = LoadedCharacter::load(&target(&bvh_character)).expect("the character");
    let written = |raw_out: bool| {
        let out = dir.join(if raw_out { "raw.bvh" } else { "cleaned.bvh" });
        let options = ExportOptions {
            format: Format::Bvh,
            raw: raw_out,
            ..ExportOptions::default()
        };
        let e = export_on(&loaded, take, &[], &out, &options).expect("export");
        assert_eq!(e.joints, loaded.character.skeleton().len());
        assert!(e.cycle.is_none());
        std::fs::read(&out).expect("read back")
    };
    // What the pipeline writes is the retargeted motion, written as every
    // motion is: the same bytes.
    let direct = |motion: &Motion, name: &str| {
        let moved = loaded.onto(motion, Some(&contacts)).expect("retarget");
        let out = dir.join(name);
        let options = ExportOptions {
            format: Format::Bvh,
            ..ExportOptions::default()
        };
        export::write_motion(&Take::new(&moved), &out, &options).expect("write");
        std::fs::read(&out).expect("read back")
    };
    let (on_raw, on_cleaned) = (written(true), written(false));
    assert_eq!(on_raw, direct(&raw, "direct_raw.bvh"), "the raw motion");
    assert_eq!(
        on_cleaned,
        direct(&cleaned, "direct_cleaned.bvh"),
        "the cleaned one"
    );
    assert_ne!(on_raw, on_cleaned, "--raw chooses the motion");
    // A take of one motion has no raw one to write.
    let mocap = Take::new(&cleaned);
    let options = ExportOptions {
        format: Format::Bvh,
        raw: true,
        ..ExportOptions::default()
    };
    let e = export_on(&loaded, mocap, &[], &dir.join("none.bvh"), &options).expect_err("no raw");
    assert!(matches!(e, Error::NoRawMotion), "{e}");
    assert!(!dir.join("none.bvh").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_glb_character_keeps_its_file_with_the_frames_asked_for() {
    let dir = scratch_dir("character_export_glb");
    let (bvh_character, glb_character) = characters(&dir);
    let glb_target = target(&glb_character);
    assert!(glb_target.keeps_meshes(Format::Glb));
    assert!(!glb_target.keeps_meshes(Format::Gltf));
    assert!(!glb_target.keeps_meshes(Format::Bvh));
    assert!(!target(&bvh_character).keeps_meshes(Format::Glb));
    let (raw, cleaned, contacts) = synthesized();
    let take = Take::synthesized(&raw, &cleaned, Some(&contacts));
    let loaded = LoadedCharacter::load(&glb_target).expect("the character");
    let out = dir.join("on_fixture.glb");
    let options = ExportOptions {
        format: Format::Glb,
        frames: FrameRange::Take { first: 5, last: 34 },
        fps: Some(24.0),
        in_place: true,
        ..ExportOptions::default()
    };
    let e = export_on(&loaded, take, &[], &out, &options).expect("export");
    let want = resample::frame_count(30, cleaned.fps(), 24.0);
    assert_eq!(e.written.frames, want);
    let back = gltf_reader::read_file(&out).expect("the animation");
    assert_eq!(back.frame_count(), want);
    assert!((back.fps() - 24.0).abs() < 1e-3, "{}", back.fps());
    // The character's own file: its nodes, with the new animation.
    let json = |p: &Path| {
        let (json, _) =
            fingerwalk_tests::character_rig::glb_chunks(&std::fs::read(p).expect("read"));
        json
    };
    assert_eq!(json(&out)["nodes"], json(&glb_character)["nodes"]);
    // A range outside the take: an error, no file.
    let bad = ExportOptions {
        frames: FrameRange::Take {
            first: 5,
            last: cleaned.frame_count(),
        },
        ..options
    };
    let none = dir.join("none.glb");
    let e = export_on(&loaded, take, &[], &none, &bad).expect_err("the range");
    assert!(matches!(e, Error::FrameRange { .. }), "{e}");
    assert!(!none.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A rig read alone (for `synth`, `cycle`, the locomotion set) finds its
/// sole points on only the vertices its feet carry, without the rest of
/// its meshes: the same points, in the same order, as a read of its meshes
/// to draw finds (`render`, the editor). On the fixture (written with the
/// built-in body), and on the dataset's characters where they are here:
/// RobotExpressive, a Quaternius glTF and the same character's FBX.
#[test]
fn a_rig_read_alone_has_the_sole_points_of_its_drawn_meshes() {
    let test = "a_rig_read_alone_has_the_sole_points_of_its_drawn_meshes";
    let dir = scratch_dir(test);
    let (_, glb) = characters(&dir);
    let mut targets = vec![target(&glb)];
    if let Some(robot) = fingerwalk_tests::robot_expressive(test) {
        let map = fingerwalk_tests::workspace_root().join("samples/robot_expressive.map.json");
        targets.push(CharacterTarget {
            map: Some(map),
            skin: Some(0),
            ..target(&robot)
        });
    }
    for file in [
        "quaternius-superhero/gltf/Superhero_Male_FullBody.gltf",
        "quaternius-superhero/fbx/Superhero_Female_FullBody.fbx",
    ] {
        if let Some(path) = fingerwalk_tests::character_file(test, file) {
            targets.push(target(&path));
        }
    }
    for t in &targets {
        let name = t.path.display();
        let rig = LoadedCharacter::load(t).expect("the rig");
        let (drawn, look) = LoadedCharacter::load_with_look(t).expect("the rig and its meshes");
        drop(look);
        let (a, b) = (rig.character.sole_points(), drawn.character.sole_points());
        println!("{name}: {} + {} sole points", b[0].len(), b[1].len());
        assert!(
            !b[0].is_empty() && !b[1].is_empty(),
            "{name}: no sole points on the drawn meshes"
        );
        assert_eq!(a, b, "{name}: the rig's sole points differ");
    }
}
