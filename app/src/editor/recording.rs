//! Turning finger input into a take while recording: contact intervals
//! from touch-down to lift-off with their pad samples, the steering curve
//! from the third finger (or keys, or the wheel), and the raw touch log.
//! Pure (no egui): the pad panel feeds it [`PadEvent`]s with times, and it
//! hands out one [`InputFrame`] per recorded frame for the live stream.

use std::collections::BTreeMap;

use fingerwalk_core::features::InputFrame;
use fingerwalk_core::session::{
    Contact, ContactId, Contacts, Foot, Interpolation, Invalid, Metadata, PadSample, Session,
    SessionParts, SteeringKey, TouchEvent, TouchPhase,
};
use glam::Vec2;

/// Pad metres of horizontal steering-finger motion per radian of turn: a
/// 10 cm swipe across the strip turns about 90 degrees.
pub const STEER_RAD_PER_PAD_M: f32 = 15.0;
/// A steering key is written at most every this many frames while turning.
const KEY_EVERY_FRAMES: usize = 3;
/// Yaw changes smaller than this (radians) write no key.
const KEY_EPSILON_RAD: f32 = 1e-3;

/// Settings of one recording.
#[derive(Clone, Debug, PartialEq)]
pub struct RecorderConfig {
    pub fps: f32,
    /// Ground metres per pad metre.
    pub pad_to_ground_scale: f32,
    pub style: Option<String>,
    pub start_yaw_rad: f32,
    pub name: String,
}

/// One thing a finger (or the mouse, or a key) did on the pad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PadEvent {
    /// A finger touched the pad at `pad_m` (pad metres, x right, y up).
    /// `in_strip`: it landed in the steering strip. `foot`: the foot it
    /// must be (mouse buttons, alternate-feet mode), or None to choose by
    /// side.
    Down {
        finger: u64,
        pad_m: Vec2,
        in_strip: bool,
        foot: Option<Foot>,
    },
    Move {
        finger: u64,
        pad_m: Vec2,
    },
    Up {
        finger: u64,
        pad_m: Vec2,
    },
    /// Turn by `delta_rad` (keys, wheel); positive turns left.
    Steer {
        delta_rad: f32,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    Foot(Foot),
    Steering,
    /// A third foot finger: ignored until it lifts.
    Ignored,
}

#[derive(Clone, Copy, Debug)]
struct Finger {
    role: Role,
    last_pad_m: Vec2,
}

#[derive(Clone, Debug)]
struct OpenContact {
    start_secs: f32,
    samples: Vec<PadSample>,
}

/// A take being recorded.
#[derive(Clone, Debug)]
pub struct Recorder {
    config: RecorderConfig,
    fingers: BTreeMap<u64, Finger>,
    open: [Option<OpenContact>; 2],
    closed: [Vec<Contact>; 2],
    next_id: u64,
    yaw_rad: f32,
    keys: Vec<SteeringKey>,
    last_key_frame: usize,
    touch_log: Vec<TouchEvent>,
    /// Frames handed out so far (frame 0 is the start pose, never stepped).
    frames_out: usize,
    last_time_secs: f32,
}

impl Recorder {
    pub fn new(config: RecorderConfig) -> Self {
        let yaw = if config.start_yaw_rad.is_finite() {
            config.start_yaw_rad
        } else {
            0.0
        };
        Self {
            keys: vec![SteeringKey::new(0.0, yaw, Interpolation::Smooth)],
            config,
            fingers: BTreeMap::new(),
            open: [None, None],
            closed: [Vec::new(), Vec::new()],
            next_id: 1,
            yaw_rad: yaw,
            last_key_frame: 0,
            touch_log: Vec::new(),
            frames_out: 1,
            last_time_secs: 0.0,
        }
    }

    pub fn config(&self) -> &RecorderConfig {
        &self.config
    }

    pub fn yaw_rad(&self) -> f32 {
        self.yaw_rad
    }

    pub fn elapsed_secs(&self) -> f32 {
        self.last_time_secs
    }

    /// The ground position (metres, pad frame) of each foot that is down.
    pub fn feet_down(&self) -> [Option<Vec2>; 2] {
        [0, 1].map(|k| {
            self.open[k]
                .as_ref()
                .and_then(|c| c.samples.last())
                .map(|s| s.pad_position)
        })
    }

    /// Contacts finished so far, per foot.
    pub fn closed_contacts(&self, foot: Foot) -> &[Contact] {
        &self.closed[foot.index()]
    }

    /// Start time of the open contact of `foot`, if it is down.
    pub fn open_since(&self, foot: Foot) -> Option<f32> {
        self.open[foot.index()].as_ref().map(|c| c.start_secs)
    }

    /// Handles one event at `time_secs` (seconds since the take started;
    /// times are clamped so that they never run backwards).
    pub fn handle(&mut self, time_secs: f32, event: PadEvent) {
        let t = self.clock(time_secs);
        let scale = self.config.pad_to_ground_scale;
        match event {
            PadEvent::Down {
                finger,
                pad_m,
                in_strip,
                foot,
            } => {
                if self.fingers.contains_key(&finger) || !finite(pad_m) {
                    return;
                }
                self.log(t, finger, TouchPhase::Down, pad_m);
                let role = self.assign(pad_m, in_strip, foot);
                self.fingers.insert(
                    finger,
                    Finger {
                        role,
                        last_pad_m: pad_m,
                    },
                );
                if let Role::Foot(f) = role {
                    let k = f.index();
                    // Contacts of a foot may not touch: start just after the
                    // previous one if a finger re-lands at once.
                    let after_prev = self.closed[k].last().map_or(0.0, |c| c.end_secs + 1e-3);
                    let start = t.max(after_prev);
                    self.open[k] = Some(OpenContact {
                        start_secs: start,
                        samples: vec![PadSample {
                            time_secs: start,
                            pad_position: pad_m * scale,
                        }],
                    });
                }
            }
            PadEvent::Move { finger, pad_m } => {
                if !finite(pad_m) {
                    return;
                }
                let Some(state) = self.fingers.get(&finger).copied() else {
                    return;
                };
                self.log(t, finger, TouchPhase::Move, pad_m);
                match state.role {
                    Role::Foot(f) => self.sample(f, t, pad_m * scale),
                    Role::Steering => {
                        let dx = pad_m.x - state.last_pad_m.x;
                        // Moving right turns right (negative yaw).
                        self.yaw_rad -= dx * STEER_RAD_PER_PAD_M;
                    }
                    Role::Ignored => {}
                }
                if let Some(s) = self.fingers.get_mut(&finger) {
                    s.last_pad_m = pad_m;
                }
            }
            PadEvent::Up { finger, pad_m } => {
                let Some(state) = self.fingers.remove(&finger) else {
                    return;
                };
                let pad_m = if finite(pad_m) {
                    pad_m
                } else {
                    state.last_pad_m
                };
                self.log(t, finger, TouchPhase::Up, pad_m);
                if let Role::Foot(f) = state.role {
                    self.sample(f, t, pad_m * scale);
                    self.close(f, t);
                }
            }
            PadEvent::Steer { delta_rad } => {
                if delta_rad.is_finite() {
                    self.yaw_rad += delta_rad;
                }
            }
        }
    }

    /// The network inputs of every frame whose time has passed by
    /// `time_secs` and was not handed out yet (frames 1, 2, ...: the stream
    /// starts at frame 0), each with the target facing to steer towards.
    pub fn advance(&mut self, time_secs: f32) -> Vec<(InputFrame, f32)> {
        let t = self.clock(time_secs);
        let fps = self.config.fps;
        let mut out = Vec::new();
        while (self.frames_out as f32) / fps <= t {
            let i = self.frames_out;
            self.key_frame(i);
            let mut input = InputFrame {
                target_yaw: self.yaw_rad,
                ..Default::default()
            };
            for (k, pos) in self.feet_down().into_iter().enumerate() {
                if let Some(p) = pos {
                    input.contact[k] = true;
                    input.pad[k] = p;
                }
            }
            out.push((input, self.yaw_rad));
            self.frames_out += 1;
        }
        out
    }

    /// Ends the take at `time_secs`: feet still down are lifted there, and
    /// the take becomes a session (at least two frames long).
    pub fn finish(mut self, time_secs: f32) -> Result<Session, Invalid> {
        let fps = self.config.fps;
        let t = self.clock(time_secs).max(1.0 / fps);
        let fingers: Vec<(u64, Finger)> = self.fingers.iter().map(|(k, v)| (*k, *v)).collect();
        for (finger, state) in fingers {
            self.handle(
                t,
                PadEvent::Up {
                    finger,
                    pad_m: state.last_pad_m,
                },
            );
        }
        let last_frame = (t * fps).floor() as usize;
        self.key_frame(last_frame);
        // A tap stretched to one frame may end just after the last event.
        let t = self
            .closed
            .iter()
            .flatten()
            .map(|c| c.end_secs)
            .fold(t, f32::max);
        let [left, right] = self.closed;
        let mut keys = self.keys;
        keys.retain(|k| k.time_secs <= t);
        let parts = SessionParts {
            fps,
            duration_secs: t,
            pad_to_ground_scale: self.config.pad_to_ground_scale,
            style: self.config.style,
            metadata: Metadata {
                name: self.config.name,
                created_by: format!("fingerwalk {} editor", env!("CARGO_PKG_VERSION")),
                ..Default::default()
            },
            contacts: Contacts { left, right },
            steering: keys,
            touch_log: Some(self.touch_log),
        };
        Session::from_parts(parts)
    }

    fn clock(&mut self, time_secs: f32) -> f32 {
        if time_secs.is_finite() && time_secs > self.last_time_secs {
            self.last_time_secs = time_secs;
        }
        self.last_time_secs
    }

    fn log(&mut self, t: f32, finger: u64, phase: TouchPhase, pad_m: Vec2) {
        self.touch_log.push(TouchEvent {
            time_secs: t,
            finger: u32::try_from(finger).unwrap_or(u32::MAX),
            phase,
            pad_position: pad_m,
        });
    }

    /// Which role a new finger gets: the steering strip's finger, else a
    /// free foot (the asked one, or by side at touch-down), else none.
    fn assign(&self, pad_m: Vec2, in_strip: bool, asked: Option<Foot>) -> Role {
        let taken = |f: Foot| self.open[f.index()].is_some();
        let steering_taken = self.fingers.values().any(|f| f.role == Role::Steering);
        if in_strip && asked.is_none() {
            return if steering_taken {
                Role::Ignored
            } else {
                Role::Steering
            };
        }
        if let Some(f) = asked {
            return if taken(f) {
                Role::Ignored
            } else {
                Role::Foot(f)
            };
        }
        let by_side = if pad_m.x < 0.0 {
            Foot::Left
        } else {
            Foot::Right
        };
        match (taken(Foot::Left), taken(Foot::Right)) {
            (false, false) => Role::Foot(by_side),
            (true, false) => Role::Foot(Foot::Right),
            (false, true) => Role::Foot(Foot::Left),
            (true, true) => Role::Ignored,
        }
    }

    fn sample(&mut self, foot: Foot, t: f32, ground_m: Vec2) {
        let Some(c) = self.open[foot.index()].as_mut() else {
            return;
        };
        let t = t.max(c.start_secs);
        match c.samples.last_mut() {
            Some(last) if last.time_secs >= t => last.pad_position = ground_m,
            _ => c.samples.push(PadSample {
                time_secs: t,
                pad_position: ground_m,
            }),
        }
    }

    fn close(&mut self, foot: Foot, t: f32) {
        let k = foot.index();
        let Some(c) = self.open[k].take() else {
            return;
        };
        // A tap shorter than half a frame is noise; a short one is
        // stretched to one frame so it reaches the networks.
        let min = 1.0 / self.config.fps;
        if t - c.start_secs < 0.5 * min {
            return;
        }
        let end = t.max(c.start_secs + min * 0.999);
        let id = ContactId(self.next_id);
        self.next_id += 1;
        self.closed[k].push(Contact {
            id,
            start_secs: c.start_secs,
            end_secs: end,
            samples: c.samples,
        });
    }

    /// Writes steering keys at frame `i` if the yaw moved: a hold key one
    /// frame before a turn starts (so the curve does not lean into it
    /// early), then a key every few frames while it turns.
    fn key_frame(&mut self, i: usize) {
        let fps = self.config.fps;
        let Some(last) = self.keys.last().copied() else {
            return;
        };
        if (self.yaw_rad - last.yaw_rad).abs() <= KEY_EPSILON_RAD
            || i < self.last_key_frame + KEY_EVERY_FRAMES
        {
            return;
        }
        let t = i as f32 / fps;
        if i >= self.last_key_frame + 2 * KEY_EVERY_FRAMES {
            let hold_t = (i - 1) as f32 / fps;
            if hold_t > last.time_secs {
                self.keys.push(SteeringKey::new(
                    hold_t,
                    last.yaw_rad,
                    Interpolation::Smooth,
                ));
            }
        }
        if self.keys.last().is_none_or(|k| k.time_secs < t) {
            self.keys
                .push(SteeringKey::new(t, self.yaw_rad, Interpolation::Smooth));
            self.last_key_frame = i;
        }
    }
}

fn finite(v: Vec2) -> bool {
    v.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec() -> Recorder {
        Recorder::new(RecorderConfig {
            fps: 30.0,
            pad_to_ground_scale: 10.0,
            style: None,
            start_yaw_rad: 0.0,
            name: "test".into(),
        })
    }

    fn down(finger: u64, x: f32, y: f32) -> PadEvent {
        PadEvent::Down {
            finger,
            pad_m: Vec2::new(x, y),
            in_strip: false,
            foot: None,
        }
    }

    #[test]
    fn two_fingers_make_alternating_contacts() {
        let mut r = rec();
        r.handle(0.0, down(1, -0.01, 0.02));
        r.handle(
            0.3,
            PadEvent::Move {
                finger: 1,
                pad_m: Vec2::new(-0.01, -0.01),
            },
        );
        // Frames handed out reflect the fingers at the time of the call.
        let frames = r.advance(0.35);
        assert_eq!(frames.len(), 10);
        assert!(frames.iter().all(|(f, _)| f.contact[0] && !f.contact[1]));
        assert!((frames[0].0.pad[0] - Vec2::new(-0.1, -0.1)).length() < 1e-5);
        r.handle(0.4, down(2, 0.01, 0.03));
        r.handle(
            0.5,
            PadEvent::Up {
                finger: 1,
                pad_m: Vec2::new(-0.01, -0.02),
            },
        );
        let frames = r.advance(0.5);
        assert_eq!(frames.len(), 5);
        assert!(frames.iter().all(|(f, _)| !f.contact[0] && f.contact[1]));
        r.handle(
            0.9,
            PadEvent::Up {
                finger: 2,
                pad_m: Vec2::new(0.01, -0.02),
            },
        );
        let s = r.finish(1.0).unwrap();
        assert_eq!(s.contacts(Foot::Left).len(), 1);
        assert_eq!(s.contacts(Foot::Right).len(), 1);
        let l = &s.contacts(Foot::Left)[0];
        assert_eq!((l.start_secs, l.end_secs), (0.0, 0.5));
        // Ground metres: pad metres times the scale.
        assert!((l.samples[0].pad_position - Vec2::new(-0.1, 0.2)).length() < 1e-5);
        assert_eq!(s.touch_log().map(<[_]>::len), Some(5));
        assert!((s.duration_secs() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_strip_finger_steers() {
        let mut r = rec();
        r.handle(
            0.0,
            PadEvent::Down {
                finger: 7,
                pad_m: Vec2::new(0.0, -0.05),
                in_strip: true,
                foot: None,
            },
        );
        r.advance(0.5);
        r.handle(
            0.5,
            PadEvent::Move {
                finger: 7,
                pad_m: Vec2::new(-0.05, -0.05),
            },
        );
        assert!(r.yaw_rad() > 0.7, "moving left turns left: {}", r.yaw_rad());
        r.advance(1.0);
        let s = r.finish(1.0).unwrap();
        assert!(s.contacts(Foot::Left).is_empty());
        assert!(s.steering().keys().len() >= 2);
        assert!((s.facing_at(1.0) - 0.75).abs() < 1e-3);
        assert!(s.facing_at(0.2).abs() < 1e-3, "held until the turn");
    }

    #[test]
    fn quick_relanding_does_not_overlap() {
        let mut r = rec();
        r.handle(0.0, down(1, -0.01, 0.0));
        r.handle(
            0.2,
            PadEvent::Up {
                finger: 1,
                pad_m: Vec2::new(-0.01, 0.0),
            },
        );
        r.handle(0.2, down(3, -0.01, 0.0));
        r.handle(
            0.1,
            PadEvent::Steer {
                delta_rad: f32::NAN,
            },
        );
        let s = r.finish(0.5).unwrap();
        assert_eq!(s.contacts(Foot::Left).len(), 2);
    }

    #[test]
    fn mouse_buttons_pick_the_foot() {
        let mut r = rec();
        r.handle(
            0.0,
            PadEvent::Down {
                finger: 100,
                pad_m: Vec2::new(-0.02, 0.0),
                in_strip: true,
                foot: Some(Foot::Right),
            },
        );
        assert!(r.feet_down()[1].is_some());
        r.handle(0.1, PadEvent::Steer { delta_rad: 0.2 });
        let s = r.finish(0.3).unwrap();
        assert_eq!(s.contacts(Foot::Right).len(), 1);
        assert!((s.facing_at(0.3) - 0.2).abs() < 1e-4);
    }
}
