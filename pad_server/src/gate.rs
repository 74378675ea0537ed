//! Who gets in: the accept loop, and every connection until its request
//! has been read. One thread, non-blocking sockets: a stranger that
//! connects and says nothing (or a byte every few seconds) costs a socket
//! and a buffer, never a thread, and never the phone's place.
//!
//! | rule | so that |
//! | --- | --- |
//! | one deadline, [`HEAD_DEADLINE`] from the accept, for the whole request head | a byte every 4 s does not keep a connection |
//! | at most [`MAX_PENDING_PER_ADDRESS`] strangers (no valid token shown yet) per remote address; one more closes that address's oldest | one machine fills only its own share, and its new connections push out its own old ones |
//! | at most [`MAX_PENDING`] strangers in all; one more closes the oldest | accepting never stops, so a new connection is always read |
//! | a request line that shows the valid token leaves the strangers at once: never closed for room, served on its own thread (up to [`MAX_SERVED`]) | the phone always has a place, however many strangers knock |
//! | a request line with another token (or none) is refused at once, before its headers | |
//! | refusals logged at most once a second, with a count by reason | a flood is one line a second, not one per connection |

use std::io::{ErrorKind, Read as _, Write as _};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use crate::http::{self, FirstLine, HEAD_DEADLINE, Head, MAX_HEAD_BYTES};
use crate::{Shared, log};

/// Strangers (connections that have not shown the valid token) kept per
/// remote address.
pub const MAX_PENDING_PER_ADDRESS: usize = 8;
/// Strangers kept in all.
pub const MAX_PENDING: usize = 64;
/// Connections with the valid token served at once (a phone needs one
/// socket, a page load, and a reload's new socket while the old one
/// closes): more get 503.
pub const MAX_SERVED: usize = 16;
/// How long the loop sleeps when nothing happened.
const IDLE_SLEEP: Duration = Duration::from_millis(5);
/// Refusals are logged at most this often.
const LOG_EVERY: Duration = Duration::from_secs(1);

/// Why a connection was refused or closed before it was served.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Refused {
    Token,
    Host,
    Origin,
    Malformed,
    TimedOut,
    PerAddress,
    Crowd,
    Busy,
    Method,
    NotFound,
}

impl Refused {
    fn what(self) -> &'static str {
        match self {
            Self::Token => "wrong or missing token",
            Self::Host => "a Host that is not this server's address",
            Self::Origin => "foreign Origin",
            Self::Malformed => "not an HTTP request",
            Self::TimedOut => "no complete request within 5 s",
            Self::PerAddress => "over the per-address cap",
            Self::Crowd => "too many waiting connections",
            Self::Busy => "too many connections with the token",
            Self::Method => "not GET",
            Self::NotFound => "no such page",
        }
    }
}

/// Refusals since the last log line.
#[derive(Default)]
pub(crate) struct RefusalLog {
    counts: std::collections::BTreeMap<Refused, u64>,
    last_peer: Option<SocketAddr>,
    since: Option<Instant>,
    logged: Option<Instant>,
}

impl RefusalLog {
    pub(crate) fn note(&mut self, why: Refused, peer: SocketAddr) {
        *self.counts.entry(why).or_default() += 1;
        self.last_peer = Some(peer);
        self.since.get_or_insert_with(Instant::now);
    }

    /// Logs what was counted, unless a line went out less than a second
    /// ago.
    pub(crate) fn flush(&mut self, now: Instant) {
        if self.counts.is_empty() || self.logged.is_some_and(|t| now - t < LOG_EVERY) {
            return;
        }
        let total: u64 = self.counts.values().sum();
        let reasons: Vec<String> = self
            .counts
            .iter()
            .map(|(why, n)| {
                if total == 1 {
                    why.what().to_string()
                } else {
                    format!("{n} {}", why.what())
                }
            })
            .collect();
        let peer = self.last_peer.map_or(String::new(), |p| p.to_string());
        let line = if total == 1 {
            format!("refused {peer}: {}", reasons.join(""))
        } else {
            let secs = self.since.map_or(0.0, |t| (now - t).as_secs_f64());
            format!(
                "refused {total} connections in {secs:.1} s ({}; the last from {peer})",
                reasons.join(", ")
            )
        };
        log(&line);
        self.counts.clear();
        self.since = None;
        self.logged = Some(now);
    }
}

/// A connection whose request is being read.
struct Pending {
    stream: TcpStream,
    peer: SocketAddr,
    buf: Vec<u8>,
    accepted: Instant,
    /// Its request line showed the valid token.
    trusted: bool,
}

/// What became of a pending connection this round.
enum Step {
    Wait,
    Progress,
    Gone,
    Refuse(Refused),
    Serve(Head),
}

/// Accepts, reads requests, refuses or hands each to its own thread,
/// until the server stops.
pub(crate) fn accept_loop(shared: &Arc<Shared>, listeners: &[TcpListener]) {
    let mut pending: Vec<Pending> = Vec::new();
    let mut chunk = [0u8; 4096];
    while !shared.stopping() {
        let mut busy = false;
        for listener in listeners {
            loop {
                match listener.accept() {
                    Ok((stream, peer)) => {
                        busy = true;
                        admit(shared, &mut pending, stream, peer);
                    }
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    Err(e) if e.kind() == ErrorKind::Interrupted => {}
                    Err(e) => {
                        // Out of file descriptors, say: the connection
                        // waits in the backlog for the next round.
                        shared.log_accept_error(&e);
                        break;
                    }
                }
            }
        }
        let now = Instant::now();
        let mut i = 0;
        while i < pending.len() {
            match step(shared, &mut pending[i], &mut chunk, now) {
                Step::Wait => i += 1,
                Step::Progress => {
                    busy = true;
                    i += 1;
                }
                done => {
                    busy = true;
                    let p = pending.remove(i);
                    finish(shared, p, done);
                }
            }
        }
        shared.refusals().flush(Instant::now());
        if !busy {
            std::thread::sleep(IDLE_SLEEP);
        }
    }
    let mut log = shared.refusals();
    log.logged = None;
    log.flush(Instant::now());
}

/// A new connection joins the strangers, closing the oldest of its
/// address, or of all, to make room.
fn admit(shared: &Shared, pending: &mut Vec<Pending>, stream: TcpStream, peer: SocketAddr) {
    if stream.set_nonblocking(true).is_err() {
        return;
    }
    let stranger_of = |p: &Pending| !p.trusted && p.peer.ip() == peer.ip();
    if pending.iter().filter(|p| stranger_of(p)).count() >= MAX_PENDING_PER_ADDRESS
        && let Some(i) = pending.iter().position(stranger_of)
    {
        let old = pending.remove(i);
        shared.refused(Refused::PerAddress, old.peer);
    }
    if pending.iter().filter(|p| !p.trusted).count() >= MAX_PENDING
        && let Some(i) = pending.iter().position(|p| !p.trusted)
    {
        let old = pending.remove(i);
        shared.refused(Refused::Crowd, old.peer);
    }
    pending.push(Pending {
        stream,
        peer,
        buf: Vec::new(),
        accepted: Instant::now(),
        trusted: false,
    });
}

/// Reads what has arrived and decides, if it can.
fn step(shared: &Shared, p: &mut Pending, chunk: &mut [u8], now: Instant) -> Step {
    let mut progressed = false;
    // Closed by the client (what it sent before still counts: a refused
    // request is counted as one).
    let mut eof = false;
    while p.buf.len() < MAX_HEAD_BYTES {
        match p.stream.read(chunk) {
            Ok(0) => {
                eof = true;
                break;
            }
            Ok(n) => {
                p.buf.extend_from_slice(&chunk[..n]);
                progressed = true;
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => break,
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(_) => return Step::Gone,
        }
    }
    if progressed {
        if !p.trusted {
            match http::first_line(&p.buf, shared.token()) {
                FirstLine::Incomplete => {}
                FirstLine::Token => p.trusted = true,
                FirstLine::NoToken => return Step::Refuse(Refused::Token),
                FirstLine::Malformed => return Step::Refuse(Refused::Malformed),
            }
        }
        if p.trusted {
            match http::parse_head(&p.buf) {
                Ok(Some(head)) => return Step::Serve(head),
                Ok(None) => {}
                Err(_) => return Step::Refuse(Refused::Malformed),
            }
        }
    }
    if eof {
        return Step::Gone;
    }
    if now.duration_since(p.accepted) >= HEAD_DEADLINE {
        return Step::Refuse(Refused::TimedOut);
    }
    if progressed {
        Step::Progress
    } else {
        Step::Wait
    }
}

fn finish(shared: &Arc<Shared>, p: Pending, step: Step) {
    let Pending {
        mut stream, peer, ..
    } = p;
    match step {
        Step::Wait | Step::Progress | Step::Gone => {}
        Step::Refuse(why) => {
            shared.refused(why, peer);
            answer(&mut stream, why);
        }
        Step::Serve(head) => {
            if let Err(why) = http::check(&head, shared.token(), shared.hosts()) {
                let why = match why {
                    http::Refusal::Token => Refused::Token,
                    http::Refusal::Host => Refused::Host,
                    http::Refusal::Origin => Refused::Origin,
                };
                shared.refused(why, peer);
                answer(&mut stream, why);
                return;
            }
            if shared.served.fetch_add(1, Ordering::SeqCst) >= MAX_SERVED {
                shared.served.fetch_sub(1, Ordering::SeqCst);
                shared.refused(Refused::Busy, peer);
                answer(&mut stream, Refused::Busy);
                return;
            }
            let s = Arc::clone(shared);
            let spawned = std::thread::Builder::new()
                .name("pad-connection".into())
                .spawn(move || {
                    crate::serve(&s, stream, head, peer);
                    s.served.fetch_sub(1, Ordering::SeqCst);
                });
            if let Err(e) = spawned {
                shared.served.fetch_sub(1, Ordering::SeqCst);
                log(&format!("{peer}: no thread for the connection ({e})"));
            }
        }
    }
}

/// The short answer to a refused connection, written once without
/// waiting (a client that does not read it loses nothing it was owed).
fn answer(stream: &mut TcpStream, why: Refused) {
    let (status, body): (&str, &[u8]) = match why {
        Refused::Token => (
            "403 Forbidden",
            b"forbidden: open the address the editor shows, token included\n",
        ),
        Refused::Host => (
            "403 Forbidden",
            b"forbidden: open the pad by the address the editor shows\n",
        ),
        Refused::Origin => (
            "403 Forbidden",
            b"forbidden: the pad only talks to its own page\n",
        ),
        Refused::Malformed => ("400 Bad Request", b"bad request\n"),
        Refused::TimedOut => ("408 Request Timeout", b"no request in time\n"),
        Refused::Busy => ("503 Service Unavailable", b"busy: try again\n"),
        Refused::PerAddress | Refused::Crowd => return,
        Refused::Method => ("405 Method Not Allowed", b"only GET\n"),
        Refused::NotFound => ("404 Not Found", b"not found\n"),
    };
    let _ = stream.write_all(&http::response_bytes(status, "text/plain", body));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_are_counted_and_logged_at_most_once_a_second() {
        let mut log = RefusalLog::default();
        let peer: SocketAddr = "127.0.0.1:5000".parse().expect("addr");
        let t0 = Instant::now();
        log.note(Refused::Token, peer);
        log.flush(t0);
        assert!(log.counts.is_empty(), "the first one goes out at once");
        for _ in 0..500 {
            log.note(Refused::TimedOut, peer);
        }
        log.note(Refused::PerAddress, peer);
        log.flush(t0 + Duration::from_millis(500));
        assert_eq!(log.counts.values().sum::<u64>(), 501, "held back");
        log.flush(t0 + Duration::from_millis(1000));
        assert!(log.counts.is_empty(), "one line for all of them");
    }
}
