//! Instant edits in the editor (issue #17): an edit in the middle of a long
//! take shows first as a preview (exact past the edit, the rest of the
//! previous take moved onto the new path), then as the whole take; the
//! editor's stats record both times.

mod common;

use common::editor::{harness, step_until, walk};
use fingerwalk::editor::commands::Command;
use fingerwalk_core::session::{Edit, Foot};

#[test]
fn an_edit_in_the_middle_shows_a_preview_then_the_whole_take() {
    let s = walk(60.0);
    let id = s
        .contacts(Foot::Left)
        .iter()
        .min_by(|a, b| {
            (a.start_secs - 30.0)
                .abs()
                .total_cmp(&(b.start_secs - 30.0).abs())
        })
        .map(|c| c.id)
        .expect("a contact");
    let mut h = harness(Some(s));
    step_until(&mut h, "the first take", |a| {
        a.rt.take.is_some() && a.rt.synth_progress.is_none()
    });
    let first = h.state().rt.stats.edits.clone();
    assert_eq!(first.len(), 1, "{first:?}");
    assert!(
        !first[0].preview,
        "the first synthesis has nothing to preview with"
    );

    h.state_mut().apply(
        &egui::Context::default(),
        Command::Edit(Edit::MoveContact {
            id,
            delta_secs: 2.0 / 30.0,
        }),
    );
    step_until(&mut h, "the edited take", |a| {
        a.rt.synth_progress.is_none() && a.rt.stats.edits.len() == 2
    });
    let edit = h.state().rt.stats.edits[1];
    assert!(edit.preview, "a mid-take edit is previewed: {edit:?}");
    let done = edit.done_ms.expect("the whole take followed");
    assert!(done >= edit.shown_ms, "{edit:?}");
    // The figure, not a pass condition (timings depend on the machine).
    eprintln!(
        "edit at 30 s of a 60 s take: shown in {:.0} ms, whole take in {done:.0} ms",
        edit.shown_ms
    );
    assert_eq!(h.state().rt.synth_preview, None, "the whole take is shown");
    let take = h.state().rt.take.as_ref().expect("a take");
    assert_eq!(
        take.motion.raw.frame_count(),
        h.state().session().frame_count()
    );
    assert!(
        h.state().export_source().is_some(),
        "the whole take can be exported"
    );
}
