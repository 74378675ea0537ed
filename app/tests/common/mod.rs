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
