//! The export dialog: glTF (.glb or .gltf), BVH or PNG frames, with a frame
//! range, a frame rate (the take's, or resampled), in place or with root
//! motion, raw or cleaned motion, and the file name. Exports run on a thread with progress; the dialog says
//! clearly when they are done or why they failed. Outputs are written to
//! a temporary file and renamed by the writers, so a failed export leaves
//! no partial file.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, channel};

use anyhow::Context as _;
use fingerwalk_core::resample;
use fingerwalk_core::rig::Rig;
use fingerwalk_core::{Motion, Rigid, Vec3};
use fingerwalk_exporters::render::{self, Scene};

use super::viewport::CameraSettings;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ExportFormat {
    Glb,
    Gltf,
    Bvh,
    Png,
}

impl ExportFormat {
    pub const ALL: [ExportFormat; 4] = [Self::Glb, Self::Gltf, Self::Bvh, Self::Png];

    pub fn label(self) -> &'static str {
        match self {
            Self::Glb => "glTF binary (.glb)",
            Self::Gltf => "glTF (.gltf + .bin)",
            Self::Bvh => "BVH (.bvh)",
            Self::Png => "PNG frames (folder)",
        }
    }

    fn extension(self) -> Option<&'static str> {
        match self {
            Self::Glb => Some("glb"),
            Self::Gltf => Some("gltf"),
            Self::Bvh => Some("bvh"),
            Self::Png => None,
        }
    }
}

/// Export options, kept between runs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ExportSettings {
    pub format: ExportFormat,
    /// The output file (or folder, for PNG frames).
    pub path: String,
    /// First frame, numbered from 1.
    pub first_frame: usize,
    /// Last frame (inclusive); 0 = the end of the take.
    pub last_frame: usize,
    /// Remove the horizontal root motion (the character walks on the spot).
    pub in_place: bool,
    /// Export the raw network output instead of the foot-locked motion.
    pub raw: bool,
    pub png_width: u32,
    pub png_height: u32,
    /// Frame rate of the export; 0 = the take's own (no resampling).
    pub fps: f32,
}

/// Frame rates offered besides the take's own.
pub const FPS_PRESETS: [f32; 5] = [24.0, 25.0, 30.0, 50.0, 60.0];

impl Default for ExportSettings {
    fn default() -> Self {
        Self {
            format: ExportFormat::Glb,
            path: "take.glb".to_owned(),
            first_frame: 1,
            last_frame: 0,
            in_place: false,
            raw: false,
            png_width: 1280,
            png_height: 720,
            fps: 0.0,
        }
    }
}

/// What the dialog exports.
pub struct ExportSource {
    pub raw: Arc<Motion>,
    pub cleaned: Arc<Motion>,
    pub contacts: Option<[Vec<bool>; 2]>,
    pub camera: CameraSettings,
}

struct ExportJob {
    done: Arc<AtomicUsize>,
    total: usize,
    rx: Receiver<Result<String, String>>,
}

/// The dialog's state.
#[derive(Default)]
pub struct ExportDialog {
    pub open: bool,
    job: Option<ExportJob>,
    /// The last export's outcome: Ok(message) or Err(message).
    pub result: Option<Result<String, String>>,
}

impl ExportDialog {
    pub fn is_running(&self) -> bool {
        self.job.is_some()
    }

    /// Collects a finished export (call every frame).
    pub fn poll(&mut self) {
        if let Some(job) = &self.job
            && let Ok(r) = job.rx.try_recv()
        {
            self.result = Some(r);
            self.job = None;
        }
    }

    /// Starts exporting `source` with `settings` on a thread.
    pub fn start(
        &mut self,
        settings: &ExportSettings,
        source: ExportSource,
        repaint: egui::Context,
    ) {
        let motion = if settings.raw {
            source.raw
        } else {
            source.cleaned
        };
        let total = frame_range(settings, motion.frame_count()).map_or(1, |(a, b)| {
            if settings.format == ExportFormat::Png {
                let fps = export_fps(settings, motion.fps());
                resample::frame_count(b - a + 1, motion.fps(), fps)
            } else {
                1
            }
        });
        let done = Arc::new(AtomicUsize::new(0));
        let (tx, rx) = channel();
        let settings = settings.clone();
        let done_w = done.clone();
        let spawned = std::thread::Builder::new()
            .name("fingerwalk-export".into())
            .spawn(move || {
                let r = run_export(
                    &motion,
                    &settings,
                    source.contacts.as_ref(),
                    &source.camera,
                    &done_w,
                )
                .map_err(|e| format!("{e:#}"));
                let _ = tx.send(r);
                repaint.request_repaint();
            });
        match spawned {
            Ok(_) => {
                self.result = None;
                self.job = Some(ExportJob { done, total, rx });
            }
            Err(e) => self.result = Some(Err(format!("cannot start the export: {e}"))),
        }
    }
}

/// 0-based inclusive frame range of the settings for a take of `frames`.
pub fn frame_range(s: &ExportSettings, frames: usize) -> anyhow::Result<(usize, usize)> {
    if frames == 0 {
        anyhow::bail!("the take has no frames");
    }
    let first = s.first_frame.max(1);
    let last = if s.last_frame == 0 {
        frames
    } else {
        s.last_frame.min(frames)
    };
    if first > last {
        anyhow::bail!("the frame range {first}..{last} is empty (the take has frames 1..{frames})");
    }
    Ok((first - 1, last - 1))
}

/// The frame rate an export is written at.
pub fn export_fps(s: &ExportSettings, take_fps: f32) -> f32 {
    if s.fps > 0.0 { s.fps } else { take_fps }
}

/// Frames `first..=last` of `motion`, optionally with the horizontal root
/// motion removed.
pub fn prepare_motion(
    motion: &Motion,
    first: usize,
    last: usize,
    in_place: bool,
) -> anyhow::Result<Motion> {
    let sk = motion.skeleton();
    let nj = sk.len();
    let mut translations = Vec::with_capacity((last - first + 1) * nj);
    let mut rotations = Vec::with_capacity((last - first + 1) * nj);
    let root = Rig::detect(sk).map(|r| r.hips).unwrap_or(0);
    let mut world: Vec<Rigid> = Vec::new();
    let mut start_pos = None;
    for f in first..=last {
        let mut t = motion.translations(f).to_vec();
        if in_place && root < nj {
            motion.world_transforms(f, &mut world);
            let p = world[root].translation;
            let p0 = *start_pos.get_or_insert(p);
            let offset_world = Vec3::new(p.x - p0.x, 0.0, p.z - p0.z);
            let parent_rot = sk
                .parent(root)
                .map_or(fingerwalk_core::Quat::IDENTITY, |j| world[j].rotation);
            t[root] -= parent_rot.inverse() * offset_world;
        }
        translations.extend_from_slice(&t);
        rotations.extend_from_slice(motion.rotations(f));
    }
    Ok(Motion::new(
        motion.name(),
        motion.fps(),
        sk.clone(),
        translations,
        rotations,
    )?)
}

/// Exports; returns the message to show. `done` counts written frames.
pub fn run_export(
    motion: &Motion,
    s: &ExportSettings,
    contacts: Option<&[Vec<bool>; 2]>,
    camera: &CameraSettings,
    done: &AtomicUsize,
) -> anyhow::Result<String> {
    let path = PathBuf::from(s.path.trim());
    if path.as_os_str().is_empty() {
        anyhow::bail!("choose a file name to export to");
    }
    let (first, last) = frame_range(s, motion.frame_count())?;
    let m = prepare_motion(motion, first, last, s.in_place)?;
    let source_frames = m.frame_count();
    let fps = export_fps(s, m.fps());
    let m = resample::resample(&m, fps).context("cannot export at this frame rate")?;
    let frames = m.frame_count();
    let fps_label = format!("{} fps", fps_text(fps));
    match s.format {
        ExportFormat::Glb | ExportFormat::Gltf | ExportFormat::Bvh => {
            let path = with_extension(&path, s.format);
            let gltf = s.format != ExportFormat::Bvh;
            if gltf {
                fingerwalk_exporters::gltf_writer::write_file(&m, &path)
                    .map_err(anyhow::Error::from)
            } else {
                fingerwalk_core::bvh::write_file(&m, &path).map_err(anyhow::Error::from)
            }
            .with_context(|| format!("{}: export failed", path.display()))?;
            done.store(1, Ordering::Relaxed);
            // glTF keys are in seconds: Blender places them by its scene
            // frame rate, which its importer leaves as it is.
            let hint = if gltf {
                format!(
                    "; set Blender's frame rate to {} before importing",
                    fps_text(fps)
                )
            } else {
                String::new()
            };
            Ok(format!(
                "wrote {} ({frames} frames, {fps_label}{hint})",
                path.display()
            ))
        }
        ExportFormat::Png => {
            std::fs::create_dir_all(&path)
                .with_context(|| format!("{}: cannot create the folder", path.display()))?;
            let sliced = contacts.map(|c| {
                [0, 1].map(|k| {
                    let take: Vec<bool> = c[k]
                        .iter()
                        .skip(first)
                        .take(source_frames)
                        .copied()
                        .collect();
                    resample::resample_flags(&take, motion.fps(), fps)
                })
            });
            let scene = Scene::new(&m, sliced.as_ref());
            let name = if m.name().is_empty() {
                "take"
            } else {
                m.name()
            };
            let name: String = name
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            for f in 0..frames {
                // The viewport's camera: its preset, or its orbit around the
                // character at this frame.
                let opts = camera.render_options_at(&scene.path, f, s.png_width, s.png_height, 2);
                let (w, h, px) = render::render_frame(&scene, &m, f, &opts)?;
                let png = render::encode_png(w, h, &px)?;
                let out = render::frame_path(&path, &name, f);
                fingerwalk_core::atomic::write(&out, &png)
                    .with_context(|| format!("{}: cannot write", out.display()))?;
                done.store(f + 1, Ordering::Relaxed);
            }
            Ok(format!(
                "wrote {frames} frames ({fps_label}) to {} ({})",
                path.display(),
                render::frame_path(Path::new(""), &name, 0).display()
            ))
        }
    }
}

/// `24`, `29.97`: a frame rate without trailing zeros.
fn fps_text(fps: f32) -> String {
    let t = format!("{fps:.3}");
    t.trim_end_matches('0').trim_end_matches('.').to_owned()
}

fn with_extension(path: &Path, format: ExportFormat) -> PathBuf {
    match format.extension() {
        Some(ext)
            if path
                .extension()
                .is_none_or(|e| !e.eq_ignore_ascii_case(ext)) =>
        {
            PathBuf::from(format!("{}.{ext}", path.to_string_lossy()))
        }
        _ => path.to_path_buf(),
    }
}

/// The dialog window. `source` is None while there is nothing to export.
pub fn export_dialog_ui(
    ctx: &egui::Context,
    dlg: &mut ExportDialog,
    settings: &mut ExportSettings,
    source: Option<ExportSource>,
    frames: usize,
    take_fps: f32,
) {
    dlg.poll();
    if !dlg.open {
        return;
    }
    let mut open = dlg.open;
    let mut start = false;
    egui::Window::new("Export")
        .open(&mut open)
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            egui::Grid::new("export-grid")
                .num_columns(2)
                .show(ui, |ui| {
                    ui.label("Format");
                    egui::ComboBox::from_id_salt("export-format")
                        .selected_text(settings.format.label())
                        .show_ui(ui, |ui| {
                            for f in ExportFormat::ALL {
                                if ui
                                    .selectable_label(settings.format == f, f.label())
                                    .clicked()
                                {
                                    settings.format = f;
                                    if let Some(ext) = f.extension() {
                                        let p = PathBuf::from(&settings.path);
                                        settings.path =
                                            p.with_extension(ext).to_string_lossy().into_owned();
                                    } else {
                                        let p = PathBuf::from(&settings.path);
                                        settings.path =
                                            p.with_extension("").to_string_lossy().into_owned()
                                                + "_frames";
                                    }
                                }
                            }
                        });
                    ui.end_row();
                    ui.label(if settings.format == ExportFormat::Png {
                        "Folder"
                    } else {
                        "File"
                    });
                    ui.add(egui::TextEdit::singleline(&mut settings.path).desired_width(320.0));
                    ui.end_row();
                    ui.label("Frames");
                    ui.horizontal(|ui| {
                        ui.add(
                            egui::DragValue::new(&mut settings.first_frame)
                                .range(1..=frames.max(1)),
                        );
                        ui.label("to");
                        ui.add(
                            egui::DragValue::new(&mut settings.last_frame).range(0..=frames.max(1)),
                        );
                        ui.weak(format!("(0 = end; the take has {frames})"));
                    });
                    ui.end_row();
                    ui.label("Frame rate");
                    ui.horizontal(|ui| {
                        let current = if settings.fps > 0.0 {
                            format!("{} fps", fps_text(settings.fps))
                        } else {
                            format!("the take's ({} fps)", fps_text(take_fps))
                        };
                        egui::ComboBox::from_id_salt("export-fps")
                            .selected_text(current)
                            .show_ui(ui, |ui| {
                                ui.selectable_value(
                                    &mut settings.fps,
                                    0.0,
                                    format!("the take's ({} fps)", fps_text(take_fps)),
                                );
                                for f in FPS_PRESETS {
                                    ui.selectable_value(
                                        &mut settings.fps,
                                        f,
                                        format!("{} fps", fps_text(f)),
                                    );
                                }
                            });
                        ui.add(
                            egui::DragValue::new(&mut settings.fps)
                                .range(0.0..=resample::MAX_FPS)
                                .speed(0.1)
                                .suffix(" fps"),
                        )
                        .on_hover_text("0 = the take's own rate; other rates resample the motion");
                    });
                    ui.end_row();
                    ui.label("Root motion");
                    ui.horizontal(|ui| {
                        ui.radio_value(&mut settings.in_place, false, "with root motion");
                        ui.radio_value(&mut settings.in_place, true, "in place");
                    });
                    ui.end_row();
                    ui.label("Motion");
                    ui.horizontal(|ui| {
                        ui.radio_value(&mut settings.raw, false, "cleaned (foot lock)");
                        ui.radio_value(&mut settings.raw, true, "raw");
                    });
                    ui.end_row();
                    if settings.format == ExportFormat::Png {
                        ui.label("Size");
                        ui.horizontal(|ui| {
                            ui.add(egui::DragValue::new(&mut settings.png_width).range(16..=8192));
                            ui.label("x");
                            ui.add(egui::DragValue::new(&mut settings.png_height).range(16..=8192));
                            ui.weak("camera as in the viewport");
                        });
                        ui.end_row();
                    }
                });
            ui.separator();
            if let Some(job) = &dlg.job {
                let d = job.done.load(Ordering::Relaxed);
                ui.add(
                    egui::ProgressBar::new(d as f32 / job.total.max(1) as f32)
                        .text(format!("{d} / {}", job.total)),
                );
                ui.ctx().request_repaint();
            }
            match &dlg.result {
                Some(Ok(m)) => {
                    ui.colored_label(egui::Color32::from_rgb(80, 200, 100), format!("Done: {m}"));
                }
                Some(Err(e)) => {
                    ui.colored_label(egui::Color32::from_rgb(240, 90, 80), format!("Failed: {e}"));
                }
                None => {}
            }
            let can = source.is_some() && dlg.job.is_none();
            let button = ui.add_enabled(can, egui::Button::new("Export"));
            if source.is_none() {
                ui.weak("nothing to export yet (synthesis has not finished)");
            }
            start = button.clicked();
        });
    dlg.open = open;
    if start && let Some(src) = source {
        dlg.start(settings, src, ctx.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_checked() {
        let mut s = ExportSettings::default();
        assert_eq!(frame_range(&s, 10).ok(), Some((0, 9)));
        s.first_frame = 3;
        s.last_frame = 5;
        assert_eq!(frame_range(&s, 10).ok(), Some((2, 4)));
        s.first_frame = 8;
        assert!(frame_range(&s, 10).is_err());
        assert!(frame_range(&ExportSettings::default(), 0).is_err());
    }

    #[test]
    fn exports_resample_to_the_chosen_rate() {
        let dir = std::env::temp_dir().join(format!("fw-export-fps-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let session =
            fingerwalk_core::generator::generate(&fingerwalk_core::generator::GeneratorParams {
                duration_secs: 2.0,
                ..fingerwalk_core::generator::GeneratorParams::walk()
            });
        let mut model = fingerwalk_core::synth::Model::builtin().expect("model");
        let r = fingerwalk_core::synth::synthesize(&mut model, &session, Default::default())
            .expect("synth");
        let frames = r.cleaned.frame_count();
        let mut s = ExportSettings {
            format: ExportFormat::Bvh,
            path: dir.join("take24").to_string_lossy().into_owned(),
            fps: 24.0,
            ..ExportSettings::default()
        };
        let done = AtomicUsize::new(0);
        let cam = CameraSettings::default();
        let msg = run_export(&r.cleaned, &s, None, &cam, &done).expect("export");
        assert!(msg.contains("24 fps"), "{msg}");
        let back = fingerwalk_core::bvh::read_file(dir.join("take24.bvh"), Default::default())
            .expect("read back");
        assert!((back.fps() - 24.0).abs() < 1e-3, "{}", back.fps());
        assert_eq!(
            back.frame_count(),
            resample::frame_count(frames, 30.0, 24.0)
        );
        assert!((back.duration_secs() - r.cleaned.duration_secs()).abs() < 1.0 / 24.0);
        s.fps = 5000.0;
        s.path = dir.join("bad").to_string_lossy().into_owned();
        let e = run_export(&r.cleaned, &s, None, &cam, &done).expect_err("bad fps");
        assert!(format!("{e:#}").contains("frame rate"), "{e:#}");
        assert!(!dir.join("bad.bvh").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn extensions_follow_the_format() {
        assert_eq!(
            with_extension(Path::new("a/take"), ExportFormat::Glb),
            PathBuf::from("a/take.glb")
        );
        assert_eq!(
            with_extension(Path::new("a/take.GLB"), ExportFormat::Glb),
            PathBuf::from("a/take.GLB")
        );
        assert_eq!(
            with_extension(Path::new("x.glb"), ExportFormat::Bvh),
            PathBuf::from("x.glb.bvh")
        );
    }
}
