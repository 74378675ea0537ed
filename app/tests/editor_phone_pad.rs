//! The editor's phone pad (issue 16), driven by egui_kittest: File >
//! Phone pad... starts the server and shows its address; a phone (a
//! WebSocket client) walks the scripted walk while recording, and the take
//! has the walk's contacts and turn, as from local touch, and the export
//! dialog writes its motion as `fingerwalk synth` would. Issue 28: on
//! loopback the window says why no phone can reach it, the page is told
//! the take's state, the phone's Stop stops the recording, the local
//! network puts its address in the code, and closing the window stops
//! the server.

mod common;

use std::time::{Duration, Instant};

use common::editor::{harness, step_until};
use egui_kittest::kittest::Queryable as _;
use fingerwalk::editor::EditorApp;
use fingerwalk::editor::commands::Command;
use fingerwalk_core::session::Foot;
use fingerwalk_tests::pad::{PhoneClient, touch_json, walk};

#[test]
fn a_phone_records_a_take_through_the_phone_pad_window() {
    let mut h = harness(None);
    step_until(
        &mut h,
        "the first synthesis",
        EditorApp::synthesis_is_current,
    );
    h.get_by_label("File").click();
    h.step();
    h.step();
    h.get_by_label_contains("Phone pad").click();
    h.step();
    h.step();
    let (addr, token, url) = {
        let server = h.state().rt.phone.server().expect("the phone pad started");
        (
            server.local_addr(),
            server.token().to_string(),
            server.url().to_string(),
        )
    };
    assert!(addr.ip().is_loopback());
    h.get_by_label(&url); // the window shows the address
    // ... and says why no phone can use it.
    h.get_by_label_contains("No phone can open the pad yet: it listens on 127.0.0.1");
    // The window may cover the toolbar: record as the R key would.
    h.state_mut().rt.queued.push(Command::StartRecording);
    h.step();
    h.step();
    assert!(h.state().is_recording());

    let mut phone = PhoneClient::connect(addr, &token, None).expect("connect");
    phone.pump(600);
    let steps = walk();
    let start = Instant::now();
    let start_ms = phone.clock_ms();
    let mut next_frame = Instant::now();
    for s in &steps {
        while start.elapsed().as_secs_f64() * 1000.0 < s.t_ms {
            if Instant::now() >= next_frame {
                h.step();
                next_frame += Duration::from_millis(33);
            }
            phone.pump(1);
        }
        phone.send_text(&touch_json(s.phase, start_ms + s.t_ms, &s.touches));
    }
    for _ in 0..10 {
        phone.pump(20);
        h.step();
    }
    assert!(
        h.state()
            .rt
            .phone
            .status()
            .is_some_and(|s| s.contains("connected")),
        "{:?}",
        h.state().rt.phone.status()
    );
    assert!(
        phone
            .take
            .is_some_and(|(rec, secs)| rec && secs.is_some_and(|t| t > 1.0)),
        "the page is told the take records, and for how long: {:?}",
        phone.take
    );
    // The phone's Stop stops the recording.
    phone.send_text(r#"{"type":"stop"}"#);
    let until = Instant::now() + Duration::from_secs(5);
    while h.state().is_recording() {
        assert!(
            Instant::now() < until,
            "the phone's Stop did not stop the take"
        );
        phone.pump(20);
        h.step();
    }
    for _ in 0..5 {
        phone.pump(20);
        h.step();
    }
    assert_eq!(
        phone.take,
        Some((false, None)),
        "the page is told it stopped"
    );
    let s = h.state().session();
    assert_eq!(s.contacts(Foot::Left).len(), 2, "{:?}", s.all_contacts());
    assert_eq!(s.contacts(Foot::Right).len(), 2);
    // The steering finger slid right: a right turn (negative yaw).
    assert!(
        s.facing_at(s.duration_secs()) < -0.3,
        "{}",
        s.facing_at(s.duration_secs())
    );
    assert!(s.touch_log().is_some_and(|l| l.len() >= 70));
    // The phone's take is what Export writes, as `fingerwalk synth` would.
    step_until(&mut h, "the phone take's synthesis", |a| {
        a.synthesis_is_current()
    });
    // The phone pad's window is not modal; the export dialog is.
    common::editor::assert_exports_the_session_on_screen(&mut h, "the phone pad's take");
}

#[test]
fn closing_the_window_stops_the_server_and_the_local_network_fills_the_code() {
    let mut h = harness(None);
    h.step();
    h.get_by_label("File").click();
    h.step();
    h.step();
    h.get_by_label_contains("Phone pad").click();
    h.step();
    h.step();
    let (addr, token) = {
        let server = h.state().rt.phone.server().expect("the phone pad started");
        (server.local_addr(), server.token().to_string())
    };
    let mut phone = PhoneClient::connect(addr, &token, None).expect("connect");
    phone.pump(200);

    // Allowing the local network restarts the server with its address in
    // the code (never contacted here: only what is shown is checked).
    h.get_by_label_contains("Allow the local network").click();
    h.step();
    h.step();
    match h.state().rt.phone.server() {
        Some(server) => {
            let lan = server.lan_addr().expect("a local-network address");
            assert!(server.url().starts_with(&format!("http://{lan}/")));
            assert!(!lan.ip().is_loopback());
            let url = server.url().to_string();
            h.get_by_label(&url);
            h.get_by_label_contains("Every device on this network can reach the page");
        }
        // No default route on this machine: the window says so.
        None => {
            h.get_by_label_contains("no local network address");
        }
    }
    phone.pump(300);
    assert!(
        phone.ended.is_some(),
        "the old server told the page its session ended"
    );

    // Closing the window stops the server.
    h.get_by_label("Close window").click();
    h.step();
    h.step();
    assert!(h.state().rt.phone.server().is_none(), "still serving");
    assert!(!h.state().rt.phone.open);
}
