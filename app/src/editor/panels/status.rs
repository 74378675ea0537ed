//! The status bar: the file and whether it is saved, the model, the
//! synthesis, the last message (until it expires) and the frame time.

use super::super::app::EditorApp;

const ERROR_COLOR: egui::Color32 = egui::Color32::from_rgb(240, 90, 80);

pub fn status_ui(ui: &mut egui::Ui, app: &EditorApp, now: f64) {
    let rt = &app.rt;
    ui.horizontal(|ui| {
        let name = rt.doc.path.as_ref().map_or_else(
            || format!("{} (not saved yet)", take_name(app)),
            |p| p.to_string_lossy().into_owned(),
        );
        ui.label(format!(
            "{name}{}",
            if rt.doc.is_dirty() { " *" } else { "" }
        ));
        ui.separator();
        match (&rt.model, &rt.model_error) {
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
        if let Some(e) = &rt.synth_error {
            ui.separator();
            ui.colored_label(ERROR_COLOR, format!("synthesis: {e}"));
        } else if let Some(t) = &rt.take {
            ui.separator();
            let stale = if app.synthesis_is_current() {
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
        if let Some(s) = rt.phone.status() {
            ui.separator();
            ui.weak(s);
        }
        if let Some(s) = rt.current_status(now) {
            ui.separator();
            if s.is_error {
                ui.colored_label(ERROR_COLOR, &s.text);
            } else {
                ui.label(&s.text);
            }
        }
        if let Some(ms) = rt.stats.mean_ms() {
            ui.separator();
            ui.weak(format!("frame {ms:.1} ms"));
        }
    });
}

/// The take's name, or "new take".
fn take_name(app: &EditorApp) -> String {
    let n = &app.session().metadata().name;
    if n.is_empty() {
        "new take".to_owned()
    } else {
        n.clone()
    }
}
