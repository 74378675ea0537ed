//! Recording: what fingers do on a pad becomes a take. Contact intervals
//! run from touch-down to lift-off with their pad samples, the steering
//! curve comes from a finger in the steering strip (or keys, or the
//! wheel), and the raw touch log is kept.
//!
//! UI-free: any input source (touch on the editor's pad, the mouse, a
//! phone used as a remote pad) reports the same [`PadEvent`]s, and the
//! [`Recorder`] decides which finger is which foot, so that every source
//! records the same way. While recording it hands out one [`InputFrame`]
//! per frame for the live synthesis stream.
//!
//! Pad coordinates of an event are normalised by the pad's feet area:
//!
//! | normalised pad position   | meaning                                       |
//! | ------------------------- | --------------------------------------------- |
//! | (0, 0)                    | centre of the feet area (the character root)  |
//! | +x                        | right                                         |
//! | +y                        | forward (up on the screen)                    |
//! | y from -0.5 to 0.5        | the feet area's height (x in the same unit)   |
//! | y below -0.5              | the steering strip along the pad's bottom     |
//!
//! One normalised unit is [`PAD_HEIGHT_M`] pad metres (a phone-sized
//! pad); the session's pad-to-ground scale turns pad metres into ground
//! metres.

use std::collections::BTreeMap;

use glam::Vec2;

use super::{
    Contact, ContactId, Contacts, Foot, Interpolation, Invalid, Metadata, PadSample, Session,
    SessionParts, SteeringKey, TouchEvent, TouchPhase,
};
use crate::features::InputFrame;

/// Height of the pad's feet area in pad metres: one normalised unit.
pub const PAD_HEIGHT_M: f32 = 0.12;
/// Normalised pad positions below this `y` are in the steering strip.
pub const STRIP_TOP: f32 = -0.5;
/// Fraction of a pad's height that is the steering strip, the rest being
/// the feet area: one number for every pad that is drawn (the editor's
/// pad, the phone page of the pad server), so that a finger lands at the
/// same normalised position on each.
pub const STRIP_FRACTION: f32 = 0.16;
/// Pad metres of horizontal steering-finger motion per radian of turn: a
/// 10 cm swipe across the strip turns about 90 degrees.
pub const STEER_RAD_PER_PAD_M: f32 = 15.0;
/// Follow mode: the pad origin moves towards the feet's midpoint with this
/// time constant (seconds), under half a finger-walk step, so that it has
/// mostly caught up by the next step and moves while a foot is down.
pub const FOLLOW_TAU_SECS: f32 = 0.2;
/// Follow mode: a foot landing after no foot was down for this long
/// (seconds), or the take's first, starts afresh: the origin jumps to its
/// height, so that lifting both fingers and placing them lower (the pad's
/// top reached) goes on walking instead of walking back.
pub const FOLLOW_RESET_SECS: f32 = 0.4;
/// A steering key is written at most every this many frames while turning.
const KEY_EVERY_FRAMES: usize = 3;
/// Yaw changes smaller than this (radians) write no key.
const KEY_EPSILON_RAD: f32 = 1e-3;
/// A finished take keeps only the steering keys needed to stay within
/// this of the recorded curve (half a degree: no visible difference).
pub const KEY_THIN_TOLERANCE_RAD: f32 = 0.5 * std::f32::consts::PI / 180.0;

/// Settings of one recording.
#[derive(Clone, Debug, PartialEq)]
pub struct RecorderConfig {
    pub fps: f32,
    /// Ground metres per pad metre.
    pub pad_to_ground_scale: f32,
    pub style: Option<String>,
    pub start_yaw_rad: f32,
    pub name: String,
    /// When the take starts, on the input source's clock (seconds): event
    /// times are counted from here.
    pub origin_secs: f64,
    /// The pad follows the fingers (table walk): positions are read in a
    /// pad frame whose origin moves towards the midpoint of the two feet's
    /// latest contact positions (the recorder's `Follow`), so that steps
    /// placed further up the pad walk forward, as fingers walk across a
    /// table, where on the plain pad (false, a treadmill) they march in
    /// place and a planted finger must slide back to walk. The session is written in
    /// the ordinary treadmill coordinates either way: a finger that stays
    /// put while the origin moves up reads as a planted foot sliding back,
    /// so synthesis and export need nothing of it. The touch log keeps the
    /// raw positions.
    pub follow_fingers: bool,
}

/// What a pointer did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PointerPhase {
    /// It touched the pad. `foot`: the foot it must be (mouse buttons,
    /// alternate-feet mode), or None to choose by side.
    Down { foot: Option<Foot> },
    /// It moved while down.
    Move,
    /// It lifted at this position.
    Up,
    /// The system took the touch away (a gesture, a lost connection): it
    /// is lifted where it last was.
    Cancel,
}

/// One thing a pointer (a finger, a mouse button, a pen) did on a pad: the
/// one event type every input source feeds the [`Recorder`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadEvent {
    /// The pointer or touch id, unique among the pointers down at once.
    pub pointer: u64,
    pub phase: PointerPhase,
    /// Normalised pad position (see the module docs).
    pub position: Vec2,
    /// When, on the input source's clock (seconds).
    pub time_secs: f64,
}

impl PadEvent {
    /// The position in pad metres.
    pub fn pad_m(&self) -> Vec2 {
        self.position * PAD_HEIGHT_M
    }

    /// Whether the position is in the steering strip.
    pub fn in_strip(&self) -> bool {
        self.position.y < STRIP_TOP
    }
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
    /// The finger's latest position on the pad (pad metres, before the
    /// follow mode's origin and the pad-to-ground scale).
    raw_pad_m: Vec2,
}

/// The pad frame of follow mode ([`RecorderConfig::follow_fingers`]):
/// its origin `o(t)` on the pad (pad metres) moves towards the midpoint of
/// the two feet's latest contact positions with time constant
/// [`FOLLOW_TAU_SECS`], and a finger at `p` reads at `p - o(t)`. Walking
/// on a table, each new foot lands further up; the midpoint moves up by
/// half a step, the origin after it, and the planted finger, still on the
/// table, reads as sliding back by as much: what the treadmill pad asks
/// the user to do by hand, so the body travels as far as the fingers.
/// On a treadmill walk the midpoint stays near the pad's centre, so the
/// origin only sways about it and the travel is kept over a walk.
#[derive(Clone, Debug, Default)]
struct Follow {
    origin: Vec2,
    /// Each foot's latest contact position (pad metres, raw), since the
    /// last fresh start.
    latest: [Option<Vec2>; 2],
    /// The take time the origin was moved to.
    time_secs: f32,
    /// When the last foot lifted (None: never).
    last_up_secs: Option<f32>,
}

impl Follow {
    fn target(&self) -> Option<Vec2> {
        match self.latest {
            [Some(l), Some(r)] => Some(0.5 * (l + r)),
            _ => None,
        }
    }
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
    /// Follow mode's pad frame (None: the plain treadmill pad).
    follow: Option<Follow>,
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
            fingers: BTreeMap::new(),
            open: [None, None],
            closed: [Vec::new(), Vec::new()],
            next_id: 1,
            yaw_rad: yaw,
            last_key_frame: 0,
            touch_log: Vec::new(),
            frames_out: 1,
            last_time_secs: 0.0,
            follow: config.follow_fingers.then(Follow::default),
            config,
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

    /// Seconds since the take started of a time on the source's clock.
    pub fn take_time(&self, time_secs: f64) -> f32 {
        (time_secs - self.config.origin_secs) as f32
    }

    /// Handles one pointer event (times are clamped so that they never
    /// run backwards; a non-finite position is ignored, or on lift-off
    /// replaced by the last one).
    pub fn handle(&mut self, event: &PadEvent) {
        let t = self.clock(self.take_time(event.time_secs));
        self.follow_to(t);
        let finger = event.pointer;
        let pad_m = event.pad_m();
        match event.phase {
            PointerPhase::Down { foot } => {
                if self.fingers.contains_key(&finger) || !finite(pad_m) {
                    return;
                }
                self.log(t, finger, TouchPhase::Down, pad_m);
                let role = self.assign(pad_m, event.in_strip(), foot);
                self.fingers.insert(
                    finger,
                    Finger {
                        role,
                        last_pad_m: pad_m,
                    },
                );
                if let Role::Foot(f) = role {
                    let k = f.index();
                    self.follow_landing(f, t, pad_m);
                    let ground_m = self.ground_m(pad_m);
                    // Contacts of a foot may not touch: start just after the
                    // previous one if a finger re-lands at once.
                    let after_prev = self.closed[k].last().map_or(0.0, |c| c.end_secs + 1e-3);
                    let start = t.max(after_prev);
                    self.open[k] = Some(OpenContact {
                        start_secs: start,
                        samples: vec![PadSample {
                            time_secs: start,
                            pad_position: ground_m,
                        }],
                        raw_pad_m: pad_m,
                    });
                }
            }
            PointerPhase::Move => {
                if !finite(pad_m) {
                    return;
                }
                let Some(state) = self.fingers.get(&finger).copied() else {
                    return;
                };
                self.log(t, finger, TouchPhase::Move, pad_m);
                match state.role {
                    Role::Foot(f) => self.sample(f, t, pad_m),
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
            PointerPhase::Up | PointerPhase::Cancel => {
                let Some(state) = self.fingers.remove(&finger) else {
                    return;
                };
                let pad_m = if finite(pad_m) && event.phase == PointerPhase::Up {
                    pad_m
                } else {
                    state.last_pad_m
                };
                self.lift(t, finger, state, pad_m);
            }
        }
    }

    /// Turns by `delta_rad` at `time_secs` (keys, the wheel); positive
    /// turns left. A non-finite turn is ignored.
    pub fn steer(&mut self, time_secs: f64, delta_rad: f32) {
        self.clock(self.take_time(time_secs));
        if delta_rad.is_finite() {
            self.yaw_rad += delta_rad;
        }
    }

    fn lift(&mut self, t: f32, finger: u64, state: Finger, pad_m: Vec2) {
        self.log(t, finger, TouchPhase::Up, pad_m);
        if let Role::Foot(f) = state.role {
            self.sample(f, t, pad_m);
            self.close(f, t);
            if let Some(follow) = &mut self.follow {
                follow.last_up_secs = Some(t);
            }
        }
    }

    /// The network inputs of every frame whose time has passed by
    /// `time_secs` (the source's clock) and was not handed out yet (frames 1, 2, ...: the stream
    /// starts at frame 0), each with the target facing to steer towards.
    pub fn advance(&mut self, time_secs: f64) -> Vec<(InputFrame, f32)> {
        let t = self.clock(self.take_time(time_secs));
        self.follow_to(t);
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

    /// Ends the take at `time_secs` (the source's clock): feet still down
    /// are lifted there, and the take becomes a session (at least two
    /// frames long).
    pub fn finish(mut self, time_secs: f64) -> Result<Session, Invalid> {
        let fps = self.config.fps;
        let t = self.clock(self.take_time(time_secs)).max(1.0 / fps);
        self.last_time_secs = t;
        self.follow_to(t);
        for (finger, state) in std::mem::take(&mut self.fingers) {
            self.lift(t, finger, state, state.last_pad_m);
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
        let keys = super::steering::thin_keys(&keys, KEY_THIN_TOLERANCE_RAD, 1.0 / fps);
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
            take: Default::default(),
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

    /// A position on the pad (pad metres) as the session holds it: in the
    /// follow mode's pad frame, then in ground metres.
    fn ground_m(&self, pad_m: Vec2) -> Vec2 {
        let origin = self.follow.as_ref().map_or(Vec2::ZERO, |f| f.origin);
        (pad_m - origin) * self.config.pad_to_ground_scale
    }

    /// Follow mode: a foot lands at `pad_m` (raw) at `t`. The take's
    /// first landing, or one after no foot was down for
    /// [`FOLLOW_RESET_SECS`], starts afresh: the origin jumps to its
    /// height and the other foot's latest position is forgotten.
    fn follow_landing(&mut self, foot: Foot, t: f32, pad_m: Vec2) {
        let none_down = self.open.iter().all(Option::is_none);
        let Some(follow) = &mut self.follow else {
            return;
        };
        let fresh = none_down
            && follow
                .last_up_secs
                .is_none_or(|up| t - up >= FOLLOW_RESET_SECS);
        if fresh {
            follow.origin.y = pad_m.y;
            follow.latest = [None, None];
        }
        follow.latest[foot.index()] = Some(pad_m);
    }

    /// Follow mode: moves the origin on to take time `t`, frame by frame,
    /// and samples each foot that is down at every frame on the way, so
    /// that a finger held still reads as sliding while the origin moves.
    fn follow_to(&mut self, t: f32) {
        let step = 1.0 / self.config.fps;
        loop {
            let Some(follow) = &mut self.follow else {
                return;
            };
            let Some(target) = follow.target().filter(|_| follow.time_secs < t) else {
                follow.time_secs = follow.time_secs.max(t);
                return;
            };
            let mut next = ((follow.time_secs / step).floor() + 1.0) * step;
            if next <= follow.time_secs {
                next = follow.time_secs + step;
            }
            let next = next.min(t);
            let dt = next - follow.time_secs;
            follow.origin += (target - follow.origin) * (1.0 - (-dt / FOLLOW_TAU_SECS).exp());
            follow.time_secs = next;
            for foot in [Foot::Left, Foot::Right] {
                if let Some(raw) = self.open[foot.index()].as_ref().map(|c| c.raw_pad_m) {
                    self.sample(foot, next, raw);
                }
            }
        }
    }

    /// Adds a sample of `foot` at `t` at pad position `pad_m` (raw).
    fn sample(&mut self, foot: Foot, t: f32, pad_m: Vec2) {
        let ground_m = self.ground_m(pad_m);
        let Some(c) = self.open[foot.index()].as_mut() else {
            return;
        };
        c.raw_pad_m = pad_m;
        if let Some(follow) = &mut self.follow {
            follow.latest[foot.index()] = Some(pad_m);
        }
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
mod tests;
