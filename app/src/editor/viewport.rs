//! The central viewport: the software renderer's image of the current
//! frame (`fingerwalk_exporters::render::render_frame`, the one that writes
//! the PNG frames), uploaded as an egui texture at the viewport's pixel
//! size, so the animator sees exactly what a render shows. One sample per
//! pixel while playing or dragging, 2x2 supersampling when still.
//!
//! Rendering runs on its own thread (latest request wins), so a slow
//! frame never stalls the UI: the view shows the newest finished image.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::Instant;

use egui::{Color32, Sense, TextureOptions, Vec2 as EVec2};
use fingerwalk_core::Motion;
use fingerwalk_exporters::render::{self, Background, CameraPreset, RenderOptions, Scene};

/// Largest image rendered for the viewport (pixels per side).
const MAX_VIEW_PX: f32 = 2048.0;

/// Camera settings kept between runs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct CameraSettings {
    /// A [`CameraPreset`] name (`follow`, `side`, `front`, `three-quarter`).
    pub preset: String,
    pub focal_mm: f32,
    pub show_path: bool,
}

impl Default for CameraSettings {
    fn default() -> Self {
        Self {
            preset: CameraPreset::Follow.name().to_owned(),
            focal_mm: 35.0,
            show_path: true,
        }
    }
}

impl CameraSettings {
    pub fn preset(&self) -> CameraPreset {
        CameraPreset::parse(&self.preset).unwrap_or(CameraPreset::Follow)
    }

    /// The render options for an image of `width` x `height` pixels.
    pub fn render_options(&self, width: u32, height: u32, supersample: u32) -> RenderOptions {
        RenderOptions {
            width,
            height,
            camera: self.preset(),
            focal_mm: self.focal_mm.clamp(5.0, 500.0),
            background: Background::Solid([236, 239, 243]),
            show_path: self.show_path,
            supersample,
            camera_override: None,
        }
    }
}

/// What to draw: a motion, its scene, the frame, and an id that changes
/// whenever the motion or scene does (the render cache key).
pub struct ViewContent<'a> {
    pub id: u64,
    pub scene: &'a Arc<Scene>,
    pub motion: &'a Arc<Motion>,
    pub frame: usize,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct RenderKey {
    content: u64,
    frame: usize,
    width: u32,
    height: u32,
    options: RenderOptions,
}

struct RenderRequest {
    key: RenderKey,
    scene: Arc<Scene>,
    motion: Arc<Motion>,
}

type RenderResult = (RenderKey, Result<(u32, u32, Vec<u8>), String>, f32);

/// The render thread: takes the newest request, renders, answers.
struct RenderThread {
    tx: Sender<RenderRequest>,
    rx: Receiver<RenderResult>,
}

impl RenderThread {
    fn spawn(repaint: egui::Context) -> Option<Self> {
        let (tx, jobs) = channel::<RenderRequest>();
        let (done, rx) = channel();
        std::thread::Builder::new()
            .name("fingerwalk-viewport".into())
            .spawn(move || {
                while let Ok(mut req) = jobs.recv() {
                    // Skip to the newest request.
                    while let Ok(newer) = jobs.try_recv() {
                        req = newer;
                    }
                    let start = Instant::now();
                    let r = render::render_frame(
                        &req.scene,
                        &req.motion,
                        req.key.frame,
                        &req.key.options,
                    )
                    .map_err(|e| e.to_string());
                    let ms = start.elapsed().as_secs_f32() * 1000.0;
                    if done.send((req.key, r, ms)).is_err() {
                        return;
                    }
                    repaint.request_repaint();
                }
            })
            .ok()?;
        Some(Self { tx, rx })
    }
}

/// The viewport's texture and render state.
#[derive(Default)]
pub struct Viewport {
    texture: Option<egui::TextureHandle>,
    thread: Option<RenderThread>,
    requested: Option<RenderKey>,
    shown: Option<RenderKey>,
    /// Time of the last render (milliseconds), for the stats line.
    pub last_render_ms: Option<f32>,
    /// Renders done since start.
    pub renders: u64,
    error: Option<String>,
}

impl Viewport {
    /// True when the image on screen is the one last asked for.
    pub fn is_up_to_date(&self) -> bool {
        self.requested.is_some() && self.shown == self.requested
    }

    fn receive(&mut self, ctx: &egui::Context) {
        let Some(t) = &self.thread else {
            return;
        };
        while let Ok((key, result, ms)) = t.rx.try_recv() {
            self.renders += 1;
            self.last_render_ms = Some(ms);
            self.shown = Some(key);
            match result {
                Ok((w, h, px)) => {
                    let image =
                        egui::ColorImage::from_rgba_unmultiplied([w as usize, h as usize], &px);
                    match &mut self.texture {
                        Some(tex) => tex.set(image, TextureOptions::LINEAR),
                        None => {
                            self.texture =
                                Some(ctx.load_texture("viewport", image, TextureOptions::LINEAR))
                        }
                    }
                    self.error = None;
                }
                Err(e) => self.error = Some(e),
            }
        }
    }
}

pub fn viewport_ui(
    ui: &mut egui::Ui,
    vp: &mut Viewport,
    camera: &mut CameraSettings,
    content: Option<ViewContent<'_>>,
    interacting: bool,
) {
    ui.horizontal(|ui| {
        ui.label("Camera");
        egui::ComboBox::from_id_salt("viewport-camera")
            .selected_text(camera.preset().name())
            .show_ui(ui, |ui| {
                for p in CameraPreset::ALL {
                    if ui
                        .selectable_label(camera.preset() == p, p.name())
                        .clicked()
                    {
                        camera.preset = p.name().to_owned();
                    }
                }
            });
        ui.add(
            egui::DragValue::new(&mut camera.focal_mm)
                .range(10.0..=200.0)
                .speed(0.5)
                .suffix(" mm"),
        )
        .on_hover_text("Focal length (zoom); the wheel over the view changes it too");
        ui.checkbox(&mut camera.show_path, "Path");
        if let Some(ms) = vp.last_render_ms {
            ui.weak(format!("render {ms:.1} ms"));
        }
    });
    let avail = ui.available_size().max(EVec2::splat(16.0));
    let (rect, response) = ui.allocate_exact_size(avail, Sense::hover());
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            camera.focal_mm = (camera.focal_mm * (1.0 + scroll * 0.002)).clamp(10.0, 200.0);
        }
    }
    let painter = ui.painter_at(rect);
    let Some(content) = content else {
        painter.rect_filled(rect, 0.0, Color32::from_rgb(60, 64, 72));
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "no motion yet: record a take, or wait for synthesis",
            egui::FontId::proportional(15.0),
            Color32::from_gray(220),
        );
        return;
    };
    let ppp = ui.ctx().pixels_per_point();
    let w = (rect.width() * ppp).clamp(16.0, MAX_VIEW_PX) as u32;
    let h = (rect.height() * ppp).clamp(16.0, MAX_VIEW_PX) as u32;
    let options = camera.render_options(w, h, if interacting { 1 } else { 2 });
    let key = RenderKey {
        content: content.id,
        frame: content.frame,
        width: w,
        height: h,
        options,
    };
    if vp.thread.is_none() {
        vp.thread = RenderThread::spawn(ui.ctx().clone());
    }
    if vp.requested != Some(key)
        && let Some(t) = &vp.thread
    {
        let req = RenderRequest {
            key,
            scene: content.scene.clone(),
            motion: content.motion.clone(),
        };
        if t.tx.send(req).is_ok() {
            vp.requested = Some(key);
        }
    }
    vp.receive(ui.ctx());
    if let Some(t) = &vp.texture {
        painter.image(
            t.id(),
            rect,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            Color32::WHITE,
        );
    }
    if let Some(e) = &vp.error {
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            format!("cannot render: {e}"),
            egui::FontId::proportional(14.0),
            Color32::RED,
        );
    }
}
