//! The editable tracks: one per foot with the contacts as bars, and the
//! steering curve with its keys. Pointer input becomes seconds and yaw
//! here; what a drag edits is decided by the pure rules of [`super::drag`].

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2 as EVec2};
use fingerwalk_core::session::{Edit, Foot, Interpolation, Session, SteeringKey};

use super::super::commands::{Command, Selection};
use super::super::ids;
use super::super::pad::foot_color;
use super::super::timeline_map::snap_to_frame;
use super::drag::{self, Drag};
use super::{TimelineLayout, TimelineState, new_contact};

pub(super) fn foot_track_ui(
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
    let bg = ui.interact(row, ids::foot_track(foot), Sense::click());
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
        let id = ids::contact(c.id);
        let resp = ui.interact(
            bar.expand2(EVec2::new(3.0, 0.0)),
            id,
            Sense::click_and_drag(),
        );
        let selected = selection == Some(Selection::Contact(c.id));
        if let Some(h) = resp.hover_pos()
            && drag::near_edge(bar.min.x, bar.max.x, h.x)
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
            let kind = drag::grab_contact(c, bar.min.x, bar.max.x, press.x);
            state.drag = Some(Drag { kind, press });
            cmds.push(Command::Select(Some(Selection::Contact(c.id))));
            cmds.push(Command::BeginDrag);
        }
        if let Some(drag) = state.drag
            && resp.dragged()
            && let Some(p) = resp.interact_pointer_pos()
        {
            let dt = map.secs_from_px(p.x - drag.press.x);
            if let Some(edit) = drag::contact_edit(drag.kind, c, dt, fps, duration) {
                cmds.push(Command::Edit(edit));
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

pub(super) fn steering_ui(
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
    let bg = ui.interact(row, ids::steering_row(), Sense::click());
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
        let resp = ui.interact(hit, ids::steering_key(index), Sense::click_and_drag());
        let selected = selection == Some(Selection::SteeringKey(index));
        if resp.clicked() {
            cmds.push(Command::Select(Some(Selection::SteeringKey(index))));
        }
        if resp.drag_started() {
            let press = ui.input(|i| i.pointer.press_origin()).unwrap_or(p);
            state.drag = Some(Drag {
                kind: drag::DragKind::Key {
                    index,
                    orig_time: key.time_secs,
                    orig_yaw: key.yaw_rad,
                },
                press,
            });
            cmds.push(Command::Select(Some(Selection::SteeringKey(index))));
            cmds.push(Command::BeginDrag);
        }
        if let Some(drag) = state.drag
            && resp.dragged()
            && let Some(pp) = resp.interact_pointer_pos()
        {
            let dt = map.secs_from_px(pp.x - drag.press.x);
            let dyaw = -(pp.y - drag.press.y) * layout.yaw_per_pt();
            if let Some(edit) = drag::key_edit(drag.kind, keys, index, dt, dyaw, fps, duration) {
                cmds.push(Command::Edit(edit));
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
