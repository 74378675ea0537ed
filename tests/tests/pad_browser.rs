//! The pad page in a real browser (issue 16): Debian's headless Chromium,
//! driven over the DevTools protocol by `tools/pad-browser/walk.mjs`
//! (`Input.dispatchTouchEvent` with several touch points, on 127.0.0.1).
//! The scripted walk must arrive as the same down, move and up sequence
//! (ids, order and counts exact, positions within 0.5 % of the pad) and
//! record the golden take; a page reload and a touch cancel leave no foot
//! down. Skips with a logged reason when Chromium, Node or the script's
//! npm package are missing; fails then under `FINGERWALK_REQUIRE_CLIENTS=1`.

use std::process::Command;
use std::time::Duration;

use fingerwalk_core::session::Session;
use fingerwalk_core::session::recorder::{PAD_HEIGHT_M, PointerPhase, STRIP_FRACTION};
use fingerwalk_pad_server::take::{self, PAD_TO_GROUND_SCALE};
use fingerwalk_pad_server::{Feet, PHONE_POINTER_BASE, PadServer, ServerConfig};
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
    let mut cmd = Command::new(node);
    cmd.arg(tool.join("walk.mjs"))
        .arg(server.url())
        .arg(walk_path())
        .env("CHROMIUM", &chromium);
    let run = run_client(cmd);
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
    assert_eq!(server.feet(), Feet::default());
    let stats = server.stats();
    eprintln!("{}", stats.summary());
}
