//! glTF export: golden file, round trip through the `gltf` crate, and
//! determinism.
//!
//! Golden tolerance: the JSON's structure and strings exactly, its numbers
//! (accessor bounds) and the float data in the buffer within 1e-6 (integer
//! data exactly). Regenerate on purpose with
//! `UPDATE_GOLDEN=1 cargo test -p fingerwalk-tests --test gltf_export`.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::{Motion, bvh};
use fingerwalk_exporters::{gltf_reader, gltf_writer};
use fingerwalk_tests::golden::assert_json_close;
use fingerwalk_tests::{scratch_dir, walking_bvh, workspace_root};
use gltf_json::accessor::ComponentType;

/// Numbers in the golden glTF (JSON and buffer), in their own units.
const FLOAT_TOLERANCE: f32 = 1e-6;

fn fixture() -> Motion {
    bvh::parse(
        &walking_bvh(40),
        "walk_fixture",
        bvh::ReadOptions::default(),
    )
    .expect("fixture parses")
}

#[test]
fn gltf_matches_golden() {
    let motion = fixture();
    let (json, bin) = gltf_writer::to_gltf(&motion, "walk_fixture.bin").expect("export");
    let dir = workspace_root().join("tests/golden");
    let json_path = dir.join("walk_fixture.gltf");
    let bin_path = dir.join("walk_fixture.bin");
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(&dir).expect("golden dir");
        std::fs::write(&json_path, &json).expect("write golden json");
        std::fs::write(&bin_path, &bin).expect("write golden bin");
        eprintln!("UPDATE_GOLDEN: rewrote {}", json_path.display());
        return;
    }
    let golden_json = std::fs::read_to_string(&json_path)
        .expect("tests/golden/walk_fixture.gltf missing: run with UPDATE_GOLDEN=1");
    let golden_bin = std::fs::read(&bin_path).expect("golden bin");
    let parse = |text: &str| serde_json::from_str::<serde_json::Value>(text).expect("glTF JSON");
    assert_json_close(
        &parse(&json),
        &parse(&golden_json),
        FLOAT_TOLERANCE as f64,
        "walk_fixture.gltf",
    );
    assert_eq!(bin.len(), golden_bin.len(), "buffer length differs");
    // Compare accessor by accessor: floats within 1e-6, integers exactly.
    let root: gltf_json::Root = serde_json::from_str(&json).expect("json");
    for (i, acc) in root.accessors.iter().enumerate() {
        let view = &root.buffer_views[acc.buffer_view.expect("view").value()];
        let start = view.byte_offset.map_or(0, |o| o.0 as usize)
            + acc.byte_offset.map_or(0, |o| o.0 as usize);
        let len = view.byte_length.0 as usize;
        let (a, b) = (&bin[start..start + len], &golden_bin[start..start + len]);
        let is_float = matches!(
            acc.component_type,
            gltf_json::validation::Checked::Valid(gltf_json::accessor::GenericComponentType(
                ComponentType::F32
            ))
        );
        if is_float {
            for (k, (x, y)) in a.chunks_exact(4).zip(b.chunks_exact(4)).enumerate() {
                let x = f32::from_le_bytes(x.try_into().expect("4 bytes"));
                let y = f32::from_le_bytes(y.try_into().expect("4 bytes"));
                assert!(
                    (x - y).abs() <= FLOAT_TOLERANCE,
                    "accessor {i} value {k}: {x} vs golden {y}"
                );
            }
        } else {
            assert_eq!(a, b, "integer accessor {i} differs");
        }
    }
}

fn assert_same_world_positions(a: &Motion, b: &Motion, tol: f32) {
    assert_eq!(a.frame_count(), b.frame_count());
    assert_eq!(a.skeleton().len(), b.skeleton().len());
    for j in 0..a.skeleton().len() {
        assert_eq!(a.skeleton().joint(j).name, b.skeleton().joint(j).name);
    }
    let (pa, pb) = (a.world_positions(), b.world_positions());
    let nj = a.skeleton().len();
    for (i, (x, y)) in pa.iter().zip(&pb).enumerate() {
        let d = x.distance(*y);
        assert!(
            d <= tol,
            "frame {} joint {}: {d} m apart",
            i / nj,
            a.skeleton().joint(i % nj).name
        );
    }
}

#[test]
fn glb_and_gltf_round_trip_through_the_gltf_crate() {
    let motion = fixture();
    let dir = scratch_dir("gltf-roundtrip");
    for name in ["walk.glb", "walk.gltf"] {
        let path = dir.join(name);
        gltf_writer::write_file(&motion, &path).expect("export");
        // The gltf crate's own validation accepts it.
        let doc = gltf::Gltf::open(&path).expect("gltf crate opens the export");
        assert_eq!(doc.animations().count(), 1);
        assert_eq!(
            doc.animations()
                .next()
                .and_then(|a| a.name().map(str::to_string))
                .as_deref(),
            Some("walk_fixture")
        );
        assert_eq!(doc.skins().count(), 1);
        assert_eq!(doc.meshes().count(), 1, "a body mesh is exported");
        let back = gltf_reader::read_file(&path).expect("read back");
        assert_eq!(back.fps(), 30.0);
        assert_same_world_positions(&motion, &back, 1e-5);
    }
}

#[test]
fn keys_are_one_per_frame_and_quaternions_unit() {
    let motion = fixture();
    let dir = scratch_dir("gltf-keys");
    let path = dir.join("walk.glb");
    gltf_writer::write_file(&motion, &path).expect("export");
    let bytes = std::fs::read(&path).expect("read");
    let g = gltf::Gltf::from_slice(&bytes).expect("parse");
    let blob = g.blob.clone().expect("bin");
    let anim = g.animations().next().expect("animation");
    let mut rotation_channels = 0;
    let mut translation_nodes = Vec::new();
    for ch in anim.channels() {
        assert_eq!(
            ch.sampler().interpolation(),
            gltf::animation::Interpolation::Linear
        );
        let r = ch.reader(|_| Some(blob.as_slice()));
        let t: Vec<f32> = r.read_inputs().expect("inputs").collect();
        assert_eq!(t.len(), motion.frame_count());
        for (i, ti) in t.iter().enumerate() {
            assert!((ti - i as f32 / 30.0).abs() < 1e-6);
        }
        match r.read_outputs().expect("outputs") {
            gltf::animation::util::ReadOutputs::Rotations(q) => {
                rotation_channels += 1;
                for q in q.into_f32() {
                    let n = q.iter().map(|v| v * v).sum::<f32>().sqrt();
                    assert!((n - 1.0).abs() < 1e-5, "non-unit quaternion {q:?}");
                }
            }
            gltf::animation::util::ReadOutputs::Translations(_) => {
                translation_nodes.push(ch.target().node().name().unwrap_or("").to_string());
            }
            _ => panic!("unexpected channel"),
        }
    }
    assert_eq!(
        rotation_channels,
        motion.skeleton().len(),
        "a rotation channel for every joint"
    );
    assert!(
        translation_nodes.contains(&"joint_Root".to_string()),
        "root translation"
    );
    assert!(
        translation_nodes.contains(&"Hips".to_string()),
        "moving hips translation"
    );
}

#[test]
fn export_is_byte_identical() {
    let a = gltf_writer::to_glb(&fixture()).expect("export");
    let b = gltf_writer::to_glb(&fixture()).expect("export");
    assert_eq!(a, b);
}

#[test]
fn world_positions_are_the_bvh_positions_times_0_01() {
    // Read the same file in centimetres (scale 1) and in metres: the
    // exported joints equal the BVH's own positions times 0.01.
    let text = walking_bvh(20);
    let cm = bvh::parse(&text, "walk_fixture", bvh::ReadOptions { scale: 1.0 }).expect("cm");
    let dir = scratch_dir("gltf-scale");
    let path = dir.join("walk.glb");
    gltf_writer::write_file(&fixture(), &path).expect("export");
    let back = gltf_reader::read_file(&path).expect("read back");
    for (x, y) in cm.world_positions().iter().zip(back.world_positions()) {
        assert!((*x * 0.01 - y).length() < 1e-5, "{x} cm vs {y} m");
    }
}
