//! Every subcommand against bad input: a missing file, an unreadable one, a
//! PNG or random bytes where a BVH or a session belongs, an empty take, a
//! NaN in a session, a take of one frame, a take of one hour, and unknown
//! options. The command line's contract: exit status 1 with one line on stderr
//! that names the file and what is wrong; never a panic (101); clap's usage
//! errors are 2; never an output file (or a temporary) left behind.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::Instant;

use fingerwalk_tests::{scratch_dir, walking_bvh, workspace_root};

mod common;
use common::{fw, s};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit status 1 and exactly one line on stderr, containing every needle.
fn assert_user_error(what: &str, o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{what}: expected exit 1, got {:?}; stderr: {err}",
        o.status
    );
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{what}: expected one line, got: {err}");
    assert!(
        lines[0].starts_with("fingerwalk: error: "),
        "{what}: {}",
        lines[0]
    );
    for n in needles {
        assert!(lines[0].contains(n), "{what}: '{n}' not in: {}", lines[0]);
    }
}

/// Like [`assert_user_error`] for commands that print progress lines
/// first (dataset, eval, a batch): the error is the last line and the only
/// error line.
fn assert_user_error_after_progress(what: &str, o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{what}: {:?}; {err}", o.status);
    let errors: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("fingerwalk: error: "))
        .collect();
    assert_eq!(errors.len(), 1, "{what}: one error line, got: {err}");
    assert_eq!(err.lines().last(), Some(errors[0]), "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    for n in needles {
        assert!(errors[0].contains(n), "{what}: '{n}' not in: {}", errors[0]);
    }
}

/// Every file under `dir`, recursively, relative names.
fn files_under(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    out.sort();
    out
}

/// The bad input files every reading command is tried with, as (label,
/// path): missing, unreadable, a PNG, random bytes, empty.
fn bad_files(dir: &Path, ext: &str) -> Vec<(&'static str, PathBuf)> {
    let png: &[u8] = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x01\0\0\0\x01\x08\x02\0\0\0";
    let mut random = vec![0u8; 4096];
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    for b in &mut random {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        *b = x as u8;
    }
    let files = [
        ("png", png.to_vec()),
        ("random", random),
        ("empty", Vec::new()),
    ];
    let mut out = vec![("missing", dir.join(format!("missing{ext}")))];
    out.push(("unreadable", unreadable(dir, &format!("unreadable{ext}"))));
    for (label, bytes) in files {
        let p = dir.join(format!("{label}{ext}"));
        std::fs::write(&p, bytes).unwrap();
        out.push((label, p));
    }
    out
}

/// A file that cannot be read: mode 000, or (as root, where mode bits do not
/// stop reads) a directory of that name, which no reader can read either.
fn unreadable(dir: &Path, name: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt as _;
    let p = dir.join(name);
    std::fs::write(&p, b"secret").unwrap();
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o000)).unwrap();
    if std::fs::read(&p).is_ok() {
        eprintln!(
            "NOTE: running as root, chmod 000 does not stop reads: a directory stands in for the unreadable {name}"
        );
        std::fs::remove_file(&p).unwrap();
        std::fs::create_dir(&p).unwrap();
    }
    p
}

/// Each BVH-reading command, as (label, args before the input, args after).
fn bvh_commands(out: &Path, good_bvh: &Path) -> Vec<(String, Vec<String>)> {
    let o = |n: &str| s(&out.join(n)).to_string();
    vec![
        (
            "convert glb".into(),
            vec!["convert".into(), "IN".into(), "-o".into(), o("x.glb")],
        ),
        (
            "convert gltf".into(),
            vec!["convert".into(), "IN".into(), "-o".into(), o("x.gltf")],
        ),
        (
            "convert bvh".into(),
            vec!["convert".into(), "IN".into(), "-o".into(), o("x.bvh")],
        ),
        (
            "plot-contacts".into(),
            vec!["plot-contacts".into(), "IN".into(), "-o".into(), o("x.png")],
        ),
        (
            "session-from-bvh".into(),
            vec![
                "session-from-bvh".into(),
                "IN".into(),
                "-o".into(),
                o("x.fwalk.json"),
            ],
        ),
        (
            "render".into(),
            vec![
                "render".into(),
                "IN".into(),
                "-o".into(),
                o("frames"),
                "--width".into(),
                "32".into(),
                "--height".into(),
                "18".into(),
            ],
        ),
        (
            "diff".into(),
            vec!["diff".into(), "IN".into(), s(good_bvh).into()],
        ),
    ]
}

fn with_input(args: &[String], input: &Path) -> Vec<String> {
    args.iter()
        .map(|a| {
            if a == "IN" {
                s(input).to_string()
            } else {
                a.clone()
            }
        })
        .collect()
}

fn run_args(args: &[String]) -> Output {
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    fw(&refs)
}

#[test]
fn bvh_commands_reject_bad_files_by_name_and_write_nothing() {
    let dir = scratch_dir("bad-bvh");
    let inputs = dir.join("in");
    let out = dir.join("out");
    std::fs::create_dir_all(&inputs).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    let good = inputs.join("good.bvh");
    std::fs::write(&good, walking_bvh(40)).unwrap();
    let mut bad = bad_files(&inputs, ".bvh");
    let zero = inputs.join("zero.bvh");
    std::fs::write(&zero, walking_bvh(0)).unwrap();
    bad.push(("zero frames", zero));
    let half = inputs.join("cut.bvh");
    let text = walking_bvh(40);
    std::fs::write(&half, &text[..text.len() / 2]).unwrap();
    bad.push(("cut in half", half));
    for (label, args) in bvh_commands(&out, &good) {
        for (what, input) in &bad {
            let o = run_args(&with_input(&args, input));
            let name = input.file_name().unwrap().to_str().unwrap();
            assert_user_error(&format!("{label} on {what}"), &o, &[name]);
            assert_eq!(files_under(&out), Vec::<String>::new(), "{label} on {what}");
        }
    }
}

#[test]
fn a_take_of_one_frame() {
    let dir = scratch_dir("one-frame");
    let one = dir.join("one.bvh");
    std::fs::write(&one, walking_bvh(1)).unwrap();
    // Export works and reads back as one frame.
    for ext in ["glb", "gltf", "bvh"] {
        let out = dir.join(format!("one_out.{ext}"));
        let o = fw(&["convert", s(&one), "-o", s(&out)]);
        assert!(o.status.success(), "{ext}: {}", stderr(&o));
        let d = fw(&["diff", s(&out), s(&one)]);
        assert!(d.status.success(), "{ext}: {}", stderr(&d));
        assert!(String::from_utf8_lossy(&d.stdout).starts_with("1 frames"));
    }
    let o = fw(&["plot-contacts", s(&one), "-o", s(&dir.join("one.png"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fw(&[
        "render",
        s(&one),
        "-o",
        s(&dir.join("f")),
        "--width",
        "32",
        "--height",
        "18",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files_under(&dir.join("f")), ["one_0001.png"]);
    // A session needs two frames: said, with the file and the count.
    let o = fw(&[
        "session-from-bvh",
        s(&one),
        "-o",
        s(&dir.join("one.fwalk.json")),
    ]);
    assert_user_error("session-from-bvh", &o, &["one.bvh", "1 frame"]);
    assert!(!dir.join("one.fwalk.json").exists());
    // The shortest session: under one frame long is refused; two frames work.
    let text = std::fs::read_to_string(workspace_root().join("samples/walk.fwalk.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["contacts"] = serde_json::json!({"left": [], "right": []});
    v["steering"] = serde_json::json!([]);
    v["touch_log"] = serde_json::Value::Null;
    for (secs, frames) in [(0.01, 1), (1.0 / 30.0, 2)] {
        v["duration_secs"] = serde_json::json!(secs);
        let p = dir.join(format!("short{frames}.fwalk.json"));
        std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
        let out = dir.join(format!("short{frames}.glb"));
        let o = fw(&["synth", s(&p), "-o", s(&out)]);
        if frames == 1 {
            assert_user_error("one-frame session", &o, &["short1.fwalk.json", "1 frame"]);
            assert!(!out.exists());
            let o = fw(&["render", s(&p), "-o", s(&dir.join("g"))]);
            assert_user_error("render one-frame session", &o, &["short1.fwalk.json"]);
        } else {
            assert!(o.status.success(), "{}", stderr(&o));
            let m = fingerwalk_exporters::gltf_reader::read_file(&out).unwrap();
            assert_eq!(m.frame_count(), 2);
        }
    }
}

#[test]
fn session_commands_reject_bad_sessions_by_name() {
    let dir = scratch_dir("bad-session");
    let inputs = dir.join("in");
    let out = dir.join("out");
    std::fs::create_dir_all(&inputs).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    let text = std::fs::read_to_string(workspace_root().join("samples/walk.fwalk.json")).unwrap();
    let mut bad: Vec<(&str, PathBuf, &str)> = bad_files(&inputs, ".fwalk.json")
        .into_iter()
        .map(|(l, p)| {
            // Binary files are named for what they are not.
            let needle = if matches!(l, "png" | "random") {
                "not a session file"
            } else {
                ""
            };
            (l, p, needle)
        })
        .collect();
    let mut variant = |label: &'static str, name: &str, body: String, needle: &'static str| {
        assert_ne!(body, text, "{label}: the edit applied");
        let p = inputs.join(name);
        std::fs::write(&p, body).unwrap();
        bad.push((label, p, needle));
    };
    // JSON has no NaN: a NaN written by hand or by another tool.
    variant(
        "NaN duration",
        "nan.fwalk.json",
        text.replacen("\"duration_secs\": 8.0", "\"duration_secs\": NaN", 1),
        "",
    );
    let i = text.find("\"pad_position\": [").unwrap() + "\"pad_position\": [".len();
    let j = i + text[i..].find(',').unwrap();
    variant(
        "NaN pad position",
        "nanpad.fwalk.json",
        format!("{}NaN{}", &text[..i], &text[j..]),
        "",
    );
    variant(
        "NaN as a string",
        "nanstr.fwalk.json",
        text.replacen("\"fps\": 30.0", "\"fps\": \"NaN\"", 1),
        "",
    );
    variant(
        "overflow to infinity",
        "inf.fwalk.json",
        text.replacen(
            "\"pad_to_ground_scale\": 10.0",
            "\"pad_to_ground_scale\": 1e39",
            1,
        ),
        "pad_to_ground_scale",
    );
    variant(
        "zero length",
        "zero.fwalk.json",
        text.replacen("\"duration_secs\": 8.0", "\"duration_secs\": 0.0", 1),
        "duration_secs",
    );
    variant(
        "newer version",
        "v9.fwalk.json",
        text.replacen("\"version\": 1", "\"version\": 9", 1),
        "version 9",
    );
    variant(
        "unknown style",
        "style.fwalk.json",
        text.replacen("\"style\": \"normal\"", "\"style\": \"moonwalk\"", 1),
        "moonwalk",
    );
    variant(
        "other fps",
        "fps.fwalk.json",
        text.replacen("\"fps\": 30.0", "\"fps\": 24.0", 1),
        "24 fps",
    );
    variant("BVH text", "bvh.fwalk.json", walking_bvh(3), "");
    let commands: [(&str, Vec<String>); 2] = [
        (
            "synth",
            vec![
                "synth".into(),
                "IN".into(),
                "-o".into(),
                s(&out.join("x.glb")).into(),
            ],
        ),
        (
            "render",
            vec![
                "render".into(),
                "IN".into(),
                "-o".into(),
                s(&out.join("frames")).into(),
                "--range".into(),
                "1..1".into(),
            ],
        ),
    ];
    for (label, args) in &commands {
        for (what, input, needle) in &bad {
            let o = run_args(&with_input(args, input));
            let name = input.file_name().unwrap().to_str().unwrap();
            assert_user_error(&format!("{label} on {what}"), &o, &[name, needle]);
            assert_eq!(files_under(&out), Vec::<String>::new(), "{label} on {what}");
        }
    }
    // A folder holding only bad sessions: each is named, none written.
    let o = fw(&["synth", s(&inputs), "-o", s(&out)]);
    assert_user_error_after_progress(
        "synth of a folder of bad sessions",
        &o,
        &["takes failed", "nan.fwalk.json", "v9.fwalk.json"],
    );
    assert_eq!(files_under(&out), Vec::<String>::new());
}

#[test]
fn folder_commands_reject_bad_folders_and_name_the_bad_take() {
    let dir = scratch_dir("bad-folder");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let file = dir.join("a.bvh");
    std::fs::write(&file, walking_bvh(40)).unwrap();
    let bad = dir.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join("good.bvh"), walking_bvh(40)).unwrap();
    std::fs::write(bad.join("image.bvh"), b"\x89PNG\r\n\x1a\n").unwrap();
    let zero = dir.join("zero");
    std::fs::create_dir_all(&zero).unwrap();
    std::fs::write(zero.join("good.bvh"), walking_bvh(40)).unwrap();
    std::fs::write(zero.join("still.bvh"), walking_bvh(0)).unwrap();
    let out = dir.join("out");
    let cases = [
        ("missing folder", dir.join("nowhere"), "nowhere"),
        ("a file", file.clone(), "a.bvh"),
        ("empty folder", empty.clone(), "no "),
        ("a PNG among the takes", bad.clone(), "image.bvh"),
        ("a take of zero frames", zero.clone(), "still.bvh"),
    ];
    for (what, folder, needle) in &cases {
        let o = fw(&["dataset", "--bvh", s(folder), "-o", s(&out)]);
        assert_user_error_after_progress(&format!("dataset, {what}"), &o, &[needle]);
        let o = fw(&[
            "eval",
            "--bvh",
            s(folder),
            "--split",
            "all",
            "--json",
            s(&out),
        ]);
        assert_user_error_after_progress(&format!("eval, {what}"), &o, &[needle]);
        assert!(
            !out.exists() && !out.with_extension("safetensors").exists(),
            "{what}"
        );
    }
    let o = fw(&[
        "dataset",
        "--bvh",
        s(&empty),
        "-o",
        s(&out),
        "--val-fraction",
        "1.5",
    ]);
    assert_user_error("val fraction", &o, &["--val-fraction"]);
}

#[test]
fn generate_refuses_what_it_would_clamp() {
    let dir = scratch_dir("bad-generate");
    let out = dir.join("g.fwalk.json");
    let cases: &[(&[&str], &str)] = &[
        (&["--seconds", "0"], "--seconds"),
        (&["--seconds", "NaN"], "--seconds"),
        (&["--seconds", "7200"], "3600"),
        (&["--seconds", "0.01"], "--seconds"),
        (&["--turn", "1e30"], "--turn"),
        (&["--turn", "inf"], "--turn"),
        (&["--turn", "30", "--turn-from", "NaN"], "--turn-from"),
        (
            &["--turn", "30", "--turn-from", "5", "--turn-to", "2"],
            "--turn-from",
        ),
        (&["--turn", "30", "--turn-to", "99"], "--turn-to"),
        (&["--style", "Not A Label"], "--style"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["generate", "-o", s(&out)];
        args.extend_from_slice(extra);
        assert_user_error(&format!("generate {extra:?}"), &fw(&args), &[needle]);
        assert!(!out.exists(), "{extra:?}");
    }
    // A session is not written over a file of another kind.
    let o = fw(&["generate", "-o", s(&dir.join("take.glb"))]);
    assert_user_error("generate -o .glb", &o, &["take.glb", ".fwalk.json"]);
    let o = fw(&["generate", "-o", s(&dir.join("nodir/g.fwalk.json"))]);
    assert_user_error(
        "generate into a missing folder",
        &o,
        &["nodir/g.fwalk.json"],
    );
    assert_eq!(files_under(&dir), Vec::<String>::new());
}

#[test]
fn outputs_that_cannot_be_written_or_would_replace_the_input() {
    let dir = scratch_dir("bad-output");
    let bvh = dir.join("take.bvh");
    let text = walking_bvh(40);
    std::fs::write(&bvh, &text).unwrap();
    let a_dir = dir.join("folder.glb");
    std::fs::create_dir_all(&a_dir).unwrap();
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        (
            "convert over its input",
            vec!["convert", s(&bvh), "-o", s(&bvh)],
            "the input",
        ),
        (
            "session-from-bvh over its input",
            vec!["session-from-bvh", s(&bvh), "-o", s(&bvh)],
            "take.bvh",
        ),
        (
            "plot over its input",
            vec!["plot-contacts", s(&bvh), "-o", s(&bvh)],
            "take.bvh",
        ),
        (
            "convert onto a folder",
            vec!["convert", s(&bvh), "-o", s(&a_dir)],
            "folder.glb",
        ),
        (
            "convert under a file",
            vec!["convert", s(&bvh), "-o", "/dev/null/x.glb"],
            "/dev/null/x.glb",
        ),
        (
            "unknown format",
            vec!["convert", s(&bvh), "-o", "x.fbx"],
            "x.fbx",
        ),
    ];
    for (what, args, needle) in cases {
        assert_user_error(what, &fw(&args), &[needle]);
        assert_eq!(
            std::fs::read_to_string(&bvh).unwrap(),
            text,
            "{what}: input intact"
        );
    }
    let mut names = files_under(&dir);
    names.retain(|n| !n.ends_with("take.bvh"));
    assert_eq!(names, Vec::<String>::new());
}

#[test]
fn diff_rejects_files_that_are_not_exports() {
    let dir = scratch_dir("bad-diff");
    let bvh = dir.join("take.bvh");
    std::fs::write(&bvh, walking_bvh(20)).unwrap();
    let glb = dir.join("take.glb");
    assert!(fw(&["convert", s(&bvh), "-o", s(&glb)]).status.success());
    let bytes = std::fs::read(&glb).unwrap();
    let cases: Vec<(&str, &[u8], &str)> = vec![
        (
            "png.glb",
            b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR",
            "not a binary glTF",
        ),
        ("empty.glb", b"", "not a binary glTF"),
        ("cut.glb", &bytes[..bytes.len() / 3], "cut.glb"),
        ("text.gltf", b"hello", "text.gltf"),
        ("take.txt", b"hello", "unknown format"),
    ];
    for (name, content, needle) in cases {
        let p = dir.join(name);
        std::fs::write(&p, content).unwrap();
        assert_user_error(name, &fw(&["diff", s(&p), s(&glb)]), &[name, needle]);
        assert_user_error(name, &fw(&["diff", s(&glb), s(&p)]), &[name]);
    }
    let o = fw(&["diff", s(&glb), s(&glb), "--tolerance", "NaN"]);
    assert_user_error("NaN tolerance", &o, &["--tolerance"]);
    // The same file is the same, with no rotation difference at all (the
    // acos-based angle used to read 1e-3 rad here).
    let o = fw(&["diff", s(&glb), s(&glb)]);
    assert!(o.status.success());
    let line = String::from_utf8_lossy(&o.stdout);
    assert!(line.contains("worst rotation 0.000e0 rad"), "{line}");
}

#[test]
fn unknown_options_and_missing_arguments_are_usage_errors() {
    let commands: &[&[&str]] = &[
        &["convert", "a.bvh", "-o", "b.glb"],
        &["plot-contacts", "a.bvh", "-o", "b.png"],
        &["dataset", "--bvh", "d", "-o", "o"],
        &["session-from-bvh", "a.bvh", "-o", "b.fwalk.json"],
        &["synth", "a.fwalk.json", "-o", "b.glb"],
        &["eval", "--bvh", "d"],
        &["render", "a.bvh", "-o", "d"],
        &["generate", "-o", "g.fwalk.json"],
        &["diff", "a.glb", "b.glb"],
        &["edit", "a.fwalk.json"],
    ];
    for c in commands {
        let mut args = c.to_vec();
        args.push("--frobnicate");
        let o = fw(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("--frobnicate"), "{args:?}");
        // The first word alone: a missing argument (edit takes none).
        if c[0] != "edit" {
            let o = fw(&c[..1]);
            assert_eq!(o.status.code(), Some(2), "{:?}: {}", &c[..1], stderr(&o));
        }
    }
    let o = fw(&["transmogrify"]);
    assert_eq!(o.status.code(), Some(2));
    // Values clap checks.
    for args in [
        &["render", "a.bvh", "-o", "d", "--camera", "orbit"][..],
        &["render", "a.bvh", "-o", "d", "--width", "-5"],
        &["synth", "a", "-o", "b", "--format", "fbx"],
        &["synth", "a", "-o", "b", "--jobs", "many"],
        &["eval", "--bvh", "d", "--split", "some"],
    ] {
        assert_eq!(fw(args).status.code(), Some(2), "{args:?}");
    }
}

/// 108,000 frames (one hour at 30 fps): convert, session-from-bvh, plot and
/// render a range, each in bounded memory (the `--stats` line's peak).
/// Synthesizing the hour takes about 90 s (release or debug: the networks
/// are optimised in both), so it runs only with FINGERWALK_LONG_TESTS=1.
#[test]
fn a_take_of_one_hour() {
    const FRAMES: usize = 108_000;
    let dir = scratch_dir("one-hour");
    let bvh = dir.join("hour.bvh");
    std::fs::write(&bvh, walking_bvh(FRAMES)).unwrap();
    let glb = dir.join("hour.glb");
    let start = Instant::now();
    let o = fw(&["convert", s(&bvh), "-o", s(&glb), "--stats"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stats = String::from_utf8_lossy(&o.stdout).into_owned();
    println!(
        "convert, one hour: {stats} (wall {:.1} s)",
        start.elapsed().as_secs_f64()
    );
    assert!(stats.starts_with(&format!("frames {FRAMES} ")), "{stats}");
    let peak = peak_mib(&stats);
    assert!(peak < 1024.0, "convert of an hour peaked at {peak} MiB");
    let m = fingerwalk_exporters::gltf_reader::read_file(&glb).unwrap();
    assert_eq!(m.frame_count(), FRAMES);

    let timed = |what: &str, args: &[&str]| {
        let start = Instant::now();
        let o = fw(args);
        assert!(o.status.success(), "{what}: {}", stderr(&o));
        println!("{what}, one hour: {:.1} s", start.elapsed().as_secs_f64());
    };
    timed(
        "session-from-bvh",
        &[
            "session-from-bvh",
            s(&bvh),
            "-o",
            s(&dir.join("hour.fwalk.json")),
        ],
    );
    timed(
        "plot-contacts",
        &["plot-contacts", s(&bvh), "-o", s(&dir.join("hour.png"))],
    );
    timed(
        "render 54000..54002",
        &[
            "render",
            s(&bvh),
            "-o",
            s(&dir.join("frames")),
            "--range",
            "54000..54002",
            "--width",
            "160",
            "--height",
            "90",
        ],
    );
    assert_eq!(
        files_under(&dir.join("frames")),
        ["hour_54000.png", "hour_54001.png", "hour_54002.png"]
    );

    if std::env::var_os("FINGERWALK_LONG_TESTS").is_none() {
        fingerwalk_tests::skip(
            "a_take_of_one_hour",
            "synth of a one-hour take (about 90 s); set FINGERWALK_LONG_TESTS=1 to run it",
            None,
        );
        return;
    }
    let session = dir.join("gen.fwalk.json");
    let o = fw(&["generate", "--seconds", "3600", "-o", s(&session)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.join("synth.glb");
    let start = Instant::now();
    let o = fw(&["synth", s(&session), "-o", s(&out), "--stats"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stats = String::from_utf8_lossy(&o.stdout).into_owned();
    println!(
        "synth, one hour: {stats} (wall {:.1} s)",
        start.elapsed().as_secs_f64()
    );
    assert!(stats.starts_with("frames 108001 "), "{stats}");
    let peak = peak_mib(&stats);
    assert!(peak < 1536.0, "synth of an hour peaked at {peak} MiB");
}

/// The MiB figure of a `--stats` line's `peak memory N MiB` (Linux).
fn peak_mib(stats: &str) -> f64 {
    let rest = stats
        .split("peak memory ")
        .nth(1)
        .unwrap_or_else(|| panic!("no peak memory in: {stats}"));
    rest.split_whitespace().next().unwrap().parse().unwrap()
}
