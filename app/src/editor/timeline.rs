//! The timeline: a ruler with the playhead, one track per foot with the
//! contact intervals as bars, the steering curve with its keys, and the
//! style track. Reads the session and pushes [`Command`]s; every change
//! goes through the app's one `apply`.
//!
//! Mouse: click selects, drag moves (the middle of a bar) or resizes (its
//! ends), double-click on an empty track adds a contact or a key; drags
//! are one undo step each. Wheel pans, Ctrl+wheel zooms about the cursor.

use egui::{Color32, Id, Pos2, Rect, Sense, Stroke, Vec2 as EVec2};
use fingerwalk_core::session::{
    Contact, ContactEdge, ContactId, Edit, Foot, Interpolation, Session, SteeringKey,
};
use glam::Vec2;

use super::commands::{Command, Selection};
use super::pad::foot_color;
use super::timeline_map::{TimelineMap, TimelineView, snap_to_frame};

const LABEL_W: f32 = 70.0;
const RULER_H: f32 = 20.0;
const FOOT_H: f32 = 28.0;
const STEER_H: f32 = 80.0;
const STYLE_H: f32 = 22.0;
/// Pointer distance (points) from a bar's end that grabs the end.
const EDGE_GRAB_PT: f32 = 6.0;
/// Length of a contact added by double-click.
const NEW_CONTACT_SECS: f32 = 0.3;

/// Rows of the timeline, top to bottom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimelineLayout {
    pub map: TimelineMap,
    pub ruler: Rect,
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

#[derive(Clone, Copy, Debug, PartialEq)]
enum DragKind {
    Move {
        id: ContactId,
        orig_start: f32,
    },
    Resize {
        id: ContactId,
        edge: ContactEdge,
        orig: f32,
    },
    Key {
        index: usize,
        orig_time: f32,
        orig_yaw: f32,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Drag {
    kind: DragKind,
    press: Pos2,
}

/// The timeline's state between frames.
#[derive(Default)]
pub struct TimelineState {
    pub view: TimelineView,
    /// Fit the whole take on the next frame (new take, "Fit" button).
    pub fit_pending: bool,
    drag: Option<Drag>,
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

pub struct TimelineInput<'a> {
    pub session: &'a Session,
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
    let height = RULER_H + 2.0 * FOOT_H + STEER_H + STYLE_H;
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
    let left = row(ruler.max.y, FOOT_H);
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
        egui::ComboBox::from_id_salt("timeline-style")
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
    let r = ui.interact(
        layout.ruler,
        Id::unique("timeline-ruler"),
        Sense::click_and_drag(),
    );
    if (r.clicked() || r.dragged())
        && let Some(p) = r.interact_pointer_pos()
    {
        let t = snap_to_frame(map.time_from_x(p.x), fps).clamp(0.0, duration);
        cmds.push(Command::Seek(t));
    }
}

fn foot_track_ui(
    ui: &mut egui::Ui,
    state: &mut TimelineState,
    layout: &TimelineLayout,
    session: &Session,
    foot: Foot,
    selection: Option<Selection>,
    cmds: &mut Vec<Command>,
) {
    let row = layout.foot_row(foot);
    let map = layout.map;
    let fps = session.fps();
    let duration = session.duration_secs();
    // The empty track first, so bars drawn later take the pointer.
    let bg = ui.interact(
        row,
        Id::unique(("timeline-track", foot.index())),
        Sense::click(),
    );
    if bg.double_clicked()
        && let Some(p) = bg.interact_pointer_pos()
    {
        let contact = new_contact(session, foot, map.time_from_x(p.x));
        cmds.push(Command::Edit(Edit::AddContact { foot, contact }));
    } else if bg.clicked()
        && let Some(p) = bg.interact_pointer_pos()
    {
        cmds.push(Command::Select(None));
        cmds.push(Command::Seek(
            snap_to_frame(map.time_from_x(p.x), fps).clamp(0.0, duration),
        ));
    }
    let painter = ui.painter_at(row);
    for c in session.contacts(foot) {
        let bar = layout.contact_rect(foot, c.start_secs, c.end_secs);
        if bar.max.x < row.min.x || bar.min.x > row.max.x {
            continue;
        }
        let id = Id::unique(("timeline-contact", c.id.0));
        let resp = ui.interact(
            bar.expand2(EVec2::new(3.0, 0.0)),
            id,
            Sense::click_and_drag(),
        );
        let selected = selection == Some(Selection::Contact(c.id));
        let near_edge = |x: f32| {
            bar.width() > 2.5 * EDGE_GRAB_PT
                && ((x - bar.min.x).abs() <= EDGE_GRAB_PT || (x - bar.max.x).abs() <= EDGE_GRAB_PT)
        };
        if let Some(h) = resp.hover_pos()
            && near_edge(h.x)
        {
            ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
        }
        if resp.clicked() {
            cmds.push(Command::Select(Some(Selection::Contact(c.id))));
        }
        if resp.drag_started() {
            let press = ui
                .input(|i| i.pointer.press_origin())
                .or(resp.interact_pointer_pos())
                .unwrap_or(bar.center());
            let kind = if bar.width() > 2.5 * EDGE_GRAB_PT
                && (press.x - bar.min.x).abs() <= EDGE_GRAB_PT
            {
                DragKind::Resize {
                    id: c.id,
                    edge: ContactEdge::Start,
                    orig: c.start_secs,
                }
            } else if bar.width() > 2.5 * EDGE_GRAB_PT
                && (press.x - bar.max.x).abs() <= EDGE_GRAB_PT
            {
                DragKind::Resize {
                    id: c.id,
                    edge: ContactEdge::End,
                    orig: c.end_secs,
                }
            } else {
                DragKind::Move {
                    id: c.id,
                    orig_start: c.start_secs,
                }
            };
            state.drag = Some(Drag { kind, press });
            cmds.push(Command::Select(Some(Selection::Contact(c.id))));
            cmds.push(Command::BeginDrag);
        }
        if let Some(drag) = state.drag
            && resp.dragged()
            && let Some(p) = resp.interact_pointer_pos()
        {
            let dt = map.secs_from_px(p.x - drag.press.x);
            match drag.kind {
                DragKind::Move { id, orig_start } if id == c.id => {
                    let len = c.duration_secs();
                    let want =
                        snap_to_frame(orig_start + dt, fps).clamp(0.0, (duration - len).max(0.0));
                    let delta = want - c.start_secs;
                    if delta.abs() > 1e-6 {
                        cmds.push(Command::Edit(Edit::MoveContact {
                            id,
                            delta_secs: delta,
                        }));
                    }
                }
                DragKind::Resize { id, edge, orig } if id == c.id => {
                    let want = snap_to_frame(orig + dt, fps).clamp(0.0, duration);
                    let current = match edge {
                        ContactEdge::Start => c.start_secs,
                        ContactEdge::End => c.end_secs,
                    };
                    if (want - current).abs() > 1e-6 {
                        cmds.push(Command::Edit(Edit::ResizeContact {
                            id,
                            edge,
                            time_secs: want,
                        }));
                    }
                }
                _ => {}
            }
        }
        if resp.drag_stopped() {
            state.drag = None;
            cmds.push(Command::EndDrag);
        }
        let col = foot_color(foot);
        painter.rect_filled(
            bar,
            3.0,
            if selected {
                col
            } else {
                col.gamma_multiply(0.75)
            },
        );
        if selected {
            painter.rect_stroke(
                bar,
                3.0,
                Stroke::new(2.0, Color32::WHITE),
                egui::StrokeKind::Outside,
            );
        }
    }
}

fn steering_ui(
    ui: &mut egui::Ui,
    state: &mut TimelineState,
    layout: &TimelineLayout,
    session: &Session,
    selection: Option<Selection>,
    cmds: &mut Vec<Command>,
) {
    let row = layout.steering;
    let map = layout.map;
    let fps = session.fps();
    let duration = session.duration_secs();
    let bg = ui.interact(row, Id::unique("timeline-steering"), Sense::click());
    if bg.double_clicked()
        && let Some(p) = bg.interact_pointer_pos()
    {
        let t = snap_to_frame(map.time_from_x(p.x), fps).clamp(0.0, duration);
        let (lo, _) = layout.yaw_range;
        let yaw = lo + (layout.y_from_yaw(lo) - p.y) * layout.yaw_per_pt();
        cmds.push(Command::Edit(Edit::AddSteeringKey {
            key: SteeringKey::new(t, yaw, Interpolation::Smooth),
        }));
    } else if bg.clicked() {
        cmds.push(Command::Select(None));
    }
    let painter = ui.painter_at(row);
    // Zero facing and the curve, one sample per 2 points.
    let zero_y = layout.y_from_yaw(0.0);
    if zero_y > row.min.y && zero_y < row.max.y {
        painter.line_segment(
            [Pos2::new(row.min.x, zero_y), Pos2::new(row.max.x, zero_y)],
            Stroke::new(1.0, Color32::from_gray(70)),
        );
    }
    let x0 = map.x_from_time(0.0).max(row.min.x);
    let x1 = map.x_from_time(duration).min(row.max.x);
    let mut pts = Vec::new();
    let mut x = x0;
    while x <= x1 {
        pts.push(Pos2::new(
            x,
            layout.y_from_yaw(session.facing_at(map.time_from_x(x))),
        ));
        x += 2.0;
    }
    if pts.len() > 1 {
        painter.add(egui::Shape::line(
            pts,
            Stroke::new(2.0, Color32::from_rgb(90, 150, 255)),
        ));
    }
    let keys = session.steering().keys();
    for (index, key) in keys.iter().enumerate() {
        let p = layout.key_pos(key);
        if !row.expand(4.0).contains(p) {
            continue;
        }
        let hit = Rect::from_center_size(p, EVec2::splat(12.0));
        let resp = ui.interact(
            hit,
            Id::unique(("timeline-key", index)),
            Sense::click_and_drag(),
        );
        let selected = selection == Some(Selection::SteeringKey(index));
        if resp.clicked() {
            cmds.push(Command::Select(Some(Selection::SteeringKey(index))));
        }
        if resp.drag_started() {
            let press = ui.input(|i| i.pointer.press_origin()).unwrap_or(p);
            state.drag = Some(Drag {
                kind: DragKind::Key {
                    index,
                    orig_time: key.time_secs,
                    orig_yaw: key.yaw_rad,
                },
                press,
            });
            cmds.push(Command::Select(Some(Selection::SteeringKey(index))));
            cmds.push(Command::BeginDrag);
        }
        if let Some(Drag {
            kind:
                DragKind::Key {
                    index: di,
                    orig_time,
                    orig_yaw,
                },
            press,
        }) = state.drag
            && di == index
            && resp.dragged()
            && let Some(pp) = resp.interact_pointer_pos()
        {
            let lo = if index == 0 {
                0.0
            } else {
                keys[index - 1].time_secs + 1e-3
            };
            let hi = keys.get(index + 1).map_or(duration, |k| k.time_secs - 1e-3);
            let t = snap_to_frame(orig_time + map.secs_from_px(pp.x - press.x), fps)
                .clamp(lo, hi.max(lo));
            let yaw = orig_yaw - (pp.y - press.y) * layout.yaw_per_pt();
            if (t - key.time_secs).abs() > 1e-6 || (yaw - key.yaw_rad).abs() > 1e-6 {
                cmds.push(Command::Edit(Edit::MoveSteeringKey {
                    index,
                    time_secs: t,
                    yaw_rad: yaw,
                }));
            }
        }
        if resp.drag_stopped() {
            state.drag = None;
            cmds.push(Command::EndDrag);
        }
        let col = if selected {
            Color32::WHITE
        } else {
            Color32::from_rgb(150, 190, 255)
        };
        painter.circle_filled(p, if selected { 5.5 } else { 4.0 }, col);
    }
}
