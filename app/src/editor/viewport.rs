//! The central viewport: the software renderer's image of the current
//! frame (`fingerwalk_exporters::render::render_frame`, the one that writes
//! the PNG frames), uploaded as an egui texture at the viewport's pixel
//! size, so the animator sees exactly what a render shows. While playing,
//! recording or dragging it renders at half size with one sample per pixel
//! (see [`view_pixels`]); a still view is full size, 2x2 supersampled.
//!
//! Rendering runs on its own thread (latest request wins), so a slow
//! frame never stalls the UI: the view shows the newest finished image.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::Instant;

use egui::{Color32, Sense, TextureOptions, Vec2 as EVec2};
use fingerwalk_core::Motion;
use fingerwalk_exporters::render::camera::{ORBIT_DISTANCE_RANGE, ORBIT_PITCH_LIMIT, Orbit};
use fingerwalk_exporters::render::{self, Background, Camera, CameraPreset, RenderOptions, Scene};
use glam::Vec3;

/// Largest image rendered for the viewport (pixels per side).
const MAX_VIEW_PX: f32 = 2048.0;

/// While the image changes every frame (playing, recording, dragging), a
/// view wider than this renders at half its size per side with one sample
/// per pixel, and the texture is scaled up: a quarter of the pixels, so
/// the image keeps up with the take's frame rate (as Blender lowers its
/// viewport resolution while navigating). A still view renders at full
/// size, 2x2 supersampled: what the PNG export writes.
const INTERACTIVE_FULL_WIDTH_MAX: f32 = 720.0;

/// The render size of a view of `width` x `height` physical pixels.
pub fn view_pixels(width: f32, height: f32, interacting: bool) -> (u32, u32) {
    let scale = if interacting && width > INTERACTIVE_FULL_WIDTH_MAX {
        0.5
    } else {
        1.0
    };
    let side = |v: f32| (v * scale).round().clamp(16.0, MAX_VIEW_PX) as u32;
    (side(width), side(height))
}

/// Camera settings kept between runs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct CameraSettings {
    /// A [`CameraPreset`] name (`follow`, `side`, `front`, `three-quarter`).
    pub preset: String,
    pub focal_mm: f32,
    pub show_path: bool,
    /// Orbit mode: the camera circles a target that follows the character
    /// (left-drag orbits, right/middle-drag pans, the wheel zooms); the
    /// preset is ignored while it is on.
    pub orbit: bool,
    /// Orbit angles (degrees) and distance (metres) around the target.
    pub orbit_yaw_deg: f32,
    pub orbit_pitch_deg: f32,
    pub orbit_distance: f32,
    /// Pan offset of the orbit target from the character (metres).
    pub orbit_pan: [f32; 3],
}

/// The view "Reset view" goes back to: about where the follow preset looks
/// from at 35 mm (behind and to the side, a little above).
const ORBIT_DEFAULT_YAW: f32 = 135.0;
const ORBIT_DEFAULT_PITCH: f32 = 14.0;
const ORBIT_DEFAULT_DISTANCE: f32 = 4.0;

impl Default for CameraSettings {
    fn default() -> Self {
        Self {
            preset: CameraPreset::Follow.name().to_owned(),
            focal_mm: 35.0,
            show_path: true,
            orbit: false,
            orbit_yaw_deg: ORBIT_DEFAULT_YAW,
            orbit_pitch_deg: ORBIT_DEFAULT_PITCH,
            orbit_distance: ORBIT_DEFAULT_DISTANCE,
            orbit_pan: [0.0; 3],
        }
    }
}

/// The orbit camera: the eye `distance` from `target`, at `yaw` about +Y
/// (0 = on +Z, 90 = on +X) and `pitch` above the horizontal (degrees).
pub fn orbit_camera(
    target: Vec3,
    yaw_deg: f32,
    pitch_deg: f32,
    distance: f32,
    focal_mm: f32,
) -> Camera {
    Orbit {
        yaw_deg,
        pitch_deg,
        distance,
        pan: Vec3::ZERO,
        focal_mm,
    }
    .camera_around(target)
}

impl CameraSettings {
    pub fn preset(&self) -> CameraPreset {
        CameraPreset::parse(&self.preset).unwrap_or(CameraPreset::Follow)
    }

    fn focal(&self) -> f32 {
        self.focal_mm.clamp(5.0, 500.0)
    }

    /// Puts the orbit back to its default view (no pan).
    pub fn reset_orbit(&mut self) {
        let d = Self::default();
        self.orbit_yaw_deg = d.orbit_yaw_deg;
        self.orbit_pitch_deg = d.orbit_pitch_deg;
        self.orbit_distance = d.orbit_distance;
        self.orbit_pan = d.orbit_pan;
    }

    /// The orbit as the exporters place it (whether or not it is on).
    pub fn orbit_view(&self) -> Orbit {
        Orbit {
            yaw_deg: self.orbit_yaw_deg,
            pitch_deg: self.orbit_pitch_deg,
            distance: self.orbit_distance,
            pan: Vec3::from_array(self.orbit_pan),
            focal_mm: self.focal(),
        }
    }

    /// The orbit target at `frame` of a take whose character origins are
    /// `path`: the character's hips plus the pan offset.
    pub fn orbit_target(&self, path: &[Vec3], frame: usize) -> Vec3 {
        self.orbit_view().target(path, frame)
    }

    /// The camera placed by the orbit mode, or None when it is off.
    pub fn orbit_camera(&self, path: &[Vec3], frame: usize) -> Option<Camera> {
        self.orbit.then(|| self.orbit_view().camera(path, frame))
    }

    /// Turns the orbit by a drag of (`dx`, `dy`) points.
    pub fn orbit_by(&mut self, dx: f32, dy: f32) {
        self.orbit_yaw_deg = (self.orbit_yaw_deg - dx * 0.4).rem_euclid(360.0);
        self.orbit_pitch_deg =
            (self.orbit_pitch_deg + dy * 0.4).clamp(-ORBIT_PITCH_LIMIT, ORBIT_PITCH_LIMIT);
    }

    /// Pans the orbit target by a drag of (`dx`, `dy`) points in a view
    /// `view_width` points wide, so the floor under the target follows the
    /// pointer.
    pub fn pan_by(&mut self, dx: f32, dy: f32, view_width: f32) {
        let cam = orbit_camera(
            Vec3::ZERO,
            self.orbit_yaw_deg,
            self.orbit_pitch_deg,
            self.orbit_distance,
            self.focal(),
        );
        let forward = (cam.target - cam.eye).normalize_or(Vec3::NEG_Z);
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(forward);
        // Metres per point at the target's depth.
        let scale = self.orbit_distance * 36.0 / self.focal() / view_width.max(1.0);
        let pan = Vec3::from_array(self.orbit_pan) + (-right * dx + up * dy) * scale;
        self.orbit_pan = pan.to_array();
    }

    /// Zooms the orbit: positive `scroll` (wheel up) comes closer.
    pub fn zoom_by(&mut self, scroll: f32) {
        self.orbit_distance = (self.orbit_distance * (1.0 - scroll * 0.002).clamp(0.5, 2.0))
            .clamp(*ORBIT_DISTANCE_RANGE.start(), *ORBIT_DISTANCE_RANGE.end());
    }

    /// The render options for frame `frame` of a take whose character
    /// origins are `path`: the orbit camera when it is on, else the preset.
    pub fn render_options_at(
        &self,
        path: &[Vec3],
        frame: usize,
        width: u32,
        height: u32,
        supersample: u32,
    ) -> RenderOptions {
        RenderOptions {
            camera_override: self.orbit_camera(path, frame),
            ..self.render_options(width, height, supersample)
        }
    }

    /// The render options for an image of `width` x `height` pixels, with
    /// the preset camera (see [`Self::render_options_at`] for the orbit).
    pub fn render_options(&self, width: u32, height: u32, supersample: u32) -> RenderOptions {
        RenderOptions {
            width,
            height,
            camera: self.preset(),
            focal_mm: self.focal(),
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
    /// A line drawn over the view's top left (the loop preview's repeat
    /// and seam).
    pub caption: Option<String>,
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
    empty_message: &str,
    interacting: bool,
) {
    ui.horizontal(|ui| {
        ui.label("Camera");
        egui::ComboBox::from_id_salt(super::ids::CAMERA_COMBO)
            .selected_text(if camera.orbit {
                "orbit"
            } else {
                camera.preset().name()
            })
            .show_ui(ui, |ui| {
                for p in CameraPreset::ALL {
                    if ui
                        .selectable_label(!camera.orbit && camera.preset() == p, p.name())
                        .clicked()
                    {
                        camera.preset = p.name().to_owned();
                        camera.orbit = false;
                    }
                }
                if ui
                    .selectable_label(camera.orbit, "orbit")
                    .on_hover_text("Left-drag orbits, right- or middle-drag pans, the wheel zooms")
                    .clicked()
                {
                    camera.orbit = true;
                }
            });
        if camera.orbit
            && ui
                .button("Reset view")
                .on_hover_text("Back to the default orbit, centred on the character")
                .clicked()
        {
            camera.reset_orbit();
        }
        ui.add(
            egui::DragValue::new(&mut camera.focal_mm)
                .range(10.0..=200.0)
                .speed(0.5)
                .suffix(" mm"),
        )
        .on_hover_text(
            "Focal length (zoom); the wheel over the view changes it too \
             (in orbit mode the wheel changes the distance)",
        );
        ui.checkbox(&mut camera.show_path, "Path");
        if let Some(ms) = vp.last_render_ms {
            ui.weak(format!("render {ms:.1} ms"));
        }
    });
    let avail = ui.available_size().max(EVec2::splat(16.0));
    let sense = if camera.orbit {
        Sense::drag()
    } else {
        Sense::hover()
    };
    let (rect, response) = ui.allocate_exact_size(avail, sense);
    let mut interacting = interacting;
    if camera.orbit && response.dragged() {
        let d = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Primary) {
            camera.orbit_by(d.x, d.y);
        } else if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            camera.pan_by(d.x, d.y, rect.width());
        }
        interacting = true;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            if camera.orbit {
                camera.zoom_by(scroll);
            } else {
                camera.focal_mm = (camera.focal_mm * (1.0 + scroll * 0.002)).clamp(10.0, 200.0);
            }
        }
    }
    let painter = ui.painter_at(rect);
    let Some(content) = content else {
        painter.rect_filled(rect, 0.0, Color32::from_rgb(60, 64, 72));
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            empty_message,
            egui::FontId::proportional(15.0),
            Color32::from_gray(220),
        );
        return;
    };
    let ppp = ui.ctx().pixels_per_point();
    let (w, h) = view_pixels(rect.width() * ppp, rect.height() * ppp, interacting);
    let mut options = camera.render_options_at(
        &content.scene.path,
        content.frame,
        w,
        h,
        if interacting { 1 } else { 2 },
    );
    // A character larger or smaller than the built-in body: the orbit
    // looks at its hips from a distance scaled with it (the preset
    // cameras scale in the renderer).
    if camera.orbit && content.scene.size != 1.0 {
        options.camera_override = Some(camera.orbit_view().camera_scaled(
            &content.scene.path,
            content.frame,
            content.scene.size,
        ));
    }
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
    if let Some(c) = &content.caption {
        painter.text(
            rect.left_top() + EVec2::new(8.0, 8.0),
            egui::Align2::LEFT_TOP,
            c,
            egui::FontId::proportional(14.0),
            Color32::from_rgb(255, 220, 120),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-4
    }

    #[test]
    fn interactive_views_render_smaller() {
        assert_eq!(view_pixels(1200.0, 700.0, false), (1200, 700));
        assert_eq!(view_pixels(1200.0, 700.0, true), (600, 350));
        // Small views stay sharp; sizes stay within the renderer's range.
        assert_eq!(view_pixels(640.0, 400.0, true), (640, 400));
        assert_eq!(view_pixels(5.0, 9000.0, false), (16, 2048));
    }

    #[test]
    fn orbit_angles_place_the_eye() {
        let t = Vec3::new(1.0, 0.9, -2.0);
        let cam = orbit_camera(t, 0.0, 0.0, 5.0, 35.0);
        assert!(close(cam.eye, t + Vec3::Z * 5.0), "{:?}", cam.eye);
        assert_eq!(cam.target, t);
        let cam = orbit_camera(t, 90.0, 0.0, 5.0, 35.0);
        assert!(close(cam.eye, t + Vec3::X * 5.0), "{:?}", cam.eye);
        // Pitch is clamped short of straight up, so look-at stays defined.
        let cam = orbit_camera(t, 0.0, 120.0, 5.0, 35.0);
        assert!(cam.eye.y < t.y + 5.0 && cam.eye.y > t.y + 4.9);
        assert!(((cam.eye - t).length() - 5.0).abs() < 1e-4);
    }

    #[test]
    fn orbit_target_follows_the_character_and_projects_to_the_centre() {
        let path = vec![Vec3::ZERO, Vec3::new(2.0, 0.0, 3.0)];
        let mut s = CameraSettings {
            orbit: true,
            ..CameraSettings::default()
        };
        assert!(close(s.orbit_target(&path, 1), Vec3::new(2.0, 0.9, 3.0)));
        // Past the end holds the last frame; an empty path uses the origin.
        assert!(close(s.orbit_target(&path, 9), Vec3::new(2.0, 0.9, 3.0)));
        assert!(close(s.orbit_target(&[], 0), Vec3::Y * 0.9));
        for (yaw, pitch) in [(0.0, 0.0), (135.0, 14.0), (-60.0, 70.0), (200.0, -30.0)] {
            s.orbit_yaw_deg = yaw;
            s.orbit_pitch_deg = pitch;
            let cam = s.orbit_camera(&path, 1).expect("orbit is on");
            let (x, y, _) = cam.project(cam.target, 320, 180).expect("in front");
            assert!(
                (x - 160.0).abs() < 1e-2 && (y - 90.0).abs() < 1e-2,
                "{yaw} {pitch}: {x} {y}"
            );
        }
    }

    #[test]
    fn pan_moves_the_target_in_the_view_plane_and_reset_clears_it() {
        let path = [Vec3::ZERO];
        let mut s = CameraSettings {
            orbit: true,
            orbit_yaw_deg: 0.0,
            orbit_pitch_deg: 0.0,
            ..CameraSettings::default()
        };
        let before = s.orbit_camera(&path, 0).expect("orbit is on");
        // Dragging right moves the scene right: the target goes left (-X
        // when looking down -Z); dragging down raises it.
        s.pan_by(10.0, 0.0, 320.0);
        let after = s.orbit_camera(&path, 0).expect("orbit is on");
        assert!(after.target.x < before.target.x);
        assert!(close(after.eye - after.target, before.eye - before.target));
        s.pan_by(0.0, 10.0, 320.0);
        assert!(s.orbit_pan[1] > 0.0);
        // A point that was under the pointer stays under it.
        let p = before.target;
        let (x0, _, _) = before.project(p, 320, 180).expect("in front");
        let mut s2 = s.clone();
        s2.orbit_pan = [0.0; 3];
        s2.pan_by(10.0, 0.0, 320.0);
        let cam = s2.orbit_camera(&path, 0).expect("orbit is on");
        let (x1, _, _) = cam.project(p, 320, 180).expect("in front");
        assert!((x1 - x0 - 10.0).abs() < 0.5, "{x0} {x1}");
        s.zoom_by(100.0);
        assert!(s.orbit_distance < ORBIT_DEFAULT_DISTANCE);
        s.reset_orbit();
        assert_eq!(s.orbit_pan, [0.0; 3]);
        assert_eq!(s.orbit_distance, ORBIT_DEFAULT_DISTANCE);
    }

    #[test]
    fn presets_are_untouched_when_orbit_is_off() {
        let s = CameraSettings::default();
        let path = [Vec3::new(1.0, 0.0, 1.0)];
        assert_eq!(s.orbit_camera(&path, 0), None);
        assert_eq!(
            s.render_options_at(&path, 0, 64, 48, 1),
            s.render_options(64, 48, 1)
        );
        let on = CameraSettings {
            orbit: true,
            ..s.clone()
        };
        assert!(
            on.render_options_at(&path, 0, 64, 48, 1)
                .camera_override
                .is_some()
        );
    }

    #[test]
    fn old_settings_load_with_orbit_off() {
        let s: CameraSettings =
            serde_json::from_str(r#"{"preset":"side","focal_mm":50.0,"show_path":false}"#)
                .expect("parses");
        assert!(!s.orbit);
        assert_eq!(s.orbit_distance, ORBIT_DEFAULT_DISTANCE);
        assert_eq!(s.preset(), CameraPreset::Side);
    }
}
