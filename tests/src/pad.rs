//! Helpers of the pad-server tests: the scripted walk
//! (`tests/fixtures/pad_walk.json`), the events it makes when fed locally,
//! a plain WebSocket client that plays a phone, and comparing two takes
//! with a tolerance.

use std::net::TcpStream;
use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

use fingerwalk_core::session::recorder::{PadEvent, PointerPhase};
use fingerwalk_core::session::{Foot, Session};
use fingerwalk_pad_server::PHONE_POINTER_BASE;
use fingerwalk_pad_server::protocol::{TouchPhase, TouchPoint};
use glam::Vec2;
use serde::Deserialize;
use tungstenite::client::IntoClientRequest as _;
use tungstenite::http::HeaderValue;
use tungstenite::{Message, WebSocket};

/// One message of the scripted walk.
#[derive(Clone, Debug, Deserialize)]
pub struct WalkStep {
    pub t_ms: f64,
    pub phase: TouchPhase,
    pub touches: Vec<TouchPoint>,
}

#[derive(Deserialize)]
struct WalkFile {
    steps: Vec<WalkStep>,
}

/// The scripted walk's file.
pub fn walk_path() -> PathBuf {
    crate::workspace_root().join("tests/fixtures/pad_walk.json")
}

/// The scripted two-finger walk with a steering finger.
pub fn walk() -> Vec<WalkStep> {
    let text = std::fs::read_to_string(walk_path()).expect("read the pad walk");
    let f: WalkFile = serde_json::from_str(&text).expect("parse the pad walk");
    f.steps
}

/// The pad events the steps make when fed locally, the first at
/// `start_secs` (what the server must hand out for them).
pub fn local_events(steps: &[WalkStep], start_secs: f64) -> Vec<PadEvent> {
    let mut down = std::collections::BTreeSet::new();
    let mut out = Vec::new();
    for s in steps {
        for p in &s.touches {
            let pointer = PHONE_POINTER_BASE + u64::from(p.id);
            let phase = match s.phase {
                TouchPhase::Start if down.insert(pointer) => PointerPhase::Down { foot: None },
                TouchPhase::Move if down.contains(&pointer) => PointerPhase::Move,
                TouchPhase::End if down.remove(&pointer) => PointerPhase::Up,
                TouchPhase::Cancel if down.remove(&pointer) => PointerPhase::Cancel,
                _ => continue,
            };
            out.push(PadEvent {
                pointer,
                phase,
                position: Vec2::new(p.x, p.y),
                time_secs: start_secs + s.t_ms / 1000.0,
            });
        }
    }
    out
}

/// The JSON of a touch message.
pub fn touch_json(phase: TouchPhase, t_ms: f64, touches: &[TouchPoint]) -> String {
    serde_json::to_string(&fingerwalk_pad_server::protocol::PhoneMessage::Touch {
        phase,
        t: t_ms,
        touches: touches.to_vec(),
    })
    .expect("touch json")
}

/// The phone clock of [`PhoneClient`] is this far from the host's (ms), so
/// that the offset is really measured.
pub const PHONE_CLOCK_OFFSET_MS: f64 = -7_654_321.5;

/// A plain WebSocket client that plays a phone: it answers pings with its
/// own clock and remembers the feet the server reports.
pub struct PhoneClient {
    pub ws: WebSocket<TcpStream>,
    epoch: Instant,
    pub feet: Option<(bool, bool, bool)>,
    /// The take as the server last told it: recording, and its length.
    pub take: Option<(bool, Option<f64>)>,
    pub replaced: bool,
    /// The server stopped, with this reason.
    pub ended: Option<String>,
    pub closed: bool,
}

impl PhoneClient {
    /// Connects to the server at `addr` with `token` (and an `Origin`).
    pub fn connect(
        addr: std::net::SocketAddr,
        token: &str,
        origin: Option<&str>,
    ) -> Result<Self, tungstenite::Error> {
        let url = format!("ws://{addr}/ws?t={token}");
        let mut req = url.into_client_request()?;
        if let Some(o) = origin {
            req.headers_mut()
                .insert("Origin", HeaderValue::from_str(o).expect("origin header"));
        }
        let stream = TcpStream::connect(addr)?;
        stream.set_nodelay(true)?;
        let (ws, _) = tungstenite::client(req, stream).map_err(|e| match e {
            tungstenite::HandshakeError::Failure(e) => e,
            tungstenite::HandshakeError::Interrupted(_) => {
                tungstenite::Error::Io(std::io::ErrorKind::WouldBlock.into())
            }
        })?;
        ws.get_ref()
            .set_read_timeout(Some(Duration::from_millis(1)))?;
        Ok(Self {
            ws,
            epoch: Instant::now(),
            feet: None,
            take: None,
            replaced: false,
            ended: None,
            closed: false,
        })
    }

    /// The phone's clock (ms).
    pub fn clock_ms(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64() * 1000.0 + PHONE_CLOCK_OFFSET_MS
    }

    pub fn send_text(&mut self, text: &str) {
        self.ws.send(Message::text(text)).expect("send");
    }

    /// Sends touches stamped with the phone's clock now.
    pub fn send_touch(&mut self, phase: TouchPhase, touches: &[TouchPoint]) {
        let t = self.clock_ms();
        let text = touch_json(phase, t, touches);
        self.send_text(&text);
    }

    /// Reads what has arrived (for about `for_ms`), answering pings.
    pub fn pump(&mut self, for_ms: u64) {
        let until = Instant::now() + Duration::from_millis(for_ms);
        loop {
            match self.ws.read() {
                Ok(Message::Text(t)) => {
                    let v: serde_json::Value = serde_json::from_str(t.as_str()).expect("json");
                    match v["type"].as_str() {
                        Some("ping") => {
                            let pong = serde_json::json!({"type": "pong", "id": v["id"], "t": self.clock_ms()});
                            self.send_text(&pong.to_string());
                        }
                        Some("feet") => {
                            let b = |k: &str| v[k].as_bool().unwrap_or(false);
                            self.feet = Some((b("left"), b("right"), b("steer")));
                        }
                        Some("take") => {
                            self.take = Some((
                                v["recording"].as_bool().unwrap_or(false),
                                v["secs"].as_f64(),
                            ));
                        }
                        Some("replaced") => self.replaced = true,
                        Some("ended") => {
                            self.ended = Some(v["reason"].as_str().unwrap_or("").to_string());
                        }
                        _ => {}
                    }
                }
                Ok(Message::Close(_)) => self.closed = true,
                Ok(_) => {}
                Err(tungstenite::Error::Io(e))
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(_) => {
                    self.closed = true;
                    return;
                }
            }
            if Instant::now() >= until {
                return;
            }
        }
    }

    /// Plays the scripted steps in real time, each stamped with the phone
    /// time it was due (as a browser stamps an event when the finger
    /// moved, not when the message leaves).
    pub fn play(&mut self, steps: &[WalkStep]) {
        let start = Instant::now();
        let start_ms = self.clock_ms();
        for s in steps {
            loop {
                let left = s.t_ms / 1000.0 - start.elapsed().as_secs_f64();
                if left <= 0.0 {
                    break;
                }
                self.pump(((left * 1000.0) as u64).clamp(0, 5));
            }
            let text = touch_json(s.phase, start_ms + s.t_ms, &s.touches);
            self.send_text(&text);
        }
    }
}

/// Every event that arrives until none has for `quiet`.
pub fn drain(rx: &Receiver<PadEvent>, quiet: Duration) -> Vec<PadEvent> {
    let mut out = Vec::new();
    while let Ok(e) = rx.recv_timeout(quiet) {
        out.push(e);
    }
    out
}

/// Waits up to `timeout` for `n` events.
pub fn wait_for(rx: &Receiver<PadEvent>, n: usize, timeout: Duration) -> Vec<PadEvent> {
    let until = Instant::now() + timeout;
    let mut out = Vec::new();
    while out.len() < n {
        let left = until.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(e) => out.push(e),
            Err(_) => break,
        }
    }
    out
}

/// How close two takes must be.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    pub secs: f32,
    /// Ground metres.
    pub metres: f32,
    pub yaw_rad: f32,
}

/// Differences between two takes beyond `tol` (empty: the same take):
/// contacts per foot with their samples, the steering curve sampled every
/// frame, the touch log, the length.
pub fn compare_takes(a: &Session, b: &Session, tol: Tolerance) -> Vec<String> {
    let mut d = Vec::new();
    let near_t = |x: f32, y: f32| (x - y).abs() <= tol.secs;
    let near_p = |x: Vec2, y: Vec2| (x - y).length() <= tol.metres;
    if !near_t(a.duration_secs(), b.duration_secs()) {
        d.push(format!(
            "duration {} vs {}",
            a.duration_secs(),
            b.duration_secs()
        ));
    }
    for foot in [Foot::Left, Foot::Right] {
        let (ca, cb) = (a.contacts(foot), b.contacts(foot));
        if ca.len() != cb.len() {
            d.push(format!("{foot:?}: {} vs {} contacts", ca.len(), cb.len()));
            continue;
        }
        for (i, (x, y)) in ca.iter().zip(cb).enumerate() {
            if !near_t(x.start_secs, y.start_secs) || !near_t(x.end_secs, y.end_secs) {
                d.push(format!(
                    "{foot:?} contact {i}: {}..{} vs {}..{}",
                    x.start_secs, x.end_secs, y.start_secs, y.end_secs
                ));
            }
            if x.samples.len() != y.samples.len() {
                d.push(format!(
                    "{foot:?} contact {i}: {} vs {} samples",
                    x.samples.len(),
                    y.samples.len()
                ));
                continue;
            }
            for (j, (s, r)) in x.samples.iter().zip(&y.samples).enumerate() {
                if !near_t(s.time_secs, r.time_secs) || !near_p(s.pad_position, r.pad_position) {
                    d.push(format!("{foot:?} contact {i} sample {j}: {s:?} vs {r:?}"));
                }
            }
        }
    }
    let fps = a.fps();
    let frames = (a.duration_secs().min(b.duration_secs()) * fps) as usize;
    for f in 0..=frames {
        let t = f as f32 / fps;
        let (ya, yb) = (a.steering().facing_at(t), b.steering().facing_at(t));
        if (ya - yb).abs() > tol.yaw_rad {
            d.push(format!("facing at {t:.3} s: {ya} vs {yb}"));
            break;
        }
    }
    match (a.touch_log(), b.touch_log()) {
        (Some(la), Some(lb)) if la.len() == lb.len() => {
            for (i, (x, y)) in la.iter().zip(lb).enumerate() {
                if x.finger != y.finger
                    || x.phase != y.phase
                    || !near_t(x.time_secs, y.time_secs)
                    || !near_p(x.pad_position, y.pad_position)
                {
                    d.push(format!("touch log {i}: {x:?} vs {y:?}"));
                    break;
                }
            }
        }
        (la, lb) => d.push(format!(
            "touch logs of {:?} vs {:?} events",
            la.map(<[_]>::len),
            lb.map(<[_]>::len)
        )),
    }
    d
}

/// The golden take of the scripted walk fed locally.
pub fn golden_walk_path() -> PathBuf {
    crate::workspace_root().join("tests/golden/pad/pad_walk.fwalk.json")
}
