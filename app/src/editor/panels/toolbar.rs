//! The toolbar under the menu: record, playback, what is shown, synthesis,
//! export, and the walk-cycle loop preview.

use fingerwalk_core::cycle::RootMode;

use super::super::app::EditorApp;
use super::super::commands::{Command, Dialog, Toggle};

/// A checkbox that pushes [`Command::Set`] instead of writing the flag.
fn toggle(
    ui: &mut egui::Ui,
    cmds: &mut Vec<Command>,
    t: Toggle,
    on: bool,
    label: &str,
) -> egui::Response {
    let mut v = on;
    let r = ui.checkbox(&mut v, label);
    if r.changed() {
        cmds.push(Command::Set(t, v));
    }
    r
}

pub fn toolbar_ui(ui: &mut egui::Ui, app: &EditorApp, cmds: &mut Vec<Command>) {
    let rt = &app.rt;
    // Wraps onto a second row in a narrow window rather than hiding
    // buttons past its edge.
    ui.horizontal_wrapped(|ui| {
        let recording = app.is_recording();
        let can_record = rt.model.is_some();
        if recording {
            if ui.button("Stop").on_hover_text("Stop recording (R)").clicked() {
                cmds.push(Command::StopRecording);
            }
        } else if ui
            .add_enabled(can_record, egui::Button::new("Record"))
            .on_hover_text(
                "Finger-walk on the pad (R); the take starts at the first touch and becomes a new, unsaved take",
            )
            .clicked()
        {
            cmds.push(Command::StartRecording);
        }
        toggle(ui, cmds, Toggle::KeepLeadIn, app.keep_lead_in, "Keep lead-in")
            .on_hover_text("Start the take when Record is pressed, not at the first touch");
        ui.separator();
        let playing = rt.playback.playing;
        if ui
            .add_enabled(!recording, egui::Button::new(if playing { "Pause" } else { "Play" }))
            .on_hover_text("Space")
            .clicked()
        {
            cmds.push(Command::TogglePlay);
        }
        if ui
            .add_enabled(!recording, egui::Button::new("<"))
            .on_hover_text("Previous frame (Left)")
            .clicked()
        {
            cmds.push(Command::StepFrames(-1));
        }
        if ui
            .add_enabled(!recording, egui::Button::new(">"))
            .on_hover_text("Next frame (Right)")
            .clicked()
        {
            cmds.push(Command::StepFrames(1));
        }
        let mut looping = rt.playback.looping;
        if ui.checkbox(&mut looping, "Repeat").changed() {
            cmds.push(Command::SetLooping(looping));
        }
        ui.separator();
        let mut raw = app.show_raw;
        if ui.selectable_value(&mut raw, false, "Cleaned").changed()
            | ui.selectable_value(&mut raw, true, "Raw").changed()
        {
            cmds.push(Command::Set(Toggle::ShowRaw, raw));
        }
        toggle(ui, cmds, Toggle::AutoResynthesize, app.auto_resynthesize, "Auto re-synthesize");
        if ui
            .add_enabled(!recording && rt.model.is_some(), egui::Button::new("Re-synthesize"))
            .clicked()
        {
            cmds.push(Command::Resynthesize);
        }
        if let Some((done, total)) = rt.synth_progress {
            ui.add(
                egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                    .desired_width(120.0)
                    .text(format!("synthesis {done}/{total}")),
            )
            .on_hover_text(match rt.synth_preview {
                Some(f) => format!(
                    "the edit is shown; frames from {f} on are the previous take's until they are re-made"
                ),
                None => "the networks run forward from the first edited frame".to_string(),
            });
        }
        ui.separator();
        loop_controls(ui, app, cmds);
        ui.separator();
        if ui.button("Export...").clicked() {
            cmds.push(Command::Show(Dialog::Export));
        }
        if rt.reference.is_some() {
            ui.separator();
            toggle(ui, cmds, Toggle::ShowReference, rt.show_reference, "Show reference clip");
            if ui.button("Session from clip").clicked() {
                cmds.push(Command::SessionFromReference);
            }
        }
    });
}

/// The walk-cycle preview: play the loop region on repeat, in place or
/// with root motion (the take's setting, which the export follows too),
/// and place the best loop again.
fn loop_controls(ui: &mut egui::Ui, app: &EditorApp, cmds: &mut Vec<Command>) {
    let looping = &app.rt.looping;
    let recording = app.is_recording();
    let has_region = looping.region.is_some() && !recording;
    let playing = looping.playing && app.rt.playback.playing;
    let play = ui
        .add_enabled(
            has_region,
            egui::Button::new(if playing { "Stop loop" } else { "Play loop" }).selected(playing),
        )
        .on_hover_text("Play only the timeline's loop region, on repeat; its end is the seam")
        .on_disabled_hover_text("The take has no full stride to loop");
    if play.clicked() {
        cmds.push(Command::Set(Toggle::PlayLoop, !playing));
    }
    let in_place = app.session().take_settings().in_place;
    let mut mode = if in_place {
        RootMode::InPlace
    } else {
        RootMode::RootMotion
    };
    ui.add_enabled_ui(!recording, |ui| {
        if ui
            .selectable_value(&mut mode, RootMode::InPlace, "In place")
            .on_hover_text("The take exports (and its loop plays) on the spot")
            .changed()
            | ui.selectable_value(&mut mode, RootMode::RootMotion, "Root motion")
                .on_hover_text("The take exports (and its loop plays) travelling")
                .changed()
        {
            cmds.push(Command::SetLoopRootMode(mode));
        }
    });
    if ui
        .add_enabled(
            !looping.windows.is_empty() && !recording,
            egui::Button::new("Best loop"),
        )
        .on_hover_text("Place the loop region on the stride with the best seam")
        .clicked()
    {
        cmds.push(Command::SuggestLoopRegion);
    }
}
