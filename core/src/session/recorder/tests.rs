//! The recorder without a UI: events in, sessions and stream frames out.

use super::*;

fn config() -> RecorderConfig {
    RecorderConfig {
        fps: 30.0,
        pad_to_ground_scale: 10.0,
        style: None,
        start_yaw_rad: 0.0,
        name: "test".into(),
        origin_secs: 0.0,
        follow_fingers: false,
    }
}

fn rec() -> Recorder {
    Recorder::new(config())
}

/// An event at pad metres (`x`, `y`), `t` seconds into the take.
fn ev(pointer: u64, phase: PointerPhase, x: f32, y: f32, t: f64) -> PadEvent {
    PadEvent {
        pointer,
        phase,
        position: Vec2::new(x, y) / PAD_HEIGHT_M,
        time_secs: t,
    }
}

fn down(pointer: u64, x: f32, y: f32, t: f64) -> PadEvent {
    ev(pointer, PointerPhase::Down { foot: None }, x, y, t)
}

fn mv(pointer: u64, x: f32, y: f32, t: f64) -> PadEvent {
    ev(pointer, PointerPhase::Move, x, y, t)
}

fn up(pointer: u64, x: f32, y: f32, t: f64) -> PadEvent {
    ev(pointer, PointerPhase::Up, x, y, t)
}

#[test]
fn two_fingers_make_alternating_contacts() {
    let mut r = rec();
    r.handle(&down(1, -0.01, 0.02, 0.0));
    r.handle(&mv(1, -0.01, -0.01, 0.3));
    // Frames handed out reflect the fingers at the time of the call.
    let frames = r.advance(0.35);
    assert_eq!(frames.len(), 10);
    assert!(frames.iter().all(|(f, _)| f.contact[0] && !f.contact[1]));
    assert!((frames[0].0.pad[0] - Vec2::new(-0.1, -0.1)).length() < 1e-5);
    r.handle(&down(2, 0.01, 0.03, 0.4));
    r.handle(&up(1, -0.01, -0.02, 0.5));
    let frames = r.advance(0.5);
    assert_eq!(frames.len(), 5);
    assert!(frames.iter().all(|(f, _)| !f.contact[0] && f.contact[1]));
    r.handle(&up(2, 0.01, -0.02, 0.9));
    let s = r.finish(1.0).expect("session");
    assert_eq!(s.contacts(Foot::Left).len(), 1);
    assert_eq!(s.contacts(Foot::Right).len(), 1);
    let l = &s.contacts(Foot::Left)[0];
    assert_eq!((l.start_secs, l.end_secs), (0.0, 0.5));
    // Ground metres: pad metres times the scale.
    assert!((l.samples[0].pad_position - Vec2::new(-0.1, 0.2)).length() < 1e-5);
    assert_eq!(s.touch_log().map(<[_]>::len), Some(5));
    assert!((s.duration_secs() - 1.0).abs() < 1e-6);
}

#[test]
fn the_strip_finger_steers() {
    let mut r = rec();
    // Below the feet area (y < -0.5 normalised, -6 pad cm): the strip.
    let touch = down(7, 0.0, -0.07, 0.0);
    assert!(touch.in_strip());
    assert!(!down(8, 0.0, -0.05, 0.0).in_strip());
    r.handle(&touch);
    r.advance(0.5);
    r.handle(&mv(7, -0.05, -0.07, 0.5));
    assert!(r.yaw_rad() > 0.7, "moving left turns left: {}", r.yaw_rad());
    r.advance(1.0);
    let s = r.finish(1.0).expect("session");
    assert!(s.contacts(Foot::Left).is_empty());
    assert!(s.steering().keys().len() >= 2);
    assert!((s.facing_at(1.0) - 0.75).abs() < 1e-3);
    assert!(s.facing_at(0.2).abs() < 1e-3, "held until the turn");
}

#[test]
fn quick_relanding_does_not_overlap() {
    let mut r = rec();
    r.handle(&down(1, -0.01, 0.0, 0.0));
    r.handle(&up(1, -0.01, 0.0, 0.2));
    r.handle(&down(3, -0.01, 0.0, 0.2));
    r.steer(0.1, f32::NAN);
    let s = r.finish(0.5).expect("session");
    assert_eq!(s.contacts(Foot::Left).len(), 2);
    let c = s.contacts(Foot::Left);
    assert!(c[1].start_secs > c[0].end_secs);
}

#[test]
fn mouse_buttons_pick_the_foot() {
    let mut r = rec();
    // An asked foot wins over the strip and the side.
    r.handle(&ev(
        100,
        PointerPhase::Down {
            foot: Some(Foot::Right),
        },
        -0.02,
        -0.07,
        0.0,
    ));
    assert!(r.feet_down()[1].is_some());
    r.steer(0.1, 0.2);
    let s = r.finish(0.3).expect("session");
    assert_eq!(s.contacts(Foot::Right).len(), 1);
    assert!((s.facing_at(0.3) - 0.2).abs() < 1e-4);
}

#[test]
fn a_cancelled_touch_lifts_where_it_last_was() {
    let mut r = rec();
    r.handle(&down(1, -0.01, 0.02, 0.0));
    r.handle(&mv(1, -0.01, 0.01, 0.2));
    // The cancel's position is not trusted (the system may report any).
    r.handle(&ev(1, PointerPhase::Cancel, 0.5, 0.5, 0.4));
    assert_eq!(r.feet_down(), [None, None]);
    let s = r.finish(1.0).expect("session");
    let c = &s.contacts(Foot::Left)[0];
    assert!((c.end_secs - 0.4).abs() < 1e-6);
    let last = c.samples.last().expect("samples").pad_position;
    assert!((last - Vec2::new(-0.1, 0.1)).length() < 1e-5, "{last}");
    let log = s.touch_log().expect("log");
    assert_eq!(log.last().map(|e| e.phase), Some(TouchPhase::Up));
}

#[test]
fn feet_are_chosen_by_side_and_a_third_finger_is_ignored() {
    let mut r = rec();
    r.handle(&down(1, 0.02, 0.0, 0.0));
    assert!(
        r.feet_down()[1].is_some(),
        "right of the root: the right foot"
    );
    r.handle(&down(2, 0.03, 0.0, 0.05));
    assert!(
        r.feet_down()[0].is_some(),
        "the free foot, whatever the side"
    );
    r.handle(&down(3, 0.0, 0.0, 0.1));
    r.handle(&mv(3, 0.0, 0.04, 0.15));
    r.handle(&up(3, 0.0, 0.04, 0.2));
    // A second touch-down of a pointer that is down changes nothing.
    r.handle(&down(1, -0.04, 0.0, 0.25));
    let s = r.finish(0.5).expect("session");
    assert_eq!(s.contacts(Foot::Left).len(), 1);
    assert_eq!(s.contacts(Foot::Right).len(), 1);
    let right = &s.contacts(Foot::Right)[0];
    assert!((right.samples[0].pad_position - Vec2::new(0.2, 0.0)).length() < 1e-5);
}

#[test]
fn times_count_from_the_origin_and_never_run_backwards() {
    // A remote pad's clock: the take starts at 1000 s.
    let mut remote = Recorder::new(RecorderConfig {
        origin_secs: 1000.0,
        ..config()
    });
    let mut local = rec();
    let events = [
        down(1, -0.01, 0.0, 0.0),
        mv(1, -0.01, 0.01, 0.1),
        down(2, 0.01, 0.0, 0.3),
        up(1, -0.01, 0.01, 0.4),
        up(2, 0.01, 0.0, 0.7),
    ];
    for e in &events {
        local.handle(e);
        remote.handle(&PadEvent {
            time_secs: e.time_secs + 1000.0,
            ..*e
        });
    }
    assert!((remote.elapsed_secs() - 0.7).abs() < 1e-4);
    assert_eq!(local.advance(0.5).len(), remote.advance(1000.5).len());
    let a = local.finish(1.0).expect("local");
    let b = remote.finish(1001.0).expect("remote");
    assert_eq!(a.contacts(Foot::Left).len(), b.contacts(Foot::Left).len());
    for f in Foot::BOTH {
        for (x, y) in a.contacts(f).iter().zip(b.contacts(f)) {
            assert!((x.start_secs - y.start_secs).abs() < 1e-4);
            assert!((x.end_secs - y.end_secs).abs() < 1e-4);
        }
    }
    // An event from the past is clamped to the latest time seen.
    let mut r = rec();
    r.handle(&down(1, 0.01, 0.0, 0.5));
    r.handle(&up(1, 0.01, 0.0, 0.2));
    assert_eq!(r.elapsed_secs(), 0.5);
    assert!(r.feet_down()[1].is_none(), "lifted at once: a tap");
}

#[test]
fn non_finite_input_is_ignored() {
    let mut r = rec();
    r.handle(&ev(
        1,
        PointerPhase::Down { foot: None },
        f32::NAN,
        0.0,
        0.0,
    ));
    assert_eq!(r.feet_down(), [None, None]);
    r.handle(&down(2, -0.01, 0.0, 0.0));
    r.handle(&mv(2, f32::INFINITY, 0.0, 0.1));
    // A lift-off without a position (the mouse left the window) ends at
    // the last one.
    r.handle(&ev(2, PointerPhase::Up, f32::NAN, f32::NAN, 0.3));
    r.handle(&PadEvent {
        time_secs: f64::NAN,
        ..down(3, 0.01, 0.0, 0.0)
    });
    let s = r.finish(0.5).expect("session");
    let c = &s.contacts(Foot::Left)[0];
    assert!(
        (c.samples.last().expect("sample").pad_position - Vec2::new(-0.1, 0.0)).length() < 1e-5
    );
    assert_eq!(
        s.contacts(Foot::Right).len(),
        1,
        "a NaN time is the latest time"
    );
}

#[test]
fn a_finger_down_at_the_end_is_lifted_there() {
    let mut r = rec();
    r.handle(&down(1, -0.01, 0.0, 0.1));
    let s = r.finish(0.6).expect("session");
    let c = &s.contacts(Foot::Left)[0];
    assert!((c.end_secs - 0.6).abs() < 1e-6);
    // An empty take is at least one frame long.
    let s = rec().finish(0.0).expect("empty take");
    assert!(s.duration_secs() >= 1.0 / 30.0 - 1e-6);
}

fn follow() -> Recorder {
    Recorder::new(RecorderConfig {
        follow_fingers: true,
        ..config()
    })
}

#[test]
fn follow_mode_reads_a_still_planted_finger_as_sliding_back() {
    let mut r = follow();
    // The first foot lands low on the pad: a fresh start reads it at the
    // root's height.
    r.handle(&down(1, -0.01, -0.03, 0.0));
    let [left, _] = r.feet_down();
    assert!((left.expect("down") - Vec2::new(-0.1, 0.0)).length() < 1e-5);
    // The second lands 2 cm further up; the first stays put on the pad
    // and no move event comes, yet the origin moves up to their midpoint.
    r.handle(&down(2, 0.01, -0.01, 0.3));
    r.advance(0.6);
    let [left, right] = r.feet_down();
    let (left, right) = (left.expect("down"), right.expect("down"));
    // Most of the way (0.3 s, 1.5 time constants) to the midpoint, 1 cm
    // above the first foot (0.1 m on the ground).
    assert!(left.y < -0.05 && left.y > -0.1, "{left}");
    assert!(right.y > 0.1 && right.y < 0.15, "{right}");
    r.handle(&up(1, -0.01, -0.03, 0.7));
    r.handle(&up(2, 0.01, -0.01, 1.0));
    let s = r.finish(1.0).expect("session");
    let c = &s.contacts(Foot::Left)[0];
    assert!(c.samples.len() > 10, "sampled every frame while it moved");
    let slid = c.samples[0].pad_position.y - c.samples.last().expect("samples").pad_position.y;
    assert!(slid > 0.08, "slid back {slid}");
    // The touch log keeps the raw positions.
    let log = s.touch_log().expect("log");
    assert!(
        log.iter()
            .all(|e| (e.pad_position.y + 0.03).abs() < 1e-6
                || (e.pad_position.y + 0.01).abs() < 1e-6)
    );
}

#[test]
fn follow_mode_starts_afresh_after_a_pause_and_is_off_by_default() {
    assert!(!config().follow_fingers);
    let mut r = follow();
    r.handle(&down(1, -0.01, 0.0, 0.0));
    r.handle(&down(2, 0.01, 0.04, 0.2));
    r.handle(&up(1, -0.01, 0.0, 0.5));
    r.handle(&up(2, 0.01, 0.04, 0.8));
    // The top of the pad reached: both lifted for a while, placed lower.
    r.handle(&down(3, -0.01, -0.04, 1.5));
    let [left, _] = r.feet_down();
    // Read at the root's height, not 6 cm behind: no walking back.
    assert!(left.expect("down").y.abs() < 1e-5, "{left:?}");
    // The plain pad reads positions as they are.
    let mut plain = rec();
    plain.handle(&down(1, -0.01, -0.03, 0.0));
    plain.handle(&down(2, 0.01, -0.01, 0.3));
    plain.advance(0.6);
    let [left, _] = plain.feet_down();
    assert!((left.expect("down") - Vec2::new(-0.1, -0.3)).length() < 1e-5);
}
