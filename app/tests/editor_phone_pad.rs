//! The editor's phone pad (issue 16), driven by egui_kittest: File >
//! Phone pad... starts the server and shows its address; a phone (a
//! WebSocket client) walks the scripted walk while recording, and the take
//! has the walk's contacts and turn, as from local touch, and the export
//! dialog writes its motion as `fingerwalk synth` would.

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
    h.state_mut().rt.queued.push(Command::StopRecording);
    h.step();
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
