//! The golden walk cycle: `samples/walk.fwalk.json` synthesized with the
//! built-in model, its best one-stride loop closed in place and with root
//! motion, written as `.glb` and compared with `tests/golden/cycle/`:
//! evaluated joint positions within 0.1 mm at every key, the same window,
//! the same number of keys and the same loop `extras` (strings exactly,
//! numbers within `golden::JSON_TOLERANCE`, since tract's kernels follow
//! the CPU); two runs on this machine give the same bytes. Regenerate on purpose (a new model, a change to the cycle
//! code) with `UPDATE_GOLDEN=1 cargo test -p fingerwalk-tests --test golden_cycle`.

use fingerwalk_core::compare::compare;
use fingerwalk_core::cycle::{CycleOptions, RootMode, make_cycle};
use fingerwalk_core::session::Session;
use fingerwalk_core::synth::{self, Model};
use fingerwalk_exporters::cycle::write_cycle;
use fingerwalk_exporters::gltf_reader;
use fingerwalk_tests::golden::{JSON_TOLERANCE, assert_json_close};
use fingerwalk_tests::{scratch_dir, workspace_root};

/// Largest joint position difference from the golden file, metres.
const TOLERANCE_M: f32 = 1e-4;

fn extras(bytes: &[u8]) -> serde_json::Value {
    let len = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
    let doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + len]).expect("JSON chunk");
    doc["animations"][0]["extras"].clone()
}

#[test]
fn sample_walk_cycle_matches_its_golden_file() {
    let session = Session::load(&workspace_root().join("samples/walk.fwalk.json")).expect("sample");
    let model = Model::builtin().expect("model");
    let s = synth::synthesize(&model, &synth::SynthRequest::new(&session)).expect("synth");
    let contacts = s.contacts();
    let golden = workspace_root().join("tests/golden/cycle");
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    let dir = scratch_dir("golden-cycle");
    for mode in [RootMode::InPlace, RootMode::RootMotion] {
        let options = CycleOptions {
            root_mode: mode,
            ..Default::default()
        };
        let write = |name: &str| {
            let c = make_cycle(&s.cleaned, &contacts, &options).expect("a cycle");
            let path = dir.join(name);
            write_cycle(&c, &path).expect("write");
            (c, std::fs::read(&path).expect("read back"), path)
        };
        let (cycle, first, path) = write(&format!("{}_a.glb", mode.name()));
        let (_, second, _) = write(&format!("{}_b.glb", mode.name()));
        assert!(
            first == second,
            "{}: two runs gave different bytes",
            mode.name()
        );
        let golden_path = golden.join(format!("walk_loop_{}.glb", mode.name()));
        eprintln!(
            "{}: window {}..{} ({} frames), seam after: {:?}",
            mode.name(),
            cycle.window.start_frame,
            cycle.window.end_frame,
            cycle.frames(),
            cycle.after
        );
        if update {
            std::fs::create_dir_all(&golden).expect("golden folder");
            std::fs::write(&golden_path, &first).expect("write golden");
            eprintln!("UPDATE_GOLDEN: rewrote {}", golden_path.display());
            continue;
        }
        let want_bytes = std::fs::read(&golden_path).unwrap_or_else(|e| {
            panic!(
                "{}: {e}: run with UPDATE_GOLDEN=1 to create it",
                golden_path.display()
            )
        });
        assert_json_close(
            &extras(&first),
            &extras(&want_bytes),
            JSON_TOLERANCE,
            &format!("{}: loop extras", mode.name()),
        );
        let now = gltf_reader::read_file(&path).expect("read export");
        let want = gltf_reader::read_file(&golden_path).expect("read golden");
        assert_eq!(
            now.frame_count(),
            want.frame_count(),
            "{}: keys",
            mode.name()
        );
        let r = compare(&now, &want).expect("comparable");
        eprintln!(
            "{}: worst {:.2e} m ({} at frame {})",
            mode.name(),
            r.max_position_m,
            r.max_position_at.1,
            r.max_position_at.0
        );
        assert!(
            r.max_position_m <= TOLERANCE_M,
            "{}: {} at frame {} is {} m from the golden cycle (tolerance {TOLERANCE_M} m)",
            mode.name(),
            r.max_position_at.1,
            r.max_position_at.0,
            r.max_position_m
        );
    }
}
