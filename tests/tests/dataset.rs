//! Every BVH file of the training folder parses and converts to glTF.
//! Skips, with a message, when the dataset is absent (see
//! `fingerwalk_tests::dataset_train_dir`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use fingerwalk_core::bvh::{self, ReadOptions};
use fingerwalk_core::{Motion, Rigid};
use fingerwalk_exporters::gltf_writer;
use fingerwalk_tests::{dataset_train_dir, scratch_dir};

fn bvh_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("read the dataset folder")
        .map(|e| e.expect("dataset folder entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .collect();
    files.sort();
    files
}

/// What one file gave: its frame count and the size of its `.glb`.
struct Checked {
    frames: usize,
    glb_bytes: usize,
}

/// The dataset's facts about one clip; panics with the file's name.
fn check_motion(path: &Path, m: &Motion) {
    let name = path.display();
    let sk = m.skeleton();
    assert_eq!(sk.len(), 22, "{name}: joint count");
    assert_eq!(m.fps(), 30.0, "{name}: fps");
    assert!(m.frame_count() > 0, "{name}: no frames");
    assert_eq!(sk.joint(0).name, "joint_Root", "{name}: root joint");
    let hips = sk
        .find("Hips")
        .unwrap_or_else(|| panic!("{name}: no joint named Hips"));
    let mut world: Vec<Rigid> = Vec::new();
    m.world_transforms(0, &mut world);
    let y = world[hips].translation.y;
    assert!(
        (0.5..=1.2).contains(&y),
        "{name}: Hips at {y} m above the ground at frame 0"
    );
    // Every joint stays in a plausible height band at every frame (metres,
    // not centimetres; no joint flung away by a wrong rotation order).
    for f in 0..m.frame_count() {
        m.world_transforms(f, &mut world);
        for (j, w) in world.iter().enumerate() {
            let p = w.translation;
            assert!(
                p.is_finite() && (-0.5..=2.5).contains(&p.y),
                "{name}: joint {} at {p} at frame {f}",
                sk.joint(j).name
            );
        }
    }
}

fn check_file(path: &Path) -> Checked {
    let m = bvh::read_file(path, ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    check_motion(path, &m);
    let stem = path.file_stem().expect("file stem").to_string_lossy();
    assert_eq!(m.name(), stem, "clip named after the file");
    let glb = gltf_writer::to_glb(&m)
        .unwrap_or_else(|e| panic!("{}: glTF conversion failed: {e}", path.display()));
    Checked {
        frames: m.frame_count(),
        glb_bytes: glb.len(),
    }
}

#[test]
fn every_training_bvh_parses_and_converts_to_gltf() {
    let Some(dir) = dataset_train_dir("every_training_bvh_parses_and_converts_to_gltf") else {
        return;
    };
    let files = bvh_files(&dir);
    assert!(!files.is_empty(), "no .bvh file in {}", dir.display());
    let start = Instant::now();

    // The files are independent: use the cores there are.
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(files.len());
    let chunk = files.len().div_ceil(threads);
    let results: Vec<Checked> = std::thread::scope(|s| {
        let handles: Vec<_> = files
            .chunks(chunk)
            .map(|part| s.spawn(move || part.iter().map(|p| check_file(p)).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    assert_eq!(results.len(), files.len());
    let frames: usize = results.iter().map(|r| r.frames).sum();
    let glb_mb = results.iter().map(|r| r.glb_bytes).sum::<usize>() as f64 / 1e6;
    println!(
        "dataset: {} files, {frames} frames parsed and converted to glTF ({glb_mb:.1} MB of .glb) in {:.2} s on {threads} threads",
        files.len(),
        start.elapsed().as_secs_f64()
    );

    // The file writer on the first and last clips, into a scratch folder.
    let out = scratch_dir("dataset");
    for path in [&files[0], &files[files.len() - 1]] {
        let m = bvh::read_file(path, ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let stem = path.file_stem().expect("file stem").to_string_lossy();
        let glb = out.join(format!("{stem}.glb"));
        gltf_writer::write_file(&m, &glb)
            .unwrap_or_else(|e| panic!("{}: glTF export failed: {e}", path.display()));
        let bytes = std::fs::read(&glb).unwrap_or_else(|e| panic!("{}: {e}", glb.display()));
        let doc = gltf::Gltf::from_slice(&bytes)
            .unwrap_or_else(|e| panic!("{}: not valid glTF: {e}", glb.display()));
        let names: Vec<&str> = doc.nodes().filter_map(|n| n.name()).collect();
        for joint in m.skeleton().joints() {
            assert!(
                names.contains(&joint.name.as_str()),
                "{}: no node named {}",
                glb.display(),
                joint.name
            );
        }
        assert!(
            doc.animations().count() >= 1,
            "{}: no animation",
            glb.display()
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}
