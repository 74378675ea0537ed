//! The finger-walking pad: multi-touch (egui touch events), a mouse and
//! keyboard fallback, an alternate-feet mode for one button or a pen, the
//! steering strip along the bottom, and fading trails (left foot green,
//! right foot red). The pad only reports what fingers did
//! ([`PadEvent`]s, in normalised pad positions); which finger is which
//! foot is decided by the [`Recorder`](fingerwalk_core::session::recorder::Recorder),
//! so recording and practice agree, and any other input source records the
//! same way.
//!
//! | pad metres        | normalised | screen                               |
//! | ----------------- | ---------- | ------------------------------------ |
//! | origin (0, 0)     | (0, 0)     | centre of the feet area (the root)   |
//! | +x                | +x         | right                                |
//! | +y (forward)      | +y         | up                                   |
//! | [`PAD_HEIGHT_M`]  | 1          | the feet area's height               |
//! | y < -0.06         | y < -0.5   | the steering strip below it          |

use std::collections::{BTreeSet, VecDeque};

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2 as EVec2};
use fingerwalk_core::session::{Contact, ContactId, Edit, Foot, FootPositionChange};
use glam::Vec2;

pub use fingerwalk_core::session::recorder::PAD_HEIGHT_M;
use fingerwalk_core::session::recorder::{PadEvent, PointerPhase, STRIP_FRACTION};

use super::commands::Command;

/// How long a trail point stays visible.
const TRAIL_SECS: f64 = 1.5;
/// Keyboard steering rate.
const KEY_STEER_RAD_PER_SEC: f32 = 0.7;
/// Seconds a steering key is held before it turns at the full rate: a tap
/// nudges, a hold turns (a 2 s hold turns about 70 degrees).
const KEY_STEER_RAMP_SECS: f32 = 0.6;
/// Wheel steering: degrees a notch of the wheel turns (egui scrolls a
/// notch as `line_scroll_speed` points), a few so that a spin of the wheel
/// is a gentle curve, not a tight loop.
pub const WHEEL_STEER_DEG_PER_NOTCH: f32 = 2.5;

/// Finger ids of the mouse buttons (touch ids are offset past them).
const MOUSE_FINGER: [u64; 2] = [1_000_000, 1_000_001];

pub const LEFT_COLOR: Color32 = Color32::from_rgb(60, 200, 90);
pub const RIGHT_COLOR: Color32 = Color32::from_rgb(235, 70, 60);

pub fn foot_color(foot: Foot) -> Color32 {
    match foot {
        Foot::Left => LEFT_COLOR,
        Foot::Right => RIGHT_COLOR,
    }
}

/// Where the pad is on screen and how it maps to pad metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadGeometry {
    pub rect: Rect,
    pub strip: Rect,
    centre: Pos2,
    m_per_pt: f32,
}

impl PadGeometry {
    pub fn new(rect: Rect) -> Self {
        let strip_h = rect.height() * STRIP_FRACTION;
        let feet = Rect::from_min_max(rect.min, Pos2::new(rect.max.x, rect.max.y - strip_h));
        let strip = Rect::from_min_max(Pos2::new(rect.min.x, rect.max.y - strip_h), rect.max);
        Self {
            rect,
            strip,
            centre: feet.center(),
            m_per_pt: PAD_HEIGHT_M / feet.height().max(1.0),
        }
    }

    pub fn pad_from_screen(&self, p: Pos2) -> Vec2 {
        Vec2::new(
            (p.x - self.centre.x) * self.m_per_pt,
            (self.centre.y - p.y) * self.m_per_pt,
        )
    }

    /// The normalised pad position of a screen point (the recorder's
    /// coordinates: pad metres over [`PAD_HEIGHT_M`]).
    pub fn normalised_from_screen(&self, p: Pos2) -> Vec2 {
        self.pad_from_screen(p) / PAD_HEIGHT_M
    }

    pub fn screen_from_pad(&self, v: Vec2) -> Pos2 {
        Pos2::new(
            self.centre.x + v.x / self.m_per_pt,
            self.centre.y - v.y / self.m_per_pt,
        )
    }

    pub fn in_strip(&self, p: Pos2) -> bool {
        self.strip.contains(p)
    }
}

#[derive(Clone, Copy, Debug)]
struct TrailPoint {
    time: f64,
    pad_m: Vec2,
}

/// What the app tells the pad each frame.
pub struct PadView<'a> {
    /// Ground position of each foot that is down (from the recorder).
    pub feet_down_ground_m: [Option<Vec2>; 2],
    pub pad_to_ground_scale: f32,
    pub recording: bool,
    /// Recording, but the take starts at the first touch, still to come.
    pub waiting_for_touch: bool,
    /// The window has keyboard focus (the keys steer only then).
    pub has_focus: bool,
    /// No modal dialog is open: the keys and the wheel are the pad's.
    pub input_enabled: bool,
    /// Show how to walk forward: a drawn finger sliding back.
    pub walk_hint: bool,
    /// Room to leave below the pad (points): its help text's height, so
    /// that a short window shrinks the pad rather than cutting the help.
    pub reserve_below_pt: f32,
    pub yaw_rad: f32,
    pub alternate_feet: bool,
    /// The contact selected on the timeline, drawn and draggable when not
    /// recording.
    pub selected: Option<(Foot, &'a Contact)>,
    /// UI clock (seconds).
    pub now: f64,
}

#[derive(Default)]
pub struct PadOutput {
    /// What the pointers did, stamped with the UI clock.
    pub events: Vec<PadEvent>,
    /// Turn asked by the keys and the wheel this frame (radians, positive
    /// turns left).
    pub steer_rad: f32,
    pub commands: Vec<Command>,
}

/// The pad's own state between frames.
#[derive(Default)]
pub struct PadPanel {
    trails: [VecDeque<TrailPoint>; 2],
    touches: BTreeSet<u64>,
    mouse_down: [bool; 2],
    /// The foot the next press is in alternate-feet mode.
    alternate_left_next: bool,
    last_touch_time: Option<f64>,
    footprint_drag: Option<ContactId>,
    /// How long the steering key has been held (seconds), and which way.
    key_held: Option<(f32, f32)>,
    /// Last frame's geometry (the smoke test replays touches onto it).
    pub geometry: Option<PadGeometry>,
    /// Last frame showed how to walk forward.
    pub hint_shown: bool,
}

impl PadPanel {
    fn next_alternate(&mut self) -> Foot {
        self.alternate_left_next = !self.alternate_left_next;
        if self.alternate_left_next {
            Foot::Left
        } else {
            Foot::Right
        }
    }
}

/// The pad panel: reads touches, mouse, keys and wheel, draws the pad.
pub fn pad_ui(ui: &mut egui::Ui, pad: &mut PadPanel, view: &PadView<'_>) -> PadOutput {
    let mut out = PadOutput::default();
    let width = ui.available_width().max(120.0);
    // The help text below keeps its room (a short window shrinks the pad).
    let height = (width * 1.25).min((ui.available_height() - view.reserve_below_pt).max(160.0));
    let (rect, response) =
        ui.allocate_exact_size(EVec2::new(width, height), Sense::click_and_drag());
    let geo = PadGeometry::new(rect);
    pad.geometry = Some(geo);
    pad.hint_shown = view.walk_hint;
    let scale = view.pad_to_ground_scale.max(1e-6);

    let (events, pointer_pos, buttons, dt, scroll) = ui.input(|i| {
        (
            i.events.clone(),
            i.pointer.interact_pos().or(i.pointer.hover_pos()),
            [
                (
                    i.pointer.button_down(egui::PointerButton::Primary),
                    i.pointer.button_pressed(egui::PointerButton::Primary),
                ),
                (
                    i.pointer.button_down(egui::PointerButton::Secondary),
                    i.pointer.button_pressed(egui::PointerButton::Secondary),
                ),
            ],
            i.stable_dt.min(0.1),
            i.smooth_scroll_delta,
        )
    });
    let text_focus = ui.ctx().text_edit_focused();

    // Touches: the first ones that land on the pad are ours.
    let event = |pointer: u64, phase: PointerPhase, p: Option<Pos2>| PadEvent {
        pointer,
        phase,
        position: p.map_or(Vec2::NAN, |p| geo.normalised_from_screen(p)),
        time_secs: view.now,
    };
    for ev in &events {
        if let egui::Event::Touch { id, phase, pos, .. } = ev {
            pad.last_touch_time = Some(view.now);
            let finger = id.0.saturating_add(2_000_000);
            let at = Some(*pos);
            match phase {
                egui::TouchPhase::Start if rect.contains(*pos) => {
                    pad.touches.insert(finger);
                    let foot = view.alternate_feet.then(|| pad.next_alternate());
                    out.events
                        .push(event(finger, PointerPhase::Down { foot }, at));
                }
                egui::TouchPhase::Move if pad.touches.contains(&finger) => {
                    out.events.push(event(finger, PointerPhase::Move, at));
                }
                egui::TouchPhase::End if pad.touches.remove(&finger) => {
                    out.events.push(event(finger, PointerPhase::Up, at));
                }
                egui::TouchPhase::Cancel if pad.touches.remove(&finger) => {
                    out.events.push(event(finger, PointerPhase::Cancel, at));
                }
                _ => {}
            }
        }
    }
    // egui-winit also turns the first touch into pointer events: the mouse
    // fallback stays off while touches are in use.
    let touch_active =
        !pad.touches.is_empty() || pad.last_touch_time.is_some_and(|t| view.now - t < 0.5);

    // Dragging the selected contact's footprint (not while recording).
    let selected = view.selected.filter(|_| !view.recording);
    if let (Some((_, contact)), Some(p)) = (selected, pointer_pos)
        && buttons[0].1
        && pad.footprint_drag.is_none()
        && !touch_active
    {
        let near = contact
            .samples
            .iter()
            .any(|s| geo.screen_from_pad(s.pad_position / scale).distance(p) < 14.0);
        if near {
            pad.footprint_drag = Some(contact.id);
            out.commands.push(Command::BeginDrag);
        }
    }
    if let Some(id) = pad.footprint_drag {
        if buttons[0].0 {
            let delta_pt = ui.input(|i| i.pointer.delta());
            if delta_pt != EVec2::ZERO {
                let d = Vec2::new(delta_pt.x, -delta_pt.y) * geo.m_per_pt * scale;
                out.commands.push(Command::Edit(Edit::MoveFootPosition {
                    id,
                    change: FootPositionChange::Offset { delta_m: d },
                }));
            }
        } else {
            pad.footprint_drag = None;
            out.commands.push(Command::EndDrag);
        }
    }

    // Mouse fallback: left button = left foot, right button = right foot
    // (or alternate feet with one button); the cursor is the foot.
    if pad.footprint_drag.is_none() && !touch_active {
        for (k, &(down, pressed)) in buttons.iter().enumerate() {
            let finger = MOUSE_FINGER[k];
            match (pad.mouse_down[k], down, pointer_pos) {
                (false, true, Some(p)) if pressed && rect.contains(p) => {
                    let foot = if view.alternate_feet {
                        pad.next_alternate()
                    } else if k == 0 {
                        Foot::Left
                    } else {
                        Foot::Right
                    };
                    pad.mouse_down[k] = true;
                    let phase = PointerPhase::Down { foot: Some(foot) };
                    out.events.push(event(finger, phase, Some(p)));
                }
                (true, true, Some(p)) => {
                    let p = p.clamp(rect.min, rect.max);
                    out.events.push(event(finger, PointerPhase::Move, Some(p)));
                }
                (true, false, p) => {
                    pad.mouse_down[k] = false;
                    let p = p.map(|p| p.clamp(rect.min, rect.max));
                    out.events.push(event(finger, PointerPhase::Up, p));
                }
                _ => {}
            }
        }
    }

    // Steering from keys (while recording) and the wheel over the pad.
    if view.recording && !text_focus && view.input_enabled {
        let (left, right) = ui.input(|i| {
            (
                i.key_down(egui::Key::A) || i.key_down(egui::Key::ArrowLeft),
                i.key_down(egui::Key::D) || i.key_down(egui::Key::ArrowRight),
            )
        });
        let dir = f32::from(u8::from(left)) - f32::from(u8::from(right));
        pad.key_held = match pad.key_held {
            _ if dir == 0.0 => None,
            Some((held, d)) if d == dir => Some((held + dt, dir)),
            _ => Some((0.0, dir)),
        };
        if let Some((held, dir)) = pad.key_held {
            out.steer_rad += dir * key_turn(held, dt);
        }
    } else {
        pad.key_held = None;
    }
    if response.hovered() && view.input_enabled && scroll.y != 0.0 {
        let pt_per_notch = ui.ctx().options(|o| o.input_options.line_scroll_speed);
        out.steer_rad += wheel_turn(scroll.y, pt_per_notch);
    }

    update_trails(pad, view, scale);
    draw_pad(ui, pad, view, &geo, scale);
    out
}

/// The turn (radians) `scroll_pt` points of wheel scroll ask for, when a
/// notch is `pt_per_notch` points: [`WHEEL_STEER_DEG_PER_NOTCH`] a notch.
pub fn wheel_turn(scroll_pt: f32, pt_per_notch: f32) -> f32 {
    scroll_pt / pt_per_notch.max(1.0) * WHEEL_STEER_DEG_PER_NOTCH.to_radians()
}

/// The turn (radians) a steering key held for `held_secs` adds over the
/// next `dt_secs`: the rate rises smoothly from zero to
/// [`KEY_STEER_RAD_PER_SEC`] over [`KEY_STEER_RAMP_SECS`], so that how long
/// the user steers sets how much the character turns.
pub fn key_turn(held_secs: f32, dt_secs: f32) -> f32 {
    // The integral of the smoothstep ramp from held to held + dt.
    let ramp_integral = |t: f32| {
        let u = (t / KEY_STEER_RAMP_SECS).clamp(0.0, 1.0);
        // Integral of 3u^2 - 2u^3 over u, scaled by the ramp length, plus
        // the full rate after the ramp.
        KEY_STEER_RAMP_SECS * (u.powi(3) - 0.5 * u.powi(4)) + (t - KEY_STEER_RAMP_SECS).max(0.0)
    };
    KEY_STEER_RAD_PER_SEC * (ramp_integral(held_secs + dt_secs) - ramp_integral(held_secs))
}

fn update_trails(pad: &mut PadPanel, view: &PadView<'_>, scale: f32) {
    for (k, trail) in pad.trails.iter_mut().enumerate() {
        if let Some(g) = view.feet_down_ground_m[k] {
            let pad_m = g / scale;
            let moved = trail
                .back()
                .is_none_or(|b| (b.pad_m - pad_m).length() > 1e-5 || view.now - b.time > 0.05);
            if moved {
                trail.push_back(TrailPoint {
                    time: view.now,
                    pad_m,
                });
            }
        }
        while trail
            .front()
            .is_some_and(|p| view.now - p.time > TRAIL_SECS)
        {
            trail.pop_front();
        }
    }
}

fn draw_pad(ui: &egui::Ui, pad: &PadPanel, view: &PadView<'_>, geo: &PadGeometry, scale: f32) {
    let painter = ui.painter_at(geo.rect);
    let rect = geo.rect;
    painter.rect_filled(rect, 6.0, Color32::from_rgb(28, 31, 36));
    // Grid every 2 pad cm, the root cross and the forward direction.
    let grid = Color32::from_rgb(48, 52, 60);
    let step_m = 0.02;
    for i in -10..=10 {
        let v = i as f32 * step_m;
        let x = geo.screen_from_pad(Vec2::new(v, 0.0)).x;
        let y = geo.screen_from_pad(Vec2::new(0.0, v)).y;
        if x > rect.min.x && x < rect.max.x {
            painter.line_segment(
                [Pos2::new(x, rect.min.y), Pos2::new(x, geo.strip.min.y)],
                Stroke::new(1.0, grid),
            );
        }
        if y > rect.min.y && y < geo.strip.min.y {
            painter.line_segment(
                [Pos2::new(rect.min.x, y), Pos2::new(rect.max.x, y)],
                Stroke::new(1.0, grid),
            );
        }
    }
    let c = geo.screen_from_pad(Vec2::ZERO);
    let axis = Color32::from_rgb(110, 118, 130);
    painter.line_segment(
        [c - EVec2::new(8.0, 0.0), c + EVec2::new(8.0, 0.0)],
        Stroke::new(1.5, axis),
    );
    painter.arrow(c, EVec2::new(0.0, -28.0), Stroke::new(1.5, axis));

    // Steering strip with the current facing.
    painter.rect_filled(geo.strip, 0.0, Color32::from_rgb(40, 44, 56));
    painter.text(
        geo.strip.center_top() + EVec2::new(0.0, 3.0),
        egui::Align2::CENTER_TOP,
        "steering strip: slide left / right",
        egui::FontId::proportional(11.0),
        Color32::from_rgb(150, 156, 170),
    );
    let yaw_deg = view.yaw_rad.to_degrees();
    let marker_x = (geo.strip.center().x - yaw_deg / 180.0 * geo.strip.width() * 0.5)
        .clamp(geo.strip.min.x, geo.strip.max.x);
    painter.line_segment(
        [
            Pos2::new(marker_x, geo.strip.center().y),
            Pos2::new(marker_x, geo.strip.max.y - 2.0),
        ],
        Stroke::new(3.0, Color32::from_rgb(90, 150, 255)),
    );

    // What the pad needs from the user.
    let notice = if view.waiting_for_touch {
        Some((
            "recording: the take starts at the first touch",
            Color32::from_rgb(255, 200, 60),
        ))
    } else if !view.has_focus {
        Some((
            "no keyboard focus: click to steer with keys",
            Color32::from_rgb(240, 150, 90),
        ))
    } else {
        None
    };
    let labels = PadLabels::new(rect);
    if let Some((text, col)) = notice {
        // Below the REC mark, wrapped to the pad's width.
        let galley = painter.layout(
            text.to_owned(),
            egui::FontId::proportional(12.0),
            col,
            labels.banner.width(),
        );
        let at = egui::pos2(
            labels.banner.center().x - 0.5 * galley.size().x,
            labels.banner.min.y,
        );
        painter.galley(at, galley, col);
    }
    if view.walk_hint {
        draw_walk_hint(&painter, geo);
    }

    // The selected contact's foot path (draggable).
    if let Some((foot, contact)) = view.selected.filter(|_| !view.recording) {
        let pts: Vec<Pos2> = contact
            .samples
            .iter()
            .map(|s| geo.screen_from_pad(s.pad_position / scale))
            .collect();
        let col = foot_color(foot);
        if pts.len() > 1 {
            painter.add(egui::Shape::line(pts.clone(), Stroke::new(3.0, col)));
        }
        for p in pts.first().into_iter().chain(pts.last()) {
            painter.circle_stroke(*p, 7.0, Stroke::new(2.0, col));
        }
    }

    // Trails, older points fading.
    for (k, trail) in pad.trails.iter().enumerate() {
        let col = if k == 0 { LEFT_COLOR } else { RIGHT_COLOR };
        let pts: Vec<(f64, Pos2)> = trail
            .iter()
            .map(|p| (p.time, geo.screen_from_pad(p.pad_m)))
            .collect();
        for w in pts.windows(2) {
            let age = (view.now - w[1].0) / TRAIL_SECS;
            let alpha = (1.0 - age).clamp(0.0, 1.0) as f32;
            painter.line_segment(
                [w[0].1, w[1].1],
                Stroke::new(4.0, col.gamma_multiply(alpha)),
            );
        }
        if let Some(g) = view.feet_down_ground_m[k] {
            painter.circle_filled(geo.screen_from_pad(g / scale), 9.0, col);
        }
    }
    if view.recording {
        painter.circle_filled(
            labels.rec.left_center() + EVec2::new(6.0, 0.0),
            6.0,
            Color32::from_rgb(230, 40, 40),
        );
        painter.text(
            labels.rec.left_center() + EVec2::new(18.0, 0.0),
            egui::Align2::LEFT_CENTER,
            "REC",
            egui::FontId::proportional(13.0),
            Color32::from_rgb(230, 80, 80),
        );
    }
}

/// Where the pad's own labels go: the REC mark in the top-left corner and
/// the banner (what the pad needs from the user) in a row below it, so
/// that the two never overlap however narrow the pad is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadLabels {
    pub rec: Rect,
    pub banner: Rect,
}

impl PadLabels {
    pub fn new(pad: Rect) -> Self {
        let rec = Rect::from_min_size(pad.min + EVec2::new(8.0, 6.0), EVec2::new(52.0, 18.0));
        let banner = Rect::from_min_max(
            Pos2::new(pad.min.x + 8.0, rec.max.y + 2.0),
            Pos2::new(pad.max.x - 8.0, rec.max.y + 34.0),
        );
        Self { rec, banner }
    }
}

/// How to walk forward, drawn on the pad: a finger planted ahead of the
/// root, an arrow sliding it back towards the body (as on a treadmill),
/// and the words.
fn draw_walk_hint(painter: &egui::Painter, geo: &PadGeometry) {
    let col = Color32::from_rgb(120, 190, 255);
    let from = geo.screen_from_pad(Vec2::new(0.012, 0.035));
    let to = geo.screen_from_pad(Vec2::new(0.012, -0.02));
    painter.circle_stroke(from, 11.0, Stroke::new(2.0, col));
    painter.circle_filled(from, 4.0, col);
    painter.arrow(
        from + EVec2::new(0.0, 14.0),
        to - from - EVec2::new(0.0, 14.0),
        Stroke::new(3.0, col),
    );
    let text_at = Pos2::new(geo.rect.center().x, geo.strip.min.y - 6.0);
    let galley = painter.layout(
        "slide the planted finger back to walk".to_owned(),
        egui::FontId::proportional(13.0),
        col,
        geo.rect.width() - 16.0,
    );
    let at = Pos2::new(
        text_at.x - 0.5 * galley.size().x,
        text_at.y - galley.size().y,
    );
    painter.rect_filled(
        Rect::from_min_size(at, galley.size()).expand(3.0),
        3.0,
        Color32::from_black_alpha(160),
    );
    painter.galley(at, galley, col);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_key_turns_by_how_long_it_is_held() {
        // Frame by frame at 60 fps, as the pad adds it up.
        let turn = |secs: f32| {
            let dt = 1.0 / 60.0;
            (0..(secs / dt).round() as usize)
                .map(|i| key_turn(i as f32 * dt, dt))
                .sum::<f32>()
                .to_degrees()
        };
        let tap = turn(0.1);
        let two = turn(2.0);
        assert!(tap < 1.0, "a tap nudges: {tap} degrees");
        assert!((55.0..90.0).contains(&two), "a 2 s hold: {two} degrees");
        // After the ramp the rate is the limit.
        let rate = key_turn(5.0, 1.0);
        assert!((rate - KEY_STEER_RAD_PER_SEC).abs() < 1e-5);
    }

    #[test]
    fn a_wheel_notch_steers_a_few_degrees() {
        // egui's default: 40 points a notch.
        let notch = wheel_turn(40.0, 40.0).to_degrees();
        assert!((2.0..=4.0).contains(&notch), "{notch} degrees a notch");
        // 36 notches, the spin that made tight loops, is a quarter turn.
        let spin = wheel_turn(36.0 * 40.0, 40.0).to_degrees();
        assert!((70.0..=110.0).contains(&spin), "{spin} degrees");
    }

    #[test]
    fn rec_never_overlaps_the_banner() {
        for w in [120.0, 180.0, 300.0, 520.0] {
            let pad = Rect::from_min_size(Pos2::new(5.0, 40.0), EVec2::new(w, w * 1.25));
            let l = PadLabels::new(pad);
            assert!(!l.rec.intersects(l.banner), "{w}: {l:?}");
            assert!(pad.contains_rect(l.rec) && pad.contains_rect(l.banner));
        }
    }

    #[test]
    fn pad_and_screen_round_trip() {
        let g = PadGeometry::new(Rect::from_min_size(
            Pos2::new(10.0, 20.0),
            EVec2::new(300.0, 400.0),
        ));
        for v in [Vec2::ZERO, Vec2::new(0.03, -0.02), Vec2::new(-0.05, 0.05)] {
            assert!((g.pad_from_screen(g.screen_from_pad(v)) - v).length() < 1e-6);
        }
        // Up on screen is forward on the pad; the strip is at the bottom.
        let c = g.screen_from_pad(Vec2::ZERO);
        assert!(g.pad_from_screen(c - EVec2::new(0.0, 10.0)).y > 0.0);
        assert!(g.in_strip(Pos2::new(100.0, 415.0)));
        assert!(!g.in_strip(c));
        // The strip on screen is the recorder's strip: normalised y < -0.5.
        let strip_top = Pos2::new(100.0, g.strip.min.y);
        let n = |dy: f32| g.normalised_from_screen(strip_top + EVec2::new(0.0, dy)).y;
        assert!((n(0.0) + 0.5).abs() < 1e-5, "{}", n(0.0));
        assert!(n(1.0) < fingerwalk_core::session::recorder::STRIP_TOP);
        assert!(n(-1.0) > fingerwalk_core::session::recorder::STRIP_TOP);
    }
}
