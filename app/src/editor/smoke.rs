//! The smoke run (`FINGERWALK_SMOKE_SCREENSHOT=out.png`): the real window
//! replays a scripted finger-walk as egui touch events on the pad (two
//! feet and a steering finger, from the procedural walk), records it,
//! waits for the synthesis, takes a screenshot through eframe, saves it
//! and quits. A CI script then checks that the picture is not blank.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::session::Foot;
use glam::Vec2;

use super::app::{EditorApp, PAD_TO_GROUND_SCALE};
use super::commands::Command;

/// Give up after this long (seconds).
const TIMEOUT_SECS: f64 = 300.0;
/// Length of the replayed walk.
const WALK_SECS: f32 = 4.0;

#[derive(Clone, Copy, Debug)]
struct ScriptedTouch {
    time_secs: f32,
    id: u64,
    phase: egui::TouchPhase,
    /// Pad metres, or None for "the steering strip at this x".
    pad_m: Vec2,
    in_strip: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    WaitModel,
    Replay,
    WaitSynth,
    Settle(u32),
    Shoot,
    WaitShot,
}

pub struct SmokeRun {
    path: PathBuf,
    phase: Phase,
    script: Vec<ScriptedTouch>,
    next: usize,
    replay_start: Option<f64>,
    started: Option<f64>,
    shot: Arc<Mutex<Option<Result<(), String>>>>,
}

impl SmokeRun {
    pub fn new(path: PathBuf) -> Self {
        Self {
            path,
            phase: Phase::WaitModel,
            script: script(),
            next: 0,
            replay_start: None,
            started: None,
            shot: Arc::new(Mutex::new(None)),
        }
    }
}

/// Touches of a procedural walk: each contact is one finger down, moving
/// with the samples, then up; a third finger in the strip turns left.
fn script() -> Vec<ScriptedTouch> {
    let session = generate(&GeneratorParams {
        duration_secs: WALK_SECS,
        ..GeneratorParams::walk()
    });
    let mut out = Vec::new();
    let mut id = 10;
    for foot in Foot::BOTH {
        for c in session.contacts(foot) {
            id += 1;
            let n = c.samples.len();
            for (i, s) in c.samples.iter().enumerate() {
                let phase = if i == 0 {
                    egui::TouchPhase::Start
                } else if i + 1 == n {
                    egui::TouchPhase::End
                } else {
                    egui::TouchPhase::Move
                };
                out.push(ScriptedTouch {
                    time_secs: s.time_secs,
                    id,
                    phase,
                    pad_m: s.pad_position / PAD_TO_GROUND_SCALE,
                    in_strip: false,
                });
            }
            if n == 1 {
                out.push(ScriptedTouch {
                    time_secs: c.end_secs,
                    id,
                    phase: egui::TouchPhase::End,
                    pad_m: c.samples[0].pad_position / PAD_TO_GROUND_SCALE,
                    in_strip: false,
                });
            }
        }
    }
    // Steering: slide 2 cm left between 1 s and 3 s.
    for i in 0..=20 {
        let t = 1.0 + i as f32 * 0.1;
        out.push(ScriptedTouch {
            time_secs: t,
            id: 1,
            phase: match i {
                0 => egui::TouchPhase::Start,
                20 => egui::TouchPhase::End,
                _ => egui::TouchPhase::Move,
            },
            pad_m: Vec2::new(-0.001 * i as f32, 0.0),
            in_strip: true,
        });
    }
    out.sort_by(|a, b| a.time_secs.total_cmp(&b.time_secs));
    out
}

/// Called from `raw_input_hook`: adds the touches that are due.
pub fn inject(app: &mut EditorApp, _ctx: &egui::Context, raw: &mut egui::RawInput) {
    let geometry = app.rt.pad.geometry;
    let Some(run) = &mut app.rt.smoke else {
        return;
    };
    let (Phase::Replay, Some(start), Some(now), Some(geo)) =
        (run.phase, run.replay_start, raw.time, geometry)
    else {
        return;
    };
    let elapsed = (now - start) as f32;
    while let Some(t) = run.script.get(run.next).filter(|t| t.time_secs <= elapsed) {
        let pos = if t.in_strip {
            let c = geo.strip.center();
            let x = geo.screen_from_pad(Vec2::new(t.pad_m.x, 0.0)).x;
            egui::pos2(x, c.y)
        } else {
            geo.screen_from_pad(t.pad_m)
        };
        raw.events.push(egui::Event::Touch {
            device_id: egui::TouchDeviceId(1),
            id: egui::TouchId(t.id),
            phase: t.phase,
            pos,
            force: None,
        });
        run.next += 1;
    }
}

/// Called after every frame: moves the run along.
pub fn drive(app: &mut EditorApp, ctx: &egui::Context) {
    let now = ctx.input(|i| i.time);
    let synthesis_current = app.synthesis_is_current();
    let viewport_ready = app.rt.viewport.is_up_to_date();
    let duration = app.session().duration_secs();
    let mut finished = false;
    let Some(run) = &mut app.rt.smoke else {
        return;
    };
    let started = *run.started.get_or_insert(now);
    if now - started > TIMEOUT_SECS {
        eprintln!("editor smoke: timed out in phase {:?}", run.phase);
        std::process::exit(2);
    }
    if let Some(e) = &app.rt.model_error {
        eprintln!("editor smoke: the model did not load: {e}");
        std::process::exit(2);
    }
    match run.phase {
        Phase::WaitModel => {
            if app.rt.model.is_some() && app.rt.pad.geometry.is_some() {
                run.phase = Phase::Replay;
                run.replay_start = Some(now);
                app.rt.queued.push(Command::StartRecording);
            }
        }
        Phase::Replay => {
            let end = run.script.last().map_or(0.0, |t| t.time_secs) + 0.3;
            let elapsed = run.replay_start.map_or(0.0, |s| (now - s) as f32);
            if run.next >= run.script.len() && elapsed > end {
                run.phase = Phase::WaitSynth;
                app.rt.queued.push(Command::StopRecording);
            }
        }
        Phase::WaitSynth => {
            if let Some(e) = &app.rt.synth_error {
                eprintln!("editor smoke: synthesis failed: {e}");
                std::process::exit(2);
            }
            if synthesis_current {
                run.phase = Phase::Settle(10);
                app.rt.queued.push(Command::Seek(duration * 0.5));
            }
        }
        Phase::Settle(0) if viewport_ready => run.phase = Phase::Shoot,
        Phase::Settle(0) => {}
        Phase::Settle(n) => run.phase = Phase::Settle(n - 1),
        Phase::Shoot => {
            let slot = run.shot.clone();
            let path = run.path.clone();
            ctx.request_screenshot(move |image| {
                let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
                let [w, h] = image.size;
                let r = fingerwalk_exporters::render::encode_png(w as u32, h as u32, &rgba)
                    .map_err(|e| e.to_string())
                    .and_then(|png| {
                        fingerwalk_core::atomic::write(&path, &png).map_err(|e| e.to_string())
                    });
                if let Ok(mut s) = slot.lock() {
                    *s = Some(r);
                }
            });
            run.phase = Phase::WaitShot;
        }
        Phase::WaitShot => {
            let done = run.shot.lock().ok().and_then(|s| s.clone());
            match done {
                Some(Ok(())) => {
                    let s = &app.rt.stats;
                    let session = app.rt.doc.session();
                    eprintln!(
                        "editor smoke: recorded {:.2} s, {} left and {} right contacts, {} steering keys; \
                         ui time per frame over the run: {}; frame cpu (ui + paint): {}; frame interval: {}{}; screenshot {}",
                        session.duration_secs(),
                        session.contacts(Foot::Left).len(),
                        session.contacts(Foot::Right).len(),
                        session.steering().keys().len(),
                        super::stats::summary(&s.all_ms),
                        super::stats::summary(&s.all_cpu_ms),
                        super::stats::summary(&s.all_interval_ms),
                        s.live_step_ms
                            .map(|(m, x)| format!(", live synth step mean {m:.2} ms max {x:.2} ms"))
                            .unwrap_or_default(),
                        run.path.display()
                    );
                    finished = true;
                }
                Some(Err(e)) => {
                    eprintln!("editor smoke: cannot save the screenshot: {e}");
                    std::process::exit(2);
                }
                None => {}
            }
        }
    }
    if finished {
        app.rt.smoke = None;
        app.allow_close_without_prompt();
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}
