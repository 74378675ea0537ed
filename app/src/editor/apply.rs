//! [`EditorApp::apply`]: the one place where commands from the panels
//! change the session, the selection, the playhead, the view settings or
//! the files; and what it calls (opening, saving, the synthesis worker's
//! replies, autosave).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fingerwalk_core::cycle::RootMode;
use fingerwalk_core::features;
use fingerwalk_core::mocap_session::session_from_motion;
use fingerwalk_core::session::{Edit, Session, trim};
use fingerwalk_exporters::render::Scene;

use super::app::{EditorApp, NEW_TAKE_SECS, Pending, ReferenceClip, TakeView};
use super::character::{CharacterDialog, LoadedCharacter};
use super::commands::{
    CharacterChoice, Command, Dialog, RecoverAnswer, Selection, Toggle, UnsavedAnswer,
};
use super::document::Document;
use super::export_dialog::ExportSource;
use super::files::{self, DialogPurpose, FileDialog, Opened};
use super::synth_worker::{self, Reply};

/// Autosave interval while there are unsaved changes.
const AUTOSAVE_SECS: f64 = 5.0;

impl EditorApp {
    /// Applies one command: the only place that changes the session, the
    /// selection or the playhead.
    pub fn apply(&mut self, ctx: &egui::Context, cmd: Command) {
        let now = ctx.input(|i| i.time);
        let recording = self.rt.recording.is_some();
        let rt = &mut self.rt;
        match cmd {
            Command::Edit(edit) => {
                if recording {
                    return;
                }
                match rt.doc.apply(edit) {
                    Ok(()) => rt.clear_error(),
                    // Refusals during a drag are the drag hitting a limit.
                    Err(e) if !rt.doc.in_group() => {
                        rt.set_status(now, format!("edit refused: {e}"), true);
                    }
                    Err(_) => {}
                }
            }
            Command::BeginDrag => rt.doc.begin_group(),
            Command::EndDrag => rt.doc.end_group(),
            Command::Undo => {
                if !recording && !rt.doc.undo() {
                    rt.set_status(now, "nothing to undo", false);
                }
            }
            Command::Redo => {
                if !recording && !rt.doc.redo() {
                    rt.set_status(now, "nothing to redo", false);
                }
            }
            Command::Select(s) => rt.selection = s,
            Command::DeleteSelection => {
                let edit = match rt.selection {
                    Some(Selection::Contact(id)) => Some(Edit::DeleteContact { id }),
                    Some(Selection::SteeringKey(index)) => Some(Edit::DeleteSteeringKey { index }),
                    None => None,
                };
                if let Some(e) = edit {
                    rt.selection = None;
                    self.apply(ctx, Command::Edit(e));
                }
            }
            Command::Seek(t) => {
                let d = self.playback_duration();
                self.rt.playback.seek(t, d);
            }
            Command::SeekEnd => {
                let d = self.playback_duration();
                let fps = self.rt.doc.session().fps();
                self.rt.playback.playing = false;
                // The last frame, not past it.
                let last = ((d * fps).round() - 1.0).max(0.0) / fps;
                self.rt.playback.seek(last, d);
            }
            Command::TogglePlay => {
                let d = self.playback_duration();
                self.rt.playback.toggle(d);
            }
            Command::SetLooping(l) => rt.playback.looping = l,
            Command::StepFrames(n) => {
                let d = self.playback_duration();
                let fps = self.rt.doc.session().fps();
                self.rt.playback.step_frames(n, fps, d);
            }
            Command::StartRecording => self.start_recording(ctx),
            Command::StopRecording => self.stop_recording(ctx),
            Command::Pad(input) => self.feed_pad(input.now, &input.events, input.steer_rad),
            Command::Resynthesize => self.maybe_resynthesize(true),
            Command::NewSession => {
                if rt.doc.is_dirty() {
                    rt.pending = Some(Pending::New);
                } else {
                    self.new_session(now);
                }
            }
            Command::Open(path) => {
                let is_bvh = fingerwalk_core::FileKind::Bvh.matches(&path);
                if rt.doc.is_dirty() && !is_bvh {
                    rt.pending = Some(Pending::Open(path));
                } else {
                    self.open(&path, now);
                }
            }
            Command::Save => match rt.doc.path.clone() {
                Some(p) if !files::is_shipped_sample(&p) => self.save_to(&p, now),
                Some(p) => {
                    rt.set_status(
                        now,
                        format!(
                            "{} is a shipped sample: save your take under a new name",
                            p.display()
                        ),
                        false,
                    );
                    self.apply(ctx, Command::Show(Dialog::SaveAs));
                }
                None => self.apply(ctx, Command::Show(Dialog::SaveAs)),
            },
            Command::SaveAs(p) => {
                let same = rt.doc.path.as_deref() == Some(p.as_path());
                if p.exists() && !same {
                    rt.replace_offer = Some(p);
                } else {
                    self.save_to(&p, now);
                }
            }
            Command::ConfirmReplace(yes) => {
                if let Some(p) = rt.replace_offer.take()
                    && yes
                {
                    self.save_to(&p, now);
                }
            }
            Command::SessionFromReference => self.session_from_reference(now),
            Command::Trim {
                start_secs,
                end_secs,
            } => {
                if recording {
                    return;
                }
                match trim::trimmed(rt.doc.session(), start_secs, end_secs) {
                    Ok(s) => {
                        let d = s.duration_secs();
                        rt.doc.replace_session(s);
                        rt.selection = None;
                        let t = (rt.playback.time_secs - start_secs).clamp(0.0, d);
                        rt.playback.seek(t, d);
                        rt.timeline.fit_pending = true;
                        rt.set_status(
                            now,
                            format!("trimmed the take to {d:.2} s (Ctrl+Z undoes it)"),
                            false,
                        );
                    }
                    Err(e) => rt.set_status(now, format!("cannot trim: {e}"), true),
                }
            }
            Command::Quit => {
                if rt.doc.is_dirty() {
                    rt.pending = Some(Pending::Quit);
                } else {
                    rt.allow_close = true;
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            Command::Show(Dialog::Open) => {
                rt.file_dialog = Some(FileDialog::new(DialogPurpose::Open, rt.doc.path.as_deref()));
            }
            Command::Show(Dialog::SaveAs) => {
                let start =
                    files::save_as_start(rt.doc.path.as_deref(), &rt.doc.session().metadata().name);
                rt.file_dialog = Some(FileDialog::new(DialogPurpose::SaveAs, Some(&start)));
            }
            Command::Show(Dialog::Export) => rt.export.open = true,
            Command::Show(Dialog::OpenCharacter) => {
                let current = rt.character.as_ref().map(|c| &c.choice);
                rt.character_dialog = Some(CharacterDialog::new(current));
            }
            Command::SetCharacter(choice) => self.set_character(choice, now),
            Command::Show(Dialog::PhonePad) => rt.phone.open(ctx),
            Command::AnswerUnsaved(answer) => self.answer_unsaved(ctx, answer, now),
            Command::AnswerRecover(answer) => self.answer_recover(answer, now),
            Command::Set(toggle, on) => match toggle {
                Toggle::ShowRaw => self.show_raw = on,
                Toggle::AutoResynthesize => self.auto_resynthesize = on,
                Toggle::AlternateFeet => self.alternate_feet = on,
                Toggle::KeepLeadIn => self.keep_lead_in = on,
                Toggle::ShowReference => rt.show_reference = on && rt.reference.is_some(),
                Toggle::PlayLoop => rt.looping.set_playing(on),
            },
            Command::SetLoopRegion(region) => rt.looping.set_region(region),
            Command::SuggestLoopRegion => rt.looping.suggest_again(),
            Command::SetLoopRootMode(mode) => {
                rt.looping.root_mode = mode;
                // The export writes what the preview shows.
                self.export_settings.in_place = mode == RootMode::InPlace;
            }
        }
    }

    fn answer_unsaved(&mut self, ctx: &egui::Context, answer: UnsavedAnswer, now: f64) {
        let Some(pending) = self.rt.pending.take() else {
            return;
        };
        if answer == UnsavedAnswer::Cancel {
            return;
        }
        if answer == UnsavedAnswer::SaveFirst {
            match self.rt.doc.path.clone() {
                Some(p) => self.save_to(&p, now),
                // Nowhere to save yet: ask where, and leave the action.
                None => {
                    self.apply(ctx, Command::Show(Dialog::SaveAs));
                    return;
                }
            }
            if self.rt.doc.is_dirty() {
                // The save failed; its error is in the status bar.
                return;
            }
        }
        match pending {
            Pending::New => self.new_session(now),
            Pending::Open(p) => self.open(&p, now),
            Pending::Quit => {
                self.rt.allow_close = true;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }

    fn answer_recover(&mut self, answer: RecoverAnswer, now: f64) {
        let Some(path) = self.rt.recover_offer.take() else {
            return;
        };
        match answer {
            RecoverAnswer::Recover => match Session::load(&path) {
                Ok(s) => {
                    self.rt.doc = Document::new(s, None);
                    self.rt.doc.mark_dirty();
                    self.after_new_take();
                    self.rt
                        .set_status(now, "recovered the autosaved take (not saved yet)", false);
                }
                Err(e) => self
                    .rt
                    .set_status(now, format!("cannot recover: {e}"), true),
            },
            RecoverAnswer::Discard => {
                let _ = std::fs::remove_file(&path);
            }
        }
    }

    /// Frames the export dialog can write.
    pub(super) fn export_frames(&self) -> usize {
        match &self.rt.reference {
            Some(r) if self.rt.show_reference => r.motion.frame_count(),
            _ => self
                .rt
                .take
                .as_ref()
                .map_or(0, |t| t.motion.raw.frame_count()),
        }
    }

    /// What the export dialog writes: the reference clip when it is shown,
    /// else the synthesized take (and its loop region for a walk cycle);
    /// nothing while an edit's preview stands in for the take.
    pub fn export_source(&self) -> Option<ExportSource> {
        if let Some(r) = self
            .rt
            .reference
            .as_ref()
            .filter(|_| self.rt.show_reference)
        {
            return Some(ExportSource {
                raw: r.motion.clone(),
                cleaned: r.motion.clone(),
                contacts: None,
                camera: self.camera.clone(),
                loop_region: None,
                character: None,
                model_take: None,
            });
        }
        if self.rt.synth_preview.is_some() {
            return None;
        }
        // On a character: the motions shown, already retargeted.
        let character = self.rt.character.clone();
        self.rt.take.as_ref().map(|t| {
            let on_character = !Arc::ptr_eq(&t.shown_cleaned, &t.motion.cleaned);
            ExportSource {
                raw: t.shown_raw.clone(),
                cleaned: t.shown_cleaned.clone(),
                contacts: Some(t.motion.contacts.clone()),
                camera: self.camera.clone(),
                loop_region: self.rt.looping.region,
                character: character.filter(|_| on_character),
                model_take: on_character.then(|| (t.motion.raw.clone(), t.motion.cleaned.clone())),
            }
        })
    }

    pub(super) fn poll_worker(&mut self) {
        let Some(worker) = &self.rt.worker else {
            return;
        };
        for reply in synth_worker::drain(worker) {
            match reply {
                Reply::Ready(info) => {
                    self.rt.model = Some(info);
                    self.rt.model_error = None;
                }
                Reply::LoadFailed(e) => self.rt.model_error = Some(e),
                Reply::Progress {
                    revision,
                    done,
                    total,
                } => {
                    if revision == self.rt.requested_revision {
                        self.rt.synth_progress = Some((done, total));
                    }
                }
                Reply::Preview {
                    revision,
                    take,
                    exact_until,
                } => {
                    if revision == self.rt.requested_revision {
                        self.rt.synth_preview = Some(exact_until);
                        self.show_take(take, true);
                    }
                }
                Reply::Done { revision, result } => {
                    if revision != self.rt.requested_revision {
                        continue;
                    }
                    self.rt.synth_progress = None;
                    self.rt.synth_preview = None;
                    match result {
                        Ok(m) => {
                            self.rt.synth_error = None;
                            self.show_take(m, false);
                        }
                        Err(e) => self.rt.synth_error = Some(e),
                    }
                }
                Reply::Live(frame) => self.live_frame(frame),
                Reply::LiveFailed(e) => {
                    let now = self.rt.last_time.unwrap_or(0.0);
                    self.rt
                        .set_status(now, format!("live synthesis stopped: {e}"), true);
                }
            }
        }
    }

    /// Shows a synthesized take (an edit's preview or the whole take) and
    /// records when it was shown for the request.
    fn show_take(&mut self, m: synth_worker::TakeMotion, preview: bool) {
        self.display_take(m);
        if let Some((asked, shown)) = self.rt.requested_at {
            self.rt.stats.take_shown(asked, preview, !shown);
            self.rt.requested_at = preview.then_some((asked, true));
        }
    }

    /// Shows a take: on the built-in body, or retargeted onto the
    /// character (a failure says why and shows the built-in body).
    fn display_take(&mut self, m: synth_worker::TakeMotion) {
        self.rt.content_counter += 1;
        let on_character = self.rt.character.as_ref().map(|c| {
            let moved = c
                .retarget(&m.raw, &m.contacts)
                .and_then(|raw| Ok((raw, c.retarget(&m.cleaned, &m.contacts)?)));
            (c.clone(), moved)
        });
        let view = match on_character {
            Some((c, Ok((raw, cleaned)))) => TakeView {
                scene_raw: Arc::new(Scene::on_character(&raw, Some(&m.contacts), &c.look)),
                scene_cleaned: Arc::new(Scene::on_character(&cleaned, Some(&m.contacts), &c.look)),
                shown_raw: Arc::new(raw),
                shown_cleaned: Arc::new(cleaned),
                motion: m,
                content_id: self.rt.content_counter,
            },
            other => {
                if let Some((c, Err(e))) = other {
                    let now = self.rt.last_time.unwrap_or(0.0);
                    self.rt.set_status(
                        now,
                        format!("cannot show the take on {}: {e:#}", c.name()),
                        true,
                    );
                }
                TakeView {
                    scene_raw: Arc::new(Scene::new(&m.raw, Some(&m.contacts))),
                    scene_cleaned: Arc::new(Scene::new(&m.cleaned, Some(&m.contacts))),
                    shown_raw: m.raw.clone(),
                    shown_cleaned: m.cleaned.clone(),
                    motion: m,
                    content_id: self.rt.content_counter,
                }
            }
        };
        self.rt.take = Some(view);
    }

    /// Character > Built-in (None) or a character file: loads it, then
    /// shows the take on it. A file that cannot be read keeps the current
    /// character and says why.
    fn set_character(&mut self, choice: Option<CharacterChoice>, now: f64) {
        match choice {
            None => {
                self.rt.character = None;
                self.character = None;
                self.rt
                    .set_status(now, "character: the built-in body", false);
            }
            Some(c) => match LoadedCharacter::load(&c) {
                Ok(loaded) => {
                    let text = format!(
                        "character: {} ({} joints)",
                        loaded.name(),
                        loaded.character.skeleton().len()
                    );
                    self.rt.character = Some(Arc::new(loaded));
                    self.character = Some(c);
                    self.rt.set_status(now, text, false);
                }
                Err(e) => {
                    self.rt
                        .set_status(now, format!("cannot open the character: {e:#}"), true);
                    return;
                }
            },
        }
        // The take (and the loop preview) again, on the new body.
        self.rt.looping.preview = None;
        if let Some(t) = self.rt.take.take() {
            self.display_take(t.motion);
        }
    }

    /// Keeps the loop region and its preview in step with the take.
    pub(super) fn refresh_loop(&mut self) {
        let rt = &mut self.rt;
        let take = rt.take.as_ref().filter(|_| rt.recording.is_none());
        let character = rt.character.as_deref();
        rt.looping
            .refresh(take.map(|t| (t.content_id, &t.motion)), character);
    }

    /// Asks for the whole take when it changed (and no drag is going on),
    /// or always when `force`.
    pub(super) fn maybe_resynthesize(&mut self, force: bool) {
        let rt = &mut self.rt;
        let Some(worker) = &rt.worker else {
            return;
        };
        if rt.model.is_none() || rt.recording.is_some() || rt.doc.in_group() {
            return;
        }
        let rev = rt.doc.revision();
        let changed = rev != rt.requested_revision;
        let first = rt.take.is_none() && rt.requested_revision == 0;
        if force || (changed && (self.auto_resynthesize || first)) {
            rt.requested_revision = rev;
            rt.requested_at = Some((std::time::Instant::now(), false));
            rt.synth_progress = Some((0, rt.doc.session().frame_count()));
            rt.synth_error = None;
            worker.synthesize(rev, rt.doc.session().clone());
        }
    }

    pub(super) fn after_new_take(&mut self) {
        self.rt.selection = None;
        self.rt.playback.seek(0.0, 0.0);
        self.rt.playback.playing = false;
        self.rt.timeline.fit_pending = true;
        self.rt.show_reference = false;
        self.rt.looping.new_take();
    }

    fn new_session(&mut self, now: f64) {
        let fps = self
            .rt
            .model
            .as_ref()
            .map_or(fingerwalk_core::session::DEFAULT_FPS, |m| m.fps);
        match Session::new(fps, NEW_TAKE_SECS) {
            Ok(s) => {
                self.rt.doc = Document::new(s, None);
                self.rt.take = None;
                self.after_new_take();
                self.rt.set_status(now, "new take", false);
            }
            Err(e) => self
                .rt
                .set_status(now, format!("cannot make a new take: {e}"), true),
        }
    }

    fn open(&mut self, path: &Path, now: f64) {
        match files::open_path(path) {
            Ok(Opened::Session(s)) => {
                self.rt.doc = Document::new(s, Some(path.to_path_buf()));
                self.rt.take = None;
                self.after_new_take();
                files::push_recent(&mut self.recent_files, path);
                self.rt
                    .set_status(now, format!("opened {}", path.display()), false);
            }
            Ok(Opened::Reference(m)) => {
                self.rt.content_counter += 1;
                let scene = Arc::new(Scene::new(&m, None));
                self.rt.reference = Some(ReferenceClip {
                    path: path.to_path_buf(),
                    motion: Arc::new(m),
                    scene,
                    content_id: self.rt.content_counter + 2_000_000,
                });
                self.rt.show_reference = true;
                self.rt.playback.seek(0.0, 0.0);
                self.rt.set_status(
                    now,
                    format!(
                        "opened {} as a reference clip; \"Session from clip\" makes it a session",
                        path.display()
                    ),
                    false,
                );
            }
            Err(e) => self.rt.set_status(now, format!("{e:#}"), true),
        }
    }

    pub(super) fn save_to(&mut self, path: &Path, now: f64) {
        if files::is_shipped_sample(path) {
            let message = format!(
                "cannot save: {} is a shipped sample; choose another name",
                path.display()
            );
            self.rt.set_status(now, message, true);
            return;
        }
        match self.rt.doc.session().save(path) {
            Ok(()) => {
                self.rt.doc.mark_saved(Some(path.to_path_buf()));
                files::push_recent(&mut self.recent_files, path);
                self.rt
                    .set_status(now, format!("saved {}", path.display()), false);
                if let Some(r) = &self.rt.recovery_path {
                    let _ = std::fs::remove_file(r);
                }
            }
            Err(e) => self.rt.set_status(now, format!("cannot save: {e}"), true),
        }
    }

    fn session_from_reference(&mut self, now: f64) {
        let Some(r) = &self.rt.reference else {
            return;
        };
        let result = features::compute(&r.motion)
            .and_then(|f| session_from_motion(&r.motion, &f))
            .map_err(|e| format!("{}: {e}", r.path.display()));
        match result {
            Ok(s) => {
                self.rt.doc.replace_session(s);
                // A new document: saving asks where.
                self.rt.doc.path = None;
                self.after_new_take();
                self.rt.set_status(
                    now,
                    "made a session from the clip (Ctrl+Z undoes it)",
                    false,
                );
            }
            Err(e) => self.rt.set_status(now, e, true),
        }
    }

    pub(super) fn autosave(&mut self, now: f64) {
        let rt = &mut self.rt;
        let Some(path) = &rt.recovery_path else {
            return;
        };
        if now - rt.last_autosave < AUTOSAVE_SECS {
            return;
        }
        rt.last_autosave = now;
        if !rt.doc.is_dirty() || rt.doc.revision() == rt.autosaved_revision || rt.doc.in_group() {
            return;
        }
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let path: PathBuf = path.clone();
        match rt.doc.session().save(&path) {
            Ok(()) => rt.autosaved_revision = rt.doc.revision(),
            Err(e) => rt.set_status(now, format!("autosave failed: {e}"), true),
        }
    }
}
