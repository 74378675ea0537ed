//! A phone or tablet as fingerwalk's finger-walking pad (issue 16).
//!
//! Most desktops have no touch screen, but every animator has a phone. The
//! pad server serves one embedded page (a full-screen pad with the
//! desktop pad's layout) and a WebSocket; the page reports touches with
//! their ids, normalised pad positions and the phone's own timestamps, and
//! the server turns them into the [`PadEvent`]s every other input source
//! reports, handed to the UI over a channel. UI-free: the editor and the
//! `fingerwalk pad-server` command both use it.
//!
//! | concern | rule |
//! | --- | --- |
//! | who may connect | only with the random token of [`PadServer::url`]; a `Host` that is not one of the server's own addresses, or a foreign `Origin`, is refused (403) |
//! | strangers | cannot crowd the phone out: one 5 s deadline per request, a cap per remote address, the token's own place ([`gate`]) |
//! | where it listens | loopback, unless [`ServerConfig::lan`] (then the local-network address too, the default route's, not every interface) |
//! | timing | the phone's timestamps, moved onto the host clock by a ping-measured offset ([`clock`]) |
//! | a second phone | takes the pad over: the first one's feet are lifted, it is told so and stops reconnecting (a phone that reloads or comes back from a dead Wi-Fi is that second phone, so refusing would lock it out) |
//! | a lost phone | touch cancel, the page hidden, the socket closed or silent for 3 s: every foot it held is lifted (Cancel events) |
//! | malformed input | a bad message is logged and ignored; a broken WebSocket ends that connection only |
//! | the take | the page shows whether it records and for how long ([`PadServer::set_take`]); its Stop button asks [`PadServer::take_stop_request`]; a stopping server tells the page the session ended ([`PadServer::close`]) |
//! | threads | an accept thread (which also reads every request head) and one per connection with the token; the UI only drains a channel |
//!
//! Times of the events are seconds on the server's clock
//! ([`PadServer::now_secs`]).

mod clock;
mod connection;
mod gate;
mod http;
mod pad_state;
pub mod protocol;
mod qr;
mod stats;
pub mod take;
mod token;

use std::io::Write as _;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use fingerwalk_core::session::recorder::{PadEvent, PointerPhase, STRIP_FRACTION};
use glam::Vec2;

pub use gate::{MAX_PENDING, MAX_PENDING_PER_ADDRESS, MAX_SERVED};
pub use http::HEAD_DEADLINE;
pub use pad_state::Feet;
pub use protocol::TakeStatus;
pub use qr::QrMatrix;
pub use stats::{PadStats, percentile};

use clock::ClockSync;
use gate::{RefusalLog, Refused};
use http::Hosts;
use pad_state::PadState;
use protocol::{TouchPhase, TouchPoint};
use stats::Counters;

/// The port the pad listens on unless told otherwise (a fixed one, so a
/// firewall rule or a bookmarked address keeps working).
pub const DEFAULT_PORT: u16 = 8642;
/// Pointer ids of the phone's touches: the page's `Touch.identifier` plus
/// this, past the ids of the editor's mouse buttons and local touches.
pub const PHONE_POINTER_BASE: u64 = 3_000_000;
/// How long a stopping server waits for its connections to tell their
/// pages the session ended.
const CLOSE_WAIT: Duration = Duration::from_secs(1);
/// What the page is told when the server stops without a reason.
const STOPPED: &str = "the pad server stopped";

/// The page, with the layout constants filled in by [`page`].
const PAGE: &str = include_str!("page.html");

/// Errors of the pad server.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The port could not be opened (in use, or not allowed).
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: SocketAddr,
        source: std::io::Error,
    },
    /// The system's random generator failed (no token can be made).
    #[error("no random token for the pad's address: {0}")]
    Random(String),
    /// Setting the listener up or starting its thread failed.
    #[error("pad server: {0}")]
    Io(#[from] std::io::Error),
    /// The address does not fit a QR code.
    #[error("QR code of the pad's address: {0}")]
    Qr(String),
    /// The local network was asked for, and this machine has no address
    /// on one.
    #[error(
        "no local network address (this machine has no default route), so no phone can reach it; without the local network the pad is for this machine only"
    )]
    NoLan,
}

/// Called after events were sent (the editor asks egui for a repaint).
pub type Notify = Arc<dyn Fn() + Send + Sync>;

/// How to start a [`PadServer`].
#[derive(Clone, Default)]
pub struct ServerConfig {
    /// 0: any free port.
    pub port: u16,
    /// Listen on the local-network address too (the phone on the same
    /// Wi-Fi), not on loopback only.
    pub lan: bool,
    pub notify: Option<Notify>,
}

/// A running pad server; dropping it stops it (the phone's feet are
/// lifted, the page is told to close).
pub struct PadServer {
    shared: Arc<Shared>,
    addr: SocketAddr,
    lan_addr: Option<SocketAddr>,
    url: String,
    accept: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for PadServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PadServer")
            .field("addr", &self.addr)
            .finish()
    }
}

impl PadServer {
    /// Opens the port and starts serving; pad events arrive on the
    /// returned channel, in order.
    pub fn start(config: ServerConfig) -> Result<(Self, Receiver<PadEvent>), Error> {
        let bind = |addr: SocketAddr| {
            let l = TcpListener::bind(addr).map_err(|source| Error::Bind { addr, source })?;
            l.set_nonblocking(true)?;
            Ok::<_, Error>(l)
        };
        let loopback = bind(SocketAddr::new(
            IpAddr::V4(Ipv4Addr::LOCALHOST),
            config.port,
        ))?;
        let addr = loopback.local_addr()?;
        let mut listeners = vec![loopback];
        let lan_addr = if config.lan {
            let ip = lan_address().ok_or(Error::NoLan)?;
            let l = bind(SocketAddr::new(ip, addr.port()))?;
            let a = l.local_addr()?;
            listeners.push(l);
            Some(a)
        } else {
            None
        };
        let token = token::new_token()?;
        let url = format!("http://{}/?t={token}", lan_addr.unwrap_or(addr));
        let (tx, rx) = channel();
        let shared = Arc::new(Shared {
            token,
            hosts: Hosts::new(addr.port(), lan_addr.map(|a| a.ip())),
            epoch: Instant::now(),
            stop: AtomicBool::new(false),
            stop_requested: AtomicBool::new(false),
            served: AtomicUsize::new(0),
            end_reason: Mutex::new(None),
            refusals: Mutex::new(RefusalLog::default()),
            state: Mutex::new(State::default()),
            events: tx,
            notify: config.notify,
        });
        let accept = {
            let shared = Arc::clone(&shared);
            std::thread::Builder::new()
                .name("pad-server".into())
                .spawn(move || gate::accept_loop(&shared, &listeners))?
        };
        Ok((
            Self {
                shared,
                addr,
                lan_addr,
                url,
                accept: Some(accept),
            },
            rx,
        ))
    }

    /// Stops the server and tells the page why (`reason`, one line: "the
    /// take is saved as walk.fwalk.json"): the session is over, and the
    /// page asks for the new code instead of reconnecting. Dropping the
    /// server does the same with a plain "the pad server stopped".
    pub fn close(mut self, reason: &str) {
        self.shutdown(reason);
    }

    fn shutdown(&mut self, reason: &str) {
        if self.accept.is_none() {
            return;
        }
        *self
            .shared
            .end_reason
            .lock()
            .unwrap_or_else(PoisonError::into_inner) = Some(reason.to_string());
        self.shared.stop.store(true, Ordering::SeqCst);
        if let Some(h) = self.accept.take() {
            let _ = h.join();
        }
        // The connections see the stop within a poll and tell their pages.
        let until = Instant::now() + CLOSE_WAIT;
        while self.shared.served.load(Ordering::SeqCst) > 0 && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// What the page shows about the take: call it when recording starts
    /// or stops (the editor: every frame).
    pub fn set_take(&self, status: TakeStatus) {
        let now = self.shared.now();
        self.shared.lock().take = match status {
            TakeStatus::Idle => TakeState::Idle,
            TakeStatus::Armed => TakeState::Armed,
            TakeStatus::Recording { secs } => TakeState::Since(now - secs),
        };
    }

    /// Whether the phone asked to stop the take (its Stop button, once
    /// confirmed) since the last call.
    pub fn take_stop_request(&self) -> bool {
        self.shared.stop_requested.swap(false, Ordering::SeqCst)
    }

    /// The page's full address, token included (what the QR code holds).
    pub fn url(&self) -> &str {
        &self.url
    }

    /// Where it listens on loopback (always).
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Where it listens on the local network ([`ServerConfig::lan`]).
    pub fn lan_addr(&self) -> Option<SocketAddr> {
        self.lan_addr
    }

    /// The address's token.
    pub fn token(&self) -> &str {
        &self.shared.token
    }

    /// The server's clock (seconds since it started): the clock of the
    /// events' `time_secs`.
    pub fn now_secs(&self) -> f64 {
        self.shared.now()
    }

    pub fn stats(&self) -> PadStats {
        let now = self.shared.now();
        self.shared.lock().counters.snapshot(now)
    }

    /// Which feet the phone holds down now.
    pub fn feet(&self) -> Feet {
        self.shared.feet()
    }

    /// The address as a QR code.
    pub fn qr(&self) -> Result<QrMatrix, Error> {
        QrMatrix::encode(&self.url)
    }
}

impl Drop for PadServer {
    fn drop(&mut self) {
        self.shutdown(STOPPED);
    }
}

/// The page with the layout constants the desktop pad uses.
pub fn page() -> String {
    PAGE.replace("__STRIP_FRACTION__", &STRIP_FRACTION.to_string())
}

/// Logs one line on stderr (the command line's and the editor's log).
/// A closed stderr (the terminal is gone) loses the line, not the take.
pub(crate) fn log(line: &str) {
    let _ = writeln!(std::io::stderr(), "fingerwalk pad server: {line}");
}

/// The address other machines on the local network reach this one by:
/// the source address of the default route. Connecting a UDP socket sends
/// nothing; it only asks the routing table. The address is from the
/// documentation range, so it is never contacted.
fn lan_address() -> Option<IpAddr> {
    let s = UdpSocket::bind((Ipv4Addr::UNSPECIFIED, 0)).ok()?;
    s.connect((Ipv4Addr::new(192, 0, 2, 1), 9)).ok()?;
    let ip = s.local_addr().ok()?.ip();
    (!ip.is_unspecified()).then_some(ip)
}

/// What the threads share.
pub(crate) struct Shared {
    token: String,
    hosts: Hosts,
    epoch: Instant,
    stop: AtomicBool,
    /// The phone's Stop button.
    stop_requested: AtomicBool,
    /// Connections with the token being served.
    served: AtomicUsize,
    /// What the page is told when the server stops.
    end_reason: Mutex<Option<String>>,
    refusals: Mutex<RefusalLog>,
    state: Mutex<State>,
    events: Sender<PadEvent>,
    notify: Option<Notify>,
}

#[derive(Default)]
struct State {
    pad: PadState,
    /// The connection that holds the pad.
    active: Option<u64>,
    next_connection: u64,
    counters: Counters,
    /// Time of the last event handed out: the stream never runs backwards.
    last_secs: f64,
    take: TakeState,
    /// When an accept error was last logged.
    accept_error_logged: Option<Instant>,
}

/// [`TakeStatus`] with the start on the server's clock.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) enum TakeState {
    #[default]
    Idle,
    Armed,
    Since(f64),
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        // A panic elsewhere leaves the state consistent event by event.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    pub(crate) fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    pub(crate) fn stopping(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    pub(crate) fn token(&self) -> &str {
        &self.token
    }

    pub(crate) fn hosts(&self) -> &Hosts {
        &self.hosts
    }

    pub(crate) fn end_reason(&self) -> String {
        self.end_reason
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
            .unwrap_or_else(|| STOPPED.to_string())
    }

    pub(crate) fn refusals(&self) -> MutexGuard<'_, RefusalLog> {
        self.refusals.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Counts a refusal (logged with the others, at most once a second).
    pub(crate) fn refused(&self, why: Refused, peer: SocketAddr) {
        self.refusals().note(why, peer);
        self.lock().counters.refused += 1;
    }

    pub(crate) fn log_accept_error(&self, e: &std::io::Error) {
        let mut st = self.lock();
        let now = Instant::now();
        if st
            .accept_error_logged
            .is_none_or(|t| now - t >= Duration::from_secs(1))
        {
            st.accept_error_logged = Some(now);
            drop(st);
            log(&format!("accept failed: {e}"));
        }
    }

    /// The take as the page is told it: recording, and for how long.
    pub(crate) fn take(&self) -> (bool, Option<f64>) {
        let now = self.now();
        match self.lock().take {
            TakeState::Idle => (false, None),
            TakeState::Armed => (true, None),
            TakeState::Since(t) => (true, Some((now - t).max(0.0))),
        }
    }

    /// The phone of connection `id` asks to stop the take.
    pub(crate) fn request_stop(&self, id: u64, peer: SocketAddr) {
        if !self.is_active(id) {
            return;
        }
        log(&format!("{peer} asks to stop the take"));
        self.stop_requested.store(true, Ordering::SeqCst);
        self.wake();
    }

    pub(crate) fn is_active(&self, id: u64) -> bool {
        self.lock().active == Some(id)
    }

    pub(crate) fn feet(&self) -> Feet {
        self.lock().pad.feet()
    }

    fn emit(&self, st: &mut State, mut event: PadEvent) {
        event.time_secs = event.time_secs.max(st.last_secs);
        st.last_secs = event.time_secs;
        st.pad.apply(&event);
        let now = self.now();
        st.counters.event(now);
        // A receiver that is gone (the editor closed the pad) is no error.
        let _ = self.events.send(event);
    }

    fn wake(&self) {
        if let Some(n) = &self.notify {
            n();
        }
    }

    fn cancel_all(&self, st: &mut State) -> bool {
        let now = self.now();
        let cancels = st.pad.cancel_all(now);
        for c in &cancels {
            self.emit(st, *c);
        }
        !cancels.is_empty()
    }

    /// A new phone connection takes the pad; the previous one (if any)
    /// loses it and its feet are lifted.
    pub(crate) fn take_over(&self, peer: SocketAddr) -> u64 {
        let lifted = {
            let mut st = self.lock();
            st.next_connection += 1;
            let id = st.next_connection;
            let lifted = self.cancel_all(&mut st);
            if st.active.is_some() {
                log(&format!("{peer} takes the pad over from the phone before"));
            } else {
                log(&format!("{peer} connected"));
            }
            st.active = Some(id);
            st.counters.connected = true;
            st.counters.peer = Some(peer.to_string());
            st.counters.connections += 1;
            (id, lifted)
        };
        if lifted.1 {
            self.wake();
        }
        lifted.0
    }

    /// A connection ends: if it held the pad, every foot is lifted.
    pub(crate) fn release(&self, id: u64, peer: SocketAddr) {
        let lifted = {
            let mut st = self.lock();
            if st.active != Some(id) {
                return;
            }
            st.active = None;
            st.counters.connected = false;
            st.counters.peer = None;
            let lifted = self.cancel_all(&mut st);
            if lifted {
                log(&format!("{peer} is gone: every foot it held is lifted"));
            }
            lifted
        };
        if lifted {
            self.wake();
        }
    }

    /// The page of connection `id` says its touches are gone.
    pub(crate) fn lift_all(&self, id: u64, why: &str) {
        let lifted = {
            let mut st = self.lock();
            st.active == Some(id) && self.cancel_all(&mut st)
        };
        if lifted {
            log(&format!("{why}: every foot is lifted"));
            self.wake();
        }
    }

    pub(crate) fn ignored(&self, why: &str) {
        log(why);
        self.lock().counters.ignored += 1;
    }

    pub(crate) fn set_rtt(&self, rtt_secs: Option<f64>) {
        self.lock().counters.rtt_secs = rtt_secs;
    }

    /// Touches of connection `id`, with the phone's time (seconds) and the
    /// host time they arrived.
    pub(crate) fn touch(
        &self,
        id: u64,
        phase: TouchPhase,
        phone_secs: f64,
        touches: &[TouchPoint],
        received_secs: f64,
        clock: &mut ClockSync,
    ) {
        let sent = {
            let mut st = self.lock();
            if st.active != Some(id) {
                return;
            }
            let host = clock.host_time(phone_secs, received_secs);
            st.counters.latency(received_secs - host);
            // Not later than it arrived (an offset a little off must not
            // put a touch in the future).
            let time_secs = host.min(received_secs);
            let mut sent = false;
            for p in touches {
                let pointer = PHONE_POINTER_BASE + u64::from(p.id);
                let down = st.pad.is_down(pointer);
                let phase = match phase {
                    TouchPhase::Start if !down => PointerPhase::Down { foot: None },
                    TouchPhase::Move if down => PointerPhase::Move,
                    TouchPhase::End if down => PointerPhase::Up,
                    TouchPhase::Cancel if down => PointerPhase::Cancel,
                    _ => continue,
                };
                let event = PadEvent {
                    pointer,
                    phase,
                    position: Vec2::new(p.x, p.y),
                    time_secs,
                };
                self.emit(&mut st, event);
                sent = true;
            }
            sent
        };
        if sent {
            self.wake();
        }
    }
}

/// A request with the token, on its own thread: the page, the
/// WebSocket, or a refusal.
fn serve(shared: &Arc<Shared>, mut stream: TcpStream, head: http::Head, peer: SocketAddr) {
    if stream.set_nonblocking(false).is_err() {
        return;
    }
    let _ = stream.set_nodelay(true);
    let _ = stream.set_write_timeout(Some(Duration::from_secs(2)));
    let refuse = |stream: &mut TcpStream, why: Refused, status: &str, body: &[u8]| {
        shared.refused(why, peer);
        let _ = http::respond(stream, status, "text/plain", body);
    };
    if head.method != "GET" {
        return refuse(
            &mut stream,
            Refused::Method,
            "405 Method Not Allowed",
            b"only GET\n",
        );
    }
    match (head.path.as_str(), head.is_websocket_upgrade()) {
        ("/", false) => {
            let _ = http::respond(
                &mut stream,
                "200 OK",
                "text/html; charset=utf-8",
                page().as_bytes(),
            );
        }
        ("/ws", true) => match http::accept_websocket(&mut stream, &head) {
            Some(Ok(())) => connection::run(Arc::clone(shared), stream, head.rest, peer),
            Some(Err(_)) => {}
            None => refuse(
                &mut stream,
                Refused::Malformed,
                "400 Bad Request",
                b"a WebSocket handshake needs Sec-WebSocket-Key and version 13\n",
            ),
        },
        _ => refuse(
            &mut stream,
            Refused::NotFound,
            "404 Not Found",
            b"not found\n",
        ),
    }
}
