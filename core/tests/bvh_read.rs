//! The BVH reader on small files written here: layouts it must accept, the
//! rotation convention, and malformed files, each of which must give an
//! error naming its line (never a panic).

use std::path::Path;

use fingerwalk_core::bvh::{self, ReadOptions};
use fingerwalk_core::{Error, Motion, Quat, Vec3};

/// The base file, one entry a line (line `i + 1` is `BASE[i]`). Channel
/// orders differ on every joint; `Head` has 6 channels in a scrambled order
/// and `Chest` and `Leg` have 3; 18 values a frame.
const BASE: &[&str] = &[
    "HIERARCHY",                                                                    // 1
    "ROOT Hips",                                                                    // 2
    "{",                                                                            // 3
    "  OFFSET 0 90 0",                                                              // 4
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",     // 5
    "  JOINT Chest",                                                                // 6
    "  {",                                                                          // 7
    "    OFFSET 0 20 0",                                                            // 8
    "    CHANNELS 3 Zrotation Xrotation Yrotation",                                 // 9
    "    JOINT Head",                                                               // 10
    "    {",                                                                        // 11
    "      OFFSET 0 10 5",                                                          // 12
    "      CHANNELS 6 Yrotation Xposition Zrotation Yposition Xrotation Zposition", // 13
    "      End Site",                                                               // 14
    "      {",                                                                      // 15
    "        OFFSET 0 8 0",                                                         // 16
    "      }",                                                                      // 17
    "    }",                                                                        // 18
    "  }",                                                                          // 19
    "  JOINT Leg",                                                                  // 20
    "  {",                                                                          // 21
    "    OFFSET 10 -5 0",                                                           // 22
    "    CHANNELS 3 Xrotation Yrotation Zrotation",                                 // 23
    "    End Site",                                                                 // 24
    "    {",                                                                        // 25
    "      OFFSET 0 -40 0",                                                         // 26
    "    }",                                                                        // 27
    "  }",                                                                          // 28
    "}",                                                                            // 29
    "MOTION",                                                                       // 30
    "Frames: 2",                                                                    // 31
    "Frame Time: 0.0333333",                                                        // 32
    "1 2 3 0 0 0 0 0 0 10 1 20 11 30 6 5 6 7",                                      // 33
    "-4 95.5 2.5e1 90 -45 30 15 -20 25 0 0.5 0 10.5 0 5 -90 0 1E-2",                // 34
];

fn lines() -> Vec<String> {
    BASE.iter().map(|s| s.to_string()).collect()
}

fn join(lines: &[String], eol: &str) -> String {
    let mut s = lines.join(eol);
    s.push_str(eol);
    s
}

fn base_text() -> String {
    join(&lines(), "\n")
}

/// The base file with 1-based line `line` replaced.
fn with_line(line: usize, text: &str) -> String {
    let mut l = lines();
    l[line - 1] = text.to_string();
    join(&l, "\n")
}

fn read(text: &str) -> Motion {
    bvh::parse(text, "test", ReadOptions::default())
        .unwrap_or_else(|e| panic!("should parse: {e}\n{text}"))
}

/// Parses text that must fail; checks that the error is a parse error at
/// `line` whose Display is `<text>:line: message`, and returns the message.
#[track_caller]
fn error_at(text: &str, line: usize) -> String {
    let e = match bvh::parse(text, "test", ReadOptions::default()) {
        Ok(_) => panic!("should not parse:\n{text}"),
        Err(e) => e,
    };
    let shown = e.to_string();
    let prefix = format!("<text>:{line}: ");
    assert!(
        shown.starts_with(&prefix),
        "error should name line {line}, got: {shown}"
    );
    match e {
        Error::Parse {
            line: l, message, ..
        } => {
            assert_eq!(l, line, "{shown}");
            assert!(!message.is_empty());
            message
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    a.distance(b) <= tol
}

#[track_caller]
fn assert_vec(a: Vec3, b: Vec3) {
    assert!(close(a, b, 1e-5), "{a} != {b}");
}

#[track_caller]
fn assert_rot(a: Quat, b: Quat) {
    assert!(
        a.dot(b).abs() > 1.0 - 1e-6,
        "rotations differ: {a:?} vs {b:?}"
    );
}

fn deg(d: f32) -> f32 {
    d.to_radians()
}

fn rx(d: f32) -> Quat {
    Quat::from_rotation_x(deg(d))
}
fn ry(d: f32) -> Quat {
    Quat::from_rotation_y(deg(d))
}
fn rz(d: f32) -> Quat {
    Quat::from_rotation_z(deg(d))
}

// ---------------------------------------------------------------- accepted

#[test]
fn reads_hierarchy_in_metres() {
    let m = read(&base_text());
    let sk = m.skeleton();
    let names: Vec<&str> = sk.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["Hips", "Chest", "Head", "Leg"]);
    let parents: Vec<Option<usize>> = sk.joints().iter().map(|j| j.parent).collect();
    assert_eq!(parents, [None, Some(0), Some(1), Some(0)]);
    // Centimetres become metres.
    assert_vec(sk.joint(0).offset, Vec3::new(0.0, 0.9, 0.0));
    assert_vec(sk.joint(2).offset, Vec3::new(0.0, 0.1, 0.05));
    assert_vec(sk.joint(3).offset, Vec3::new(0.1, -0.05, 0.0));
    // End Sites.
    assert_eq!(sk.joint(0).end_site, None);
    assert_eq!(sk.joint(1).end_site, None);
    assert_vec(
        sk.joint(2).end_site.expect("head end"),
        Vec3::new(0.0, 0.08, 0.0),
    );
    assert_vec(
        sk.joint(3).end_site.expect("leg end"),
        Vec3::new(0.0, -0.4, 0.0),
    );
    assert_eq!(m.frame_count(), 2);
    assert_eq!(m.fps(), 30.0);
    assert_eq!(m.name(), "test");
}

#[test]
fn channels_in_any_order_on_any_joint() {
    let m = read(&base_text());
    // Frame 0. Hips: 6 channels, positions replace the OFFSET.
    let t = m.translations(0);
    let r = m.rotations(0);
    assert_vec(t[0], Vec3::new(0.01, 0.02, 0.03));
    assert_rot(r[0], Quat::IDENTITY);
    // Chest: 3 channels, so its translation is its OFFSET.
    assert_vec(t[1], Vec3::new(0.0, 0.2, 0.0));
    assert_rot(r[1], Quat::IDENTITY);
    // Head: Yrotation Xposition Zrotation Yposition Xrotation Zposition
    //       10        1         20        11        30        6
    assert_vec(t[2], Vec3::new(0.01, 0.11, 0.06));
    assert_rot(r[2], ry(10.0) * rz(20.0) * rx(30.0));
    // Leg: Xrotation Yrotation Zrotation = 5 6 7.
    assert_vec(t[3], Vec3::new(0.1, -0.05, 0.0));
    assert_rot(r[3], rx(5.0) * ry(6.0) * rz(7.0));

    // Frame 1, with exponents and a leading minus.
    let t = m.translations(1);
    let r = m.rotations(1);
    assert_vec(t[0], Vec3::new(-0.04, 0.955, 0.25));
    assert_rot(r[0], rz(90.0) * rx(-45.0) * ry(30.0));
    assert_rot(r[1], rz(15.0) * rx(-20.0) * ry(25.0));
    assert_vec(t[2], Vec3::new(0.005, 0.105, 0.05));
    assert_rot(r[2], ry(0.0) * rz(0.0) * rx(0.0));
    assert_rot(r[3], rx(-90.0) * ry(0.0) * rz(0.01));
}

#[test]
fn three_channels_on_the_root_and_six_on_a_leaf() {
    let mut l = lines();
    l[4] = "  CHANNELS 3 Yrotation Xrotation Zrotation".into();
    l[22] = "    CHANNELS 6 Zposition Xposition Yposition Zrotation Yrotation Xrotation".into();
    // 3 + 3 + 6 + 6 values.
    l[32] = "10 20 30  0 0 0  0 0 0 0 0 0  1 2 3 40 50 60".into();
    l[33] = "0 0 0  0 0 0  0 0 0 0 0 0  0 0 0 0 0 0".into();
    let m = read(&join(&l, "\n"));
    let (t, r) = (m.translations(0), m.rotations(0));
    assert_vec(t[0], Vec3::new(0.0, 0.9, 0.0));
    assert_rot(r[0], ry(10.0) * rx(20.0) * rz(30.0));
    assert_vec(t[3], Vec3::new(0.02, 0.03, 0.01));
    assert_rot(r[3], rz(40.0) * ry(50.0) * rx(60.0));
}

#[test]
fn zero_channels_and_partial_positions() {
    let mut l = lines();
    l[8] = "    CHANNELS 0".into();
    l[22] = "    CHANNELS 2 Yposition Xrotation".into();
    // 6 + 0 + 6 + 2 values.
    l[32] = "1 2 3 0 0 0  0 0 0 0 0 0  -7 45".into();
    l[33] = "1 2 3 0 0 0  0 0 0 0 0 0  -7 45".into();
    let m = read(&join(&l, "\n"));
    assert_vec(m.translations(0)[1], Vec3::new(0.0, 0.2, 0.0));
    assert_rot(m.rotations(0)[1], Quat::IDENTITY);
    // Only Y is replaced; X and Z stay those of the OFFSET.
    assert_vec(m.translations(0)[3], Vec3::new(0.1, -0.07, 0.0));
    assert_rot(m.rotations(0)[3], rx(45.0));
}

#[test]
fn crlf_tabs_and_spaces_read_the_same() {
    let reference = read(&base_text());
    let crlf = join(&lines(), "\r\n");
    let tabs: Vec<String> = lines().iter().map(|l| l.replace(' ', "\t")).collect();
    let mixed: Vec<String> = lines()
        .iter()
        .map(|l| format!(" \t{}\t ", l.replace(' ', " \t  ")))
        .collect();
    for (what, text) in [
        ("CRLF", crlf),
        ("tabs", join(&tabs, "\n")),
        ("tabs and CRLF", join(&tabs, "\r\n")),
        ("mixed blanks and CRLF", join(&mixed, "\r\n")),
        ("no final newline", lines().join("\n")),
        ("blank lines", join(&lines(), "\n\n")),
        ("byte order mark", format!("\u{feff}{}", base_text())),
    ] {
        let m = bvh::parse(&text, "test", ReadOptions::default())
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(m, reference, "{what}");
    }
}

#[test]
fn scale_applies_to_offsets_end_sites_and_positions() {
    let text = base_text();
    let cm = bvh::parse(&text, "t", ReadOptions { scale: 1.0 }).expect("parse");
    let m = read(&text);
    assert_eq!(
        ReadOptions::default().scale,
        bvh::CENTIMETRES_TO_METRES,
        "metres by default"
    );
    assert_eq!(bvh::CENTIMETRES_TO_METRES, 0.01);
    for (a, b) in cm.skeleton().joints().iter().zip(m.skeleton().joints()) {
        assert_vec(a.offset * 0.01, b.offset);
        assert_eq!(a.end_site.is_some(), b.end_site.is_some());
        if let (Some(x), Some(y)) = (a.end_site, b.end_site) {
            assert_vec(x * 0.01, y);
        }
    }
    for f in 0..2 {
        for (a, b) in cm.translations(f).iter().zip(m.translations(f)) {
            assert_vec(*a * 0.01, *b);
        }
        // Rotations are not lengths.
        assert_eq!(cm.rotations(f), m.rotations(f));
    }
    assert_vec(cm.translations(1)[0], Vec3::new(-4.0, 95.5, 25.0));
}

#[test]
fn fps_from_frame_time() {
    let m = read(&with_line(32, "Frame Time: 0.00833333"));
    assert_eq!(m.fps(), 120.0);
    let m = read(&with_line(32, "Frame Time:\t0.04"));
    assert_eq!(m.fps(), 25.0);
    // Not a whole number of frames a second: kept as it is.
    let m = read(&with_line(32, "Frame Time: 0.0333667"));
    assert!((m.fps() - 29.97).abs() < 1e-2, "{}", m.fps());
}

#[test]
fn no_frames() {
    let mut l = lines();
    l.truncate(32);
    l[30] = "Frames: 0".into();
    let m = read(&join(&l, "\n"));
    assert_eq!(m.frame_count(), 0);
    assert_eq!(m.skeleton().len(), 4);
}

#[test]
fn read_file_names_the_clip_and_the_path() {
    let dir = std::env::temp_dir().join(format!("fingerwalk-bvh-read-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let good = dir.join("walk_001.bvh");
    std::fs::write(&good, base_text()).expect("write");
    let m = bvh::read_file(&good, ReadOptions::default()).expect("read");
    assert_eq!(m.name(), "walk_001");
    assert_eq!(m, read(&base_text()).tap_name("walk_001"));

    let bad = dir.join("bad.bvh");
    std::fs::write(&bad, with_line(34, "1 2 3")).expect("write");
    let e = bvh::read_file(&bad, ReadOptions::default()).expect_err("must fail");
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("{}:34: ", bad.display())),
        "{shown}"
    );

    // Not UTF-8 on line 3.
    let mut bytes = b"HIERARCHY\nROOT a\n{ \xff\xfe }\n".to_vec();
    bytes.extend_from_slice(b"MOTION\n");
    let binary = dir.join("binary.bvh");
    std::fs::write(&binary, &bytes).expect("write");
    let e = bvh::read_file(&binary, ReadOptions::default()).expect_err("must fail");
    assert!(
        e.to_string()
            .starts_with(&format!("{}:3: ", binary.display())),
        "{e}"
    );

    let missing = dir.join("missing.bvh");
    let e = bvh::read_file(&missing, ReadOptions::default()).expect_err("must fail");
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("missing.bvh"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

trait TapName {
    fn tap_name(self, name: &str) -> Self;
}

impl TapName for Motion {
    fn tap_name(mut self, name: &str) -> Self {
        self.set_name(name);
        self
    }
}

// ------------------------------------------------------ rotation semantics

/// A root with rotation channels in `order` and the angles `values` (in the
/// file's order), and a child at (1, 2, 3) m; returns the child's world
/// position at frame 0.
fn child_world(order: &str, values: &str) -> Vec3 {
    let text = format!(
        "HIERARCHY\nROOT r\n{{\n OFFSET 0 0 0\n CHANNELS 3 {order}\n JOINT c\n {{\n  OFFSET 100 200 300\n  CHANNELS 0\n  End Site\n  {{\n   OFFSET 0 0 0\n  }}\n }}\n}}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n{values}\n"
    );
    let m = read(&text);
    let world = m.world_positions();
    assert_eq!(world.len(), 2);
    assert_vec(world[0], Vec3::ZERO);
    world[1]
}

#[test]
fn zxy_order_is_intrinsic_rz_rx_ry() {
    // Quarter turns, worked by hand on p = (1, 2, 3):
    // Ry(90) p = (3, 2, -1); Rx(90) of that = (3, 1, 2); Rz(90) = (-1, 3, 2).
    let p = child_world("Zrotation Xrotation Yrotation", "90 90 90");
    assert_vec(p, Vec3::new(-1.0, 3.0, 2.0));
    // Each channel's value goes to its axis: only Z turns here.
    // Rz(90) (1, 2, 3) = (-2, 1, 3).
    assert_vec(
        child_world("Zrotation Xrotation Yrotation", "90 0 0"),
        Vec3::new(-2.0, 1.0, 3.0),
    );
    // Only X: Rx(90) (1, 2, 3) = (1, -3, 2).
    assert_vec(
        child_world("Zrotation Xrotation Yrotation", "0 90 0"),
        Vec3::new(1.0, -3.0, 2.0),
    );
    // Only Y: Ry(90) (1, 2, 3) = (3, 2, -1).
    assert_vec(
        child_world("Zrotation Xrotation Yrotation", "0 0 90"),
        Vec3::new(3.0, 2.0, -1.0),
    );
    // Arbitrary angles: the intrinsic product Rz * Rx * Ry, and not the
    // reverse product Ry * Rx * Rz.
    let got = child_world("Zrotation Xrotation Yrotation", "30 -50 70");
    let p = Vec3::new(1.0, 2.0, 3.0);
    assert_vec(got, rz(30.0) * rx(-50.0) * ry(70.0) * p);
    assert!(!close(got, ry(70.0) * rx(-50.0) * rz(30.0) * p, 1e-2));
}

#[test]
fn other_orders_are_honoured() {
    // X Y Z, by hand: Rz(90) p = (-2, 1, 3); Ry(90) = (3, 1, 2); Rx(90) = (3, -2, 1).
    let p = child_world("Xrotation Yrotation Zrotation", "90 90 90");
    assert_vec(p, Vec3::new(3.0, -2.0, 1.0));
    assert!(!close(p, Vec3::new(-1.0, 3.0, 2.0), 1e-2));

    // Every order of the three axes, with the same angle for each axis but
    // listed in that order.
    let (ax, ay, az) = (25.0, -70.0, 40.0);
    let p = Vec3::new(1.0, 2.0, 3.0);
    let mut seen: Vec<Vec3> = Vec::new();
    for order in [
        ['X', 'Y', 'Z'],
        ['X', 'Z', 'Y'],
        ['Y', 'X', 'Z'],
        ['Y', 'Z', 'X'],
        ['Z', 'X', 'Y'],
        ['Z', 'Y', 'X'],
    ] {
        let names: Vec<String> = order.iter().map(|a| format!("{a}rotation")).collect();
        let angle = |a: char| match a {
            'X' => ax,
            'Y' => ay,
            _ => az,
        };
        let values: Vec<String> = order.iter().map(|&a| angle(a).to_string()).collect();
        let q = order
            .iter()
            .map(|&a| match a {
                'X' => rx(ax),
                'Y' => ry(ay),
                _ => rz(az),
            })
            .fold(Quat::IDENTITY, |q, r| q * r);
        let got = child_world(&names.join(" "), &values.join(" "));
        assert_vec(got, q * p);
        assert!(
            seen.iter().all(|s| !close(*s, got, 1e-3)),
            "order {order:?} gives the same point as another order"
        );
        seen.push(got);
    }
}

#[test]
fn rotation_applies_to_children_not_to_own_offset() {
    // Hips turned 90° about Y: its own position is its channels, the child's
    // offset (10, 0, 0) cm turns to (0, 0, -10) cm.
    let text = "HIERARCHY\nROOT h\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT c\n {\n  OFFSET 10 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 0 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n0 100 0 0 0 90 0 0 0\n";
    let w = read(text).world_positions();
    assert_vec(w[0], Vec3::new(0.0, 1.0, 0.0));
    assert_vec(w[1], Vec3::new(0.0, 1.0, -0.1));
}

// ---------------------------------------------------------------- rejected

#[test]
fn empty_file() {
    error_at("", 1);
    error_at("\n\n  \n", 1);
    error_at("\r\n", 1);
}

#[test]
fn missing_motion() {
    // Hierarchy only: the error names its last line.
    let mut l = lines();
    l.truncate(29);
    let m = error_at(&join(&l, "\n"), 29);
    assert!(m.contains("MOTION"), "{m}");
    // Frames without the MOTION keyword: the first stray word.
    let mut l = lines();
    l.remove(29);
    let m = error_at(&join(&l, "\n"), 30);
    assert!(m.contains("MOTION"), "{m}");
    // MOTION but no header.
    let mut l = lines();
    l.truncate(30);
    let m = error_at(&join(&l, "\n"), 30);
    assert!(m.contains("Frames"), "{m}");
}

#[test]
fn truncated_hierarchy() {
    // The file stops inside the Leg joint.
    let mut l = lines();
    l.truncate(23);
    let m = error_at(&join(&l, "\n"), 23);
    assert!(m.contains("ends"), "{m}");
    // A closing brace missing before MOTION: named at MOTION.
    let mut l = lines();
    l.remove(28);
    let m = error_at(&join(&l, "\n"), 29);
    assert!(m.contains('}'), "{m}");
    // No HIERARCHY keyword.
    let m = error_at(&with_line(1, "HIERARCH"), 1);
    assert!(m.contains("HIERARCHY"), "{m}");
    // No ROOT.
    error_at(&with_line(2, "JOINT Hips"), 2);
}

#[test]
fn truncated_motion_block() {
    // Two frames declared, one given: named at the last frame line.
    let mut l = lines();
    l.truncate(33);
    let m = error_at(&join(&l, "\n"), 33);
    assert!(m.contains("1 of 2"), "{m}");
    // The same with CRLF, blank lines at the end and no final newline.
    error_at(&join(&l, "\r\n"), 33);
    error_at(&format!("{}\n\n\n", join(&l, "\n")), 33);
    error_at(&l.join("\n"), 33);
    // Declared frames but the file stops after the header.
    let mut l = lines();
    l.truncate(32);
    let m = error_at(&join(&l, "\n"), 32);
    assert!(m.contains("0 of 2"), "{m}");
    // The file stops in the middle of the last frame line.
    let text = base_text();
    let cut = text.trim_end().len() - 8;
    let m = error_at(&text[..cut], 34);
    assert!(m.contains("values"), "{m}");
    // Stops after the Frames line.
    let mut l = lines();
    l.truncate(31);
    let m = error_at(&join(&l, "\n"), 31);
    assert!(m.contains("Frame Time"), "{m}");
}

#[test]
fn channel_count_mismatch_in_hierarchy() {
    // CHANNELS 6 listing 5: named at the CHANNELS line.
    let m = error_at(
        &with_line(
            5,
            "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation",
        ),
        5,
    );
    assert!(m.contains('6') && m.contains('5'), "{m}");
    // CHANNELS 3 listing 4: the fourth is a stray word.
    error_at(
        &with_line(9, "    CHANNELS 3 Zrotation Xrotation Yrotation Xposition"),
        9,
    );
    // Bad counts.
    error_at(
        &with_line(9, "    CHANNELS 7 Zrotation Xrotation Yrotation"),
        9,
    );
    error_at(&with_line(9, "    CHANNELS -1"), 9);
    error_at(&with_line(9, "    CHANNELS three"), 9);
    // A channel name that is not one.
    error_at(
        &with_line(9, "    CHANNELS 3 Zrotation Wrotation Yrotation"),
        9,
    );
    // The same channel twice.
    error_at(
        &with_line(9, "    CHANNELS 3 Zrotation Zrotation Yrotation"),
        9,
    );
    // Two CHANNELS lines in one joint.
    let mut l = lines();
    l.insert(9, "    CHANNELS 3 Zrotation Xrotation Yrotation".into());
    error_at(&join(&l, "\n"), 10);
}

#[test]
fn frame_with_too_few_or_too_many_values() {
    let m = error_at(&with_line(33, "1 2 3 0 0 0 0 0 0 10 1 20 11 30 6 5 6"), 33);
    assert!(m.contains("17") && m.contains("18"), "{m}");
    let m = error_at(
        &with_line(34, "1 2 3 0 0 0 0 0 0 10 1 20 11 30 6 5 6 7 8"),
        34,
    );
    assert!(m.contains("19") && m.contains("18"), "{m}");
    // More frame lines than declared.
    let mut l = lines();
    l.push("0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0".into());
    let m = error_at(&join(&l, "\n"), 35);
    assert!(m.contains('2'), "{m}");
}

#[test]
fn non_numeric_values() {
    let m = error_at(
        &with_line(34, "1 2 3 0 0 0 0 0 0 10 1 2O 11 30 6 5 6 7"),
        34,
    );
    assert!(m.contains("2O"), "{m}");
    error_at(
        &with_line(33, "1 2 3 0 0 0 0 0 0 10 1 20 11 30 6 5 6 7,"),
        33,
    );
    error_at(
        &with_line(33, "1 2 3 0 0 0 0 0 0 10 1 20 11 30 6 5 6 --7"),
        33,
    );
    error_at(&with_line(12, "      OFFSET 0 ten 5"), 12);
    error_at(&with_line(12, "      OFFSET 0 10"), 13);
    error_at(&with_line(16, "        OFFSET 0 8 x"), 16);
}

#[test]
fn nan_and_infinity() {
    for v in ["nan", "NaN", "inf", "-inf", "infinity", "1e39"] {
        let m = error_at(&with_line(22, &format!("    OFFSET 10 {v} 0")), 22);
        assert!(m.contains(v), "{m}");
        let m = error_at(
            &with_line(34, &format!("1 2 3 0 0 0 0 0 0 10 1 20 11 {v} 6 5 6 7")),
            34,
        );
        assert!(m.contains(v), "{m}");
    }
    error_at(&with_line(16, "        OFFSET NaN 8 0"), 16);
}

#[test]
fn unknown_keywords() {
    let m = error_at(&with_line(8, "    OFSET 0 20 0"), 8);
    assert!(m.contains("OFSET"), "{m}");
    error_at(&with_line(14, "      End Sight"), 14);
    error_at(&with_line(20, "  BONE Leg"), 20);
    // A second ROOT is not supported.
    let mut l = lines();
    let extra = ["ROOT Other", "{", "  OFFSET 0 0 0", "}"];
    for (k, e) in extra.iter().enumerate() {
        l.insert(29 + k, e.to_string());
    }
    error_at(&join(&l, "\n"), 30);
    // A joint without OFFSET, or without a name.
    let mut l = lines();
    l.remove(7);
    error_at(&join(&l, "\n"), 6);
    error_at(&with_line(6, "  JOINT"), 7);
}

#[test]
fn bad_frame_time_and_frames() {
    for bad in [
        "Frame Time: 0",
        "Frame Time: -0.033",
        "Frame Time: abc",
        "Frame Time:",
        "Frame Time: nan",
        "Frame Time: 1e-45",
        "FrameTime: 0.033",
    ] {
        error_at(&with_line(32, bad), 32);
    }
    for bad in [
        "Frames: -1",
        "Frames: 2.5",
        "Frames: two",
        "Frames:",
        "Frame: 2",
    ] {
        error_at(&with_line(31, bad), 31);
    }
    // A huge frame count is an error at the end, not an allocation failure.
    let m = error_at(&with_line(31, "Frames: 99999999999999999"), 34);
    assert!(m.contains("2 of 99999999999999999"), "{m}");
    // Swapped header lines.
    let mut l = lines();
    l.swap(30, 31);
    error_at(&join(&l, "\n"), 31);
}

#[test]
fn long_lines_are_shortened_in_messages() {
    // The frame line where "Frames:" was expected is quoted, but not whole.
    let mut l = lines();
    l.remove(30);
    l.remove(30);
    l[30] = ["12345.678"; 500].join(" ");
    let m = error_at(&join(&l, "\n"), 31);
    assert!(m.len() < 200, "{m}");
}

#[test]
fn every_prefix_and_corruption_fails_cleanly() {
    // Cutting the file anywhere, or overwriting any byte with something
    // wrong, gives Ok or an error that names a line of the file: never a
    // panic.
    let text = base_text();
    let line_count = |s: &str| s.split('\n').count();
    let check = |s: &str| {
        if let Err(e) = bvh::parse(s, "t", ReadOptions::default()) {
            match e {
                Error::Parse { line, .. } => {
                    assert!(
                        (1..=line_count(s)).contains(&line),
                        "line {line} is outside the text: {e}"
                    );
                }
                other => panic!("{other:?}"),
            }
        }
    };
    let mut ok = 0;
    for cut in 0..=text.len() {
        check(&text[..cut]);
        ok += usize::from(bvh::parse(&text[..cut], "t", ReadOptions::default()).is_ok());
    }
    // Only the cuts in the last frame line's final value or its newline can
    // parse (the value shortened, e.g. "1E-2" to "1E-"... does not).
    assert!(ok <= 3, "{ok} prefixes parsed");
    let bytes = text.as_bytes();
    for i in 0..bytes.len() {
        for b in [b'x', b'{', b'}', b'\n', b' ', b'-', b'.', b'9'] {
            let mut v = bytes.to_vec();
            v[i] = b;
            check(std::str::from_utf8(&v).expect("ASCII"));
        }
    }
}

#[test]
fn parse_errors_use_the_text_path() {
    let e = bvh::parse("", "t", ReadOptions::default()).expect_err("empty");
    match &e {
        Error::Parse { path, .. } => assert_eq!(path, Path::new("<text>")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn numbers_parse_exactly_as_the_standard_library() {
    // Values in every form a writer may use, read through Xposition etc.
    // with scale 1, must be the bits `str::parse::<f32>` gives.
    let mut state = 0x1234_5678_9abc_def1u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut tokens: Vec<String> = [
        "0",
        "-0",
        "0.0",
        "-0.000",
        "1",
        "-1",
        "16777216",
        "16777217",
        "16777218",
        "167772161",
        "0.1",
        "0.2",
        "0.3",
        "1e10",
        "1e-10",
        "1e11",
        "1e-11",
        "3.4028235e38",
        "1.17549435e-38",
        "1e-45",
        "7e-46",
        "123456789012345678901234567890",
        "0.000000000000000000000000001",
        "5.1072e-06",
        "-5.51764e-07",
        "1.87007e-05",
        "-130.536",
        "+1.5",
        "1.",
        ".5",
        "-.5",
        "1E+2",
        "2.5E-3",
        "00012.50",
        "1e0",
        "1e-0",
        "9999999.9",
        "0.99999999999",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for _ in 0..3000 {
        let r = next();
        let digits = 1 + (r % 10) as usize;
        let mut d: String = (0..digits)
            .map(|k| char::from(b'0' + ((r >> (8 + 4 * k)) % 10) as u8))
            .collect();
        let point = (r >> 50) as usize % (digits + 1);
        if point > 0 && point < digits {
            d.insert(point, '.');
        }
        if (r >> 56) % 2 == 1 {
            d.insert(0, '-');
        }
        match (r >> 58) % 4 {
            0 => {}
            1 => d.push_str(&format!("e-{}", (r >> 20) % 16)),
            2 => d.push_str(&format!("e{}", (r >> 20) % 14)),
            _ => d.push_str(&format!("E+0{}", (r >> 20) % 9)),
        }
        tokens.push(d);
    }
    // Long mantissas and wide exponents (the fast path's limits), and the
    // exact decimal halfway points between neighbouring f32s (ties: the
    // standard library rounds them to even).
    for _ in 0..3000 {
        let r = next();
        let digits = 1 + (r % 18) as usize;
        let d: String = (0..digits)
            .map(|k| char::from(b'0' + ((next() >> (3 * k)) % 10) as u8))
            .collect();
        let t = format!("{d}e{}", (r >> 32) as i64 % 26 - (r >> 40) as i64 % 26);
        if t.parse::<f32>().is_ok_and(f32::is_finite) {
            tokens.push(t);
        }
        let x = f32::from_bits(((r >> 8) as u32) & 0x7eff_ffff);
        if x.is_finite() {
            let up = f32::from_bits(x.to_bits() + 1);
            let mid = (f64::from(x) + f64::from(up)) / 2.0;
            tokens.push(format!("{mid:e}"));
            tokens.push(format!("{:e}", f64::from(x)));
        }
    }
    for k in 0..30 {
        let x = f32::from_bits(0x3f80_0000 + k);
        let mid = (f64::from(x) + f64::from(f32::from_bits(x.to_bits() + 1))) / 2.0;
        tokens.push(format!("{mid}"));
    }
    while !tokens.len().is_multiple_of(3) {
        tokens.push("1".into());
    }
    let frames: Vec<String> = tokens.chunks(3).map(|c| c.join(" ")).collect();
    let text = format!(
        "HIERARCHY\nROOT r\n{{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n End Site\n {{\n  OFFSET 0 0 0\n }}\n}}\nMOTION\nFrames: {}\nFrame Time: 0.5\n{}\n",
        frames.len(),
        frames.join("\n")
    );
    let m = bvh::parse(&text, "t", ReadOptions { scale: 1.0 }).expect("parse");
    for (f, chunk) in tokens.chunks(3).enumerate() {
        let t = m.translations(f)[0];
        for (k, token) in chunk.iter().enumerate() {
            let want: f32 = token.parse().expect("a valid float");
            assert_eq!(
                t[k].to_bits(),
                want.to_bits(),
                "'{token}' read as {} instead of {want}",
                t[k]
            );
        }
    }
}
