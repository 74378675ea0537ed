//! The pad server's soak tests, only with `FINGERWALK_LONG_TESTS=1` (CI
//! sets it):
//! - ten minutes of touch events at 120 Hz over loopback lose none and
//!   keep memory flat (issue 16);
//! - a real take while 40 slow clients (a byte every 4 s) and 500 idle
//!   connections crowd the server: the page loads, the phone connects
//!   every time, and the walk arrives whole (issue 28).
//!
//! The count is the (10 min x 120 Hz = 72,000 events, a walk of
//! two feet stepping in turn), with phone timestamps 1/120 s apart, but
//! sent in about a minute of wall time (paced at 1,200 events a second,
//! ten times real time) so that CI stays short. What is checked does not
//! depend on the pace: every event arrives, in order, none twice; the
//! process's resident memory after the last event is within 8 MiB of what
//! it was after the first tenth.

use std::time::{Duration, Instant};

use fingerwalk_core::session::recorder::PointerPhase;
use fingerwalk_pad_server::protocol::{TouchPhase, TouchPoint};
use fingerwalk_pad_server::{PHONE_POINTER_BASE, PadServer, ServerConfig};
use fingerwalk_tests::pad::{PhoneClient, touch_json};
use fingerwalk_tests::pad_attack::{AttackConfig, walk_through_a_crowd};

/// The soaks run one at a time: the memory soak measures the whole
/// process's resident memory, which the crowd's hundreds of sockets and
/// threads would grow, and each soak's timing should not depend on the
/// other's load.
static ONE_SOAK_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

const LONG_ENV: &str = "FINGERWALK_LONG_TESTS";
const RATE_HZ: f64 = 120.0;
const PHONE_SECS: f64 = 600.0;
/// Wall-time speed-up over the phone's clock.
const SPEED_UP: f64 = 10.0;
/// Resident memory may grow this much from the first minute to the end.
const MAX_GROWTH_BYTES: i64 = 8 << 20;

fn rss_bytes() -> Option<i64> {
    let s = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: i64 = s.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

#[test]
fn ten_minutes_at_120_hz_lose_nothing_and_keep_memory_flat() {
    let _one = ONE_SOAK_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    if std::env::var(LONG_ENV).as_deref() != Ok("1") {
        fingerwalk_tests::skip("pad_soak", &format!("a long test: set {LONG_ENV}=1"), None);
        return;
    }
    let (server, rx) = PadServer::start(ServerConfig::default()).expect("start");
    let mut phone =
        PhoneClient::connect(server.local_addr(), server.token(), None).expect("connect");
    let n = (PHONE_SECS * RATE_HZ) as usize;
    // Consumer: the UI thread's part, counting and checking order.
    let consumer = std::thread::spawn(move || {
        let mut count = 0usize;
        let mut last_t = f64::NEG_INFINITY;
        let mut first_t = None;
        let mut downs = 0usize;
        while count < n {
            let Ok(e) = rx.recv_timeout(Duration::from_secs(10)) else {
                break;
            };
            assert!(e.time_secs >= last_t, "time ran backwards at event {count}");
            last_t = e.time_secs;
            first_t.get_or_insert(e.time_secs);
            if matches!(e.phase, PointerPhase::Down { .. }) {
                downs += 1;
            }
            assert!(e.pointer >= PHONE_POINTER_BASE);
            count += 1;
        }
        (count, last_t - first_t.unwrap_or(last_t), downs)
    });
    let start = Instant::now();
    let t0 = phone.clock_ms();
    let mut rss_minute = None;
    let mut sent = 0usize;
    // Cycles of 60 events (half a second of phone time): left down, 28
    // moves, up; right down, 28 moves, up. One touch per message, so a
    // message is one event.
    while sent < n {
        let k = sent % 60;
        let foot = if k < 30 { 1 } else { 2 };
        let i = k % 30;
        let x = if foot == 1 { -0.15 } else { 0.15 };
        let y = 0.2 - 0.4 * (i as f32 / 29.0);
        let phase = match i {
            0 => TouchPhase::Start,
            29 => TouchPhase::End,
            _ => TouchPhase::Move,
        };
        let phone_ms = t0 + sent as f64 * 1000.0 / RATE_HZ;
        let text = touch_json(phase, phone_ms, &[TouchPoint { id: foot, x, y }]);
        phone.send_text(&text);
        sent += 1;
        // Pace: event `sent` is due at phone time / SPEED_UP.
        let due = Duration::from_secs_f64(sent as f64 / RATE_HZ / SPEED_UP);
        while start.elapsed() < due {
            phone.pump(1);
        }
        if sent == (60.0 * RATE_HZ) as usize {
            rss_minute = rss_bytes();
        }
    }
    let (count, span_secs, downs) = consumer.join().expect("consumer");
    let rss_end = rss_bytes();
    let stats = server.stats();
    eprintln!(
        "pad soak: {count} of {n} events in {:.1} s wall, take span {span_secs:.1} s, rss after the first phone minute {:?} MB, at the end {:?} MB; {}",
        start.elapsed().as_secs_f64(),
        rss_minute.map(|b| b >> 20),
        rss_end.map(|b| b >> 20),
        stats.summary()
    );
    assert_eq!(count, n, "events lost");
    assert_eq!(stats.events, n as u64);
    assert_eq!(downs, n / 30);
    // Sent ten times faster than the phone clock runs, the stream is
    // timed by arrival (an event is never put later than it came): the
    // span is the wall time, at most the phone's ten minutes.
    assert!(span_secs > 0.0 && span_secs <= PHONE_SECS, "{span_secs}");
    if let (Some(a), Some(b)) = (rss_minute, rss_end) {
        assert!(
            b - a < MAX_GROWTH_BYTES,
            "memory grew by {} KiB",
            (b - a) >> 10
        );
    }
}

#[test]
fn a_take_through_40_slow_clients_and_500_idle_connections_loses_nothing() {
    let _one = ONE_SOAK_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    if std::env::var(LONG_ENV).as_deref() != Ok("1") {
        fingerwalk_tests::skip(
            "pad_soak crowd",
            &format!("a long test: set {LONG_ENV}=1"),
            None,
        );
        return;
    }
    let cfg = AttackConfig {
        slow: 40,
        slow_byte_every: Duration::from_secs(4),
        idle: 500,
        reopen_per_sec: 200,
        max_duration: Duration::from_secs(90),
    };
    // Ten seconds of crowd first: past two of the slow clients' bytes, so
    // a per-read timeout would have let them hold every place by now.
    let start = Instant::now();
    let w = walk_through_a_crowd(cfg, Duration::from_secs(10), 5);
    eprintln!(
        "pad soak crowd: {:.1} s; page {}; phone connects {:?} ms; {} of {} events; strangers {:?}; {}; refused {}",
        start.elapsed().as_secs_f64(),
        w.page_status,
        w.connects,
        w.events.len(),
        w.expected.len(),
        w.report,
        w.stats.summary(),
        w.stats.refused
    );
    assert!(w.page_status.contains("200"), "{}", w.page_status);
    for c in &w.connects {
        let ms = c.as_ref().expect("the phone connects through the crowd");
        assert!(*ms < 2000.0, "a connection took {ms} ms");
    }
    assert_eq!(w.events.len(), w.expected.len(), "events lost or added");
    for (g, e) in w.events.iter().zip(&w.expected) {
        assert_eq!((g.pointer, g.phase), (e.pointer, e.phase));
        assert!((g.position - e.position).length() < 1e-6, "{g:?} vs {e:?}");
    }
    assert!(
        w.report.opened >= 540 && w.report.closed_by_server > 0,
        "the crowd was there: {:?}",
        w.report
    );
    assert!(w.stats.refused > 0);
}
