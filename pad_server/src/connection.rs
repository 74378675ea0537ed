//! One phone's WebSocket: read its messages, answer with pings, the feet
//! that are down and the take's state, pass its Stop on, and give the pad
//! up when it goes quiet, closes, is taken over, or the server stops (then
//! the page is told the session ended, and why). Runs on its own thread; every read
//! waits at most [`POLL`], so the loop notices all of these promptly.

use std::collections::VecDeque;
use std::io::ErrorKind;
use std::net::{SocketAddr, TcpStream};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tungstenite::protocol::{Role, WebSocketConfig};
use tungstenite::{Message, WebSocket};

use crate::clock::ClockSync;
use crate::http::POLL;
use crate::protocol::{self, PhoneMessage, ServerMessage};
use crate::{Shared, log};

/// How often the server pings (clock samples, and proof it is alive).
const PING_EVERY_SECS: f64 = 0.5;
/// A phone silent this long is gone (its page pongs every ping): every
/// foot it held is lifted. The page gives up on a silent server after the
/// same time and reconnects.
const SILENCE: Duration = Duration::from_secs(3);
/// A write that cannot finish in this time means the phone is gone.
const WRITE_TIMEOUT: Duration = Duration::from_secs(2);
/// Largest message a page sends is well under 4 KiB.
const MAX_MESSAGE_BYTES: usize = 64 * 1024;
/// Pings remembered for matching their pongs.
const PINGS_KEPT: usize = 8;
/// The take's length is sent this often (the page counts on between).
const TAKE_EVERY_SECS: f64 = 1.0;

/// Serves one phone until it goes; its feet are lifted then.
pub(crate) fn run(shared: Arc<Shared>, stream: TcpStream, rest: Vec<u8>, peer: SocketAddr) {
    let id = shared.take_over(peer);
    match serve(&shared, id, stream, rest, peer) {
        Ok(why) => log(&format!("{peer}: {why}")),
        Err(e) => log(&format!("{peer}: connection lost ({e})")),
    }
    shared.release(id, peer);
}

fn serve(
    shared: &Shared,
    id: u64,
    stream: TcpStream,
    rest: Vec<u8>,
    peer: SocketAddr,
) -> Result<&'static str, tungstenite::Error> {
    stream.set_read_timeout(Some(POLL))?;
    stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
    stream.set_nodelay(true)?;
    let config = WebSocketConfig::default()
        .max_message_size(Some(MAX_MESSAGE_BYTES))
        .max_frame_size(Some(MAX_MESSAGE_BYTES));
    let mut ws = WebSocket::from_partially_read(stream, rest, Role::Server, Some(config));
    let mut clock = ClockSync::default();
    let mut last_heard = Instant::now();
    let mut pings: VecDeque<(u64, f64)> = VecDeque::new();
    let mut next_ping = 1u64;
    let mut last_ping_secs = f64::NEG_INFINITY;
    let mut sent_feet = None;
    let mut sent_take: Option<(bool, Option<f64>)> = None;
    let mut last_take_secs = f64::NEG_INFINITY;
    loop {
        if shared.stopping() {
            let reason = shared.end_reason();
            let _ = send(&mut ws, &ServerMessage::Ended { reason });
            let _ = ws.close(None);
            let _ = ws.flush();
            return Ok("the pad server stopped");
        }
        if !shared.is_active(id) {
            let _ = send(&mut ws, &ServerMessage::Replaced);
            let _ = ws.close(None);
            let _ = ws.flush();
            return Ok("another phone took the pad over");
        }
        if last_heard.elapsed() > SILENCE {
            return Ok("silent for 3 s: lifting every foot it held");
        }
        let now = shared.now();
        if now - last_ping_secs >= PING_EVERY_SECS {
            if pings.len() == PINGS_KEPT {
                pings.pop_front();
            }
            pings.push_back((next_ping, now));
            send(&mut ws, &ServerMessage::Ping { id: next_ping })?;
            next_ping += 1;
            last_ping_secs = now;
        }
        let feet = shared.feet();
        if sent_feet != Some(feet) {
            send(
                &mut ws,
                &ServerMessage::Feet {
                    left: feet.left,
                    right: feet.right,
                    steer: feet.steer,
                },
            )?;
            sent_feet = Some(feet);
        }
        let take = shared.take();
        let changed =
            sent_take.is_none_or(|(rec, secs)| rec != take.0 || secs.is_some() != take.1.is_some());
        if changed || now - last_take_secs >= TAKE_EVERY_SECS {
            send(
                &mut ws,
                &ServerMessage::Take {
                    recording: take.0,
                    secs: take.1,
                },
            )?;
            sent_take = Some(take);
            last_take_secs = now;
        }
        match ws.read() {
            Ok(Message::Text(text)) => {
                last_heard = Instant::now();
                let received = shared.now();
                match protocol::parse(text.as_str()) {
                    Ok(PhoneMessage::Touch { phase, t, touches }) => {
                        shared.touch(id, phase, t / 1000.0, &touches, received, &mut clock);
                    }
                    Ok(PhoneMessage::Pong { id: ping, t }) => {
                        if let Some(&(_, sent)) = pings.iter().find(|(p, _)| *p == ping) {
                            clock.add(sent, received, t / 1000.0);
                            shared.set_rtt(clock.best_rtt_secs());
                        }
                    }
                    Ok(PhoneMessage::Hidden) => shared.lift_all(id, "the page was hidden"),
                    Ok(PhoneMessage::Stop) => shared.request_stop(id, peer),
                    Err(e) => shared.ignored(&format!("ignored a malformed message ({e})")),
                }
            }
            Ok(Message::Binary(_)) => {
                last_heard = Instant::now();
                shared.ignored("ignored a binary frame (the pad speaks JSON text)");
            }
            Ok(Message::Close(_)) => return Ok("closed the pad"),
            Ok(_) => last_heard = Instant::now(),
            Err(tungstenite::Error::Io(e))
                if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(tungstenite::Error::ConnectionClosed | tungstenite::Error::AlreadyClosed) => {
                return Ok("closed the pad");
            }
            Err(e) => return Err(e),
        }
    }
}

fn send(ws: &mut WebSocket<TcpStream>, msg: &ServerMessage) -> Result<(), tungstenite::Error> {
    let text = serde_json::to_string(msg).unwrap_or_default();
    ws.send(Message::text(text))
}
