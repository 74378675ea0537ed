//! The loop row: the walk cycle's region as a bar under the ruler. Its
//! ends drag to other contact onsets of the same foot and its middle moves
//! it along the take (both snap through `loop_region::drag_to`, so the
//! region is always a loop that can be closed); a double-click on an empty
//! row places the nearest one-stride loop. The seam, where the preview
//! wraps, is marked across every row.

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2 as EVec2};
use fingerwalk_core::cycle::Window;

use super::super::commands::Command;
use super::super::ids;
use super::super::loop_region::{self, RegionGrip};
use super::drag::{self, Drag, DragKind};
use super::{LoopInput, TimelineLayout, TimelineState};

const REGION_COLOR: Color32 = Color32::from_rgb(120, 200, 140);
const SEAM_COLOR: Color32 = Color32::from_rgb(255, 120, 200);

/// The frame a grip of `region` stands on.
fn grip_frame(region: Window, grip: RegionGrip) -> usize {
    match grip {
        RegionGrip::Start | RegionGrip::Whole => region.start_frame,
        RegionGrip::End => region.end_frame,
    }
}

pub(super) fn loop_track_ui(
    ui: &mut egui::Ui,
    state: &mut TimelineState,
    layout: &TimelineLayout,
    fps: f32,
    input: &LoopInput<'_>,
    cmds: &mut Vec<Command>,
) {
    let row = layout.loop_row;
    let map = layout.map;
    let x_of = |frame: usize| map.x_from_time(frame as f32 / fps);
    let bg = ui.interact(row, ids::loop_row(), Sense::click());
    if bg.double_clicked()
        && let Some(p) = bg.interact_pointer_pos()
    {
        let frame = map.time_from_x(p.x) * fps;
        let nearest = input
            .windows
            .iter()
            .filter(|w| w.strides == 1)
            .min_by(|a, b| {
                let d = |w: &Window| (0.5 * (w.start_frame + w.end_frame) as f32 - frame).abs();
                d(a).total_cmp(&d(b))
            });
        if let Some(w) = nearest {
            cmds.push(Command::SetLoopRegion(Some(*w)));
        }
    }
    let painter = ui.painter_at(row);
    let Some(region) = input.region else {
        if !input.windows.is_empty() {
            painter.text(
                row.left_center() + EVec2::new(6.0, 0.0),
                egui::Align2::LEFT_CENTER,
                "double-click to place a walk-cycle loop",
                egui::FontId::proportional(11.0),
                Color32::from_gray(150),
            );
        }
        return;
    };
    let bar = Rect::from_min_max(
        Pos2::new(x_of(region.start_frame), row.min.y + 3.0),
        Pos2::new(
            x_of(region.end_frame).max(x_of(region.start_frame) + 3.0),
            row.max.y - 3.0,
        ),
    );
    let grips = [
        (
            RegionGrip::Start,
            Rect::from_center_size(
                bar.left_center(),
                EVec2::new(2.0 * drag::EDGE_GRAB_PT, row.height()),
            ),
        ),
        (
            RegionGrip::End,
            Rect::from_center_size(
                bar.right_center(),
                EVec2::new(2.0 * drag::EDGE_GRAB_PT, row.height()),
            ),
        ),
        (
            RegionGrip::Whole,
            bar.shrink2(EVec2::new(drag::EDGE_GRAB_PT, 0.0)),
        ),
    ];
    for (grip, rect) in grips {
        if rect.width() <= 0.0 {
            continue;
        }
        let resp = ui.interact(rect, ids::loop_grip(grip), Sense::drag());
        if resp.hovered() {
            ui.ctx().set_cursor_icon(match grip {
                RegionGrip::Whole => egui::CursorIcon::Grab,
                _ => egui::CursorIcon::ResizeHorizontal,
            });
        }
        if resp.drag_started() {
            let press = ui
                .input(|i| i.pointer.press_origin())
                .or(resp.interact_pointer_pos())
                .unwrap_or(rect.center());
            state.drag = Some(Drag {
                kind: DragKind::Loop {
                    grip,
                    orig_frame: grip_frame(region, grip),
                },
                press,
            });
            // The region is the take's setting: one drag, one undo step.
            cmds.push(Command::BeginDrag);
        }
        if let Some(Drag {
            kind:
                DragKind::Loop {
                    grip: held,
                    orig_frame,
                },
            press,
        }) = state.drag
            && held == grip
            && resp.dragged()
            && let Some(p) = resp.interact_pointer_pos()
        {
            let frame = orig_frame as f32 + map.secs_from_px(p.x - press.x) * fps;
            if let Some(w) = loop_region::drag_to(input.windows, region, grip, frame)
                && w != region
            {
                cmds.push(Command::SetLoopRegion(Some(w)));
            }
        }
        if resp.drag_stopped() {
            state.drag = None;
            cmds.push(Command::EndDrag);
        }
    }
    painter.rect_filled(bar, 3.0, REGION_COLOR.gamma_multiply(0.8));
    let secs = region.frames() as f32 / fps;
    painter.text(
        bar.left_center() + EVec2::new(6.0, 0.0),
        egui::Align2::LEFT_CENTER,
        format!(
            "loop: {} stride{}, {secs:.2} s",
            region.strides,
            if region.strides == 1 { "" } else { "s" }
        ),
        egui::FontId::proportional(11.0),
        Color32::BLACK,
    );
    // The seam across every row: where the next repeat begins.
    let all = ui.painter_at(Rect::from_min_max(
        Pos2::new(row.min.x, layout.ruler.min.y),
        Pos2::new(row.max.x, layout.style.max.y),
    ));
    let x = bar.max.x;
    let stroke = Stroke::new(if input.playing { 2.0 } else { 1.0 }, SEAM_COLOR);
    all.add(egui::Shape::dashed_line(
        &[Pos2::new(x, row.min.y), Pos2::new(x, layout.style.max.y)],
        stroke,
        4.0,
        3.0,
    ));
    all.line_segment(
        [
            Pos2::new(bar.min.x, row.min.y),
            Pos2::new(bar.min.x, layout.style.max.y),
        ],
        Stroke::new(1.0, REGION_COLOR.gamma_multiply(0.6)),
    );
    all.text(
        Pos2::new(x + 3.0, row.min.y),
        egui::Align2::LEFT_TOP,
        "seam",
        egui::FontId::proportional(10.0),
        SEAM_COLOR,
    );
}
