//! Autosave and recovery after a crash, without a GPU: an edited take is
//! autosaved within the interval, the editor "crashes" (dropped without its
//! clean-exit hook, as a killed process would be), and the next start
//! offers the take back exactly as it was. A damaged recovery file is
//! reported, not a panic, and kept for the user.

use std::path::Path;

use egui::Vec2 as EVec2;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use fingerwalk::editor::{EditorApp, Launch};
use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::session::{Edit, Foot, Session};
use fingerwalk_tests::scratch_dir;

const STEP_DT: f32 = 1.0 / 30.0;

fn editor(session: Option<Session>, recovery: &Path) -> Harness<'static, EditorApp> {
    let app = EditorApp::headless(Launch {
        session,
        recovery_path: Some(recovery.to_path_buf()),
        ..Default::default()
    });
    Harness::builder()
        .with_size(EVec2::new(1400.0, 900.0))
        .with_step_dt(STEP_DT)
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app)
}

/// Steps `secs` of simulated time (the autosave clock is the UI's).
fn run_for(h: &mut Harness<'_, EditorApp>, secs: f32) {
    for _ in 0..(secs / STEP_DT).ceil() as usize {
        h.step();
    }
}

#[test]
fn an_edited_take_survives_a_crash_and_is_offered_back() {
    let dir = scratch_dir("recovery");
    let recovery = dir.join("recovery.fwalk.json");
    let take = generate(&GeneratorParams {
        duration_secs: 3.0,
        ..GeneratorParams::walk()
    });
    let mut h = editor(Some(take.clone()), &recovery);
    h.step();
    assert!(
        h.query_by_label("Recover").is_none(),
        "no recovery file, no offer"
    );
    // Unchanged takes are not autosaved.
    run_for(&mut h, 6.0);
    assert!(!recovery.exists(), "a clean take was autosaved");
    // Edit: move the first left contact later by 0.1 s.
    let first = take.contacts(Foot::Left)[0].id;
    h.state_mut()
        .rt
        .doc
        .apply(Edit::MoveContact {
            id: first,
            delta_secs: 0.1,
        })
        .expect("the edit applies");
    let edited = h.state().session().clone();
    assert_ne!(edited, take);
    run_for(&mut h, 6.0);
    assert!(recovery.exists(), "autosave within its interval");
    let saved = Session::load(&recovery).expect("the recovery file is a whole session");
    assert_eq!(saved, edited, "the autosave is the edited take");
    // The crash: no clean exit, so the recovery file stays.
    drop(h);
    assert!(recovery.exists());

    let mut h = editor(None, &recovery);
    h.step();
    h.get_by_label("Recover").click();
    h.step();
    h.step();
    assert_eq!(h.state().session(), &edited, "recovered exactly");
    assert!(
        h.state().rt.doc.is_dirty(),
        "a recovered take is not saved yet"
    );
    drop(h);

    // Discarding the offer removes the file: it is not offered again.
    let mut h = editor(None, &recovery);
    h.step();
    h.get_by_label("Discard").click();
    h.step();
    assert!(!recovery.exists());
    assert_ne!(h.state().session(), &edited);
    drop(h);
    let mut h = editor(None, &recovery);
    h.step();
    assert!(h.query_by_label("Recover").is_none());
}

#[test]
fn a_damaged_recovery_file_is_reported_and_kept() {
    let dir = scratch_dir("recovery-damaged");
    let recovery = dir.join("recovery.fwalk.json");
    let text = generate(&GeneratorParams::walk()).to_json_string();
    // Cut in half, as a file system without atomic rename might leave it.
    std::fs::write(&recovery, &text[..text.len() / 2]).unwrap_or_else(|e| panic!("{e}"));
    let mut h = editor(None, &recovery);
    h.step();
    h.get_by_label("Recover").click();
    h.step();
    h.step();
    let status = h.state().rt.status.clone();
    let status = status.expect("a status message");
    let (msg, is_error) = (status.text, status.is_error);
    assert!(
        is_error && msg.contains("cannot recover") && msg.contains("recovery.fwalk.json"),
        "{msg}"
    );
    assert!(recovery.exists(), "the damaged file is kept for the user");
    assert!(
        !h.state().rt.doc.is_dirty(),
        "the editor keeps its new take"
    );
}
