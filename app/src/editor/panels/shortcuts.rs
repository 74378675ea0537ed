//! Keyboard shortcuts: one table that both the key handling and the menus
//! (which show them) read.

use egui::{Key, KeyboardShortcut, Modifiers};

use super::super::app::EditorApp;
use super::super::commands::{Command, Dialog};

pub const NEW: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::N);
pub const OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
pub const SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
pub const SAVE_AS: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::S);
pub const EXPORT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::E);
pub const QUIT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Q);
pub const UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
pub const REDO: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z);
/// Redo's second key, as on Windows.
const REDO_Y: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);
pub const DELETE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::Delete);
const BACKSPACE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::Backspace);
pub const PLAY: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::Space);
pub const RECORD: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::R);
pub const HOME: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::Home);
pub const END: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::End);
const PREV_FRAME: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::ArrowLeft);
const NEXT_FRAME: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::ArrowRight);

/// Turns this frame's key presses into commands. Keys that type text are
/// left to a focused text field; while recording, the arrows steer (the
/// pad reads them) instead of stepping frames. While a modal dialog is
/// open, every key is the dialog's: none reaches the editor behind it.
pub fn shortcuts(ctx: &egui::Context, app: &EditorApp, cmds: &mut Vec<Command>) {
    if app.modal_open() {
        return;
    }
    let text_focus = ctx.text_edit_focused();
    let recording = app.is_recording();
    ctx.input_mut(|i| {
        // Longer shortcuts first: Ctrl+Shift+Z is not Ctrl+Z.
        if i.consume_shortcut(&REDO) || i.consume_shortcut(&REDO_Y) {
            cmds.push(Command::Redo);
        }
        if i.consume_shortcut(&UNDO) {
            cmds.push(Command::Undo);
        }
        if i.consume_shortcut(&SAVE_AS) {
            cmds.push(Command::Show(Dialog::SaveAs));
        }
        if i.consume_shortcut(&SAVE) {
            cmds.push(Command::Save);
        }
        if i.consume_shortcut(&NEW) {
            cmds.push(Command::NewSession);
        }
        if i.consume_shortcut(&OPEN) {
            cmds.push(Command::Show(Dialog::Open));
        }
        if i.consume_shortcut(&EXPORT) {
            cmds.push(Command::Show(Dialog::Export));
        }
        if i.consume_shortcut(&QUIT) {
            cmds.push(Command::Quit);
        }
        if text_focus {
            return;
        }
        if i.consume_shortcut(&PLAY) {
            cmds.push(Command::TogglePlay);
        }
        if i.consume_shortcut(&RECORD) {
            cmds.push(if recording {
                Command::StopRecording
            } else {
                Command::StartRecording
            });
        }
        if recording {
            return;
        }
        if i.consume_shortcut(&DELETE) || i.consume_shortcut(&BACKSPACE) {
            cmds.push(Command::DeleteSelection);
        }
        if i.consume_shortcut(&HOME) {
            cmds.push(Command::Seek(0.0));
        }
        if i.consume_shortcut(&END) {
            cmds.push(Command::SeekEnd);
        }
        if i.consume_shortcut(&PREV_FRAME) {
            cmds.push(Command::StepFrames(-1));
        }
        if i.consume_shortcut(&NEXT_FRAME) {
            cmds.push(Command::StepFrames(1));
        }
    });
}
