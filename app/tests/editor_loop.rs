//! The walk-cycle loop region in the editor (issue #14): suggested on a
//! new synthesis, its ends dragged to other contact onsets, played on
//! repeat with the seam marked, in place or with root motion, and the
//! export dialog writing exactly the region.

mod common;

use common::editor::{
    drag, drawn_timeline, export_through_dialog, loop_preview, synthesized, walk,
};
use egui::Pos2;
use egui_kittest::kittest::Queryable as _;
use fingerwalk::editor::commands::Command;
use fingerwalk_core::cycle::RootMode;

#[test]
fn a_loop_region_is_suggested_and_its_end_snaps_to_an_onset() {
    let mut h = synthesized(walk(6.0));
    let layout = drawn_timeline(&mut h);
    let looping = &h.state().rt.looping;
    let region = looping.region.expect("a region is suggested for a walk");
    assert_eq!(region.strides, 1, "the suggestion is one stride");
    assert!(
        looping.windows.contains(&region),
        "the suggestion is a loop window"
    );
    let fps = h.state().session().fps();
    let suggested = region;
    // A one-stride region with room for a second stride after it.
    let region = *looping
        .windows
        .iter()
        .find(|w| {
            w.strides == 1
                && looping
                    .windows
                    .iter()
                    .any(|v| v.start_frame == w.start_frame && v.strides == 2)
        })
        .expect("a walk of 6 s has two strides");
    h.state_mut().apply(
        &egui::Context::default(),
        Command::SetLoopRegion(Some(region)),
    );
    h.step();
    // Drag the region's end by about one stride: it lands on the next
    // onset of the same foot, two strides.
    let x_end = layout.map.x_from_time(region.end_frame as f32 / fps);
    let stride_px =
        layout.map.x_from_time(region.frames() as f32 / fps) - layout.map.x_from_time(0.0);
    let y = layout.loop_row.center().y;
    drag(
        &mut h,
        Pos2::new(x_end, y),
        Pos2::new(x_end + stride_px * 0.9, y),
    );
    let after = h.state().rt.looping.region.expect("still a region");
    assert_eq!(after.start_frame, region.start_frame, "the start stays");
    assert_eq!(after.foot, region.foot);
    assert_eq!(after.strides, 2, "{region:?} -> {after:?}");
    let onsets: Vec<usize> = h
        .state()
        .rt
        .looping
        .windows
        .iter()
        .filter(|w| w.start_frame == region.start_frame)
        .map(|w| w.end_frame)
        .collect();
    assert!(onsets.contains(&after.end_frame), "snapped to an onset");
    // Best loop puts it back.
    h.get_by_label("Best loop").click();
    h.step();
    h.step();
    assert_eq!(h.state().rt.looping.region, Some(suggested));
}

#[test]
fn play_loop_repeats_only_the_region_and_marks_the_seam() {
    let mut h = synthesized(walk(6.0));
    drawn_timeline(&mut h);
    let region = h.state().rt.looping.region.expect("a region");
    let fps = h.state().session().fps();
    let (a, b) = (
        region.start_frame as f32 / fps,
        region.end_frame as f32 / fps,
    );
    h.get_by_label("In place").click();
    h.step();
    // One click plays the loop.
    h.get_by_label("Play loop").click();
    h.step();
    assert!(h.state().rt.playback.playing);
    let mut seen_seam = false;
    let mut max_repeat = 0;
    for _ in 0..(3.0 * (b - a) * 30.0) as usize {
        h.step();
        let app = h.state();
        let t = app.rt.playback.time_secs;
        assert!(
            a - 1e-4 <= t && t < b + 1e-4,
            "playhead {t} outside {a}..{b}"
        );
        let preview = app
            .rt
            .looping
            .preview
            .as_ref()
            .expect("the preview is made");
        let frame = preview.preview.frame(t, app.rt.looping.repeat);
        seen_seam |= preview.preview.is_seam(frame);
        max_repeat = max_repeat.max(app.rt.looping.repeat);
    }
    assert!(max_repeat >= 2, "it wrapped {max_repeat} times");
    assert!(seen_seam, "the seam frame was shown");
    // In place: the loop's first and last keys are the same pose.
    let p = loop_preview(&h);
    assert_eq!(p.root_mode, RootMode::InPlace);
    let n = p.cycle.frames();
    assert_eq!(p.motion.frame_count(), n + 1);
    // Root motion: the preview walks on for several repeats.
    h.get_by_label("Root motion").click();
    h.step();
    h.step();
    let p = loop_preview(&h);
    assert_eq!(p.root_mode, RootMode::RootMotion);
    assert!(p.repeats > 1 && p.motion.frame_count() == p.repeats * n + 1);
    assert!(
        !h.state().session().take_settings().in_place,
        "the take (and its export) follows the preview"
    );
}

#[test]
fn the_export_writes_exactly_the_loop_region() {
    let mut h = synthesized(walk(6.0));
    drawn_timeline(&mut h);
    let region = h.state().rt.looping.region.expect("a region");
    let dir = common::editor::scratch("loop-export");
    let out = dir.join("cycle.glb");
    {
        let app = h.state_mut();
        app.export_settings.format = fingerwalk_exporters::export::Format::Glb;
        app.export_settings.cycle = true;
    }
    let result = export_through_dialog(&mut h, &out);

    assert!(matches!(&result, Some(Ok(_))), "{result:?}");
    let motion = fingerwalk_exporters::gltf_reader::read_file(&out).expect("the .glb loads");
    assert_eq!(
        motion.frame_count(),
        region.frames() + 1,
        "N + 1 keys of the region's N frames"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_take_without_a_full_stride_has_no_region() {
    let standing = fingerwalk_core::session::Session::new(30.0, 3.0).expect("session");
    let mut h = synthesized(standing);
    drawn_timeline(&mut h);
    assert_eq!(h.state().rt.looping.region, None);
    assert!(h.state().rt.looping.windows.is_empty());
    // Play loop is there but does nothing without a region.
    let _ = h.get_by_label("Play loop");
    assert!(!h.state().rt.looping.playing);
}
