//! The pad server over loopback with a plain WebSocket client playing the
//! phone (issue 16): the token, the Host and the Origin guard it,
//! malformed frames are ignored, a lost phone lifts every foot, a second
//! phone takes over, and a scripted walk records the same take as the
//! same events fed locally (the golden file
//! `tests/golden/pad/pad_walk.fwalk.json`, regenerated only with
//! `UPDATE_GOLDEN=1`). Raw sockets (issue 28): a request has one 5 s
//! deadline, strangers cannot crowd the phone out, the page is told the
//! take's state and the session's end, and its Stop reaches the server.

use std::io::{Read as _, Write as _};
use std::net::{SocketAddr, TcpStream};
use std::sync::mpsc::Receiver;
use std::time::Duration;

use fingerwalk_core::session::Session;
use fingerwalk_core::session::recorder::{PadEvent, PointerPhase};
use fingerwalk_pad_server::protocol::{TouchPhase, TouchPoint};
use fingerwalk_pad_server::{Feet, PHONE_POINTER_BASE, PadServer, ServerConfig, take};
use fingerwalk_pad_server::{HEAD_DEADLINE, MAX_PENDING_PER_ADDRESS, TakeStatus};
use fingerwalk_tests::golden::{JSON_TOLERANCE, assert_json_close};
use fingerwalk_tests::pad::{
    PhoneClient, Tolerance, compare_takes, drain, golden_walk_path, local_events, wait_for, walk,
};
use fingerwalk_tests::pad_attack::{AttackConfig, walk_through_a_crowd};

const WAIT: Duration = Duration::from_secs(5);
const QUIET: Duration = Duration::from_millis(300);

fn start() -> (PadServer, Receiver<PadEvent>) {
    PadServer::start(ServerConfig::default()).expect("start the pad server")
}

fn pt(id: u32, x: f32, y: f32) -> TouchPoint {
    TouchPoint { id, x, y }
}

/// The status line of a plain HTTP GET.
fn http_status(addr: SocketAddr, target: &str, extra: &str) -> (String, String) {
    http_status_host(addr, &addr.to_string(), target, extra)
}

/// The same, naming `host` in the Host header.
fn http_status_host(addr: SocketAddr, host: &str, target: &str, extra: &str) -> (String, String) {
    let mut s = TcpStream::connect(addr).expect("connect");
    write!(
        s,
        "GET {target} HTTP/1.1\r\nHost: {host}\r\n{extra}Connection: close\r\n\r\n"
    )
    .expect("write");
    let mut text = String::new();
    s.read_to_string(&mut text).expect("read");
    let status = text.lines().next().unwrap_or_default().to_string();
    (status, text)
}

fn refused(e: tungstenite::Error) -> u16 {
    match e {
        tungstenite::Error::Http(r) => r.status().as_u16(),
        e => panic!("expected an HTTP refusal, got {e}"),
    }
}

#[test]
fn loopback_only_by_default_and_the_url_carries_the_token() {
    let (server, _rx) = start();
    assert!(server.local_addr().ip().is_loopback());
    let url = server.url();
    assert!(url.starts_with("http://127.0.0.1:"), "{url}");
    assert!(url.ends_with(&format!("/?t={}", server.token())), "{url}");
    assert!(server.token().len() >= 32);
    assert!(server.qr().expect("qr").width() >= 21);
}

#[test]
fn requests_without_the_token_or_from_a_foreign_origin_are_refused() {
    let (server, _rx) = start();
    let addr = server.local_addr();
    let token = server.token().to_string();
    assert!(http_status(addr, "/", "").0.contains("403"));
    assert!(http_status(addr, "/?t=0000", "").0.contains("403"));
    assert!(http_status(addr, "/ws", "").0.contains("403"));
    let (ok, page) = http_status(addr, &format!("/?t={token}"), "");
    assert!(ok.contains("200"), "{ok}");
    assert!(page.contains("touchstart") && page.contains("passive: false"));
    assert!(
        page.contains("const STRIP_FRACTION = 0.16;"),
        "layout constant filled in"
    );
    let foreign = "Origin: http://evil.example\r\n";
    assert!(
        http_status(addr, &format!("/?t={token}"), foreign)
            .0
            .contains("403")
    );

    assert_eq!(
        refused(
            PhoneClient::connect(addr, "bad", None)
                .err()
                .expect("refused")
        ),
        403
    );
    let e = PhoneClient::connect(addr, &token, Some("http://evil.example"))
        .err()
        .expect("refused");
    assert_eq!(refused(e), 403);
    let own = format!("http://{addr}");
    PhoneClient::connect(addr, &token, Some(&own)).expect("the page's own origin is let in");
}

#[test]
fn malformed_frames_are_ignored_and_the_server_keeps_running() {
    let (server, rx) = start();
    let addr = server.local_addr();
    let mut phone = PhoneClient::connect(addr, server.token(), None).expect("connect");
    phone.send_text("not json at all");
    phone.send_text(r#"{"type":"touch","phase":"start","t":1,"touches":[]}"#);
    phone
        .send_text(r#"{"type":"touch","phase":"start","t":1,"touches":[{"id":1,"x":1e30,"y":0}]}"#);
    phone.send_text(r#"{"type":"teleport"}"#);
    phone
        .ws
        .send(tungstenite::Message::binary(vec![1u8, 2, 3]))
        .expect("send");
    phone.send_touch(TouchPhase::Start, &[pt(7, 0.1, 0.2)]);
    let got = wait_for(&rx, 1, WAIT);
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].pointer, PHONE_POINTER_BASE + 7);
    assert_eq!(got[0].phase, PointerPhase::Down { foot: None });
    assert_eq!(server.stats().ignored, 5);

    // A connection that breaks the WebSocket framing only loses itself.
    let mut raw = TcpStream::connect(addr).expect("connect");
    write!(
        raw,
        "GET /ws?t={} HTTP/1.1\r\nHost: {addr}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n",
        server.token()
    )
    .expect("write");
    raw.write_all(&[0xff; 64]).expect("garbage");
    // The server answers the handshake, then closes on the garbage: by
    // then this connection has taken the pad over and lost it.
    raw.set_read_timeout(Some(WAIT)).expect("timeout");
    let mut answer = Vec::new();
    let _ = raw.read_to_end(&mut answer);
    assert!(String::from_utf8_lossy(&answer).starts_with("HTTP/1.1 101"));
    drop(raw);
    // It took the pad over (lifting finger 7), then broke; a new phone works.
    let mut phone2 = PhoneClient::connect(addr, server.token(), None).expect("reconnect");
    phone2.send_touch(TouchPhase::Start, &[pt(1, -0.1, 0.0)]);
    let got = wait_for(&rx, 2, WAIT);
    assert_eq!(got.len(), 2, "{got:?}");
    assert_eq!(got[0].phase, PointerPhase::Cancel);
    assert_eq!(got[0].pointer, PHONE_POINTER_BASE + 7);
    assert_eq!(got[1].pointer, PHONE_POINTER_BASE + 1);
}

/// Two feet and the steering finger down, then `lose` the phone: every
/// pointer gets a Cancel and no foot is left down.
fn lifts_every_foot(lose: impl FnOnce(PhoneClient)) {
    let (server, rx) = start();
    let mut phone =
        PhoneClient::connect(server.local_addr(), server.token(), None).expect("connect");
    phone.send_touch(TouchPhase::Start, &[pt(1, -0.2, 0.0)]);
    phone.send_touch(TouchPhase::Start, &[pt(2, 0.2, 0.1)]);
    phone.send_touch(TouchPhase::Start, &[pt(3, 0.0, -0.6)]);
    phone.send_touch(TouchPhase::Move, &[pt(1, -0.2, -0.1), pt(2, 0.2, 0.0)]);
    let got = wait_for(&rx, 5, WAIT);
    assert_eq!(got.len(), 5, "{got:?}");
    phone.pump(100);
    assert_eq!(
        phone.feet,
        Some((true, true, true)),
        "the phone is told which feet are down"
    );
    assert_eq!(
        server.feet(),
        Feet {
            left: true,
            right: true,
            steer: true
        }
    );
    lose(phone);
    let cancels = wait_for(&rx, 3, Duration::from_secs(8));
    let mut ids: Vec<u64> = cancels
        .iter()
        .map(|e| e.pointer - PHONE_POINTER_BASE)
        .collect();
    ids.sort_unstable();
    assert_eq!(ids, [1, 2, 3], "{cancels:?}");
    assert!(cancels.iter().all(|e| e.phase == PointerPhase::Cancel));
    // Lifted where they last were.
    let one = cancels
        .iter()
        .find(|e| e.pointer == PHONE_POINTER_BASE + 1)
        .expect("1");
    assert!((one.position - glam::Vec2::new(-0.2, -0.1)).length() < 1e-6);
    assert_eq!(server.feet(), Feet::default());
    assert!(drain(&rx, QUIET).is_empty());
}

#[test]
fn a_dropped_socket_lifts_every_foot() {
    lifts_every_foot(|phone| {
        let _ = phone.ws.get_ref().shutdown(std::net::Shutdown::Both);
        drop(phone);
    });
}

#[test]
fn a_hidden_page_lifts_every_foot() {
    lifts_every_foot(|mut phone| {
        phone.send_text(r#"{"type":"hidden"}"#);
        phone.pump(200);
    });
}

#[test]
fn a_touch_cancel_lifts_those_fingers() {
    lifts_every_foot(|mut phone| {
        phone.send_touch(
            TouchPhase::Cancel,
            &[pt(1, -0.2, -0.1), pt(2, 0.2, 0.0), pt(3, 0.0, -0.6)],
        );
        phone.pump(200);
    });
}

#[test]
fn a_silent_phone_is_given_up_and_its_feet_lifted() {
    // The socket stays open but nothing comes (a phone whose Wi-Fi died).
    lifts_every_foot(|phone| {
        std::thread::sleep(Duration::from_secs(4));
        drop(phone);
    });
}

#[test]
fn a_second_phone_takes_over() {
    let (server, rx) = start();
    let addr = server.local_addr();
    let mut first = PhoneClient::connect(addr, server.token(), None).expect("first");
    first.send_touch(TouchPhase::Start, &[pt(1, -0.2, 0.0)]);
    assert_eq!(wait_for(&rx, 1, WAIT).len(), 1);
    let mut second = PhoneClient::connect(addr, server.token(), None).expect("second");
    let got = wait_for(&rx, 1, WAIT);
    assert_eq!(got.len(), 1);
    assert_eq!(
        (got[0].pointer, got[0].phase),
        (PHONE_POINTER_BASE + 1, PointerPhase::Cancel)
    );
    first.pump(300);
    assert!(first.replaced, "the first phone is told it lost the pad");
    // The first phone's touches no longer count; the second one's do.
    if !first.closed {
        let _ = first.ws.send(tungstenite::Message::text(
            fingerwalk_tests::pad::touch_json(
                TouchPhase::Start,
                first.clock_ms(),
                &[pt(5, 0.0, 0.0)],
            ),
        ));
    }
    second.send_touch(TouchPhase::Start, &[pt(2, 0.2, 0.0)]);
    let got = wait_for(&rx, 1, WAIT);
    assert_eq!(got[0].pointer, PHONE_POINTER_BASE + 2);
    assert!(drain(&rx, QUIET).is_empty());
    assert_eq!(server.stats().connections, 2);
}

/// Times of a phone take may differ from the local feed by the clock
/// offset's error (under half a loopback round trip, plus the
/// scheduling of a loaded machine); positions travel as JSON numbers and
/// come back exact.
const WEBSOCKET_TOLERANCE: Tolerance = Tolerance {
    secs: 0.008,
    metres: 1e-5,
    yaw_rad: 0.03,
};

#[test]
fn a_scripted_walk_records_the_golden_take() {
    let steps = walk();
    // Fed locally: the golden take.
    let local = local_events(&steps, 0.0);
    let golden = take::record("pad walk", &local)
        .expect("events")
        .expect("take");
    let text = golden.to_json_string();
    let path = golden_walk_path();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().expect("folder")).expect("mkdir");
        std::fs::write(&path, &text).expect("write golden");
        eprintln!("UPDATE_GOLDEN: rewrote {}", path.display());
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (UPDATE_GOLDEN=1 writes it)", path.display()));
    // The JSON's structure and strings exactly, its numbers (seconds, pad
    // units) within the golden tolerance: floats are never compared
    // exactly against a file made on another machine.
    let parse = |t: &str| serde_json::from_str::<serde_json::Value>(t).expect("take JSON");
    assert_json_close(
        &parse(&text),
        &parse(&expected),
        JSON_TOLERANCE,
        &format!(
            "the local feed no longer records the golden take {}",
            path.display()
        ),
    );
    let golden = Session::from_json_str(&expected, &path).expect("golden loads");

    // Through the server: the same events, on the server's clock.
    let (server, rx) = start();
    let mut phone =
        PhoneClient::connect(server.local_addr(), server.token(), None).expect("connect");
    phone.pump(600); // a clock sample first
    phone.play(&steps);
    let got = wait_for(&rx, local.len(), WAIT);
    assert!(drain(&rx, QUIET).is_empty(), "more events than sent");
    assert_eq!(got.len(), local.len());
    for (g, l) in got.iter().zip(&local) {
        assert_eq!((g.pointer, g.phase), (l.pointer, l.phase));
        assert!((g.position - l.position).length() < 1e-6, "{g:?} vs {l:?}");
    }
    // The phone's timestamps, not the arrival times, time the take.
    let t0 = got[0].time_secs;
    for (g, l) in got.iter().zip(&local) {
        let dt = (g.time_secs - t0) - l.time_secs;
        assert!(
            dt.abs() < f64::from(WEBSOCKET_TOLERANCE.secs),
            "{dt} s off at {l:?}"
        );
    }
    let phone_take = take::record("pad walk", &got)
        .expect("events")
        .expect("take");
    let diffs = compare_takes(&phone_take, &golden, WEBSOCKET_TOLERANCE);
    assert!(diffs.is_empty(), "{diffs:#?}");
    let stats = server.stats();
    assert!(stats.connected && stats.events == local.len() as u64);
    assert!(
        stats.rtt_ms.is_some() && stats.latency_p95_ms.is_some(),
        "{stats:?}"
    );
    eprintln!("{}", stats.summary());
}

#[test]
fn a_host_that_is_not_the_servers_own_is_refused() {
    let (server, _rx) = start();
    let addr = server.local_addr();
    let target = format!("/?t={}", server.token());
    let port = addr.port();
    for own in [format!("localhost:{port}"), format!("127.0.0.1:{port}")] {
        let (status, _) = http_status_host(addr, &own, &target, "");
        assert!(status.contains("200"), "{own}: {status}");
    }
    // A DNS-rebinding page: its own name, with an Origin to match.
    let evil = format!("evil.example:{port}");
    let origin = format!("Origin: http://{evil}\r\n");
    for (host, extra) in [(evil.as_str(), origin.as_str()), (evil.as_str(), "")] {
        let (status, body) = http_status_host(addr, host, &target, extra);
        assert!(status.contains("403"), "{host}: {status}");
        assert!(!body.contains("touchstart"), "no page for a foreign Host");
    }
    let (status, _) = http_status_host(addr, "127.0.0.1:1", &target, "");
    assert!(status.contains("403"), "another port: {status}");
    assert!(server.stats().refused >= 3);
}

/// Reads until the server closes the connection (or `limit`): how long
/// that took (at least `limit`: still open).
fn until_closed(s: &mut TcpStream, limit: Duration) -> Duration {
    let t = std::time::Instant::now();
    s.set_read_timeout(Some(Duration::from_millis(50)))
        .expect("timeout");
    let mut buf = [0u8; 256];
    while t.elapsed() < limit {
        match s.read(&mut buf) {
            Ok(0) => return t.elapsed(),
            Ok(_) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return t.elapsed(),
        }
    }
    limit
}

#[test]
fn a_request_has_one_deadline_not_one_per_read() {
    let (server, _rx) = start();
    let addr = server.local_addr();
    // The valid token, so that only the deadline can close it: a byte a
    // second keeps every single read well within 5 s.
    let mut s = TcpStream::connect(addr).expect("connect");
    let head = format!("GET /?t={} HTTP/1.1\r\nHost: {addr}\r\n", server.token());
    s.write_all(head.as_bytes()).expect("request line");
    let writer = {
        let mut s = s.try_clone().expect("clone");
        std::thread::spawn(move || {
            for _ in 0..9 {
                std::thread::sleep(Duration::from_secs(1));
                if s.write_all(b"X").is_err() {
                    return;
                }
            }
        })
    };
    let closed = until_closed(&mut s, Duration::from_secs(9));
    let _ = writer.join();
    let secs = closed.as_secs_f64();
    assert!(
        closed < Duration::from_secs(9),
        "still open after 9 s of a byte a second"
    );
    let deadline = HEAD_DEADLINE.as_secs_f64();
    assert!(
        secs > deadline - 0.5 && secs < deadline + 1.5,
        "closed after {secs:.2} s, the deadline is {deadline} s"
    );
}

#[test]
fn a_wrong_token_is_refused_before_the_headers_arrive() {
    let (server, _rx) = start();
    let addr = server.local_addr();
    let mut s = TcpStream::connect(addr).expect("connect");
    s.write_all(b"GET /ws?t=0123456789abcdef0123456789abcdef HTTP/1.1\r\n")
        .expect("request line");
    s.set_read_timeout(Some(Duration::from_secs(2)))
        .expect("timeout");
    let mut text = String::new();
    let _ = s.read_to_string(&mut text);
    assert!(text.starts_with("HTTP/1.1 403"), "{text:?}");
}

#[test]
fn strangers_of_one_address_push_out_their_own_oldest() {
    let (server, _rx) = start();
    let addr = server.local_addr();
    let mut idle: Vec<TcpStream> = (0..MAX_PENDING_PER_ADDRESS + 4)
        .map(|_| TcpStream::connect(addr).expect("connect"))
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    // The first four are closed (the cap is per address), the rest wait.
    let closed: Vec<bool> = idle
        .iter_mut()
        .map(|s| until_closed(s, Duration::from_millis(200)) < Duration::from_millis(200))
        .collect();
    assert_eq!(closed.iter().filter(|c| **c).count(), 4, "{closed:?}");
    assert!(closed[..4].iter().all(|c| *c), "the oldest go: {closed:?}");
    // The phone still gets in, and the page loads.
    PhoneClient::connect(addr, server.token(), None).expect("the phone connects");
    assert!(
        http_status(addr, &format!("/?t={}", server.token()), "")
            .0
            .contains("200")
    );
}

#[test]
fn a_take_through_slow_and_idle_strangers_loses_nothing() {
    // The soak's crowd, smaller and faster (pad_soak has the full one).
    let cfg = AttackConfig {
        slow: 40,
        slow_byte_every: Duration::from_secs(1),
        idle: 100,
        reopen_per_sec: 100,
        max_duration: Duration::from_secs(40),
    };
    let w = walk_through_a_crowd(cfg, Duration::from_secs(2), 3);
    eprintln!("{:?} {:?} {}", w.connects, w.report, w.stats.summary());
    assert!(w.page_status.contains("200"), "{}", w.page_status);
    assert!(w.connects.iter().all(Result::is_ok), "{:?}", w.connects);
    assert_eq!(w.events.len(), w.expected.len());
    for (g, e) in w.events.iter().zip(&w.expected) {
        assert_eq!((g.pointer, g.phase), (e.pointer, e.phase));
    }
    assert!(w.stats.refused > 0, "the strangers were refused");
}

#[test]
fn the_page_is_told_the_take_and_its_stop_reaches_the_server() {
    let (server, _rx) = start();
    let mut phone =
        PhoneClient::connect(server.local_addr(), server.token(), None).expect("connect");
    phone.pump(200);
    assert_eq!(phone.take, Some((false, None)), "not recording at first");
    server.set_take(TakeStatus::Armed);
    phone.pump(200);
    assert_eq!(phone.take, Some((true, None)), "recording, no touch yet");
    server.set_take(TakeStatus::Recording { secs: 12.0 });
    phone.pump(1300);
    let secs = phone.take.and_then(|t| t.1).expect("the take's length");
    assert!((12.0..14.0).contains(&secs), "{secs}");
    assert!(!server.take_stop_request());
    phone.send_text(r#"{"type":"stop"}"#);
    let until = std::time::Instant::now() + WAIT;
    while !server.take_stop_request() {
        assert!(std::time::Instant::now() < until, "the Stop never arrived");
        phone.pump(10);
    }
    assert!(!server.take_stop_request(), "asked once, answered once");
}

#[test]
fn a_stopping_server_tells_the_page_the_session_ended() {
    let (server, _rx) = start();
    let mut phone =
        PhoneClient::connect(server.local_addr(), server.token(), None).expect("connect");
    phone.pump(200);
    server.close("the take is saved as walk.fwalk.json");
    phone.pump(300);
    assert_eq!(
        phone.ended.as_deref(),
        Some("the take is saved as walk.fwalk.json")
    );
    assert!(phone.closed);

    let (server, _rx) = start();
    let mut phone =
        PhoneClient::connect(server.local_addr(), server.token(), None).expect("connect");
    phone.pump(200);
    drop(server);
    phone.pump(300);
    assert_eq!(phone.ended.as_deref(), Some("the pad server stopped"));
}
