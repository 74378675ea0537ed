//! Golden exports of the sample sessions: each is synthesized with the
//! built-in model and exported; the export is compared with
//! `tests/golden/synth/` by `fingerwalk diff` logic (evaluated joint
//! positions, tolerance 0.1 mm), and a second run must give identical
//! bytes. Regenerate on purpose (a new model, a new sample) with
//! `UPDATE_GOLDEN=1 cargo test -p fingerwalk-tests --test golden_synth`.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::compare::compare;
use fingerwalk_core::session::Session;
use fingerwalk_core::synth::{self, Model};
use fingerwalk_exporters::{gltf_reader, gltf_writer};
use fingerwalk_tests::workspace_root;

const TOLERANCE_M: f32 = 1e-4;

#[test]
fn sample_sessions_match_their_golden_exports() {
    let samples = workspace_root().join("samples");
    let golden = workspace_root().join("tests/golden/synth");
    let mut names: Vec<_> = std::fs::read_dir(&samples)
        .expect("samples/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".fwalk.json"))
        .collect();
    names.sort();
    assert!(
        names.len() >= 4,
        "expected at least 4 sample sessions in samples/"
    );
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    let mut model = Model::builtin().expect("model");
    for path in names {
        let stem = path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .trim_end_matches(".fwalk.json")
            .to_string();
        let session = Session::load(&path).expect("sample loads");
        let run = |model: &Model| {
            let r =
                synth::synthesize(model, &synth::SynthRequest::new(&session)).expect("synthesizes");
            gltf_writer::to_glb(&r.cleaned).expect("export")
        };
        let first = run(&mut model);
        let second = run(&mut model);
        assert!(first == second, "{stem}: two runs gave different bytes");
        let golden_path = golden.join(format!("{stem}.glb"));
        if update {
            std::fs::create_dir_all(&golden).unwrap();
            std::fs::write(&golden_path, &first).unwrap();
            eprintln!("UPDATE_GOLDEN: rewrote {}", golden_path.display());
            continue;
        }
        let out = std::env::temp_dir().join(format!(
            "fingerwalk-golden-{stem}-{}.glb",
            std::process::id()
        ));
        std::fs::write(&out, &first).unwrap();
        let now = gltf_reader::read_file(&out).expect("read export");
        let _ = std::fs::remove_file(&out);
        let want = gltf_reader::read_file(&golden_path)
            .unwrap_or_else(|e| panic!("{e}: run with UPDATE_GOLDEN=1 to create it"));
        let r = compare(&now, &want).expect("comparable");
        eprintln!(
            "{stem}: worst {:.2e} m ({} at frame {})",
            r.max_position_m, r.max_position_at.1, r.max_position_at.0
        );
        assert!(
            r.max_position_m <= TOLERANCE_M,
            "{stem}: {} at frame {} is {} m from the golden export (tolerance {TOLERANCE_M} m)",
            r.max_position_at.1,
            r.max_position_at.0,
            r.max_position_m
        );
    }
}
