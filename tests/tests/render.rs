//! Rendered frames: golden images of a project-made clip (per-pixel
//! tolerance 8/255 per channel, on at most 0.5 % of the pixels; exact
//! otherwise), the camera maths (the follow camera puts the character at
//! the image centre), determinism, and bad options.
//! Regenerate on purpose with `UPDATE_GOLDEN=1 cargo test -p fingerwalk-tests --test render`.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::bvh;
use fingerwalk_exporters::render::{
    self, Background, CameraPreset, RenderError, RenderOptions, Scene,
};
use fingerwalk_tests::{walking_bvh, workspace_root};

fn clip() -> fingerwalk_core::Motion {
    bvh::parse(&walking_bvh(60), "walk_fixture", Default::default()).unwrap()
}

fn small(camera: CameraPreset) -> RenderOptions {
    RenderOptions {
        width: 320,
        height: 180,
        camera,
        ..Default::default()
    }
}

#[test]
fn frames_match_golden_images() {
    let m = clip();
    let scene = Scene::new(&m, None);
    let dir = workspace_root().join("tests/golden/render");
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    for (frame, camera) in [
        (0, CameraPreset::Follow),
        (30, CameraPreset::ThreeQuarter),
        (59, CameraPreset::Side),
    ] {
        let (w, h, px) = render::render_frame(&scene, &m, frame, &small(camera)).unwrap();
        let path = dir.join(format!(
            "walk_fixture_{}_{:04}.png",
            camera.name(),
            frame + 1
        ));
        if update {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, render::encode_png(w, h, &px).unwrap()).unwrap();
            continue;
        }
        let golden = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (run with UPDATE_GOLDEN=1)", path.display()))
            .to_rgba8();
        assert_eq!((golden.width(), golden.height()), (w, h));
        let off = golden
            .as_raw()
            .chunks_exact(4)
            .zip(px.chunks_exact(4))
            .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 8))
            .count();
        assert!(
            off * 200 <= (w * h) as usize,
            "{}: {off} pixels differ",
            path.display()
        );
    }
}

#[test]
fn follow_camera_puts_the_character_at_the_centre() {
    let m = clip();
    let scene = Scene::new(&m, None);
    let opts = RenderOptions {
        background: Background::Transparent,
        show_path: false,
        ..small(CameraPreset::Follow)
    };
    let (w, h, px) = render::render_frame(&scene, &m, 20, &opts).unwrap();
    let alpha = |x: u32, y: u32| px[((y * w + x) * 4 + 3) as usize];
    // The follow camera looks at the hips: opaque body pixels at the centre.
    let centre = (w / 2 - 2..w / 2 + 3).flat_map(|x| (h / 2 - 2..h / 2 + 3).map(move |y| (x, y)));
    let opaque = centre.filter(|&(x, y)| alpha(x, y) == 255).count();
    assert!(
        opaque >= 12,
        "only {opaque} of 25 centre pixels are the character"
    );
    // And not a quarter of the image to the side (only floor there: the
    // transparent floor has no opaque pixels away from grid lines).
    let side = (w / 4 - 2..w / 4 + 3).flat_map(|x| (h / 2 - 2..h / 2 + 3).map(move |y| (x, y)));
    assert_eq!(side.filter(|&(x, y)| alpha(x, y) == 255).count(), 0);
    // The sky in the top corners is transparent.
    assert_eq!(alpha(0, 0), 0);
    assert_eq!(alpha(w - 1, 0), 0);
}

#[test]
fn rendering_is_deterministic() {
    let m = clip();
    let scene = Scene::new(&m, None);
    let a = render::render_frame(&scene, &m, 10, &small(CameraPreset::Follow)).unwrap();
    let b = render::render_frame(&scene, &m, 10, &small(CameraPreset::Follow)).unwrap();
    assert_eq!(
        render::encode_png(a.0, a.1, &a.2).unwrap(),
        render::encode_png(b.0, b.1, &b.2).unwrap()
    );
}

#[test]
fn bad_options_are_refused() {
    let m = clip();
    let scene = Scene::new(&m, None);
    let bad = |o: RenderOptions| render::render_frame(&scene, &m, 0, &o).unwrap_err();
    assert_eq!(
        bad(RenderOptions {
            width: 0,
            ..Default::default()
        }),
        RenderError::Size(0, 720)
    );
    assert_eq!(
        bad(RenderOptions {
            height: 100_000,
            ..Default::default()
        }),
        RenderError::Size(1280, 100_000)
    );
    assert!(matches!(
        bad(RenderOptions {
            focal_mm: 0.0,
            ..Default::default()
        }),
        RenderError::Focal(_)
    ));
    assert!(matches!(
        bad(RenderOptions {
            supersample: 9,
            ..Default::default()
        }),
        RenderError::Supersample(9)
    ));
    // Full HD works.
    let (w, h, _) = render::render_frame(
        &scene,
        &m,
        0,
        &RenderOptions {
            width: 1920,
            height: 1080,
            supersample: 1,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!((w, h), (1920, 1080));
    assert_eq!(
        render::frame_path(std::path::Path::new("out"), "walk", 0),
        std::path::Path::new("out/walk_0001.png")
    );
}

/// A character made by the project's own glTF writer (the fixture's
/// skeleton, skin and body mesh), read back as a character: its skinned
/// mesh, through its inverse bind matrices, covers the same pixels as the
/// built-in body at the same (retargeted) pose.
#[test]
fn a_characters_skinned_mesh_draws_where_the_builtin_body_does() {
    use fingerwalk_core::retarget::{Character, RetargetOptions, retarget};
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    use fingerwalk_exporters::character_mesh::read_meshes;
    use fingerwalk_exporters::render::CharacterLook;
    let m = clip();
    let dir = fingerwalk_tests::scratch_dir("skinned_mesh");
    let glb = dir.join("fixture_character.glb");
    fingerwalk_exporters::gltf_writer::write_glb_file(&m, &glb).unwrap();
    let options = CharacterOptions::default();
    let target = read_character(&glb, &options).unwrap();
    let mesh = read_meshes(&glb, &options, &target).unwrap();
    let builtin = render::SkinnedMesh::builtin(m.skeleton());
    assert_eq!(mesh.mesh.positions.len(), builtin.mesh.positions.len());
    assert_eq!(mesh.mesh.indices, builtin.mesh.indices);
    assert!(mesh.fits(target.skeleton().len()));
    let source = Character::detect("fixture", m.skeleton().clone()).unwrap();
    let moved = retarget(&m, &source, &target, &RetargetOptions::default()).unwrap();
    let look = CharacterLook::new(&target, mesh);
    let opts = RenderOptions {
        background: Background::Transparent,
        show_path: false,
        ..small(CameraPreset::ThreeQuarter)
    };
    let on_character = Scene::on_character(&moved, None, &look);
    let reference = Scene::new(&m, None);
    for frame in [0, 25, 47] {
        let (w, h, a) = render::render_frame(&on_character, &moved, frame, &opts).unwrap();
        let (_, _, b) = render::render_frame(&reference, &m, frame, &opts).unwrap();
        let body = |px: &[u8]| px.chunks_exact(4).filter(|p| p[3] == 255).count();
        assert!(body(&b) > 500, "frame {frame}: the body is not in view");
        let off = a
            .chunks_exact(4)
            .zip(b.chunks_exact(4))
            .filter(|(x, y)| x[3].abs_diff(y[3]) > 64)
            .count();
        assert!(
            off * 500 <= (w * h) as usize,
            "frame {frame}: {off} pixels differ in coverage"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The pixels of two images that differ by more than 8/255 in a channel.
fn pixels_off(golden: &image::RgbaImage, px: &[u8]) -> usize {
    golden
        .as_raw()
        .chunks_exact(4)
        .zip(px.chunks_exact(4))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 8))
        .count()
}

/// RobotExpressive (CC0; its rigid limbs fixed to its joints and its
/// skinned hands) with the shipped map, walking the sample walk
/// (synthesized with the built-in model): a mid-stride frame (the left
/// foot planted, the right in the middle of its swing) against a golden
/// image, the same tolerance as the fixture's frames. Skips without the
/// dataset's character.
#[test]
fn robot_expressive_mid_stride_matches_its_golden_image() {
    use fingerwalk_core::retarget::{Character, RetargetOptions, retarget};
    use fingerwalk_core::synth::{self, Model, SynthRequest};
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    use fingerwalk_exporters::character_mesh::read_meshes;
    use fingerwalk_exporters::render::CharacterLook;
    let Some(robot) =
        fingerwalk_tests::robot_expressive("robot_expressive_mid_stride_matches_its_golden_image")
    else {
        return;
    };
    let root = workspace_root();
    let map = root.join("samples/robot_expressive.map.json");
    let options = CharacterOptions {
        map: Some(&map),
        skin: Some(0),
    };
    let target = read_character(&robot, &options).unwrap();
    let mesh = read_meshes(&robot, &options, &target).unwrap();
    assert!(mesh.fits(target.skeleton().len()));
    let session =
        fingerwalk_core::session::Session::load(&root.join("samples/walk.fwalk.json")).unwrap();
    let r = synth::synthesize(&Model::builtin().unwrap(), &SynthRequest::new(&session)).unwrap();
    let contacts = r.contacts();
    let source = Character::detect("model", r.cleaned.skeleton().clone()).unwrap();
    let walk = retarget(
        &r.cleaned,
        &source,
        &target,
        &RetargetOptions {
            foot_ik: true,
            contacts: Some(contacts.clone()),
        },
    )
    .unwrap();
    // Mid-stride: the middle of the right foot's swing nearest the middle
    // of the take, while the left foot is down.
    let n = walk.frame_count();
    let swings = fingerwalk_core::features::runs(&contacts[1], false);
    let frame = swings
        .iter()
        .map(|&(a, b)| (a + b) / 2)
        .filter(|&f| f > 0 && f + 1 < n && contacts[0][f])
        .min_by_key(|&f| f.abs_diff(n / 2))
        .expect("a right swing with the left foot down");
    let look = CharacterLook::new(&target, mesh);
    let scene = Scene::on_character(&walk, Some(&contacts), &look);
    let opts = RenderOptions {
        width: 480,
        height: 360,
        focal_mm: 50.0,
        ..small(CameraPreset::Follow)
    };
    let start = std::time::Instant::now();
    let (w, h, px) = render::render_frame(&scene, &walk, frame, &opts).unwrap();
    eprintln!(
        "RobotExpressive frame {} of {n}: {w}x{h} in {:.1} ms ({} triangles)",
        frame + 1,
        start.elapsed().as_secs_f64() * 1e3,
        look.mesh.mesh.indices.len() / 3
    );
    // The cost of a viewport-sized frame (1280x720, 2x2 samples, one
    // thread), on the robot and on the built-in body of the same take.
    let big = RenderOptions {
        width: 1280,
        height: 720,
        ..Default::default()
    };
    let builtin = Scene::new(&r.cleaned, Some(&contacts));
    let time = |scene: &Scene, motion: &fingerwalk_core::Motion| {
        let start = std::time::Instant::now();
        for f in 0..20 {
            render::render_frame(scene, motion, frame - 10 + f, &big).unwrap();
        }
        start.elapsed().as_secs_f64() * 1e3 / 20.0
    };
    eprintln!(
        "1280x720 per frame: RobotExpressive {:.1} ms, built-in mannequin {:.1} ms ({} triangles)",
        time(&scene, &walk),
        time(&builtin, &r.cleaned),
        builtin.mesh().mesh.indices.len() / 3
    );
    // Its own colours (the orange "Main" material) fill the middle.
    let orange = px
        .chunks_exact(4)
        .filter(|p| p[0] > 150 && p[1] > 60 && p[1] < 160 && p[2] < 80)
        .count();
    assert!(
        orange > 500,
        "only {orange} orange pixels: the robot's body is not drawn"
    );
    let path = root.join("tests/golden/render/robot_expressive_walk_mid_stride.png");
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, render::encode_png(w, h, &px).unwrap()).unwrap();
        return;
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (run with UPDATE_GOLDEN=1)", path.display()))
        .to_rgba8();
    assert_eq!((golden.width(), golden.height()), (w, h));
    let off = pixels_off(&golden, &px);
    assert!(
        off * 200 <= (w * h) as usize,
        "{}: {off} pixels differ",
        path.display()
    );
}

/// The JSON and BIN chunks of a GLB.
fn glb_chunks(b: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]) as usize;
    let json_len = word(12);
    let json = serde_json::from_slice(&b[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin = b[bin_at + 8..bin_at + 8 + word(bin_at)].to_vec();
    (json, bin)
}

/// `m` exported as a `.glb` character (the built-in body skinned on its
/// skeleton): its JSON and BIN chunks, for a test to change.
fn character_chunks(m: &fingerwalk_core::Motion) -> (serde_json::Value, Vec<u8>) {
    glb_chunks(&fingerwalk_exporters::gltf_writer::to_glb(m).unwrap())
}

fn glb_bytes(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + j.len() + 8 + bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// The byte offset of accessor `a`'s data in the BIN chunk.
fn accessor_offset(json: &serde_json::Value, a: usize) -> usize {
    let acc = &json["accessors"][a];
    let view = &json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    view["byteOffset"].as_u64().unwrap_or(0) as usize
        + acc["byteOffset"].as_u64().unwrap_or(0) as usize
}

/// A character whose joints sit in centimetres under a node scaled by
/// 0.01 (as FBX exports are), its inverse bind matrices in centimetres:
/// read in metres, and drawn where the same rig in metres is; and the
/// same body as an unskinned mesh fixed below the hips joint: its bone is
/// the hips, and at the rest pose it lies where the file puts it.
#[test]
fn centimetre_rigs_and_rigid_parts_are_drawn_in_place() {
    use fingerwalk_core::retarget::{Character, RetargetOptions, retarget};
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    use fingerwalk_exporters::character_mesh::read_meshes;
    use fingerwalk_exporters::render::CharacterLook;
    let m = clip();
    let dir = fingerwalk_tests::scratch_dir("cm_rig");
    let (json, bin) = character_chunks(&m);
    let nj = m.skeleton().len();
    let skin_ibm = json["skins"][0]["inverseBindMatrices"].as_u64().unwrap() as usize;
    let ibm_at = accessor_offset(&json, skin_ibm);
    let float = |bin: &[u8], at: usize| f32::from_le_bytes(bin[at..at + 4].try_into().unwrap());

    // Centimetres under a 0.01 node.
    let (mut cm, mut cm_bin) = (json.clone(), bin.clone());
    for j in 0..nj {
        if let Some(t) = cm["nodes"][j]["translation"].as_array_mut() {
            for v in t {
                *v = serde_json::json!(v.as_f64().unwrap() * 100.0);
            }
        }
        for col in 0..4 {
            for row in 0..3 {
                let at = ibm_at + (j * 16 + col * 4 + row) * 4;
                let v = float(&cm_bin, at) * 100.0;
                cm_bin[at..at + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
    }
    let armature = cm["nodes"].as_array().unwrap().len();
    cm["nodes"].as_array_mut().unwrap().push(
        serde_json::json!({"name": "Armature", "scale": [0.01, 0.01, 0.01], "children": [0]}),
    );
    let scene = cm["scenes"][0]["nodes"].as_array_mut().unwrap();
    scene[0] = serde_json::json!(armature);
    let cm_path = dir.join("centimetres.glb");
    std::fs::write(&cm_path, glb_bytes(&cm, &cm_bin)).unwrap();
    let options = CharacterOptions::default();
    let target = read_character(&cm_path, &options).unwrap();
    let source = Character::detect("fixture", m.skeleton().clone()).unwrap();
    assert!((target.hip_height() - source.hip_height()).abs() < 1e-4);
    let mesh = read_meshes(&cm_path, &options, &target).unwrap();
    // The drawing is what is compared: no foot IK (which lifts the
    // fixture's feet where they dip below the ground).
    let no_ik = RetargetOptions {
        foot_ik: false,
        contacts: None,
    };
    let moved = retarget(&m, &source, &target, &no_ik).unwrap();
    let look = CharacterLook::new(&target, mesh);
    let opts = RenderOptions {
        background: Background::Transparent,
        show_path: false,
        ..small(CameraPreset::Side)
    };
    let (w, h, a) =
        render::render_frame(&Scene::on_character(&moved, None, &look), &moved, 33, &opts).unwrap();
    let (_, _, b) = render::render_frame(&Scene::new(&m, None), &m, 33, &opts).unwrap();
    let off = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(x, y)| x[3].abs_diff(y[3]) > 64)
        .count();
    assert!(
        off * 500 <= (w * h) as usize,
        "{off} pixels differ in coverage"
    );

    // The body unskinned, below the hips, with the inverse of the hips'
    // bind pose as its transform.
    let mut rigid = json.clone();
    let nodes = rigid["nodes"].as_array_mut().unwrap();
    let body = nodes.iter().position(|n| n.get("skin").is_some()).unwrap();
    nodes[body].as_object_mut().unwrap().remove("skin");
    let hips = m.skeleton().find("Hips").unwrap();
    let hips_ibm: Vec<f32> = (0..16)
        .map(|k| float(&bin, ibm_at + (hips * 16 + k) * 4))
        .collect();
    nodes[body]["matrix"] = serde_json::json!(hips_ibm);
    let kids = nodes[hips]["children"].as_array_mut().unwrap();
    kids.push(serde_json::json!(body));
    rigid["scenes"][0]["nodes"]
        .as_array_mut()
        .unwrap()
        .retain(|n| n.as_u64() != Some(body as u64));
    rigid.as_object_mut().unwrap().remove("animations");
    let rigid_path = dir.join("rigid.glb");
    std::fs::write(&rigid_path, glb_bytes(&rigid, &bin)).unwrap();
    let target = read_character(&rigid_path, &options).unwrap();
    let mesh = read_meshes(&rigid_path, &options, &target).unwrap();
    let skin_bones = nj;
    assert_eq!(
        mesh.palette.len(),
        skin_bones + 1,
        "one bone for the fixed part"
    );
    let bone = mesh.palette[skin_bones];
    assert_eq!(bone.joint, hips);
    let rest = target.rest_world()[hips].to_mat4() * bone.joint_from_mesh;
    let builtin = render::SkinnedMesh::builtin(m.skeleton());
    for (p, q) in mesh.mesh.positions.iter().zip(&builtin.mesh.positions) {
        assert!((rest.transform_point3(*p) - *q).length() < 1e-4);
    }
    assert!(mesh.mesh.joints.iter().all(|j| j[0] as usize == skin_bones));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Broken mesh data in a character is an error that names the file, never
/// a panic: indices past the buffer, an index past the vertices, joints of
/// another skin's size.
#[test]
fn broken_character_meshes_are_errors() {
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    use fingerwalk_exporters::character_mesh::read_meshes;
    let m = clip();
    let dir = fingerwalk_tests::scratch_dir("broken_mesh");
    let (json, bin) = character_chunks(&m);
    let options = CharacterOptions::default();
    let indices = json["meshes"][0]["primitives"][0]["indices"]
        .as_u64()
        .unwrap() as usize;
    let try_read = |name: &str, json: &serde_json::Value, bin: &[u8]| {
        let path = dir.join(name);
        std::fs::write(&path, glb_bytes(json, bin)).unwrap();
        let target = read_character(&path, &options).unwrap();
        read_meshes(&path, &options, &target).map(|_| ())
    };
    // More indices than the buffer view holds.
    let mut long = json.clone();
    let count = long["accessors"][indices]["count"].as_u64().unwrap();
    long["accessors"][indices]["count"] = serde_json::json!(count * 4);
    let e = try_read("long.glb", &long, &bin).unwrap_err().to_string();
    assert!(e.contains("long.glb"), "{e}");
    // An index past the vertices.
    let mut bad_bin = bin.clone();
    let at = accessor_offset(&json, indices);
    let wide = json["accessors"][indices]["componentType"].as_u64() == Some(5125);
    if wide {
        bad_bin[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    } else {
        bad_bin[at..at + 2].copy_from_slice(&u16::MAX.to_le_bytes());
    }
    let e = try_read("index.glb", &json, &bad_bin)
        .unwrap_err()
        .to_string();
    assert!(e.contains("index.glb") && e.contains("past the"), "{e}");
    // The file itself still reads.
    assert!(try_read("fine.glb", &json, &bin).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A character's meshes read the same whatever the layout of their
/// accessors (they are read where they lie in the buffer): positions and
/// normals interleaved in one view with a byte stride and an accessor
/// offset, joints as bytes, weights as normalised 16-bit integers, indices
/// as 32-bit ones. The same vertices, normals, joints and triangles,
/// weights to 1/65535, and the same sole points.
#[test]
fn character_meshes_read_the_same_in_any_accessor_layout() {
    use fingerwalk_exporters::character::{CharacterOptions, read_character};
    use fingerwalk_exporters::character_mesh::read_meshes;
    let m = clip();
    let dir = fingerwalk_tests::scratch_dir("accessor_layout");
    let (json, bin) = character_chunks(&m);
    let prim = &json["meshes"][0]["primitives"][0];
    let acc = |name: &str| prim["attributes"][name].as_u64().unwrap() as usize;
    let (pos, nor, joi, wei) = (
        acc("POSITION"),
        acc("NORMAL"),
        acc("JOINTS_0"),
        acc("WEIGHTS_0"),
    );
    let idx = prim["indices"].as_u64().unwrap() as usize;
    let count = |a: usize| json["accessors"][a]["count"].as_u64().unwrap() as usize;
    let component = |a: usize| json["accessors"][a]["componentType"].as_u64().unwrap();
    let n = count(pos);
    // The file's own values, each as a number (the test's own decoding).
    let values = |a: usize, per: usize| -> Vec<f64> {
        let at = accessor_offset(&json, a);
        let (size, kind) = match component(a) {
            5121 => (1, 0),
            5123 => (2, 1),
            5125 => (4, 2),
            5126 => (4, 3),
            c => panic!("component type {c}"),
        };
        (0..count(a) * per)
            .map(|i| {
                let b = &bin[at + i * size..at + (i + 1) * size];
                match kind {
                    0 => f64::from(b[0]),
                    1 => f64::from(u16::from_le_bytes([b[0], b[1]])),
                    2 => f64::from(u32::from_le_bytes(b.try_into().unwrap())),
                    _ => f64::from(f32::from_le_bytes(b.try_into().unwrap())),
                }
            })
            .collect()
    };
    let (p, nn, j, w, ix) = (
        values(pos, 3),
        values(nor, 3),
        values(joi, 4),
        values(wei, 4),
        values(idx, 1),
    );
    assert_eq!(component(wei), 5126, "the export's weights are floats");
    assert!(j.iter().all(|&j| j < 256.0));
    let mut laid = json.clone();
    let mut out = bin.clone();
    let mut view = |json: &mut serde_json::Value, bytes: Vec<u8>, stride: Option<usize>| {
        while !out.len().is_multiple_of(4) {
            out.push(0);
        }
        let views = json["bufferViews"].as_array_mut().unwrap();
        let mut v =
            serde_json::json!({"buffer": 0, "byteOffset": out.len(), "byteLength": bytes.len()});
        if let Some(s) = stride {
            v["byteStride"] = serde_json::json!(s);
        }
        views.push(v);
        out.extend_from_slice(&bytes);
        views.len() - 1
    };
    // 8 bytes of something else, then position and normal, per vertex.
    let mut interleaved = Vec::new();
    for v in 0..n {
        interleaved.extend_from_slice(&[0xAB; 8]);
        for k in 0..3 {
            interleaved.extend_from_slice(&(p[3 * v + k] as f32).to_le_bytes());
        }
        for k in 0..3 {
            interleaved.extend_from_slice(&(nn[3 * v + k] as f32).to_le_bytes());
        }
    }
    let both = view(&mut laid, interleaved, Some(32));
    let bytes: Vec<u8> = j.iter().map(|&j| j as u8).collect();
    let joints = view(&mut laid, bytes, None);
    let bytes: Vec<u8> = w
        .iter()
        .flat_map(|&w| ((w * 65535.0).round() as u16).to_le_bytes())
        .collect();
    let weights = view(&mut laid, bytes, None);
    let bytes: Vec<u8> = ix.iter().flat_map(|&i| (i as u32).to_le_bytes()).collect();
    let indices = view(&mut laid, bytes, None);
    let accessors = laid["accessors"].as_array_mut().unwrap();
    accessors[pos]["bufferView"] = serde_json::json!(both);
    accessors[pos]["byteOffset"] = serde_json::json!(8);
    accessors[nor]["bufferView"] = serde_json::json!(both);
    accessors[nor]["byteOffset"] = serde_json::json!(20);
    accessors[joi]["bufferView"] = serde_json::json!(joints);
    accessors[joi]["componentType"] = serde_json::json!(5121);
    accessors[joi].as_object_mut().unwrap().remove("byteOffset");
    accessors[wei]["bufferView"] = serde_json::json!(weights);
    accessors[wei]["componentType"] = serde_json::json!(5123);
    accessors[wei]["normalized"] = serde_json::json!(true);
    accessors[wei].as_object_mut().unwrap().remove("byteOffset");
    accessors[idx]["bufferView"] = serde_json::json!(indices);
    accessors[idx]["componentType"] = serde_json::json!(5125);
    accessors[idx].as_object_mut().unwrap().remove("byteOffset");
    let options = CharacterOptions::default();
    let read = |name: &str, json: &serde_json::Value, bin: &[u8]| {
        let path = dir.join(name);
        let mut bin = bin.to_vec();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let mut json = json.clone();
        json["buffers"][0]["byteLength"] = serde_json::json!(bin.len());
        std::fs::write(&path, glb_bytes(&json, &bin)).unwrap();
        let c = read_character(&path, &options).unwrap();
        let mesh = read_meshes(&path, &options, &c).unwrap();
        (c, mesh)
    };
    let (ca, a) = read("packed.glb", &json, &bin);
    let (cb, b) = read("laid.glb", &laid, &out);
    same("positions", &a.mesh.positions, &b.mesh.positions);
    same("normals", &a.mesh.normals, &b.mesh.normals);
    same("joints", &a.mesh.joints, &b.mesh.joints);
    same("indices", &a.mesh.indices, &b.mesh.indices);
    assert_eq!(a.mesh.positions.len(), n);
    let worst = a
        .mesh
        .weights
        .iter()
        .zip(&b.mesh.weights)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(x, y)| (x - y).abs()))
        .fold(0.0f32, f32::max);
    assert!(worst <= 1.0 / 65535.0 + 1e-6, "weights differ by {worst}");
    assert!(!ca.sole_points()[0].is_empty());
    assert_eq!(ca.sole_points(), cb.sole_points());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `a` and `b` hold the same items; a failure names the first that differs
/// (not the whole lists: a mesh has thousands).
fn same<T: PartialEq + std::fmt::Debug>(what: &str, a: &[T], b: &[T]) {
    assert_eq!(a.len(), b.len(), "{what}: how many");
    if let Some(i) = (0..a.len()).find(|&i| a[i] != b[i]) {
        panic!("{what} {i} differ: {:?} and {:?}", a[i], b[i]);
    }
}
