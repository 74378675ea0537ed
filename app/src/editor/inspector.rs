//! The inspector: the selected contact's times and foot position, or the
//! selected steering key, as editable numbers; the take's summary when
//! nothing is selected. Dragging a number is one undo step.

use fingerwalk_core::session::{ContactEdge, Edit, FootPositionChange, Interpolation, Session};
use glam::Vec2;

use super::commands::{Command, Selection};

/// Groups the edits of a dragged number into one undo step.
/// A number field whose drag is one undo step (see [`grouped`]).
fn drag_field(
    ui: &mut egui::Ui,
    value: &mut f32,
    speed: f64,
    suffix: &str,
    decimals: usize,
    cmds: &mut Vec<Command>,
) -> egui::Response {
    let r = ui.add(
        egui::DragValue::new(value)
            .speed(speed)
            .suffix(suffix)
            .max_decimals(decimals),
    );
    grouped(&r, cmds);
    r
}

fn grouped(resp: &egui::Response, cmds: &mut Vec<Command>) {
    if resp.drag_started() {
        cmds.push(Command::BeginDrag);
    }
    if resp.drag_stopped() {
        cmds.push(Command::EndDrag);
    }
}

pub fn inspector_ui(
    ui: &mut egui::Ui,
    session: &Session,
    selection: Option<Selection>,
) -> Vec<Command> {
    let mut cmds = Vec::new();
    ui.heading("Inspector");
    match selection {
        Some(Selection::Contact(id)) => {
            let Some((foot, c)) = session.contact(id) else {
                ui.label("(the selected contact is gone)");
                return cmds;
            };
            // Numbered per foot in time order, as the timeline shows them
            // ("left step 3"), not by the internal id.
            let step = session
                .contacts(foot)
                .iter()
                .position(|x| x.id == id)
                .map_or(0, |i| i + 1);
            ui.label(format!("{foot} step {step}"))
                .on_hover_text(format!("contact id {id}"));
            egui::Grid::new(super::ids::INSPECTOR_CONTACT_GRID)
                .num_columns(2)
                .show(ui, |ui| {
                    let mut start = c.start_secs;
                    let mut end = c.end_secs;
                    ui.label("start");
                    let r = drag_field(ui, &mut start, 0.01, " s", 3, &mut cmds);
                    if r.changed() {
                        cmds.push(Command::Edit(Edit::ResizeContact {
                            id,
                            edge: ContactEdge::Start,
                            time_secs: start,
                        }));
                    }
                    ui.end_row();
                    ui.label("end");
                    let r = drag_field(ui, &mut end, 0.01, " s", 3, &mut cmds);
                    if r.changed() {
                        cmds.push(Command::Edit(Edit::ResizeContact {
                            id,
                            edge: ContactEdge::End,
                            time_secs: end,
                        }));
                    }
                    ui.end_row();
                    // The mean foot position; changing it shifts every sample.
                    let n = c.samples.len().max(1) as f32;
                    let mean: Vec2 = c.samples.iter().map(|s| s.pad_position).sum::<Vec2>() / n;
                    let (mut x, mut y) = (mean.x, mean.y);
                    ui.label("foot x (right)");
                    let rx = drag_field(ui, &mut x, 0.005, " m", 3, &mut cmds);
                    ui.end_row();
                    ui.label("foot y (forward)");
                    let ry = drag_field(ui, &mut y, 0.005, " m", 3, &mut cmds);
                    ui.end_row();
                    if rx.changed() || ry.changed() {
                        cmds.push(Command::Edit(Edit::MoveFootPosition {
                            id,
                            change: FootPositionChange::Offset {
                                delta_m: Vec2::new(x, y) - mean,
                            },
                        }));
                    }
                    ui.label("samples");
                    ui.label(c.samples.len().to_string());
                    ui.end_row();
                });
            ui.weak("Drag the footprint on the pad to move it.");
            if ui.button("Delete contact").clicked() {
                cmds.push(Command::DeleteSelection);
            }
        }
        Some(Selection::SteeringKey(index)) => {
            let Some(k) = session.steering().keys().get(index).copied() else {
                ui.label("(the selected key is gone)");
                return cmds;
            };
            ui.label(format!("steering key {index}"));
            let mut t = k.time_secs;
            let mut deg = k.yaw_rad.to_degrees();
            egui::Grid::new(super::ids::INSPECTOR_KEY_GRID)
                .num_columns(2)
                .show(ui, |ui| {
                    ui.label("time");
                    let rt = drag_field(ui, &mut t, 0.01, " s", 3, &mut cmds);
                    ui.end_row();
                    ui.label("facing");
                    let ry = drag_field(ui, &mut deg, 0.5, " °", 1, &mut cmds);
                    ui.end_row();
                    if rt.changed() || ry.changed() {
                        cmds.push(Command::Edit(Edit::MoveSteeringKey {
                            index,
                            time_secs: t,
                            yaw_rad: deg.to_radians(),
                        }));
                    }
                    ui.label("to the next key");
                    let mut interp = k.interpolation;
                    egui::ComboBox::from_id_salt(super::ids::INTERPOLATION_COMBO)
                        .selected_text(match interp {
                            Interpolation::Linear => "linear",
                            Interpolation::Smooth => "smooth",
                        })
                        .show_ui(ui, |ui| {
                            ui.selectable_value(&mut interp, Interpolation::Smooth, "smooth");
                            ui.selectable_value(&mut interp, Interpolation::Linear, "linear");
                        });
                    if interp != k.interpolation {
                        cmds.push(Command::Edit(Edit::SetKeyInterpolation {
                            index,
                            interpolation: interp,
                        }));
                    }
                    ui.end_row();
                });
            if ui.button("Delete key").clicked() {
                cmds.push(Command::DeleteSelection);
            }
        }
        None => {
            egui::Grid::new(super::ids::INSPECTOR_TAKE_GRID)
                .num_columns(2)
                .show(ui, |ui| {
                    let name = &session.metadata().name;
                    ui.label("take");
                    ui.label(if name.is_empty() {
                        "(unnamed)"
                    } else {
                        name.as_str()
                    });
                    ui.end_row();
                    ui.label("duration");
                    ui.label(format!("{:.2} s", session.duration_secs()));
                    ui.end_row();
                    ui.label("frames");
                    ui.label(format!(
                        "{} at {} fps",
                        session.frame_count(),
                        session.fps()
                    ));
                    ui.end_row();
                    for foot in fingerwalk_core::session::Foot::BOTH {
                        ui.label(format!("{foot} contacts"));
                        ui.label(session.contacts(foot).len().to_string());
                        ui.end_row();
                    }
                    ui.label("steering keys");
                    ui.label(session.steering().keys().len().to_string());
                    ui.end_row();
                    ui.label("pad scale");
                    ui.label(format!(
                        "{} ground m / pad m",
                        session.pad_to_ground_scale()
                    ));
                    ui.end_row();
                });
            ui.weak("Select a contact or a key on the timeline to edit it.");
        }
    }
    cmds
}
