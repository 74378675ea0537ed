//! Helpers shared by the command-line tests: run the built `fingerwalk`
//! binary from the workspace root (where `samples/` is), and paths as
//! arguments.

#![allow(dead_code)] // each test file uses its own subset
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

pub mod editor;

use std::path::Path;
use std::process::{Command, Output};

use fingerwalk_tests::workspace_root;

/// `fingerwalk ARGS` from the workspace root, not yet started.
pub fn fw_cmd(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fingerwalk"));
    c.args(args).current_dir(workspace_root());
    c
}

/// Runs `fingerwalk ARGS` to the end.
pub fn fw(args: &[&str]) -> Output {
    fw_cmd(args).output().expect("run fingerwalk")
}

/// A path as an argument (the tests' paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `fingerwalk dataset --bvh CLIPS -o OUT EXTRA...`, which must succeed.
pub fn make_dataset(clips: &Path, out: &Path, extra: &[&str]) {
    let st = Command::new(env!("CARGO_BIN_EXE_fingerwalk"))
        .args(["dataset", "--bvh"])
        .arg(clips)
        .arg("-o")
        .arg(out)
        .args(extra)
        .status()
        .expect("run fingerwalk dataset");
    assert!(st.success(), "fingerwalk dataset failed");
}

/// Output bytes as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The command succeeded; its stdout.
pub fn assert_ok(what: &str, o: &Output) -> String {
    assert!(
        o.status.success(),
        "{what}: {:?}\nstdout: {}\nstderr: {}",
        o.status,
        text(&o.stdout),
        text(&o.stderr)
    );
    text(&o.stdout)
}

/// Exit 1, one line on stderr with every needle, and no output file; the
/// line.
pub fn assert_refused(what: &str, o: &Output, out: &Path, needles: &[&str]) -> String {
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{what}: {:?}: {err}", o.status);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{what}: one line expected: {err}");
    for n in needles {
        assert!(lines[0].contains(n), "{what}: {n:?} not in {}", lines[0]);
    }
    assert!(!out.exists(), "{what}: {} was written", out.display());
    lines[0].to_owned()
}
