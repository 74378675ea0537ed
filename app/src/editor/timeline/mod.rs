//! The timeline: a ruler with the playhead, one track per foot with the
//! contact intervals as bars, the steering curve with its keys, and the
//! style track. Reads the session and pushes [`Command`]s; every change
//! goes through the app's one `apply`.
//!
//! Mouse: click selects, drag moves (the middle of a bar) or resizes (its
//! ends), double-click on an empty track adds a contact or a key; drags
//! are one undo step each. Wheel pans, Ctrl+wheel zooms about the cursor.

pub mod drag;
mod loop_track;
mod tracks;

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2 as EVec2};
use fingerwalk_core::cycle::Window;
use fingerwalk_core::session::{Contact, Edit, Foot, Interpolation, Session, SteeringKey};
use glam::Vec2;

use super::commands::{Command, Selection};
use super::ids;
use super::pad::foot_color;
use super::timeline_map::{TimelineMap, TimelineView, snap_to_frame};
use drag::Drag;
use loop_track::loop_track_ui;
use tracks::{foot_track_ui, steering_ui};

const LABEL_W: f32 = 70.0;
const RULER_H: f32 = 20.0;
const LOOP_H: f32 = 18.0;
const FOOT_H: f32 = 28.0;
const STEER_H: f32 = 80.0;
const STYLE_H: f32 = 22.0;
/// Length of a contact added by double-click.
const NEW_CONTACT_SECS: f32 = 0.3;

/// Rows of the timeline, top to bottom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimelineLayout {
    pub map: TimelineMap,
    pub ruler: Rect,
    /// The loop region's row, under the ruler.
    pub loop_row: Rect,
    pub left: Rect,
    pub right: Rect,
    pub steering: Rect,
    pub style: Rect,
    /// Yaw range shown by the steering row (radians, bottom to top).
    pub yaw_range: (f32, f32),
}

impl TimelineLayout {
    pub fn foot_row(&self, foot: Foot) -> Rect {
        match foot {
            Foot::Left => self.left,
            Foot::Right => self.right,
        }
    }

    /// Where a contact's bar is drawn.
    pub fn contact_rect(&self, foot: Foot, start_secs: f32, end_secs: f32) -> Rect {
        let row = self.foot_row(foot);
        let x0 = self.map.x_from_time(start_secs);
        let x1 = self.map.x_from_time(end_secs).max(x0 + 3.0);
        Rect::from_min_max(
            Pos2::new(x0, row.min.y + 4.0),
            Pos2::new(x1, row.max.y - 4.0),
        )
    }

    pub fn y_from_yaw(&self, yaw: f32) -> f32 {
        let (lo, hi) = self.yaw_range;
        let r = self.steering.shrink2(EVec2::new(0.0, 6.0));
        r.max.y - (yaw - lo) / (hi - lo) * r.height()
    }

    pub fn yaw_per_pt(&self) -> f32 {
        let (lo, hi) = self.yaw_range;
        (hi - lo) / (self.steering.height() - 12.0).max(1.0)
    }

    pub fn key_pos(&self, key: &SteeringKey) -> Pos2 {
        Pos2::new(
            self.map.x_from_time(key.time_secs),
            self.y_from_yaw(key.yaw_rad),
        )
    }
}

/// The timeline's state between frames.
#[derive(Default)]
pub struct TimelineState {
    pub view: TimelineView,
    /// Fit the whole take on the next frame (new take, "Fit" button).
    pub fit_pending: bool,
    drag: Option<Drag>,
    /// The range a trim drag would keep (shown shaded until release).
    pub trim_preview: Option<(f32, f32)>,
    /// Last frame's layout (tests and the smoke run aim at it).
    pub layout: Option<TimelineLayout>,
}

impl TimelineState {
    /// A timeline that fits the take on its first frame.
    pub fn fitting() -> Self {
        Self {
            fit_pending: true,
            ..Default::default()
        }
    }
}

/// A take being recorded, drawn instead of the session.
pub struct RecordingView {
    pub elapsed_secs: f32,
    /// Per foot: (start, end) of the contacts so far; a foot still down
    /// ends at `elapsed_secs`.
    pub contacts: [Vec<(f32, f32)>; 2],
}

/// The walk-cycle loop region as the timeline shows it.
pub struct LoopInput<'a> {
    pub region: Option<Window>,
    /// Where its ends can snap (see `loop_region::windows`).
    pub windows: &'a [Window],
    /// The preview plays only the region (its end is marked as the seam).
    pub playing: bool,
}

pub struct TimelineInput<'a> {
    pub session: &'a Session,
    pub looping: LoopInput<'a>,
    pub playhead_secs: f32,
    pub selection: Option<Selection>,
    pub styles: &'a [String],
    pub recording: Option<RecordingView>,
}

pub fn timeline_ui(
    ui: &mut egui::Ui,
    state: &mut TimelineState,
    input: &TimelineInput<'_>,
) -> Vec<Command> {
    let mut cmds = Vec::new();
    let session = input.session;
    let fps = session.fps();
    let duration = input
        .recording
        .as_ref()
        .map_or(session.duration_secs(), |r| r.elapsed_secs.max(1.0));

    toolbar_ui(ui, state, input, &mut cmds);

    let width = ui.available_width().max(LABEL_W + 50.0);
    let height = RULER_H + LOOP_H + 2.0 * FOOT_H + STEER_H + STYLE_H;
    let (area, _) = ui.allocate_exact_size(EVec2::new(width, height), Sense::hover());
    let tracks_left = area.min.x + LABEL_W;
    let tracks_w = area.max.x - tracks_left;
    let mut map = if state.fit_pending || input.recording.is_some() {
        state.fit_pending = false;
        TimelineMap::fit(duration, tracks_left, tracks_w)
    } else {
        TimelineMap::new(state.view, tracks_left, tracks_w)
    };

    // Zoom (Ctrl+wheel or pinch) about the cursor, pan with the wheel.
    if let Some(p) = ui
        .input(|i| i.pointer.hover_pos())
        .filter(|p| area.contains(*p))
    {
        let (zoom, scroll) = ui.input(|i| (i.zoom_delta(), i.smooth_scroll_delta));
        if zoom != 1.0 {
            map.zoom_about(zoom, p.x);
        }
        let pan = if scroll.x != 0.0 { scroll.x } else { scroll.y };
        if pan != 0.0 {
            map.pan_px(pan);
        }
    }
    map.clamp_to(duration);
    state.view = map.view;

    let row = |y0: f32, h: f32| {
        Rect::from_min_max(Pos2::new(tracks_left, y0), Pos2::new(area.max.x, y0 + h))
    };
    let ruler = row(area.min.y, RULER_H);
    let loop_row = row(ruler.max.y, LOOP_H);
    let left = row(loop_row.max.y, FOOT_H);
    let right = row(left.max.y, FOOT_H);
    let steering = row(right.max.y, STEER_H);
    let style = row(steering.max.y, STYLE_H);
    let keys = session.steering().keys();
    let (mut lo, mut hi) = keys
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), k| {
            (a.min(k.yaw_rad), b.max(k.yaw_rad))
        });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 0.0);
    }
    let mid = 0.5 * (lo + hi);
    let half = (0.5 * (hi - lo) + 0.25).max(0.5);
    let layout = TimelineLayout {
        map,
        ruler,
        loop_row,
        left,
        right,
        steering,
        style,
        yaw_range: (mid - half, mid + half),
    };
    state.layout = Some(layout);

    let painter = ui.painter_at(area);
    painter.rect_filled(area, 0.0, Color32::from_rgb(30, 32, 38));
    for (r, name) in [
        (loop_row, "loop"),
        (left, "left foot"),
        (right, "right foot"),
        (steering, "steering"),
        (style, "style"),
    ] {
        painter.rect_filled(
            r.shrink2(EVec2::new(0.0, 1.0)),
            0.0,
            Color32::from_rgb(38, 41, 48),
        );
        painter.text(
            Pos2::new(area.min.x + 6.0, r.center().y),
            egui::Align2::LEFT_CENTER,
            name,
            egui::FontId::proportional(12.0),
            Color32::from_rgb(180, 184, 194),
        );
    }
    // Outside the take.
    for (a, b) in [
        (map.time_from_x(tracks_left), 0.0),
        (duration, map.end_secs()),
    ] {
        if b > a {
            let r = Rect::from_min_max(
                Pos2::new(map.x_from_time(a).max(tracks_left), ruler.max.y),
                Pos2::new(map.x_from_time(b).min(area.max.x), area.max.y),
            );
            painter.rect_filled(r, 0.0, Color32::from_black_alpha(90));
        }
    }
    ruler_ui(
        ui,
        &layout,
        fps,
        duration,
        input.recording.is_none(),
        &mut cmds,
    );
    if input.recording.is_none() {
        trim_ui(ui, state, &layout, fps, duration, &mut cmds);
    }

    if let Some(rec) = &input.recording {
        for foot in Foot::BOTH {
            for &(a, b) in &rec.contacts[foot.index()] {
                let r = layout.contact_rect(foot, a, b);
                painter.rect_filled(r, 3.0, foot_color(foot).gamma_multiply(0.7));
            }
        }
    } else {
        for foot in Foot::BOTH {
            foot_track_ui(
                ui,
                state,
                &layout,
                session,
                foot,
                input.selection,
                &mut cmds,
            );
        }
        steering_ui(ui, state, &layout, session, input.selection, &mut cmds);
        loop_track_ui(ui, state, &layout, fps, &input.looping, &mut cmds);
        let label = session.style().unwrap_or("(no style)");
        let r = Rect::from_min_max(
            Pos2::new(map.x_from_time(0.0).max(tracks_left), style.min.y + 3.0),
            Pos2::new(map.x_from_time(duration).min(area.max.x), style.max.y - 3.0),
        );
        if r.width() > 0.0 {
            painter.rect_filled(r, 3.0, Color32::from_rgb(70, 80, 120));
            painter.text(
                r.left_center() + EVec2::new(6.0, 0.0),
                egui::Align2::LEFT_CENTER,
                label,
                egui::FontId::proportional(12.0),
                Color32::WHITE,
            );
        }
    }

    // The playhead.
    let t = input
        .recording
        .as_ref()
        .map_or(input.playhead_secs, |r| r.elapsed_secs);
    let x = map.x_from_time(t);
    if x >= tracks_left && x <= area.max.x {
        let col = Color32::from_rgb(255, 200, 60);
        painter.line_segment(
            [Pos2::new(x, ruler.min.y), Pos2::new(x, area.max.y)],
            Stroke::new(1.5, col),
        );
        painter.add(egui::Shape::convex_polygon(
            vec![
                Pos2::new(x - 5.0, ruler.min.y),
                Pos2::new(x + 5.0, ruler.min.y),
                Pos2::new(x, ruler.min.y + 8.0),
            ],
            col,
            Stroke::NONE,
        ));
    }
    cmds
}

fn toolbar_ui(
    ui: &mut egui::Ui,
    state: &mut TimelineState,
    input: &TimelineInput<'_>,
    cmds: &mut Vec<Command>,
) {
    let session = input.session;
    ui.horizontal(|ui| {
        ui.label(format!(
            "{:.2} s / {:.2} s  (frame {} of {})",
            input.playhead_secs,
            session.duration_secs(),
            session.frame_at(input.playhead_secs),
            session.frame_count()
        ));
        ui.separator();
        if ui
            .button("Fit")
            .on_hover_text("Show the whole take")
            .clicked()
        {
            state.fit_pending = true;
        }
        if ui.button("Zoom in").clicked() {
            state.view.px_per_sec *= 1.5;
        }
        if ui.button("Zoom out").clicked() {
            state.view.px_per_sec /= 1.5;
        }
        ui.separator();
        let editable = input.recording.is_none();
        for foot in Foot::BOTH {
            let label = format!("Add {foot} contact");
            if ui.add_enabled(editable, egui::Button::new(label)).clicked() {
                let contact = new_contact(session, foot, input.playhead_secs);
                cmds.push(Command::Edit(Edit::AddContact { foot, contact }));
            }
        }
        if ui
            .add_enabled(editable, egui::Button::new("Add key"))
            .clicked()
        {
            let t = snap_to_frame(input.playhead_secs, session.fps());
            cmds.push(Command::Edit(Edit::AddSteeringKey {
                key: SteeringKey::new(t, session.facing_at(t), Interpolation::Smooth),
            }));
        }
        if ui
            .add_enabled(
                editable && input.selection.is_some(),
                egui::Button::new("Delete"),
            )
            .clicked()
        {
            cmds.push(Command::DeleteSelection);
        }
        ui.separator();
        ui.label("Style");
        let current = session.style().map(str::to_owned);
        let mut chosen = current.clone();
        egui::ComboBox::from_id_salt(ids::STYLE_COMBO)
            .selected_text(current.as_deref().unwrap_or("(none)"))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut chosen, None, "(none)");
                for s in input.styles {
                    ui.selectable_value(&mut chosen, Some(s.clone()), s.as_str());
                }
            });
        if chosen != current && editable {
            cmds.push(Command::Edit(Edit::SetStyle { style: chosen }));
        }
    });
}

/// A stationary contact of `foot` at `t`, `NEW_CONTACT_SECS` long (shorter
/// at the end of the take), at the foot's usual side.
pub fn new_contact(session: &Session, foot: Foot, t: f32) -> Contact {
    let d = session.duration_secs();
    let start = snap_to_frame(t, session.fps()).clamp(0.0, (d - 1.0 / session.fps()).max(0.0));
    let end = (start + NEW_CONTACT_SECS).min(d);
    let x = match foot {
        Foot::Left => -0.1,
        Foot::Right => 0.1,
    };
    Contact::stationary(session.next_contact_id(), start, end, Vec2::new(x, 0.0))
}

fn ruler_ui(
    ui: &mut egui::Ui,
    layout: &TimelineLayout,
    fps: f32,
    duration: f32,
    interactive: bool,
    cmds: &mut Vec<Command>,
) {
    let map = layout.map;
    let painter = ui.painter_at(layout.ruler);
    painter.rect_filled(layout.ruler, 0.0, Color32::from_rgb(45, 48, 56));
    let step = map.tick_step_secs(60.0);
    for t in map.ticks(step) {
        let x = map.x_from_time(t);
        painter.line_segment(
            [
                Pos2::new(x, layout.ruler.max.y - 6.0),
                Pos2::new(x, layout.ruler.max.y),
            ],
            Stroke::new(1.0, Color32::GRAY),
        );
        painter.text(
            Pos2::new(x + 2.0, layout.ruler.min.y + 2.0),
            egui::Align2::LEFT_TOP,
            format!("{t:.2}"),
            egui::FontId::monospace(10.0),
            Color32::from_rgb(200, 200, 200),
        );
    }
    if !interactive {
        return;
    }
    let r = ui.interact(layout.ruler, ids::ruler(), Sense::click_and_drag());
    if (r.clicked() || r.dragged())
        && let Some(p) = r.interact_pointer_pos()
    {
        let t = snap_to_frame(map.time_from_x(p.x), fps).clamp(0.0, duration);
        cmds.push(Command::Seek(t));
    }
}

/// The trim handles at the take's start and end, on the ruler: dragging one
/// shades what would be cut; the release trims the take (one undo step).
fn trim_ui(
    ui: &mut egui::Ui,
    state: &mut TimelineState,
    layout: &TimelineLayout,
    fps: f32,
    duration: f32,
    cmds: &mut Vec<Command>,
) {
    let map = layout.map;
    let (a, b) = state.trim_preview.unwrap_or((0.0, duration));
    let full = Rect::from_min_max(
        layout.ruler.min,
        Pos2::new(layout.ruler.max.x, layout.style.max.y),
    );
    let painter = ui.painter_at(full);
    for (end, t) in [(false, a), (true, b)] {
        let x = map.x_from_time(t);
        let grip = Rect::from_center_size(
            Pos2::new(x, layout.ruler.center().y),
            EVec2::new(10.0, layout.ruler.height()),
        );
        let resp = ui.interact(grip, ids::trim_grip(end), Sense::drag());
        if resp.hovered() || resp.dragged() {
            ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
        }
        if resp.drag_started() {
            let press = ui
                .input(|i| i.pointer.press_origin())
                .unwrap_or(grip.center());
            state.drag = Some(Drag {
                kind: drag::DragKind::Trim {
                    end,
                    orig: (0.0, duration),
                },
                press,
            });
            state.trim_preview = Some((0.0, duration));
        }
        if let Some(Drag {
            kind: drag::DragKind::Trim { end: held, orig },
            press,
        }) = state.drag
            && held == end
            && resp.dragged()
            && let Some(p) = resp.interact_pointer_pos()
        {
            let dt = map.secs_from_px(p.x - press.x);
            state.trim_preview = Some(drag::trim_range(end, orig, dt, fps, duration));
        }
        if resp.drag_stopped() {
            state.drag = None;
            if let Some((a, b)) = state.trim_preview.take()
                && (a > 0.0 || b < duration)
            {
                cmds.push(Command::Trim {
                    start_secs: a,
                    end_secs: b,
                });
            }
        }
        let col = Color32::from_rgb(230, 230, 240);
        painter.add(egui::Shape::convex_polygon(
            if end {
                vec![
                    Pos2::new(x, layout.ruler.min.y),
                    Pos2::new(x, layout.ruler.max.y),
                    Pos2::new(x - 6.0, layout.ruler.max.y),
                ]
            } else {
                vec![
                    Pos2::new(x, layout.ruler.min.y),
                    Pos2::new(x, layout.ruler.max.y),
                    Pos2::new(x + 6.0, layout.ruler.max.y),
                ]
            },
            col,
            Stroke::NONE,
        ));
    }
    // What the trim would cut, shaded.
    if let Some((a, b)) = state.trim_preview {
        for (from, to) in [(0.0, a), (b, duration)] {
            if to > from {
                let r = Rect::from_min_max(
                    Pos2::new(map.x_from_time(from), layout.ruler.min.y),
                    Pos2::new(map.x_from_time(to), layout.style.max.y),
                );
                painter.rect_filled(r, 0.0, Color32::from_rgba_unmultiplied(200, 60, 60, 70));
            }
        }
    }
}
