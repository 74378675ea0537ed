//! The session model, its JSON file and the edit commands with undo.

// Helpers outside #[test] functions are test code too: a panic is the
// failure report there.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use fingerwalk_core::Error;
use fingerwalk_core::generator::{self, GeneratorParams};
use fingerwalk_core::session::{
    Contact, ContactEdge, ContactId, Edit, EditRefused, Editor, Foot, FootPositionChange,
    Interpolation, LoopRegion, PadSample, Session, SessionParts, SteeringKey, TakeSettings,
    TouchEvent, TouchPhase,
};
use glam::Vec2;

/// A fresh directory per test (no tempfile crate in the workspace).
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "fingerwalk-session-test-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sample(t: f32, x: f32, y: f32) -> PadSample {
    PadSample {
        time_secs: t,
        pad_position: Vec2::new(x, y),
    }
}

/// A small hand-made take: 4 s, two left contacts, one right, three keys.
fn small_parts() -> SessionParts {
    let mut parts = SessionParts::empty(4.0);
    parts.style = Some("elderly".into());
    parts.pad_to_ground_scale = 12.5;
    parts.metadata.name = "small".into();
    parts.metadata.created_by = "tests".into();
    parts.metadata.notes = "hand made".into();
    parts.metadata.extra.insert("b".into(), "2".into());
    parts.metadata.extra.insert("a".into(), "1".into());
    parts.contacts.left = vec![
        Contact {
            id: ContactId(1),
            start_secs: 0.0,
            end_secs: 1.0,
            samples: vec![sample(0.0, -0.1, 0.3), sample(1.0, -0.1, -0.3)],
        },
        Contact {
            id: ContactId(3),
            start_secs: 2.0,
            end_secs: 3.0,
            samples: vec![
                sample(2.0, -0.1, 0.3),
                sample(2.5, -0.12, 0.0),
                sample(3.0, -0.1, -0.3),
            ],
        },
    ];
    parts.contacts.right = vec![Contact::stationary(
        ContactId(2),
        1.2,
        2.2,
        Vec2::new(0.1, 0.0),
    )];
    parts.steering = vec![
        SteeringKey::new(0.0, 0.0, Interpolation::Linear),
        SteeringKey::new(2.0, 1.0, Interpolation::Smooth),
        SteeringKey::new(4.0, 1.5, Interpolation::Smooth),
    ];
    parts.touch_log = Some(vec![
        TouchEvent {
            time_secs: 0.0,
            finger: 0,
            phase: TouchPhase::Down,
            pad_position: Vec2::new(-0.01, 0.03),
        },
        TouchEvent {
            time_secs: 0.5,
            finger: 0,
            phase: TouchPhase::Move,
            pad_position: Vec2::new(-0.01, 0.0),
        },
        TouchEvent {
            time_secs: 1.0,
            finger: 0,
            phase: TouchPhase::Up,
            pad_position: Vec2::new(-0.01, -0.03),
        },
    ]);
    parts
}

fn small() -> Session {
    Session::from_parts(small_parts()).unwrap()
}

fn load_text(text: &str) -> Result<Session, Error> {
    Session::from_json_str(text, Path::new("take.fwalk.json"))
}

/// The small session's JSON with one edit to its text.
fn small_json_with(from: &str, to: &str) -> String {
    let text = small().to_json_string();
    assert!(text.contains(from), "{from:?} not in the JSON");
    text.replacen(from, to, 1)
}

// ---------------------------------------------------------------- JSON

/// The edit was refused for overlapping contact `other`.
fn overlaps(err: &EditRefused, other: ContactId) -> bool {
    matches!(err, EditRefused::Overlap { other: o, .. } if *o == other)
}

#[test]
fn json_round_trips_exactly_through_a_file() {
    let dir = temp_dir("roundtrip");
    for session in [
        small(),
        generator::generate(&GeneratorParams::walk_with_turn()),
    ] {
        let path = dir.join("take.fwalk.json");
        session.save(&path).unwrap();
        let loaded = Session::load(&path).unwrap();
        assert_eq!(loaded, session);
        // Saving again gives the same bytes (deterministic output).
        let first = std::fs::read(&path).unwrap();
        loaded.save(&path).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), first);
    }
    // No temporary file is left beside the output.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("take.fwalk.json")]);
}

#[test]
fn json_has_the_documented_shape() {
    let text = small().to_json_string();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["format"], "fingerwalk-session");
    assert_eq!(v["version"], 2);
    assert_eq!(v["take"]["loop_region"], serde_json::Value::Null);
    assert_eq!(v["take"]["in_place"], false);
    assert_eq!(v["fps"], 30.0);
    assert_eq!(v["duration_secs"], 4.0);
    assert_eq!(v["style"], "elderly");
    assert_eq!(v["contacts"]["left"][1]["id"], 3);
    assert_eq!(
        v["contacts"]["left"][1]["samples"][1]["pad_position"][1],
        0.0
    );
    assert_eq!(v["steering"][1]["interpolation"], "smooth");
    assert_eq!(v["touch_log"][2]["phase"], "up");
    // Metadata keys in sorted order, whatever the insertion order was.
    let a = text.find("\"a\": \"1\"").unwrap();
    let b = text.find("\"b\": \"2\"").unwrap();
    assert!(a < b);
    assert!(text.starts_with("{\n  \"format\": \"fingerwalk-session\",\n  \"version\": 2,"));
    assert!(text.ends_with("}\n"));
}

#[test]
fn unknown_version_is_a_clear_error() {
    let text = small_json_with("\"version\": 2", "\"version\": 3");
    let err = load_text(&text).unwrap_err();
    assert!(
        matches!(
            err,
            Error::SessionVersion {
                found: 3,
                supported: 2,
                ..
            }
        ),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(msg.contains("take.fwalk.json"), "{msg}");
    assert!(msg.contains("unsupported session version 3"), "{msg}");
    assert!(msg.contains("reads versions 1 to 2"), "{msg}");
}

/// The small session as a version 1 file wrote it (no `take`).
fn small_v1_json() -> String {
    let text = small().to_json_string();
    let v2 = "\"version\": 2,";
    assert!(text.contains(v2));
    let start = text.find("  \"take\": {").expect("a take section");
    let end = start + text[start..].find("\n  },\n").expect("its end") + "\n  },\n".len();
    format!("{}{}", &text[..start], &text[end..]).replacen(v2, "\"version\": 1,", 1)
}

#[test]
fn a_version_1_file_is_read_with_the_default_take_settings() {
    let text = small_v1_json();
    assert!(!text.contains("\"take\""), "{text}");
    let old = load_text(&text).unwrap();
    assert_eq!(old, small());
    assert_eq!(old.take_settings(), &TakeSettings::default());
    // Saved again, it is a version 2 file.
    assert!(old.to_json_string().contains("\"version\": 2,"));
    // A version 1 file has no take settings: one with them is refused.
    let with = small_json_with("\"version\": 2", "\"version\": 1");
    let err = load_text(&with).unwrap_err();
    assert!(err.to_string().contains("take"), "{err}");
}

#[test]
fn the_take_settings_round_trip_and_are_checked() {
    let region = LoopRegion {
        start_frame: 3,
        end_frame: 60,
        foot: Foot::Left,
        strides: 2,
    };
    let mut parts = small_parts();
    parts.take = TakeSettings {
        loop_region: Some(region),
        in_place: true,
    };
    let s = Session::from_parts(parts.clone()).unwrap();
    let back = load_text(&s.to_json_string()).unwrap();
    assert_eq!(back.take_settings().loop_region, Some(region));
    assert!(back.take_settings().in_place);
    // A region past the take's last frame (4 s at 30 fps: frames 0..=120).
    parts.take.loop_region = Some(LoopRegion {
        end_frame: 121,
        ..region
    });
    let e = Session::from_parts(parts).unwrap_err();
    assert_eq!(e.field, "take.loop_region");
    // The settings are an undo step of their own that does not change what
    // synthesis reads.
    let mut editor = Editor::new(small());
    let content = editor.content_revision();
    editor
        .apply(Edit::SetTakeSettings {
            settings: *s.take_settings(),
        })
        .unwrap();
    assert_eq!(editor.session().take_settings(), s.take_settings());
    assert_eq!(editor.content_revision(), content);
    assert_eq!(editor.undo_label(), Some("change the loop settings"));
    assert!(editor.undo());
    assert_eq!(editor.session(), &small());
    assert_eq!(editor.content_revision(), content);
    assert_eq!(editor.redo_label(), Some("change the loop settings"));
    let bad = Edit::SetTakeSettings {
        settings: TakeSettings {
            loop_region: Some(LoopRegion {
                start_frame: 10,
                end_frame: 10,
                ..region
            }),
            in_place: false,
        },
    };
    assert!(matches!(
        editor.apply(bad),
        Err(EditRefused::BadLoopRegion { .. })
    ));
    // A content edit moves both revisions and names its undo step.
    editor
        .apply(Edit::SetStyle {
            style: Some("normal".into()),
        })
        .unwrap();
    assert_eq!(editor.content_revision(), content + 1);
    assert_eq!(editor.undo_label(), Some("change the style"));
    editor.set_last_label("restyle");
    assert_eq!(editor.undo_label(), Some("restyle"));
}

#[test]
fn a_newer_version_is_reported_as_such_even_with_new_fields() {
    // A version-2 file may have fields version 1 does not know: the version
    // must be what the user is told about, not the unknown field.
    let text = small_json_with("\"version\": 2", "\"version\": 7, \"gait_labels\": []");
    let err = load_text(&text).unwrap_err();
    assert!(
        matches!(err, Error::SessionVersion { found: 7, .. }),
        "{err}"
    );
}

#[test]
fn wrong_or_missing_format_is_an_error() {
    let text = small_json_with("\"fingerwalk-session\"", "\"blender-scene\"");
    let err = load_text(&text).unwrap_err();
    assert!(matches!(err, Error::SessionFormat { .. }), "{err:?}");
    assert!(err.to_string().contains("\"blender-scene\""), "{err}");

    let err = load_text("{\"version\": 1}").unwrap_err();
    assert!(err.to_string().contains("no \"format\" field"), "{err}");

    let err = load_text("{\"format\": \"fingerwalk-session\"}").unwrap_err();
    assert!(err.to_string().contains("no \"version\""), "{err}");

    let err = load_text("{\"format\": \"fingerwalk-session\", \"version\": \"1\"}").unwrap_err();
    assert!(err.to_string().contains("whole number"), "{err}");
}

#[test]
fn syntax_errors_name_the_file_and_line() {
    let text = small_json_with("\"fps\": 30.0,", "\"fps\": 30.0,,");
    match load_text(&text).unwrap_err() {
        Error::Parse {
            path,
            line,
            message,
        } => {
            assert_eq!(path, Path::new("take.fwalk.json"));
            assert_eq!(line, 4);
            assert!(!message.contains(" at line "), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn missing_field_names_the_field_and_line() {
    let text = small_json_with("\"end_secs\": 1.0,", "");
    let err = load_text(&text).unwrap_err();
    let Error::Parse { line, message, .. } = &err else {
        panic!("{err:?}")
    };
    assert!(message.contains("missing field `end_secs`"), "{message}");
    assert!(*line > 10, "line {line}");
    assert!(err.to_string().starts_with("take.fwalk.json:"), "{err}");
}

#[test]
fn bad_field_types_and_unknown_fields_are_errors() {
    for (from, to, expect) in [
        ("\"fps\": 30.0", "\"fps\": \"thirty\"", "invalid type"),
        (
            "\"phase\": \"up\"",
            "\"phase\": \"lift\"",
            "unknown variant `lift`",
        ),
        (
            "\"interpolation\": \"linear\"",
            "\"interpolation\": \"cubic\"",
            "unknown variant",
        ),
        ("\"id\": 3", "\"id\": -3", "invalid value"),
        (
            "\"fps\": 30.0",
            "\"fps\": 30.0, \"fsp\": 30.0",
            "unknown field `fsp`",
        ),
        (
            "\"pad_position\": [",
            "\"pad_position\": [1.0, ",
            "trailing",
        ),
    ] {
        let err = load_text(&small_json_with(from, to)).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, Error::Parse { .. }), "{to}: {err:?}");
        assert!(msg.contains(expect), "{to}: {msg}");
    }
}

#[test]
fn numbers_out_of_range_are_errors_naming_the_field() {
    // serde_json refuses NaN literals; a number too large for f32 parses as
    // infinity, which validation must catch.
    let err = load_text(&small_json_with(
        "\"duration_secs\": 4.0",
        "\"duration_secs\": 1e39",
    ))
    .unwrap_err();
    match &err {
        Error::SessionInvalid { field, message, .. } => {
            assert_eq!(field, "duration_secs");
            assert!(message.contains("not a finite number"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        err.to_string()
            .contains("take.fwalk.json: field `duration_secs`"),
        "{err}"
    );

    let err = load_text(&small_json_with("\"fps\": 30.0", "\"fps\": 0.0")).unwrap_err();
    assert!(
        matches!(&err, Error::SessionInvalid { field, .. } if field == "fps"),
        "{err}"
    );

    let err = load_text(&small_json_with("\"fps\": 30.0", "NaN")).unwrap_err();
    assert!(matches!(err, Error::Parse { .. }), "{err}");

    // A pad position far beyond any foot.
    let err = load_text(&small_json_with("-0.12", "-1e6")).unwrap_err();
    match &err {
        Error::SessionInvalid { field, message, .. } => {
            assert_eq!(field, "contacts.left[1]");
            assert!(message.contains("samples.pad_position"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn invariants_are_checked_on_load() {
    let cases = [
        // Left contact 3 starts before contact 1 ends.
        (
            ("\"start_secs\": 2.0", "\"start_secs\": 0.5"),
            "contacts.left[1]",
            "overlap",
        ),
        // Touching ends count as overlap: the foot never lifted.
        (
            ("\"start_secs\": 2.0", "\"start_secs\": 1.0"),
            "contacts.left[1]",
            "overlap",
        ),
        // Past the end of the take.
        (
            ("\"end_secs\": 3.0", "\"end_secs\": 4.5"),
            "contacts.left[1]",
            "outside [0, 4]",
        ),
        // End before start.
        (
            ("\"end_secs\": 2.2", "\"end_secs\": 1.1"),
            "contacts.right[0]",
            "empty",
        ),
        // A sample outside its contact.
        (
            ("\"time_secs\": 2.5", "\"time_secs\": 3.5"),
            "contacts.left[1]",
            "outside the contact",
        ),
        // Duplicate id across feet.
        (
            ("\"id\": 2", "\"id\": 1"),
            "contacts.right[0].id",
            "used twice",
        ),
        // Keys out of order.
        (
            ("\"time_secs\": 4.0", "\"time_secs\": 1.0"),
            "steering[2].time_secs",
            "distinct times",
        ),
        // Touch event outside the take.
        (
            (
                "\"time_secs\": 0.5,\n      \"finger\"",
                "\"time_secs\": -0.5,\n      \"finger\"",
            ),
            "touch_log[1]",
            "outside",
        ),
        // Bad style label.
        (("\"elderly\"", "\"Elderly Man\""), "style", "not a label"),
    ];
    for ((from, to), want_field, want_msg) in cases {
        let err = load_text(&small_json_with(from, to)).unwrap_err();
        match &err {
            Error::SessionInvalid { field, message, .. } => {
                assert_eq!(field, want_field, "{to}: {err}");
                assert!(message.contains(want_msg), "{to}: {message}");
            }
            other => panic!("{to}: {other:?}"),
        }
    }
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let err = Session::load(Path::new("/nonexistent/dir/x.fwalk.json")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(
        err.to_string().contains("/nonexistent/dir/x.fwalk.json"),
        "{err}"
    );
}

#[test]
fn from_parts_validates() {
    let mut parts = small_parts();
    parts.contacts.right[0].samples.clear();
    let err = Session::from_parts(parts).unwrap_err();
    assert_eq!(err.field, "contacts.right[0]");
    assert!(err.message.contains("no pad position samples"), "{err}");

    let mut parts = small_parts();
    parts.contacts.left.swap(0, 1);
    let err = Session::from_parts(parts).unwrap_err();
    assert!(err.message.contains("time order"), "{err}");

    assert!(Session::new(30.0, -1.0).is_err());
    assert!(Session::new(f32::NAN, 1.0).is_err());
    assert!(Session::new(30.0, 1.0).unwrap().validate().is_ok());
}

// ---------------------------------------------------------------- queries

#[test]
fn frames_and_contact_queries() {
    let s = small();
    // 4 s at 30 fps: frames 0..=120.
    assert_eq!(s.frame_count(), 121);
    assert_eq!(s.time_of_frame(60), 2.0);
    assert_eq!(s.frame_at(1.99), 60);
    assert_eq!(s.frame_at(100.0), 120);

    // Interpolated between samples, held at the ends.
    assert_eq!(s.contact_at(Foot::Left, 0.5), Some(Vec2::new(-0.1, 0.0)));
    let p = s.contact_at(Foot::Left, 2.25).unwrap();
    assert!(p.abs_diff_eq(Vec2::new(-0.11, 0.15), 1e-6), "{p}");
    assert_eq!(s.contact_at(Foot::Left, 1.5), None);
    assert_eq!(s.contact_at(Foot::Right, 2.2), Some(Vec2::new(0.1, 0.0)));
    assert_eq!(s.contact_at(Foot::Right, 2.21), None);
    assert_eq!(s.contact_at(Foot::Right, 1.0), None);

    // Frame 30 is t = 1.0, the left contact's inclusive end; frame 31 is not.
    assert!(s.is_contact(Foot::Left, 30));
    assert!(!s.is_contact(Foot::Left, 31));
    assert!(!s.is_contact(Foot::Right, 35));
    assert!(s.is_contact(Foot::Right, 36)); // 1.2 s
    assert!(s.is_contact(Foot::Right, 66)); // 2.2 s
    assert!(!s.is_contact(Foot::Right, 67));

    // frame_range agrees with is_contact on every frame.
    for foot in Foot::BOTH {
        for c in s.contacts(foot) {
            let range = c.frame_range(s.fps()).unwrap();
            for f in 0..s.frame_count() {
                let inside = range.contains(&f);
                if inside {
                    assert!(s.is_contact(foot, f), "{foot} frame {f}");
                }
                assert_eq!(c.contains(s.time_of_frame(f)), inside, "{foot} frame {f}");
            }
        }
    }
    assert_eq!(
        s.contact(ContactId(3)).map(|(f, c)| (f, c.start_secs)),
        Some((Foot::Left, 2.0))
    );
    assert_eq!(s.next_contact_id(), ContactId(4));
}

#[test]
fn steering_curve_evaluation() {
    let s = small();
    assert_eq!(s.facing_at(-1.0), 0.0);
    assert_eq!(s.facing_at(1.0), 0.5); // linear segment
    assert_eq!(s.facing_at(2.0), 1.0);
    assert_eq!(s.facing_at(9.0), 1.5);
    // The smooth segment passes between its keys and never overshoots.
    let mut prev = s.facing_at(2.0);
    for i in 1..=100 {
        let y = s.facing_at(2.0 + 2.0 * i as f32 / 100.0);
        assert!(y >= prev - 1e-6 && y <= 1.5 + 1e-6, "{y}");
        prev = y;
    }
    assert!((s.facing_at(3.0) - 1.25).abs() < 0.1);
    // An empty curve faces 0.
    assert_eq!(Session::new(30.0, 1.0).unwrap().facing_at(0.5), 0.0);
}

#[test]
fn smooth_curve_does_not_overshoot_a_stop() {
    // Turn 90° then hold: a Catmull-Rom spline would swing past 90°.
    let mut parts = SessionParts::empty(4.0);
    let q = std::f32::consts::FRAC_PI_2;
    parts.steering = vec![
        SteeringKey::new(0.0, 0.0, Interpolation::Smooth),
        SteeringKey::new(1.0, q, Interpolation::Smooth),
        SteeringKey::new(2.0, q, Interpolation::Smooth),
        SteeringKey::new(3.0, 0.0, Interpolation::Smooth),
    ];
    let s = Session::from_parts(parts).unwrap();
    for i in 0..=400 {
        let y = s.facing_at(i as f32 / 100.0);
        assert!(
            (-1e-6..=q + 1e-6).contains(&y),
            "t={} y={y}",
            i as f32 / 100.0
        );
    }
    assert!((s.facing_at(1.5) - q).abs() < 1e-6); // held flat between equal keys
}

// ---------------------------------------------------------------- edits

/// Applies `edit`, checks validity, then checks that undo restores the
/// exact previous session and redo the exact edited one.
fn apply_undo_redo(editor: &mut Editor, edit: Edit) -> Session {
    let before = editor.session().clone();
    let before_json = before.to_json_string();
    editor
        .apply(edit.clone())
        .unwrap_or_else(|e| panic!("{edit:?}: {e}"));
    let after = editor.session().clone();
    assert_ne!(after, before, "{edit:?} changed nothing");
    after.validate().unwrap();
    assert!(editor.can_undo());
    assert!(editor.undo());
    assert_eq!(editor.session(), &before, "undo of {edit:?}");
    assert_eq!(editor.session().to_json_string(), before_json);
    assert!(editor.can_redo());
    assert!(editor.redo());
    assert_eq!(editor.session(), &after, "redo of {edit:?}");
    after
}

/// A refused edit leaves the session and the history untouched.
fn refused(editor: &mut Editor, edit: Edit) -> EditRefused {
    let before = editor.session().clone();
    let could_undo = editor.can_undo();
    let revision = editor.revision();
    let err = editor.apply(edit.clone()).unwrap_err();
    assert_eq!(
        editor.session(),
        &before,
        "{edit:?} was refused but changed the session"
    );
    assert_eq!(editor.can_undo(), could_undo);
    assert_eq!(editor.revision(), revision);
    editor.session().validate().unwrap();
    err
}

#[test]
fn add_contact() {
    let mut ed = Editor::new(small());
    let id = ed.session().next_contact_id();
    let c = Contact::stationary(id, 3.2, 3.9, Vec2::new(-0.1, 0.1));
    let after = apply_undo_redo(
        &mut ed,
        Edit::AddContact {
            foot: Foot::Left,
            contact: c.clone(),
        },
    );
    assert_eq!(after.contacts(Foot::Left).len(), 3);
    assert_eq!(after.contacts(Foot::Left)[2], c);

    // Inserted in time order, not at the end.
    let id2 = ed.session().next_contact_id();
    ed.apply(Edit::AddContact {
        foot: Foot::Left,
        contact: Contact::stationary(id2, 1.2, 1.8, Vec2::ZERO),
    })
    .unwrap();
    let starts: Vec<f32> = ed
        .session()
        .contacts(Foot::Left)
        .iter()
        .map(|c| c.start_secs)
        .collect();
    assert_eq!(starts, [0.0, 1.2, 2.0, 3.2]);

    // Refusals: overlap, out of the take, empty, duplicate id, no samples.
    let next = ed.session().next_contact_id();
    let err = refused(
        &mut ed,
        Edit::AddContact {
            foot: Foot::Left,
            contact: Contact::stationary(next, 2.9, 3.1, Vec2::ZERO),
        },
    );
    assert!(
        matches!(
            err,
            EditRefused::Overlap {
                foot: Foot::Left,
                other: ContactId(3),
                ..
            }
        ),
        "{err}"
    );
    // The same interval on the other foot is fine: that is double support.
    let err = refused(
        &mut ed,
        Edit::AddContact {
            foot: Foot::Right,
            contact: Contact::stationary(next, 3.0, 4.1, Vec2::ZERO),
        },
    );
    assert!(
        matches!(
            err,
            EditRefused::OutOfRange {
                field: "end_secs",
                ..
            }
        ),
        "{err}"
    );
    let err = refused(
        &mut ed,
        Edit::AddContact {
            foot: Foot::Right,
            contact: Contact::stationary(next, 3.0, 3.0, Vec2::ZERO),
        },
    );
    assert!(matches!(err, EditRefused::EmptyInterval { .. }), "{err}");
    let err = refused(
        &mut ed,
        Edit::AddContact {
            foot: Foot::Right,
            contact: Contact::stationary(ContactId(1), 3.0, 3.5, Vec2::ZERO),
        },
    );
    assert_eq!(err, EditRefused::DuplicateId(ContactId(1)));
    let mut bare = Contact::stationary(next, 3.0, 3.5, Vec2::ZERO);
    bare.samples.clear();
    let err = refused(
        &mut ed,
        Edit::AddContact {
            foot: Foot::Right,
            contact: bare,
        },
    );
    assert!(matches!(err, EditRefused::NoSamples { .. }), "{err}");
    ed.apply(Edit::AddContact {
        foot: Foot::Right,
        contact: Contact::stationary(next, 2.9, 3.5, Vec2::ZERO),
    })
    .unwrap();
}

#[test]
fn delete_contact() {
    let mut ed = Editor::new(small());
    let after = apply_undo_redo(&mut ed, Edit::DeleteContact { id: ContactId(1) });
    assert!(after.contact(ContactId(1)).is_none());
    assert_eq!(after.contacts(Foot::Left).len(), 1);
    let err = refused(&mut ed, Edit::DeleteContact { id: ContactId(1) });
    assert_eq!(err, EditRefused::UnknownContact(ContactId(1)));
}

#[test]
fn move_contact() {
    let mut ed = Editor::new(small());
    let after = apply_undo_redo(
        &mut ed,
        Edit::MoveContact {
            id: ContactId(3),
            delta_secs: 0.5,
        },
    );
    let (_, c) = after.contact(ContactId(3)).unwrap();
    assert_eq!((c.start_secs, c.end_secs), (2.5, 3.5));
    assert_eq!(c.samples[1].time_secs, 3.0);
    assert_eq!(c.samples[1].pad_position, Vec2::new(-0.12, 0.0));

    // Onto the left contact before it (which ends at 1.0).
    let err = refused(
        &mut ed,
        Edit::MoveContact {
            id: ContactId(3),
            delta_secs: -1.6,
        },
    );
    assert!(overlaps(&err, ContactId(1)), "{err}");
    // Past the end of the take.
    let err = refused(
        &mut ed,
        Edit::MoveContact {
            id: ContactId(3),
            delta_secs: 0.6,
        },
    );
    assert!(
        matches!(
            err,
            EditRefused::OutOfRange {
                field: "end_secs",
                ..
            }
        ),
        "{err}"
    );
    // Before the start.
    let err = refused(
        &mut ed,
        Edit::MoveContact {
            id: ContactId(1),
            delta_secs: -0.1,
        },
    );
    assert!(
        matches!(
            err,
            EditRefused::OutOfRange {
                field: "start_secs",
                ..
            }
        ),
        "{err}"
    );
    let err = refused(
        &mut ed,
        Edit::MoveContact {
            id: ContactId(1),
            delta_secs: f32::NAN,
        },
    );
    assert!(matches!(err, EditRefused::NotFinite { .. }), "{err}");
    let err = refused(
        &mut ed,
        Edit::MoveContact {
            id: ContactId(99),
            delta_secs: 0.1,
        },
    );
    assert_eq!(err, EditRefused::UnknownContact(ContactId(99)));
}

#[test]
fn resize_contact() {
    let mut ed = Editor::new(small());
    // Shrink the end: samples past it go, one is interpolated at the new end.
    let after = apply_undo_redo(
        &mut ed,
        Edit::ResizeContact {
            id: ContactId(3),
            edge: ContactEdge::End,
            time_secs: 2.75,
        },
    );
    let (_, c) = after.contact(ContactId(3)).unwrap();
    assert_eq!(c.end_secs, 2.75);
    assert_eq!(c.samples.len(), 3);
    assert_eq!(c.samples[2].time_secs, 2.75);
    assert!(
        c.samples[2]
            .pad_position
            .abs_diff_eq(Vec2::new(-0.11, -0.15), 1e-6)
    );

    // Lengthen the start: samples kept, the first position is held.
    let after = apply_undo_redo(
        &mut ed,
        Edit::ResizeContact {
            id: ContactId(3),
            edge: ContactEdge::Start,
            time_secs: 1.5,
        },
    );
    let (_, c) = after.contact(ContactId(3)).unwrap();
    assert_eq!(c.start_secs, 1.5);
    assert_eq!(c.samples[0].time_secs, 2.0);
    assert_eq!(
        after.contact_at(Foot::Left, 1.6),
        Some(Vec2::new(-0.1, 0.3))
    );

    // Shrinking the start past every sample still leaves one sample.
    let after = apply_undo_redo(
        &mut ed,
        Edit::ResizeContact {
            id: ContactId(1),
            edge: ContactEdge::Start,
            time_secs: 0.5,
        },
    );
    let (_, c) = after.contact(ContactId(1)).unwrap();
    assert_eq!(c.samples.first().unwrap().time_secs, 0.5);
    assert_eq!(
        c.samples.first().unwrap().pad_position,
        Vec2::new(-0.1, 0.0)
    );

    // Refusals: into the neighbour, start past end, out of the take.
    let err = refused(
        &mut ed,
        Edit::ResizeContact {
            id: ContactId(3),
            edge: ContactEdge::Start,
            time_secs: 1.0,
        },
    );
    assert!(overlaps(&err, ContactId(1)), "{err}");
    let err = refused(
        &mut ed,
        Edit::ResizeContact {
            id: ContactId(3),
            edge: ContactEdge::Start,
            time_secs: 2.75,
        },
    );
    assert!(matches!(err, EditRefused::EmptyInterval { .. }), "{err}");
    let err = refused(
        &mut ed,
        Edit::ResizeContact {
            id: ContactId(3),
            edge: ContactEdge::End,
            time_secs: 4.01,
        },
    );
    assert!(
        matches!(
            err,
            EditRefused::OutOfRange {
                field: "time_secs",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn move_foot_position() {
    let mut ed = Editor::new(small());
    let delta = Vec2::new(0.05, -0.25);
    let after = apply_undo_redo(
        &mut ed,
        Edit::MoveFootPosition {
            id: ContactId(3),
            change: FootPositionChange::Offset { delta_m: delta },
        },
    );
    let before = small();
    let (_, old) = before.contact(ContactId(3)).unwrap();
    let (_, new) = after.contact(ContactId(3)).unwrap();
    for (a, b) in old.samples.iter().zip(&new.samples) {
        assert_eq!(b.pad_position, a.pad_position + delta);
        assert_eq!(b.time_secs, a.time_secs);
    }

    let after = apply_undo_redo(
        &mut ed,
        Edit::MoveFootPosition {
            id: ContactId(2),
            change: FootPositionChange::SetSample {
                index: 1,
                pad_position: Vec2::new(0.2, -0.4),
            },
        },
    );
    assert_eq!(
        after.contact_at(Foot::Right, 2.2),
        Some(Vec2::new(0.2, -0.4))
    );
    assert_eq!(
        after.contact_at(Foot::Right, 1.2),
        Some(Vec2::new(0.1, 0.0))
    );

    let err = refused(
        &mut ed,
        Edit::MoveFootPosition {
            id: ContactId(2),
            change: FootPositionChange::SetSample {
                index: 2,
                pad_position: Vec2::ZERO,
            },
        },
    );
    assert!(
        matches!(
            err,
            EditRefused::UnknownSample {
                index: 2,
                len: 2,
                ..
            }
        ),
        "{err}"
    );
    let err = refused(
        &mut ed,
        Edit::MoveFootPosition {
            id: ContactId(2),
            change: FootPositionChange::Offset {
                delta_m: Vec2::new(f32::INFINITY, 0.0),
            },
        },
    );
    assert!(matches!(err, EditRefused::NotFinite { .. }), "{err}");
    let err = refused(
        &mut ed,
        Edit::MoveFootPosition {
            id: ContactId(2),
            change: FootPositionChange::Offset {
                delta_m: Vec2::new(0.0, 500.0),
            },
        },
    );
    assert!(matches!(err, EditRefused::OutOfRange { .. }), "{err}");
}

#[test]
fn steering_key_edits() {
    let mut ed = Editor::new(small());
    let after = apply_undo_redo(
        &mut ed,
        Edit::AddSteeringKey {
            key: SteeringKey::new(3.0, 2.0, Interpolation::Linear),
        },
    );
    let times: Vec<f32> = after
        .steering()
        .keys()
        .iter()
        .map(|k| k.time_secs)
        .collect();
    assert_eq!(times, [0.0, 2.0, 3.0, 4.0]);
    assert_eq!(after.facing_at(3.0), 2.0);

    let err = refused(
        &mut ed,
        Edit::AddSteeringKey {
            key: SteeringKey::new(2.0, 0.0, Interpolation::Linear),
        },
    );
    assert_eq!(err, EditRefused::KeyTimeTaken { time_secs: 2.0 });
    let err = refused(
        &mut ed,
        Edit::AddSteeringKey {
            key: SteeringKey::new(4.5, 0.0, Interpolation::Linear),
        },
    );
    assert!(
        matches!(
            err,
            EditRefused::OutOfRange {
                field: "time_secs",
                ..
            }
        ),
        "{err}"
    );
    let err = refused(
        &mut ed,
        Edit::AddSteeringKey {
            key: SteeringKey::new(1.0, f32::NAN, Interpolation::Linear),
        },
    );
    assert!(
        matches!(
            err,
            EditRefused::NotFinite {
                field: "yaw_rad",
                ..
            }
        ),
        "{err}"
    );

    let after = apply_undo_redo(
        &mut ed,
        Edit::MoveSteeringKey {
            index: 2,
            time_secs: 2.5,
            yaw_rad: -1.0,
        },
    );
    assert_eq!(after.steering().keys()[2].time_secs, 2.5);
    assert_eq!(after.steering().keys()[2].yaw_rad, -1.0);
    assert_eq!(
        after.steering().keys()[2].interpolation,
        Interpolation::Linear
    );
    // Moves may not cross or land on a neighbour.
    for t in [2.0, 1.0, 4.0, 4.5] {
        let err = refused(
            &mut ed,
            Edit::MoveSteeringKey {
                index: 2,
                time_secs: t,
                yaw_rad: 0.0,
            },
        );
        if t > 4.0 {
            assert!(matches!(err, EditRefused::OutOfRange { .. }), "{err}");
        } else {
            assert_eq!(
                err,
                EditRefused::KeyOrder {
                    index: 2,
                    time_secs: t
                }
            );
        }
    }
}

#[test]
fn steering_key_move_just_inside_is_accepted() {
    let mut ed = Editor::new(small());
    ed.apply(Edit::MoveSteeringKey {
        index: 1,
        time_secs: 3.9999,
        yaw_rad: 0.0,
    })
    .unwrap();
    ed.apply(Edit::MoveSteeringKey {
        index: 0,
        time_secs: 0.5,
        yaw_rad: 0.0,
    })
    .unwrap();
    let err = ed
        .apply(Edit::MoveSteeringKey {
            index: 3,
            time_secs: 1.0,
            yaw_rad: 0.0,
        })
        .unwrap_err();
    assert_eq!(err, EditRefused::UnknownKey { index: 3, len: 3 });
}

#[test]
fn delete_key_interpolation_and_style() {
    let mut ed = Editor::new(small());
    let after = apply_undo_redo(&mut ed, Edit::DeleteSteeringKey { index: 1 });
    assert_eq!(after.steering().keys().len(), 2);
    assert_eq!(after.facing_at(2.0), 0.75);
    let err = refused(&mut ed, Edit::DeleteSteeringKey { index: 2 });
    assert!(matches!(err, EditRefused::UnknownKey { .. }), "{err}");

    let after = apply_undo_redo(
        &mut ed,
        Edit::SetKeyInterpolation {
            index: 0,
            interpolation: Interpolation::Smooth,
        },
    );
    assert_eq!(
        after.steering().keys()[0].interpolation,
        Interpolation::Smooth
    );

    let after = apply_undo_redo(
        &mut ed,
        Edit::SetStyle {
            style: Some("exhausted".into()),
        },
    );
    assert_eq!(after.style(), Some("exhausted"));
    let after = apply_undo_redo(&mut ed, Edit::SetStyle { style: None });
    assert_eq!(after.style(), None);
    let err = refused(
        &mut ed,
        Edit::SetStyle {
            style: Some(String::new()),
        },
    );
    assert!(matches!(err, EditRefused::BadStyle(_)), "{err}");
    let err = refused(
        &mut ed,
        Edit::SetStyle {
            style: Some("Tired Man".into()),
        },
    );
    assert!(matches!(err, EditRefused::BadStyle(_)), "{err}");
}

#[test]
fn a_drag_is_one_undo_step() {
    let original = small();
    let mut ed = Editor::new(original.clone());
    ed.begin_group();
    for _ in 0..10 {
        ed.apply(Edit::MoveContact {
            id: ContactId(3),
            delta_secs: 0.05,
        })
        .unwrap();
    }
    // A refused move in the middle of the drag changes nothing.
    assert!(
        ed.apply(Edit::MoveContact {
            id: ContactId(3),
            delta_secs: 5.0
        })
        .is_err()
    );
    ed.apply(Edit::MoveFootPosition {
        id: ContactId(3),
        change: FootPositionChange::Offset {
            delta_m: Vec2::new(0.0, 0.1),
        },
    })
    .unwrap();
    assert!(ed.can_undo());
    ed.end_group();
    let dragged = ed.session().clone();
    let (_, c) = dragged.contact(ContactId(3)).unwrap();
    assert!((c.start_secs - 2.5).abs() < 1e-5, "{}", c.start_secs);

    assert!(ed.undo());
    assert_eq!(ed.session(), &original);
    assert!(!ed.can_undo());
    assert!(ed.redo());
    assert_eq!(ed.session(), &dragged);
    assert!(!ed.can_redo());
}

#[test]
fn nested_groups_and_groups_that_cancel_out() {
    let original = small();
    let mut ed = Editor::new(original.clone());
    ed.begin_group();
    ed.begin_group();
    ed.apply(Edit::SetStyle {
        style: Some("active".into()),
    })
    .unwrap();
    ed.end_group();
    assert!(ed.in_group());
    ed.apply(Edit::AddSteeringKey {
        key: SteeringKey::new(1.0, 0.2, Interpolation::Linear),
    })
    .unwrap();
    ed.end_group();
    assert!(!ed.in_group());
    assert!(ed.undo());
    assert_eq!(ed.session(), &original);
    assert!(!ed.undo(), "both edits were one step");

    // A drag that returns to where it started leaves no undo step.
    let mut ed = Editor::new(original.clone());
    ed.begin_group();
    ed.apply(Edit::MoveContact {
        id: ContactId(1),
        delta_secs: 0.25,
    })
    .unwrap();
    ed.apply(Edit::MoveContact {
        id: ContactId(1),
        delta_secs: -0.25,
    })
    .unwrap();
    ed.end_group();
    assert_eq!(ed.session(), &original);
    assert!(!ed.can_undo());

    // Add then delete in one group is nothing.
    ed.begin_group();
    let id = ed.session().next_contact_id();
    ed.apply(Edit::AddContact {
        foot: Foot::Right,
        contact: Contact::stationary(id, 3.0, 3.5, Vec2::ZERO),
    })
    .unwrap();
    ed.apply(Edit::DeleteContact { id }).unwrap();
    ed.end_group();
    assert!(!ed.can_undo());
}

#[test]
fn undo_history_order_and_redo_cleared_by_a_new_edit() {
    let s0 = small();
    let mut ed = Editor::new(s0.clone());
    assert!(!ed.can_undo() && !ed.can_redo());
    assert!(!ed.undo() && !ed.redo());
    ed.apply(Edit::DeleteContact { id: ContactId(2) }).unwrap();
    let s1 = ed.session().clone();
    ed.apply(Edit::MoveContact {
        id: ContactId(1),
        delta_secs: 0.5,
    })
    .unwrap();
    let s2 = ed.session().clone();
    // Now the right foot is free: a contact where contact 2 was.
    ed.apply(Edit::AddContact {
        foot: Foot::Right,
        contact: Contact::stationary(ContactId(2), 1.0, 2.5, Vec2::ONE * 0.1),
    })
    .unwrap();
    let s3 = ed.session().clone();
    let rev = ed.revision();

    assert!(ed.undo());
    assert_eq!(ed.session(), &s2);
    assert!(ed.undo());
    assert_eq!(ed.session(), &s1);
    assert!(ed.redo());
    assert_eq!(ed.session(), &s2);
    assert!(ed.revision() > rev);

    // A new edit drops the redo list.
    ed.apply(Edit::SetStyle { style: None }).unwrap();
    assert!(!ed.can_redo());
    assert!(!ed.redo());
    assert_ne!(ed.session(), &s3);
    while ed.undo() {}
    assert_eq!(ed.session(), &s0);

    // A no-op edit records nothing.
    let mut ed = Editor::new(s0.clone());
    ed.apply(Edit::MoveContact {
        id: ContactId(1),
        delta_secs: 0.0,
    })
    .unwrap();
    ed.apply(Edit::SetStyle {
        style: Some("elderly".into()),
    })
    .unwrap();
    assert!(!ed.can_undo());
    assert_eq!(ed.revision(), 0);
}

#[test]
fn replacing_the_session_is_one_undo_step_among_edits() {
    let walk = generator::generate(&GeneratorParams::walk());
    let run = generator::generate(&GeneratorParams::run());
    assert_ne!(walk, run);
    let mut ed = Editor::new(walk.clone());
    ed.apply(Edit::SetStyle {
        style: Some("elderly".into()),
    })
    .unwrap();
    let styled = ed.session().clone();
    // A drag is open when the new take arrives: the drag is its own step.
    ed.begin_group();
    ed.apply(Edit::SetStyle {
        style: Some("active".into()),
    })
    .unwrap();
    let rev = ed.revision();
    ed.apply(Edit::ReplaceSession {
        session: Box::new(run.clone()),
    })
    .unwrap();
    assert!(!ed.in_group());
    assert!(ed.revision() > rev);
    assert_eq!(ed.session(), &run);
    ed.end_group();
    // An edit of the new take, then undo back through the replacement.
    ed.apply(Edit::SetStyle { style: None }).unwrap();
    assert!(ed.undo());
    assert_eq!(ed.session(), &run);
    assert!(ed.undo());
    assert_eq!(ed.session().style(), Some("active"));
    assert_eq!(ed.session().duration_secs(), walk.duration_secs());
    assert!(ed.undo());
    assert_eq!(ed.session(), &styled);
    assert!(ed.undo());
    assert_eq!(ed.session(), &walk);
    assert!(!ed.undo());
    // Redo in the same order.
    assert!(ed.redo());
    assert_eq!(ed.session(), &styled);
    assert!(ed.redo());
    assert_eq!(ed.session().style(), Some("active"));
    assert!(ed.redo());
    assert_eq!(ed.session(), &run);
    assert!(ed.redo());
    assert_eq!(ed.session().style(), None);
    assert!(!ed.redo());
    // Replacing the session by an equal one records nothing.
    let rev = ed.revision();
    ed.apply(Edit::ReplaceSession {
        session: Box::new(ed.session().clone()),
    })
    .unwrap();
    assert_eq!(ed.revision(), rev);
}

#[test]
fn invariants_hold_under_random_edits() {
    // A little fuzz: many random edits on a generated take; after each the
    // session validates, and undoing everything restores the original.
    let original = generator::generate(&GeneratorParams::walk());
    let mut ed = Editor::new(original.clone());
    let mut state = 12345u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut accepted = 0;
    let mut refusals = 0;
    for _ in 0..2000 {
        let s = ed.session();
        let ids: Vec<ContactId> = Foot::BOTH
            .iter()
            .flat_map(|&f| s.contacts(f).iter().map(|c| c.id))
            .collect();
        let id = ids[(rnd() as usize) % ids.len()];
        let t = (rnd() % 1000) as f32 / 1000.0 * 9.0 - 0.5;
        let d = ((rnd() % 1000) as f32 / 1000.0 - 0.5) * 0.8;
        let edit = match rnd() % 7 {
            0 => Edit::MoveContact { id, delta_secs: d },
            1 => Edit::ResizeContact {
                id,
                edge: if rnd() % 2 == 0 {
                    ContactEdge::Start
                } else {
                    ContactEdge::End
                },
                time_secs: t,
            },
            2 => Edit::MoveFootPosition {
                id,
                change: FootPositionChange::Offset {
                    delta_m: Vec2::splat(d),
                },
            },
            3 => Edit::AddContact {
                foot: if rnd() % 2 == 0 {
                    Foot::Left
                } else {
                    Foot::Right
                },
                contact: Contact::stationary(s.next_contact_id(), t, t + d.abs(), Vec2::ZERO),
            },
            4 if ids.len() > 4 => Edit::DeleteContact { id },
            5 => Edit::AddSteeringKey {
                key: SteeringKey::new(t, d, Interpolation::Smooth),
            },
            _ => Edit::MoveSteeringKey {
                index: (rnd() as usize) % s.steering().keys().len().max(1),
                time_secs: t,
                yaw_rad: d,
            },
        };
        if rnd() % 5 == 0 {
            ed.begin_group();
        }
        match ed.apply(edit) {
            Ok(()) => accepted += 1,
            Err(_) => refusals += 1,
        }
        if rnd() % 5 == 0 {
            ed.end_group();
        }
        ed.session().validate().unwrap();
    }
    assert!(
        accepted > 200 && refusals > 200,
        "{accepted} accepted, {refusals} refused"
    );
    let edited = ed.session().clone();
    ed.end_group();
    while ed.undo() {}
    assert_eq!(ed.session(), &original);
    while ed.redo() {}
    assert_eq!(ed.session(), &edited);
}
