//! Loopback latency of the pad server: from a WebSocket client's send of
//! a touch message to the pad event coming out of the channel (what the
//! editor's UI thread sees), over 127.0.0.1. Issue 16's target is a p95
//! of at most 5 ms; this reports the figure and never fails on it.
//!
//! `cargo bench --bench pad_latency [-- EVENTS]`

use std::net::TcpStream;
use std::time::{Duration, Instant};

use fingerwalk_pad_server::{PadServer, ServerConfig, percentile};
use tungstenite::Message;

/// Events sent, one at a time at 240 Hz (twice a fast phone's rate).
const DEFAULT_EVENTS: usize = 2000;
const INTERVAL: Duration = Duration::from_micros(4167);

fn main() {
    let events = std::env::args()
        .skip(1)
        .find_map(|a| a.parse::<usize>().ok())
        .unwrap_or(DEFAULT_EVENTS);
    let (server, rx) = match PadServer::start(ServerConfig::default()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("pad_latency: {e}");
            std::process::exit(1);
        }
    };
    let addr = server.local_addr();
    let url = format!("ws://{addr}/ws?t={}", server.token());
    let stream = TcpStream::connect(addr).expect("connect");
    stream.set_nodelay(true).expect("nodelay");
    let (mut ws, _) = tungstenite::client(url.as_str(), stream).expect("handshake");
    ws.get_ref()
        .set_read_timeout(Some(Duration::from_micros(200)))
        .expect("timeout");
    let epoch = Instant::now();
    let mut lat_ms = Vec::with_capacity(events);
    for i in 0..events {
        // Answer pings (the server's clock samples) between events.
        while let Ok(m) = ws.read() {
            if let Message::Text(t) = m
                && t.as_str().contains("\"ping\"")
            {
                let id: serde_json::Value = serde_json::from_str(t.as_str()).unwrap_or_default();
                let pong = serde_json::json!({"type": "pong", "id": id["id"], "t": epoch.elapsed().as_secs_f64() * 1000.0});
                let _ = ws.send(Message::text(pong.to_string()));
            }
        }
        let phase = match i % 40 {
            0 => "start",
            39 => "end",
            _ => "move",
        };
        let y = 0.2 - 0.01 * (i % 40) as f32;
        let msg = format!(
            r#"{{"type":"touch","phase":"{phase}","t":{},"touches":[{{"id":1,"x":-0.1,"y":{y}}}]}}"#,
            epoch.elapsed().as_secs_f64() * 1000.0
        );
        let sent = Instant::now();
        ws.send(Message::text(msg)).expect("send");
        match rx.recv_timeout(Duration::from_secs(2)) {
            Ok(_) => lat_ms.push(sent.elapsed().as_secs_f64() as f32 * 1000.0),
            Err(_) => {
                eprintln!("pad_latency: event {i} did not arrive");
                std::process::exit(1);
            }
        }
        std::thread::sleep(INTERVAL.saturating_sub(sent.elapsed()));
    }
    lat_ms.sort_by(f32::total_cmp);
    let p = |q| percentile(&lat_ms, q).unwrap_or(f32::NAN);
    println!(
        "{{\"pad_latency\": {{\"events\": {events}, \"p50_ms\": {:.3}, \"p95_ms\": {:.3}, \"p99_ms\": {:.3}, \"max_ms\": {:.3}, \"target_p95_ms\": 5.0}}}}",
        p(0.5),
        p(0.95),
        p(0.99),
        lat_ms.last().copied().unwrap_or(f32::NAN)
    );
    let s = server.stats();
    println!("{}", s.summary());
}
