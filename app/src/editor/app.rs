//! The editor application: its state (preferences kept between runs by
//! eframe storage, as in eframe_template, plus the transient runtime), the
//! panel layout, and [`EditorApp::apply`], the one place where commands
//! from the panels change anything.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use egui::{Key, Modifiers};
use fingerwalk_core::features;
use fingerwalk_core::mocap_session::session_from_motion;
use fingerwalk_core::session::{Edit, Foot, KNOWN_STYLES, Session};
use fingerwalk_core::{Motion, Quat, Vec3};
use fingerwalk_exporters::render::{Footprint, Scene};

use super::commands::{Command, Selection};
use super::document::Document;
use super::export_dialog::{ExportDialog, ExportSettings, ExportSource, export_dialog_ui};
use super::files::{self, DialogOutcome, DialogPurpose, FileDialog, Opened};
use super::inspector::inspector_ui;
use super::pad::{PadPanel, PadView, pad_ui};
use super::playback::Playback;
use super::stats::FrameStats;
use super::synth_worker::{
    self, LiveFrame, ModelInfo, ModelSource, Reply, SynthWorker, TakeMotion,
};
use super::timeline::{RecordingView, TimelineInput, TimelineState, timeline_ui};
use super::timeline_map::TimelineView;
use super::viewport::{CameraSettings, ViewContent, Viewport, viewport_ui};
use fingerwalk_core::session::recorder::{PadEvent, Recorder, RecorderConfig};

/// Ground metres per pad metre for new recordings and for drawing
/// contacts on the pad (a 2 cm finger step is a 20 cm foot step).
pub const PAD_TO_GROUND_SCALE: f32 = 10.0;
/// Length of a new, empty take.
const NEW_TAKE_SECS: f32 = 10.0;
/// Autosave interval while there are unsaved changes.
const AUTOSAVE_SECS: f64 = 5.0;
/// Live root path points kept for the viewport while recording.
const MAX_LIVE_PATH: usize = 4000;

/// How the editor starts.
#[derive(Default)]
pub struct Launch {
    pub session: Option<Session>,
    pub session_path: Option<PathBuf>,
    pub model: ModelSource,
    /// Where autosave writes; None turns autosave and recovery off.
    pub recovery_path: Option<PathBuf>,
    /// Log frame times to stderr every few seconds.
    pub stats: bool,
    /// Replay a recording, save a screenshot there and quit (smoke test).
    pub smoke_screenshot: Option<PathBuf>,
}

/// The synthesized take and its two scenes.
pub struct TakeView {
    pub motion: TakeMotion,
    scene_raw: Arc<Scene>,
    scene_cleaned: Arc<Scene>,
    content_id: u64,
}

/// The live character while recording.
struct LiveView {
    skeleton: fingerwalk_core::Skeleton,
    rig: fingerwalk_core::rig::Rig,
    fps: f32,
    scene: Scene,
    /// The scene as last sent to the viewport.
    shown_scene: Arc<Scene>,
    motion: Arc<Motion>,
    path: std::collections::VecDeque<Vec3>,
    was_down: [bool; 2],
    content_id: u64,
}

struct ActiveRecording {
    /// Its config's origin is the UI clock when recording started.
    recorder: Recorder,
    live: Option<LiveView>,
}

struct ReferenceClip {
    path: PathBuf,
    motion: Arc<Motion>,
    scene: Arc<Scene>,
    content_id: u64,
}

/// An action waiting for the answer to "discard unsaved changes?".
#[derive(Clone, Debug, PartialEq)]
enum Pending {
    New,
    Open(PathBuf),
    Quit,
}

/// Everything that is not kept between runs.
pub struct Runtime {
    pub doc: Document,
    pub playback: Playback,
    pub selection: Option<Selection>,
    pub timeline: TimelineState,
    pub pad: PadPanel,
    pub viewport: Viewport,
    pub export: ExportDialog,
    worker: Option<SynthWorker>,
    pub model: Option<ModelInfo>,
    pub model_error: Option<String>,
    pub take: Option<TakeView>,
    pub synth_progress: Option<(usize, usize)>,
    pub synth_error: Option<String>,
    requested_revision: u64,
    recording: Option<ActiveRecording>,
    /// Interprets pad input when not recording, for the trails.
    practice: Option<Recorder>,
    reference: Option<ReferenceClip>,
    show_reference: bool,
    file_dialog: Option<FileDialog>,
    pending: Option<Pending>,
    recover_offer: Option<PathBuf>,
    /// The last message for the status bar: (text, is_error).
    pub status: Option<(String, bool)>,
    last_time: Option<f64>,
    recovery_path: Option<PathBuf>,
    last_autosave: f64,
    autosaved_revision: u64,
    allow_close: bool,
    content_counter: u64,
    /// Commands queued by code outside the panels (the smoke replay).
    pub queued: Vec<Command>,
    pub stats: FrameStats,
    log_stats: bool,
    pub(super) smoke: Option<super::smoke::SmokeRun>,
    live_step_ms: Vec<f32>,
}

impl Default for Runtime {
    fn default() -> Self {
        let session = Session::new(fingerwalk_core::session::DEFAULT_FPS, NEW_TAKE_SECS)
            .unwrap_or_else(|_| unreachable_session());
        Self {
            doc: Document::new(session, None),
            playback: Playback::default(),
            selection: None,
            timeline: TimelineState::fitting(),
            pad: PadPanel::default(),
            viewport: Viewport::default(),
            export: ExportDialog::default(),
            worker: None,
            model: None,
            model_error: None,
            take: None,
            synth_progress: None,
            synth_error: None,
            requested_revision: 0,
            recording: None,
            practice: None,
            reference: None,
            show_reference: false,
            file_dialog: None,
            pending: None,
            recover_offer: None,
            status: None,
            last_time: None,
            recovery_path: None,
            last_autosave: 0.0,
            autosaved_revision: 0,
            allow_close: false,
            content_counter: 0,
            queued: Vec::new(),
            stats: FrameStats::default(),
            log_stats: false,
            smoke: None,
            live_step_ms: Vec::new(),
        }
    }
}

/// `Session::new(30, 10)` cannot fail; this keeps the code panic-free if
/// the limits ever change.
fn unreachable_session() -> Session {
    fingerwalk_core::generator::generate(&fingerwalk_core::generator::GeneratorParams::walk())
}

/// The editor. Fields outside `rt` are preferences, saved by eframe.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct EditorApp {
    /// Sessions opened or saved, most recent first.
    pub recent_files: Vec<PathBuf>,
    pub camera: CameraSettings,
    /// Show (and export by default) the raw network output instead of the
    /// foot-locked motion.
    pub show_raw: bool,
    /// Re-synthesize when an edit ends.
    pub auto_resynthesize: bool,
    /// One button or pen: presses alternate left and right foot.
    pub alternate_feet: bool,
    pub export_settings: ExportSettings,
    pub timeline_view: TimelineView,
    #[serde(skip)]
    pub rt: Runtime,
}

impl Default for EditorApp {
    fn default() -> Self {
        Self {
            recent_files: Vec::new(),
            camera: CameraSettings::default(),
            show_raw: false,
            auto_resynthesize: true,
            alternate_feet: false,
            export_settings: ExportSettings::default(),
            timeline_view: TimelineView::default(),
            rt: Runtime::default(),
        }
    }
}

impl EditorApp {
    /// The app in an eframe window: preferences restored from storage.
    pub fn new(cc: &eframe::CreationContext<'_>, launch: Launch) -> Self {
        let prefs: Self = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        prefs.start(launch, Some(cc.egui_ctx.clone()))
    }

    /// The app without a window (tests): default preferences, no storage.
    pub fn headless(launch: Launch) -> Self {
        Self::default().start(launch, None)
    }

    fn start(mut self, launch: Launch, ctx: Option<egui::Context>) -> Self {
        let session = launch
            .session
            .unwrap_or_else(|| self.rt.doc.session().clone());
        self.rt.doc = Document::new(session, launch.session_path.clone());
        self.rt.timeline.view = self.timeline_view;
        self.rt.timeline.fit_pending = true;
        self.rt.worker = Some(SynthWorker::spawn(launch.model, ctx));
        self.rt.log_stats = launch.stats;
        self.rt.recovery_path = launch.recovery_path;
        if let Some(p) = &self.rt.recovery_path
            && p.exists()
        {
            self.rt.recover_offer = Some(p.clone());
        }
        if let Some(p) = &launch.session_path {
            files::push_recent(&mut self.recent_files, p);
        }
        self.rt.smoke = launch.smoke_screenshot.map(super::smoke::SmokeRun::new);
        if self.rt.smoke.is_some() {
            // A smoke run never asks questions.
            self.rt.recover_offer = None;
            self.rt.recovery_path = None;
        }
        self
    }

    /// The next close request closes without asking about unsaved changes.
    pub fn allow_close_without_prompt(&mut self) {
        self.rt.allow_close = true;
    }

    pub fn session(&self) -> &Session {
        self.rt.doc.session()
    }

    /// Live frames synthesized during the current (or last) recording.
    pub fn live_frames_received(&self) -> usize {
        self.rt.live_step_ms.len()
    }

    pub fn is_recording(&self) -> bool {
        self.rt.recording.is_some()
    }

    /// True when the synthesized motion matches the current session.
    pub fn synthesis_is_current(&self) -> bool {
        self.rt
            .take
            .as_ref()
            .is_some_and(|t| t.motion.revision == self.rt.doc.revision())
    }

    /// The whole editor, drawn into `ui` (the eframe window's root, or a
    /// kittest harness).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let now = ui.input(|i| i.time);
        let dt = self
            .rt
            .last_time
            .map_or(0.0, |t| (now - t).clamp(0.0, 0.25)) as f32;
        self.rt.last_time = Some(now);
        self.poll_worker();
        self.rt.export.poll();

        let mut cmds = std::mem::take(&mut self.rt.queued);
        for f in ctx.input(|i| i.raw.dropped_files.clone()) {
            let p = f.path();
            if !p.as_os_str().is_empty() {
                cmds.push(Command::Open(p.to_path_buf()));
            }
        }
        self.shortcuts(&ctx, &mut cmds);

        egui::Panel::top("menu").show(ui, |ui| {
            egui::MenuBar::new().ui(ui, |ui| self.menu_ui(ui, &mut cmds));
            self.toolbar_ui(ui, &mut cmds);
        });
        egui::Panel::bottom("status").show(ui, |ui| self.status_ui(ui));
        egui::Panel::bottom("timeline")
            .resizable(false)
            .show(ui, |ui| {
                let recording = self.rt.recording.as_ref().map(|r| {
                    let rec = &r.recorder;
                    let t = rec.take_time(now);
                    RecordingView {
                        elapsed_secs: t,
                        contacts: Foot::BOTH.map(|f| {
                            let mut v: Vec<(f32, f32)> = rec
                                .closed_contacts(f)
                                .iter()
                                .map(|c| (c.start_secs, c.end_secs))
                                .collect();
                            if let Some(s) = rec.open_since(f) {
                                v.push((s, t.max(s)));
                            }
                            v
                        }),
                    }
                });
                let styles: Vec<String> = self.rt.model.as_ref().map_or_else(
                    || KNOWN_STYLES.iter().map(|s| (*s).to_owned()).collect(),
                    |m| m.styles.clone(),
                );
                let input = TimelineInput {
                    session: self.rt.doc.session(),
                    playhead_secs: self.rt.playback.time_secs,
                    selection: self.rt.selection,
                    styles: &styles,
                    recording,
                };
                cmds.extend(timeline_ui(ui, &mut self.rt.timeline, &input));
            });
        egui::Panel::left("pad")
            .default_size(300.0)
            .resizable(true)
            .show(ui, |ui| self.pad_panel_ui(ui, now, &mut cmds));
        egui::Panel::right("inspector")
            .default_size(250.0)
            .resizable(true)
            .show(ui, |ui| {
                cmds.extend(inspector_ui(ui, self.rt.doc.session(), self.rt.selection));
            });
        egui::CentralPanel::default().show(ui, |ui| self.viewport_panel_ui(ui));

        self.dialogs_ui(&ctx, &mut cmds);
        for c in cmds {
            self.apply(&ctx, c);
        }
        self.tick_recording(now);
        let duration = self.playback_duration();
        self.rt.playback.update(dt, duration);
        self.maybe_resynthesize(false);
        self.autosave(now);
        if self.rt.playback.playing
            || self.rt.recording.is_some()
            || self.rt.synth_progress.is_some()
            || self.rt.export.is_running()
            || self.rt.model.is_none()
            || self.rt.smoke.is_some()
        {
            ctx.request_repaint();
        }
    }

    /// Applies one command: the only place that changes the session, the
    /// selection or the playhead.
    pub fn apply(&mut self, ctx: &egui::Context, cmd: Command) {
        let rt = &mut self.rt;
        let recording = rt.recording.is_some();
        match cmd {
            Command::Edit(edit) => {
                if recording {
                    return;
                }
                if let Err(e) = rt.doc.apply(edit) {
                    // Refusals during a drag are the drag hitting a limit.
                    if !rt.doc.in_group() {
                        rt.status = Some((format!("edit refused: {e}"), true));
                    }
                }
            }
            Command::BeginDrag => rt.doc.begin_group(),
            Command::EndDrag => rt.doc.end_group(),
            Command::Undo => {
                if !recording && !rt.doc.undo() {
                    rt.status = Some(("nothing to undo".into(), false));
                }
            }
            Command::Redo => {
                if !recording && !rt.doc.redo() {
                    rt.status = Some(("nothing to redo".into(), false));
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
            Command::Resynthesize => self.maybe_resynthesize(true),
            Command::NewSession => {
                if rt.doc.is_dirty() {
                    rt.pending = Some(Pending::New);
                } else {
                    self.new_session();
                }
            }
            Command::Open(path) => {
                let is_bvh = fingerwalk_core::FileKind::Bvh.matches(&path);
                if rt.doc.is_dirty() && !is_bvh {
                    rt.pending = Some(Pending::Open(path));
                } else {
                    self.open(&path);
                }
            }
            Command::Save => match rt.doc.path.clone() {
                Some(p) => self.save_to(&p),
                None => {
                    rt.file_dialog = Some(FileDialog::new(DialogPurpose::SaveAs, None));
                }
            },
            Command::SaveAs(p) => self.save_to(&p),
            Command::SessionFromReference => self.session_from_reference(),
            Command::Quit => {
                if rt.doc.is_dirty() {
                    rt.pending = Some(Pending::Quit);
                } else {
                    rt.allow_close = true;
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
        }
    }

    fn playback_duration(&self) -> f32 {
        match &self.rt.reference {
            Some(r) if self.rt.show_reference => r.motion.duration_secs(),
            _ => self.rt.doc.session().duration_secs(),
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context, cmds: &mut Vec<Command>) {
        let text_focus = ctx.text_edit_focused();
        let recording = self.rt.recording.is_some();
        ctx.input_mut(|i| {
            if i.consume_key(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z)
                || i.consume_key(Modifiers::COMMAND, Key::Y)
            {
                cmds.push(Command::Redo);
            }
            if i.consume_key(Modifiers::COMMAND, Key::Z) {
                cmds.push(Command::Undo);
            }
            if i.consume_key(Modifiers::COMMAND, Key::S) {
                cmds.push(Command::Save);
            }
            if i.consume_key(Modifiers::COMMAND, Key::N) {
                cmds.push(Command::NewSession);
            }
            if text_focus {
                return;
            }
            if i.consume_key(Modifiers::NONE, Key::Space) {
                cmds.push(Command::TogglePlay);
            }
            if !recording {
                if i.consume_key(Modifiers::NONE, Key::Delete)
                    || i.consume_key(Modifiers::NONE, Key::Backspace)
                {
                    cmds.push(Command::DeleteSelection);
                }
                if i.consume_key(Modifiers::NONE, Key::ArrowLeft) {
                    cmds.push(Command::StepFrames(-1));
                }
                if i.consume_key(Modifiers::NONE, Key::ArrowRight) {
                    cmds.push(Command::StepFrames(1));
                }
            }
        });
        if ctx.input_mut(|i| i.consume_key(Modifiers::COMMAND, Key::O)) {
            self.rt.file_dialog = Some(FileDialog::new(
                DialogPurpose::Open,
                self.rt.doc.path.as_deref(),
            ));
        }
    }

    fn menu_ui(&mut self, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
        ui.menu_button("File", |ui| {
            if ui.button("New").clicked() {
                cmds.push(Command::NewSession);
            }
            if ui.button("Open...").clicked() {
                self.rt.file_dialog = Some(FileDialog::new(
                    DialogPurpose::Open,
                    self.rt.doc.path.as_deref(),
                ));
            }
            ui.menu_button("Open recent", |ui| {
                if self.recent_files.is_empty() {
                    ui.weak("(none)");
                }
                for p in &self.recent_files {
                    if ui.button(p.to_string_lossy()).clicked() {
                        cmds.push(Command::Open(p.clone()));
                    }
                }
            });
            if ui.button("Save").clicked() {
                cmds.push(Command::Save);
            }
            if ui.button("Save as...").clicked() {
                self.rt.file_dialog = Some(FileDialog::new(
                    DialogPurpose::SaveAs,
                    self.rt.doc.path.as_deref(),
                ));
            }
            ui.separator();
            if ui.button("Export...").clicked() {
                self.rt.export.open = true;
            }
            ui.separator();
            if ui.button("Quit").clicked() {
                cmds.push(Command::Quit);
            }
        });
        ui.menu_button("Edit", |ui| {
            if ui
                .add_enabled(self.rt.doc.can_undo(), egui::Button::new("Undo"))
                .clicked()
            {
                cmds.push(Command::Undo);
            }
            if ui
                .add_enabled(self.rt.doc.can_redo(), egui::Button::new("Redo"))
                .clicked()
            {
                cmds.push(Command::Redo);
            }
            if ui
                .add_enabled(
                    self.rt.selection.is_some(),
                    egui::Button::new("Delete selection"),
                )
                .clicked()
            {
                cmds.push(Command::DeleteSelection);
            }
        });
    }

    fn toolbar_ui(&mut self, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
        ui.horizontal(|ui| {
            let recording = self.rt.recording.is_some();
            let can_record = self.rt.model.is_some();
            if recording {
                if ui.button("Stop").clicked() {
                    cmds.push(Command::StopRecording);
                }
            } else if ui
                .add_enabled(can_record, egui::Button::new("Record"))
                .on_hover_text("Finger-walk on the pad; the take replaces the session (undoable)")
                .clicked()
            {
                cmds.push(Command::StartRecording);
            }
            ui.separator();
            let playing = self.rt.playback.playing;
            if ui
                .add_enabled(
                    !recording,
                    egui::Button::new(if playing { "Pause" } else { "Play" }),
                )
                .clicked()
            {
                cmds.push(Command::TogglePlay);
            }
            if ui
                .add_enabled(!recording, egui::Button::new("<"))
                .on_hover_text("Previous frame")
                .clicked()
            {
                cmds.push(Command::StepFrames(-1));
            }
            if ui
                .add_enabled(!recording, egui::Button::new(">"))
                .on_hover_text("Next frame")
                .clicked()
            {
                cmds.push(Command::StepFrames(1));
            }
            let mut looping = self.rt.playback.looping;
            if ui.checkbox(&mut looping, "Loop").changed() {
                cmds.push(Command::SetLooping(looping));
            }
            ui.separator();
            ui.selectable_value(&mut self.show_raw, false, "Cleaned");
            ui.selectable_value(&mut self.show_raw, true, "Raw");
            ui.checkbox(&mut self.auto_resynthesize, "Auto re-synthesize");
            if ui
                .add_enabled(
                    !recording && self.rt.model.is_some(),
                    egui::Button::new("Re-synthesize"),
                )
                .clicked()
            {
                cmds.push(Command::Resynthesize);
            }
            if let Some((done, total)) = self.rt.synth_progress {
                ui.add(
                    egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                        .desired_width(120.0)
                        .text(format!("synthesis {done}/{total}")),
                );
            }
            ui.separator();
            if ui.button("Export...").clicked() {
                self.rt.export.open = true;
            }
            if self.rt.reference.is_some() {
                ui.separator();
                ui.checkbox(&mut self.rt.show_reference, "Show reference clip");
                if ui.button("Session from clip").clicked() {
                    cmds.push(Command::SessionFromReference);
                }
            }
        });
    }

    fn status_ui(&self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let name = self.rt.doc.path.as_ref().map_or_else(
                || "(new take)".to_owned(),
                |p| p.to_string_lossy().into_owned(),
            );
            ui.label(format!(
                "{name}{}",
                if self.rt.doc.is_dirty() { " *" } else { "" }
            ));
            ui.separator();
            match (&self.rt.model, &self.rt.model_error) {
                (_, Some(e)) => {
                    ui.colored_label(egui::Color32::RED, format!("model: {e}"));
                }
                (None, None) => {
                    ui.spinner();
                    ui.label("loading the model…");
                }
                (Some(m), None) => {
                    ui.weak(format!("model: {} joints, {} fps", m.skeleton.len(), m.fps));
                }
            }
            if let Some(e) = &self.rt.synth_error {
                ui.separator();
                ui.colored_label(
                    egui::Color32::from_rgb(240, 90, 80),
                    format!("synthesis: {e}"),
                );
            } else if let Some(t) = &self.rt.take {
                ui.separator();
                let stale = if self.synthesis_is_current() {
                    ""
                } else {
                    " (out of date)"
                };
                ui.weak(format!(
                    "synthesized {} frames in {:.2} s{stale}",
                    t.motion.raw.frame_count(),
                    t.motion.elapsed.as_secs_f32()
                ));
            }
            if let Some((m, is_err)) = &self.rt.status {
                ui.separator();
                if *is_err {
                    ui.colored_label(egui::Color32::from_rgb(240, 90, 80), m);
                } else {
                    ui.label(m);
                }
            }
            if let Some(ms) = self.rt.stats.mean_ms() {
                ui.separator();
                ui.weak(format!("frame {ms:.1} ms"));
            }
        });
    }

    fn pad_panel_ui(&mut self, ui: &mut egui::Ui, now: f64, cmds: &mut Vec<Command>) {
        ui.heading("Pad");
        ui.checkbox(
            &mut self.alternate_feet,
            "Alternate feet (one button / pen)",
        );
        let session = self.rt.doc.session();
        let (feet, yaw) = match (&self.rt.recording, &self.rt.practice) {
            (Some(r), _) => (r.recorder.feet_down(), r.recorder.yaw_rad()),
            (None, Some(p)) => (p.feet_down(), p.yaw_rad()),
            (None, None) => ([None, None], 0.0),
        };
        let selected = match self.rt.selection {
            Some(Selection::Contact(id)) => session.contact(id),
            _ => None,
        };
        let view = PadView {
            feet_down_ground_m: feet,
            pad_to_ground_scale: PAD_TO_GROUND_SCALE,
            recording: self.rt.recording.is_some(),
            yaw_rad: yaw,
            alternate_feet: self.alternate_feet,
            selected,
            now,
        };
        let out = pad_ui(ui, &mut self.rt.pad, &view);
        cmds.extend(out.commands);
        self.feed_pad(now, &out.events, out.steer_rad);
        ui.weak(
            "Touch: two fingers are the feet, a finger in the strip steers. \
             Mouse: left button = left foot, right button = right foot; A/D, arrows or the wheel steer.",
        );
    }

    /// Gives pad events to the recorder, or to the practice recorder that
    /// draws the trails when not recording.
    fn feed_pad(&mut self, now: f64, events: &[PadEvent], steer_rad: f32) {
        let recorder = if let Some(r) = &mut self.rt.recording {
            &mut r.recorder
        } else {
            // The practice recorder restarts when idle, so it never grows.
            let idle = self.rt.practice.as_ref().is_some_and(|p| {
                p.feet_down() == [None, None] && now - p.config().origin_secs > 30.0
            });
            let has_input = !events.is_empty() || steer_rad != 0.0;
            if idle || (self.rt.practice.is_none() && has_input) {
                self.rt.practice = Some(Recorder::new(self.recorder_config(now)));
            }
            match &mut self.rt.practice {
                Some(p) => p,
                None => return,
            }
        };
        for e in events {
            recorder.handle(e);
        }
        if steer_rad != 0.0 {
            recorder.steer(now, steer_rad);
        }
    }

    /// The settings of a recording that starts at `now` (the UI clock).
    fn recorder_config(&self, now: f64) -> RecorderConfig {
        let session = self.rt.doc.session();
        let fps = self.rt.model.as_ref().map_or(session.fps(), |m| m.fps);
        let style = session
            .style()
            .filter(|s| {
                self.rt
                    .model
                    .as_ref()
                    .is_none_or(|m| m.styles.iter().any(|x| x == s))
            })
            .map(str::to_owned);
        RecorderConfig {
            fps,
            pad_to_ground_scale: PAD_TO_GROUND_SCALE,
            style,
            start_yaw_rad: 0.0,
            name: String::new(),
            origin_secs: now,
        }
    }

    fn viewport_panel_ui(&mut self, ui: &mut egui::Ui) {
        let interacting = self.rt.playback.playing
            || self.rt.recording.is_some()
            || self.rt.doc.in_group()
            || ui.input(|i| i.pointer.any_down());
        let rt = &mut self.rt;
        let content = if let Some(live) = rt.recording.as_ref().and_then(|r| r.live.as_ref()) {
            Some(ViewContent {
                id: live.content_id,
                scene: &live.shown_scene,
                motion: &live.motion,
                frame: 0,
            })
        } else if let Some(r) = rt.reference.as_ref().filter(|_| rt.show_reference) {
            Some(ViewContent {
                id: r.content_id,
                scene: &r.scene,
                motion: &r.motion,
                frame: frame_of(&rt.playback, &r.motion),
            })
        } else {
            rt.take.as_ref().map(|t| {
                let (scene, motion, id) = if self.show_raw {
                    (&t.scene_raw, &t.motion.raw, t.content_id * 2)
                } else {
                    (&t.scene_cleaned, &t.motion.cleaned, t.content_id * 2 + 1)
                };
                ViewContent {
                    id,
                    scene,
                    motion,
                    frame: frame_of(&rt.playback, motion),
                }
            })
        };
        viewport_ui(ui, &mut rt.viewport, &mut self.camera, content, interacting);
    }

    fn dialogs_ui(&mut self, ctx: &egui::Context, cmds: &mut Vec<Command>) {
        if let Some(dlg) = &mut self.rt.file_dialog {
            match files::file_dialog_ui(ctx, dlg) {
                DialogOutcome::Open => {}
                DialogOutcome::Cancelled => self.rt.file_dialog = None,
                DialogOutcome::Chosen(p) => {
                    let purpose = dlg.purpose;
                    self.rt.file_dialog = None;
                    cmds.push(match purpose {
                        DialogPurpose::Open => Command::Open(p),
                        DialogPurpose::SaveAs => Command::SaveAs(p),
                    });
                }
            }
        }
        if let Some(pending) = self.rt.pending.clone() {
            let what = match &pending {
                Pending::New => "start a new take".to_owned(),
                Pending::Open(p) => format!("open {}", p.display()),
                Pending::Quit => "quit".to_owned(),
            };
            let mut answer = None;
            egui::Modal::new(egui::Id::unique("unsaved-prompt")).show(ctx, |ui| {
                ui.heading("Unsaved changes");
                ui.label(format!(
                    "The take has changes that are not saved. Discard them and {what}?"
                ));
                ui.horizontal(|ui| {
                    if self.rt.doc.path.is_some() && ui.button("Save first").clicked() {
                        answer = Some(0);
                    }
                    if ui.button("Discard changes").clicked() {
                        answer = Some(1);
                    }
                    if ui.button("Cancel").clicked() {
                        answer = Some(2);
                    }
                });
            });
            if let Some(a) = answer {
                self.rt.pending = None;
                if a == 0
                    && let Some(p) = self.rt.doc.path.clone()
                {
                    self.save_to(&p);
                }
                if a == 0 || a == 1 {
                    match pending {
                        Pending::New => self.new_session(),
                        Pending::Open(p) => self.open(&p),
                        Pending::Quit => {
                            self.rt.allow_close = true;
                            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                        }
                    }
                }
            }
        }
        if let Some(path) = self.rt.recover_offer.clone() {
            let mut answer = None;
            egui::Modal::new(egui::Id::unique("recover-prompt")).show(ctx, |ui| {
                ui.heading("Recover the unsaved take?");
                ui.label(format!(
                    "fingerwalk did not close cleanly last time. An autosaved take was found at {}.",
                    path.display()
                ));
                ui.horizontal(|ui| {
                    if ui.button("Recover").clicked() {
                        answer = Some(true);
                    }
                    if ui.button("Discard").clicked() {
                        answer = Some(false);
                    }
                });
            });
            if let Some(recover) = answer {
                self.rt.recover_offer = None;
                if recover {
                    match Session::load(&path) {
                        Ok(s) => {
                            self.rt.doc = Document::new(s, None);
                            self.rt.doc.mark_dirty();
                            self.after_new_take();
                            self.rt.status = Some((
                                "recovered the autosaved take (not saved yet)".into(),
                                false,
                            ));
                        }
                        Err(e) => self.rt.status = Some((format!("cannot recover: {e}"), true)),
                    }
                } else {
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
        let frames = self.export_frames();
        let source = self.export_source();
        let take_fps = source.as_ref().map_or(30.0, |s| s.cleaned.fps());
        export_dialog_ui(
            ctx,
            &mut self.rt.export,
            &mut self.export_settings,
            source,
            frames,
            take_fps,
        );
    }

    fn export_frames(&self) -> usize {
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
    /// else the synthesized take.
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
            });
        }
        self.rt.take.as_ref().map(|t| ExportSource {
            raw: t.motion.raw.clone(),
            cleaned: t.motion.cleaned.clone(),
            contacts: Some(t.motion.contacts.clone()),
            camera: self.camera.clone(),
        })
    }

    fn poll_worker(&mut self) {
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
                Reply::Done { revision, result } => {
                    if revision != self.rt.requested_revision {
                        continue;
                    }
                    self.rt.synth_progress = None;
                    match result {
                        Ok(m) => {
                            self.rt.synth_error = None;
                            self.rt.content_counter += 1;
                            let scene_raw = Arc::new(Scene::new(&m.raw, Some(&m.contacts)));
                            let scene_cleaned = Arc::new(Scene::new(&m.cleaned, Some(&m.contacts)));
                            self.rt.take = Some(TakeView {
                                motion: m,
                                scene_raw,
                                scene_cleaned,
                                content_id: self.rt.content_counter,
                            });
                        }
                        Err(e) => self.rt.synth_error = Some(e),
                    }
                }
                Reply::Live(frame) => self.live_frame(frame),
                Reply::LiveFailed(e) => {
                    self.rt.status = Some((format!("live synthesis stopped: {e}"), true))
                }
            }
        }
    }

    /// Asks for the whole take when it changed (and no drag is going on),
    /// or always when `force`.
    fn maybe_resynthesize(&mut self, force: bool) {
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
            rt.synth_progress = Some((0, rt.doc.session().frame_count()));
            rt.synth_error = None;
            worker.synthesize(rev, rt.doc.session().clone());
        }
    }

    fn start_recording(&mut self, ctx: &egui::Context) {
        let Some(model) = self.rt.model.clone() else {
            self.rt.status = Some(("the model is not loaded yet".into(), true));
            return;
        };
        if self.rt.recording.is_some() {
            return;
        }
        let now = ctx.input(|i| i.time);
        let config = self.recorder_config(now);
        let style = config
            .style
            .as_ref()
            .and_then(|s| model.styles.iter().position(|x| x == s))
            .map_or(0, |i| i + 1);
        let live = live_view(&model, self.rt.content_counter + 1_000_000);
        if let Some(w) = &self.rt.worker {
            w.live_start(style, config.start_yaw_rad);
        }
        self.rt.playback.playing = false;
        self.rt.practice = None;
        self.rt.live_step_ms.clear();
        self.rt.recording = Some(ActiveRecording {
            recorder: Recorder::new(config),
            live,
        });
        self.rt.status = Some((
            "recording: walk with two fingers (or the mouse buttons) on the pad".into(),
            false,
        ));
    }

    fn stop_recording(&mut self, ctx: &egui::Context) {
        let Some(rec) = self.rt.recording.take() else {
            return;
        };
        if let Some(w) = &self.rt.worker {
            w.live_stop();
        }
        let now = ctx.input(|i| i.time);
        let t = rec.recorder.take_time(now);
        let n = self.rt.live_step_ms.len();
        if n > 0 {
            let mean = self.rt.live_step_ms.iter().sum::<f32>() / n as f32;
            let max = self.rt.live_step_ms.iter().copied().fold(0.0, f32::max);
            self.rt.stats.live_step_ms = Some((mean, max));
            if self.rt.log_stats {
                eprintln!(
                    "editor stats: live synthesis {n} frames, step mean {mean:.2} ms, max {max:.2} ms"
                );
            }
        }
        let mut take_no = 1;
        while self.recent_take_name_taken(take_no) {
            take_no += 1;
        }
        match rec.recorder.finish(now) {
            Ok(mut session) => {
                session.metadata_mut().name = format!("take-{take_no}");
                let contacts =
                    session.contacts(Foot::Left).len() + session.contacts(Foot::Right).len();
                self.rt.doc.replace_session(session);
                self.after_new_take();
                self.rt.status = Some((
                    format!(
                        "recorded {t:.1} s with {contacts} contacts (Ctrl+Z brings the previous take back)"
                    ),
                    false,
                ));
                self.maybe_resynthesize(true);
            }
            Err(e) => self.rt.status = Some((format!("the take could not be kept: {e}"), true)),
        }
    }

    fn recent_take_name_taken(&self, n: usize) -> bool {
        self.rt.doc.session().metadata().name == format!("take-{n}")
    }

    fn tick_recording(&mut self, now: f64) {
        let Some(rec) = &mut self.rt.recording else {
            return;
        };
        let frames = rec.recorder.advance(now);
        if let Some(w) = &self.rt.worker {
            for (input, target) in frames {
                w.live_step(input, target);
            }
        }
    }

    fn live_frame(&mut self, frame: LiveFrame) {
        self.rt
            .live_step_ms
            .push(frame.step_time.as_secs_f32() * 1000.0);
        let Some(rec) = &mut self.rt.recording else {
            return;
        };
        let feet = rec.recorder.feet_down();
        let Some(live) = &mut rec.live else {
            return;
        };
        let Ok(motion) = Motion::new(
            "live",
            live.fps,
            live.skeleton.clone(),
            frame.translations,
            frame.rotations,
        ) else {
            return;
        };
        live.motion = Arc::new(motion);
        live.path.push_front(frame.origin);
        live.path.truncate(MAX_LIVE_PATH);
        live.scene.path = live.path.iter().copied().collect();
        // A footprint where each foot lands.
        let mut world = Vec::new();
        live.motion.world_transforms(0, &mut world);
        for (k, foot) in feet.iter().enumerate() {
            let down = foot.is_some();
            if down
                && !live.was_down[k]
                && let Some(a) = world.get(live.rig.ankles[k])
            {
                live.scene.footprints.push(Footprint {
                    position: Vec3::new(a.translation.x, 0.0, a.translation.z),
                    yaw: frame.yaw,
                    foot: k,
                });
            }
            live.was_down[k] = down;
        }
        live.shown_scene = Arc::new(live.scene.clone());
        live.content_id += 1;
    }

    fn after_new_take(&mut self) {
        self.rt.selection = None;
        self.rt.playback.seek(0.0, 0.0);
        self.rt.playback.playing = false;
        self.rt.timeline.fit_pending = true;
        self.rt.show_reference = false;
    }

    fn new_session(&mut self) {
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
                self.rt.status = Some(("new take".into(), false));
            }
            Err(e) => self.rt.status = Some((format!("cannot make a new take: {e}"), true)),
        }
    }

    fn open(&mut self, path: &Path) {
        match files::open_path(path) {
            Ok(Opened::Session(s)) => {
                self.rt.doc = Document::new(s, Some(path.to_path_buf()));
                self.rt.take = None;
                self.after_new_take();
                files::push_recent(&mut self.recent_files, path);
                self.rt.status = Some((format!("opened {}", path.display()), false));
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
                self.rt.status = Some((
                    format!(
                        "opened {} as a reference clip; \"Session from clip\" makes it a session",
                        path.display()
                    ),
                    false,
                ));
            }
            Err(e) => self.rt.status = Some((format!("{e:#}"), true)),
        }
    }

    fn save_to(&mut self, path: &Path) {
        match self.rt.doc.session().save(path) {
            Ok(()) => {
                self.rt.doc.mark_saved(Some(path.to_path_buf()));
                files::push_recent(&mut self.recent_files, path);
                self.rt.status = Some((format!("saved {}", path.display()), false));
                if let Some(r) = &self.rt.recovery_path {
                    let _ = std::fs::remove_file(r);
                }
            }
            Err(e) => self.rt.status = Some((format!("cannot save: {e}"), true)),
        }
    }

    fn session_from_reference(&mut self) {
        let Some(r) = &self.rt.reference else {
            return;
        };
        let result = features::compute(&r.motion)
            .and_then(|f| session_from_motion(&r.motion, &f))
            .map_err(|e| format!("{}: {e}", r.path.display()));
        match result {
            Ok(s) => {
                self.rt.doc.replace_session(s);
                self.after_new_take();
                self.rt.status = Some((
                    "made a session from the clip (Ctrl+Z undoes it)".into(),
                    false,
                ));
            }
            Err(e) => self.rt.status = Some((e, true)),
        }
    }

    fn autosave(&mut self, now: f64) {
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
        match rt.doc.session().save(path) {
            Ok(()) => rt.autosaved_revision = rt.doc.revision(),
            Err(e) => rt.status = Some((format!("autosave failed: {e}"), true)),
        }
    }
}

fn frame_of(playback: &Playback, motion: &Motion) -> usize {
    playback
        .frame(motion.fps())
        .min(motion.frame_count().saturating_sub(1))
}

/// The scene and a standing pose for the live view.
fn live_view(model: &ModelInfo, content_id: u64) -> Option<LiveView> {
    let sk = model.skeleton.clone();
    let translations: Vec<Vec3> = sk.joints().iter().map(|j| j.offset).collect();
    let rotations = vec![Quat::IDENTITY; sk.len()];
    let motion = Motion::new("live", model.fps, sk.clone(), translations, rotations).ok()?;
    let mut scene = Scene::new(&motion, Some(&[vec![false], vec![false]]));
    scene.footprints.clear();
    scene.path = vec![Vec3::ZERO];
    Some(LiveView {
        skeleton: sk,
        rig: model.rig.clone(),
        fps: model.fps,
        shown_scene: Arc::new(scene.clone()),
        scene,
        motion: Arc::new(motion),
        path: std::collections::VecDeque::from([Vec3::ZERO]),
        was_down: [false, false],
        content_id,
    })
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        if ctx.input(|i| i.viewport().close_requested())
            && !self.rt.allow_close
            && self.rt.doc.is_dirty()
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.rt.pending = Some(Pending::Quit);
        }
        self.show(ui);
        super::smoke::drive(self, &ctx);
        let renders = self.rt.viewport.renders;
        self.rt.stats.record(
            start.elapsed(),
            frame.info().cpu_usage,
            self.rt.viewport.last_render_ms,
            renders,
        );
        if self.rt.log_stats
            && let Some(line) = self.rt.stats.report_if_due(ctx.input(|i| i.time))
        {
            eprintln!("{line}");
        }
    }

    fn raw_input_hook(&mut self, ctx: &egui::Context, raw_input: &mut egui::RawInput) {
        super::smoke::inject(self, ctx, raw_input);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.timeline_view = self.rt.timeline.view;
        eframe::set_value(storage, eframe::APP_KEY, self);
    }

    fn on_exit(&mut self, _gl: Option<&eframe::glow::Context>) {
        // A clean exit: the user was asked about unsaved changes.
        if let Some(p) = &self.rt.recovery_path {
            let _ = std::fs::remove_file(p);
        }
    }
}
