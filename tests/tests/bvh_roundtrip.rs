//! BVH write then read reproduces the world position of every joint at
//! every frame within 1e-5 m: on the walking fixture and on a sample of the
//! dataset (when present). Random rotations and gimbal lock are covered in
//! `core/tests/bvh_roundtrip.rs`.

use std::path::PathBuf;

use fingerwalk_core::Motion;
use fingerwalk_core::bvh::{self, ReadOptions};
use fingerwalk_tests::{dataset_train_dir, walking_bvh};

const TOLERANCE_M: f32 = 1e-5;

fn assert_same_world(a: &Motion, b: &Motion, what: &str) {
    assert_eq!(a.frame_count(), b.frame_count(), "{what}: frame count");
    assert_eq!(a.fps(), b.fps(), "{what}: fps");
    let sk = a.skeleton();
    assert_eq!(sk.len(), b.skeleton().len(), "{what}: joint count");
    for (ja, jb) in sk.joints().iter().zip(b.skeleton().joints()) {
        assert_eq!(ja.name, jb.name, "{what}: joint names");
        assert_eq!(ja.parent, jb.parent, "{what}: parent of {}", ja.name);
    }
    let (pa, pb) = (a.world_positions(), b.world_positions());
    assert_eq!(pa.len(), a.frame_count() * sk.len());
    let mut worst = 0.0f32;
    for (i, (x, y)) in pa.iter().zip(&pb).enumerate() {
        let d = x.distance(*y);
        assert!(
            d <= TOLERANCE_M,
            "{what}: joint {} at frame {} moved {d:e} m ({x} became {y})",
            sk.joint(i % sk.len()).name,
            i / sk.len()
        );
        worst = worst.max(d);
    }
    eprintln!("{what}: largest world position error {worst:e} m");
}

fn roundtrip(m: &Motion) -> Motion {
    bvh::parse(&bvh::to_string(m), m.name(), ReadOptions::default())
        .unwrap_or_else(|e| panic!("the writer's output does not read back: {e}"))
}

#[test]
fn walking_fixture_round_trips() {
    let m = bvh::parse(&walking_bvh(90), "walk", ReadOptions::default()).expect("fixture parses");
    assert_eq!(m.frame_count(), 90);
    assert_eq!(m.skeleton().len(), 20);
    let back = roundtrip(&m);
    assert_same_world(&m, &back, "walking fixture");
    // The hips really move (the comparison is not between two rest poses).
    let hips = m.skeleton().find("Hips").expect("Hips");
    let w = m.world_positions();
    let nj = m.skeleton().len();
    assert!(w[89 * nj + hips].distance(w[hips]) > 1.0);
    // Twice round is the same as once, within the tolerance.
    assert_same_world(&back, &roundtrip(&back), "walking fixture, second round");
}

#[test]
fn dataset_sample_round_trips() {
    let Some(dir) = dataset_train_dir("dataset_sample_round_trips") else {
        return;
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("dataset folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    // Every 50th file: both datasets, several contents and styles.
    for path in files.iter().step_by(50) {
        let m = bvh::read_file(path, ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let name = path.file_name().expect("file name").to_string_lossy();
        assert_same_world(&m, &roundtrip(&m), &name);
    }
}
