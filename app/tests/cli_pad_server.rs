//! `fingerwalk pad-server` (issue 16): the page's address is the first
//! line on stdout, a phone's touches become a take written after
//! `--seconds`, and bad arguments name the problem.

mod common;

use std::io::{BufRead as _, BufReader};
use std::net::SocketAddr;
use std::process::Stdio;

use common::{fw, fw_cmd, s};
use fingerwalk_core::session::{Foot, Session};
use fingerwalk_pad_server::protocol::{TouchPhase, TouchPoint};
use fingerwalk_tests::pad::PhoneClient;
use fingerwalk_tests::scratch_dir;

#[test]
fn pad_server_prints_the_address_first_and_writes_the_take() {
    let dir = scratch_dir("cli_pad_server");
    let out = dir.join("phone.fwalk.json");
    let mut child = fw_cmd(&[
        "pad-server",
        "-o",
        s(&out),
        "--port",
        "0",
        "--seconds",
        "3",
        "--stats",
    ])
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped())
    .spawn()
    .expect("start");
    let mut stdout = BufReader::new(child.stdout.take().expect("stdout"));
    let mut first = String::new();
    stdout.read_line(&mut first).expect("first line");
    let url = first.trim();
    let rest = url.strip_prefix("http://").expect("an http address");
    let (host, token) = rest.split_once("/?t=").expect("the token in the address");
    let addr: SocketAddr = host.parse().expect("host:port");
    assert!(addr.ip().is_loopback(), "{url}");

    let mut phone = PhoneClient::connect(addr, token, None).expect("connect");
    phone.pump(600);
    let p = |id, x, y| TouchPoint { id, x, y };
    phone.send_touch(TouchPhase::Start, &[p(1, -0.15, 0.2)]);
    for i in 1..20 {
        phone.pump(15);
        phone.send_touch(TouchPhase::Move, &[p(1, -0.15, 0.2 - 0.02 * i as f32)]);
    }
    phone.send_touch(TouchPhase::Start, &[p(2, 0.15, 0.2)]);
    phone.pump(30);
    phone.send_touch(TouchPhase::End, &[p(1, -0.15, -0.18)]);
    phone.pump(300);
    // Still down when the time is up: lifted at the end of the take.

    let status = child.wait().expect("wait");
    let mut stats = String::new();
    stdout.read_line(&mut stats).expect("stats line");
    assert!(status.success(), "exit {status}");
    assert!(stats.starts_with("pad-server stats: events 22 "), "{stats}");
    let take = Session::load(&out).expect("the take loads");
    assert_eq!(take.contacts(Foot::Left).len(), 1);
    assert_eq!(take.contacts(Foot::Right).len(), 1);
    let left = &take.contacts(Foot::Left)[0];
    assert!(
        (left.end_secs - left.start_secs - 0.3).abs() < 0.1,
        "{left:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pad_server_refuses_bad_arguments_with_a_message() {
    let dir = scratch_dir("cli_pad_server_bad");
    let bad_name = dir.join("take.txt");
    let o = fw(&["pad-server", "-o", s(&bad_name), "--seconds", "1"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("take.txt") && err.contains(".fwalk.json"),
        "{err}"
    );

    let out = dir.join("t.fwalk.json");
    let o = fw(&["pad-server", "-o", s(&out), "--seconds", "-1"]);
    assert_ne!(o.status.code(), Some(0));

    // Nothing touched the pad: no file, and the message names it.
    let o = fw(&[
        "pad-server",
        "-o",
        s(&out),
        "--port",
        "0",
        "--seconds",
        "0.5",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("t.fwalk.json") && err.contains("no touch"),
        "{err}"
    );
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
