//! The modal questions (discard unsaved changes, recover an autosaved
//! take, replace an existing file), the file dialog and the export
//! dialog. Each answer is a command with an enum, never a number.

use super::super::app::{EditorApp, Pending};
use super::super::character::{self, CharacterOutcome};
use super::super::commands::{Command, RecoverAnswer, UnsavedAnswer};
use super::super::export_dialog::export_dialog_ui;
use super::super::files::{self, DialogOutcome, DialogPurpose};
use super::super::ids;

pub fn prompts_ui(ctx: &egui::Context, app: &mut EditorApp, cmds: &mut Vec<Command>) {
    file_dialog(ctx, app, cmds);
    character_dialog(ctx, app, cmds);
    if let Some(pending) = &app.rt.pending {
        unsaved_prompt(ctx, pending, app.rt.doc.path.is_some(), cmds);
    }
    if let Some(path) = &app.rt.recover_offer {
        recover_prompt(ctx, path, cmds);
    }
    if let Some(path) = &app.rt.replace_offer {
        replace_prompt(ctx, path, cmds);
    }
    let frames = app.export_frames();
    let source = app.export_source();
    let take_fps = source.as_ref().map_or(30.0, |s| s.cleaned.fps());
    export_dialog_ui(
        ctx,
        &mut app.rt.export,
        &mut app.export_settings,
        source,
        frames,
        take_fps,
    );
}

/// The file dialog keeps its own form (folder, name); what it chose is a
/// command.
fn file_dialog(ctx: &egui::Context, app: &mut EditorApp, cmds: &mut Vec<Command>) {
    let Some(dlg) = &mut app.rt.file_dialog else {
        return;
    };
    match files::file_dialog_ui(ctx, dlg) {
        DialogOutcome::Open => {}
        DialogOutcome::Cancelled => app.rt.file_dialog = None,
        DialogOutcome::Chosen(p) => {
            let purpose = dlg.purpose;
            app.rt.file_dialog = None;
            cmds.push(match purpose {
                DialogPurpose::Open => Command::Open(p),
                DialogPurpose::SaveAs => Command::SaveAs(p),
            });
        }
    }
}

/// Character > Open character...: the form's choice is a command.
fn character_dialog(ctx: &egui::Context, app: &mut EditorApp, cmds: &mut Vec<Command>) {
    let Some(dlg) = &mut app.rt.character_dialog else {
        return;
    };
    match character::character_dialog_ui(ctx, dlg) {
        CharacterOutcome::Open => {}
        CharacterOutcome::Cancelled => app.rt.character_dialog = None,
        CharacterOutcome::Chosen(c) => {
            app.rt.character_dialog = None;
            cmds.push(Command::SetCharacter(Some(c)));
        }
    }
}

fn unsaved_prompt(ctx: &egui::Context, pending: &Pending, has_path: bool, cmds: &mut Vec<Command>) {
    let what = match pending {
        Pending::New => "start a new take".to_owned(),
        Pending::Open(p) => format!("open {}", p.display()),
        Pending::Quit => "quit".to_owned(),
    };
    egui::Modal::new(ids::unsaved_prompt()).show(ctx, |ui| {
        ui.heading("Unsaved changes");
        ui.label(format!(
            "The take has changes that are not saved. Discard them and {what}?"
        ));
        ui.horizontal(|ui| {
            let save = if has_path { "Save first" } else { "Save as..." };
            if ui.button(save).clicked() {
                cmds.push(Command::AnswerUnsaved(UnsavedAnswer::SaveFirst));
            }
            if ui.button("Discard changes").clicked() {
                cmds.push(Command::AnswerUnsaved(UnsavedAnswer::Discard));
            }
            if ui.button("Cancel").clicked() {
                cmds.push(Command::AnswerUnsaved(UnsavedAnswer::Cancel));
            }
        });
    });
}

fn recover_prompt(ctx: &egui::Context, path: &std::path::Path, cmds: &mut Vec<Command>) {
    egui::Modal::new(ids::recover_prompt()).show(ctx, |ui| {
        ui.heading("Recover the unsaved take?");
        ui.label(format!(
            "fingerwalk did not close cleanly last time. An autosaved take was found at {}.",
            path.display()
        ));
        ui.horizontal(|ui| {
            if ui.button("Recover").clicked() {
                cmds.push(Command::AnswerRecover(RecoverAnswer::Recover));
            }
            if ui.button("Discard").clicked() {
                cmds.push(Command::AnswerRecover(RecoverAnswer::Discard));
            }
        });
    });
}

fn replace_prompt(ctx: &egui::Context, path: &std::path::Path, cmds: &mut Vec<Command>) {
    egui::Modal::new(ids::replace_prompt()).show(ctx, |ui| {
        ui.heading("Replace the file?");
        ui.label(format!(
            "{} already exists. Replace it with this take?",
            path.display()
        ));
        ui.horizontal(|ui| {
            if ui.button("Replace").clicked() {
                cmds.push(Command::ConfirmReplace(true));
            }
            if ui.button("Cancel").clicked() {
                cmds.push(Command::ConfirmReplace(false));
            }
        });
    });
}
