//! The pad page in a real browser (issue 16): Debian's headless Chromium,
//! driven over the DevTools protocol by `tools/pad-browser/walk.mjs`
//! (`Input.dispatchTouchEvent` with several touch points, on 127.0.0.1).
//! The scripted walk must arrive as the same down, move and up sequence
//! (ids, order and counts exact, positions within 0.5 % of the pad) and
//! record the golden take; a page reload and a touch cancel leave no foot
//! down. Issue 28: the first-time overlay shows the gesture once (not
//! after a reload); the recording indicator shows the take's length and
//! counts on; a token refused again and again ends the session with
//! "scan the new code"; Stop asks first, then reaches the server, and
//! the server's stop ends the session on the page with its reason.
//! Skips with a logged reason when Chromium, Node or the script's npm
//! package are missing; fails then under `FINGERWALK_REQUIRE_CLIENTS=1`.

use std::process::Command;
use std::time::Duration;

use fingerwalk_core::session::Session;
use fingerwalk_core::session::recorder::{PAD_HEIGHT_M, PointerPhase, STRIP_FRACTION};
use fingerwalk_pad_server::take::{self, PAD_TO_GROUND_SCALE};
use fingerwalk_pad_server::{Feet, PHONE_POINTER_BASE, PadServer, ServerConfig, TakeStatus};
use fingerwalk_tests::clients::{find_program, missing_client, run_client, tail};
use fingerwalk_tests::pad::{
    Tolerance, compare_takes, drain, golden_walk_path, local_events, walk, walk_path,
};
use fingerwalk_tests::workspace_root;

/// 0.5 % of the pad's height, in normalised units (one unit is the feet
/// area, 1 - STRIP_FRACTION of the pad).
fn position_tolerance() -> f32 {
    0.005 / (1.0 - STRIP_FRACTION)
}

#[test]
fn a_real_browser_walks_the_pad() {
    const TEST: &str = "pad_browser";
    let Some(chromium) = find_program("CHROMIUM", "chromium") else {
        return missing_client(TEST, "chromium (Debian package) not found");
    };
    let Some(node) = find_program("NODE", "node") else {
        return missing_client(TEST, "node not found");
    };
    let tool = workspace_root().join("tools/pad-browser");
    if !tool.join("node_modules/playwright-core").is_dir() {
        return missing_client(
            TEST,
            "npm playwright-core not installed in tools/pad-browser",
        );
    }

    let (server, rx) = PadServer::start(ServerConfig::default()).expect("start");
    // A take 65 s long so far: the page shows "REC 1:05" and counts on.
    server.set_take(TakeStatus::Recording { secs: 65.0 });
    let mut cmd = Command::new(node);
    cmd.arg(tool.join("walk.mjs"))
        .arg(server.url())
        .arg(walk_path())
        .env("CHROMIUM", &chromium);
    let client = std::thread::spawn(move || run_client(cmd));
    // The page's Stop (step 5) stops the server, as the command does.
    let until = std::time::Instant::now() + Duration::from_secs(150);
    while !server.take_stop_request() && !client.is_finished() {
        assert!(
            std::time::Instant::now() < until,
            "the page's Stop never arrived"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let feet = server.feet();
    let stats = server.stats();
    server.close("the take is saved as pad walk.fwalk.json");
    let run = client.join().expect("walk.mjs thread");
    assert!(
        run.success,
        "walk.mjs {}:\n{}",
        run.status,
        tail(&run.output)
    );
    let report = run
        .output
        .lines()
        .find(|l| l.starts_with("{\"done\""))
        .unwrap_or_else(|| panic!("no report from walk.mjs:\n{}", tail(&run.output)));
    eprintln!("walk.mjs: {report}");
    let events = drain(&rx, Duration::from_millis(500));
    let shown: serde_json::Value = serde_json::from_str(report).expect("the report is JSON");
    let text = |k: &str| shown[k].as_str().unwrap_or_default().to_string();
    let flag = |k: &str| shown[k].as_bool();

    // The first-time overlay: the gesture, once.
    assert_eq!(flag("help_first"), Some(true), "no first-time overlay");
    let help = text("help_text");
    for needle in [
        "Two fingers",
        "slide the planted finger back",
        "third finger",
        "strip",
    ] {
        assert!(
            help.contains(needle),
            "{needle:?} not in the overlay: {help}"
        );
    }
    assert_eq!(flag("help_after_ok"), Some(false), "Got it hides it");
    assert_eq!(flag("help_after_reload"), Some(false), "first time only");
    // The recording indicator: the take's length, counting on.
    let (rec0, rec1) = (text("rec_start"), text("rec_later"));
    let secs = |t: &str| {
        let (m, s) = t.strip_prefix("REC ")?.split_once(':')?;
        Some(m.parse::<u32>().ok()? * 60 + s.parse::<u32>().ok()?)
    };
    let (s0, s1) = (secs(&rec0), secs(&rec1));
    assert!(s0.is_some_and(|s| (65..125).contains(&s)), "{rec0}");
    assert!(
        s0.zip(s1)
            .and_then(|(a, b)| b.checked_sub(a))
            .is_some_and(|d| (1..=3).contains(&d)),
        "1.5 s later: {rec0} then {rec1}"
    );
    // The token refused again and again: the session is over.
    let refused = text("refused_text");
    assert!(
        refused.contains("Session ended: scan the new code") && refused.contains("no longer valid"),
        "{refused}"
    );
    // Stop asks first; "Keep walking" keeps the take going.
    assert_eq!(flag("confirm_shown"), Some(true));
    assert_eq!(flag("confirm_after_no"), Some(false));
    assert_eq!(text("state_after_no"), "connected");
    // The server stopped on the page's Stop: the page says so, and why.
    let ended = text("ended_text");
    assert!(
        ended.contains("Session ended: scan the new code")
            && ended.contains("The take is saved as pad walk.fwalk.json"),
        "{ended}"
    );

    // 1. The walk: exactly the scripted sequence.
    let steps = walk();
    let expected = local_events(&steps, 0.0);
    assert!(
        events.len() >= expected.len(),
        "{} events, expected at least {}:\n{events:#?}",
        events.len(),
        expected.len()
    );
    let tol = position_tolerance();
    for (i, (g, e)) in events.iter().zip(&expected).enumerate() {
        assert_eq!(
            (g.pointer, g.phase),
            (e.pointer, e.phase),
            "event {i}: {g:?}, expected {e:?}"
        );
        let off = (g.position - e.position).abs().max_element();
        assert!(
            off <= tol,
            "event {i}: {g:?} is {off} from {e:?} (at most {tol})"
        );
    }
    // The take: the golden one, within the browser's timing (its
    // timestamps follow the script's pacing over the DevTools protocol,
    // up to two frames late per dispatch; 100 ms leaves room for a loaded
    // machine) and 0.5 % of the pad in position.
    let walk_events = &events[..expected.len()];
    let t0 = walk_events[0].time_secs;
    let worst_ms = walk_events
        .iter()
        .zip(&expected)
        .map(|(g, e)| ((g.time_secs - t0) - e.time_secs).abs() * 1000.0)
        .fold(0.0, f64::max);
    eprintln!(
        "pad_browser: the browser's timestamps are at most {worst_ms:.1} ms off the script's"
    );
    let phone_take = take::record("pad walk", walk_events)
        .expect("events")
        .expect("take");
    let golden =
        Session::load(&golden_walk_path()).expect("golden take (tests/pad_server writes it)");
    let browser = Tolerance {
        secs: 0.1,
        metres: 0.005 * PAD_HEIGHT_M / (1.0 - STRIP_FRACTION) * PAD_TO_GROUND_SCALE,
        yaw_rad: 0.1,
    };
    let diffs = compare_takes(&phone_take, &golden, browser);
    assert!(diffs.is_empty(), "{diffs:#?}");

    // 2. and 3. A finger then the reload, a finger then a touch cancel:
    // each goes down and is cancelled, and no foot is left down.
    let rest: Vec<(u64, PointerPhase)> = events[expected.len()..]
        .iter()
        .map(|e| (e.pointer - PHONE_POINTER_BASE, e.phase))
        .collect();
    let down = PointerPhase::Down { foot: None };
    assert_eq!(
        rest,
        [
            (10, down),
            (10, PointerPhase::Cancel),
            (11, down),
            (11, PointerPhase::Cancel)
        ],
        "after the walk"
    );
    assert_eq!(feet, Feet::default());
    eprintln!("{}", stats.summary());
}
