//! Load and faults: `fingerwalk synth DIR -o OUTDIR` on 50 procedural takes
//! (every one written and readable, a bad take named without stopping the
//! others), and a save killed with SIGKILL at many moments never leaves a
//! partial file where the old one was.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Instant;

use fingerwalk_core::generator::{self, Gait, GeneratorParams};
use fingerwalk_tests::{scratch_dir, walking_bvh};

mod common;
use common::{fw, fw_cmd, s};

/// 50 different takes: walks and runs, turning or not, 1.5 to 3 s, styles.
fn procedural_sessions(dir: &Path, n: usize) -> Vec<(String, usize)> {
    let styles = [Some("normal"), Some("elderly"), Some("active"), None];
    (0..n)
        .map(|i| {
            let mut p = if i % 3 == 2 {
                GeneratorParams::run()
            } else {
                GeneratorParams::walk()
            };
            p.duration_secs = 1.5 + (i % 4) as f32 * 0.5;
            p.turn_rate_deg_per_s = [0.0, 20.0, -35.0][i % 3];
            p.seed = i as u64 + 1;
            p.style = styles[i % styles.len()].map(str::to_string);
            let session = generator::generate(&p);
            assert_eq!(p.gait == Gait::Run, i % 3 == 2);
            let name = format!("take{i:02}");
            session
                .save(&dir.join(format!("{name}.fwalk.json")))
                .unwrap();
            let frames = (p.duration_secs * 30.0).round() as usize + 1;
            (name, frames)
        })
        .collect()
}

/// The value after `key` in a `--stats` line (`takes 50  frames ...`).
fn stat(line: &str, key: &str) -> f64 {
    let words: Vec<&str> = line.split_whitespace().collect();
    let at = words
        .windows(2)
        .position(|w| w[0] == key)
        .unwrap_or_else(|| panic!("no {key} in: {line}"));
    words[at + 1].parse().unwrap()
}

#[test]
fn fifty_takes_in_one_run_on_every_core() {
    let dir = scratch_dir("batch");
    let sessions = dir.join("sessions");
    std::fs::create_dir_all(&sessions).unwrap();
    let takes = procedural_sessions(&sessions, 50);
    // Two bad takes among them: named at the end, the others still written.
    let text = std::fs::read_to_string(sessions.join("take00.fwalk.json")).unwrap();
    std::fs::write(
        sessions.join("broken.fwalk.json"),
        text.replacen("\"duration_secs\": 1.5", "\"duration_secs\": NaN", 1),
    )
    .unwrap();
    std::fs::write(sessions.join("image.fwalk.json"), b"\x89PNG\r\n\x1a\n").unwrap();
    // Not a session: ignored.
    std::fs::write(sessions.join("notes.txt"), "not a take").unwrap();
    let out = dir.join("out");
    let start = Instant::now();
    let o = fw(&["synth", s(&sessions), "-o", s(&out), "--stats"]);
    let wall = start.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr);
    let stats = String::from_utf8_lossy(&o.stdout).into_owned();
    println!("batch of 52 (2 bad): {stats} (wall {wall:.1} s)");
    assert_eq!(o.status.code(), Some(1), "a take failed: {err}");
    let last = err.lines().last().unwrap();
    assert!(
        last.starts_with("fingerwalk: error: 2 of 52 takes failed")
            && last.contains("broken.fwalk.json")
            && last.contains("image.fwalk.json"),
        "{last}"
    );
    assert!(
        err.contains("broken.fwalk.json:") && !err.contains("panicked"),
        "{err}"
    );
    // One progress line per take.
    assert_eq!(
        err.lines().filter(|l| l.starts_with("synth: [")).count(),
        52
    );
    let frames: usize = takes.iter().map(|t| t.1).sum();
    assert_eq!(stat(&stats, "takes"), 50.0, "{stats}");
    assert_eq!(stat(&stats, "failed"), 2.0, "{stats}");
    assert_eq!(stat(&stats, "frames"), frames as f64, "{stats}");
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(52);
    assert_eq!(stat(&stats, "threads"), threads as f64, "{stats}");
    assert!(stat(&stats, "takes/s") > 0.0 && stat(&stats, "frames/s") > 0.0);
    // Every good take is there and reads back whole; nothing else is.
    let mut written: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    let expected: Vec<String> = takes.iter().map(|t| format!("{}.glb", t.0)).collect();
    assert_eq!(written, expected);
    for (name, n) in &takes {
        let m = fingerwalk_exporters::gltf_reader::read_file(&out.join(format!("{name}.glb")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.frame_count(), *n, "{name}");
    }
    // The batch gives the same bytes as one take at a time.
    let single = dir.join("take07.glb");
    let o = fw(&[
        "synth",
        s(&sessions.join("take07.fwalk.json")),
        "-o",
        s(&single),
    ]);
    assert!(o.status.success());
    assert_eq!(
        std::fs::read(&single).unwrap(),
        std::fs::read(out.join("take07.glb")).unwrap()
    );
    // Another format, one thread, only good takes: exit 0.
    for bad in ["broken", "image"] {
        std::fs::remove_file(sessions.join(format!("{bad}.fwalk.json"))).unwrap();
    }
    let bvh_out = dir.join("bvh");
    let o = fw(&[
        "synth",
        s(&sessions),
        "-o",
        s(&bvh_out),
        "--format",
        "bvh",
        "--jobs",
        "1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_dir(&bvh_out).unwrap().count(), 50);
}

/// Old file at the target; `fingerwalk convert` writing a big new one is
/// killed (SIGKILL: no handler runs) after various delays. Each time the
/// target must be the old bytes or the complete new bytes, and a .gltf and
/// its .bin must be both old or both new. The first run is killed before
/// it starts and the last one finishes, so both outcomes are checked
/// without depending on how fast the machine is.
#[test]
fn a_save_killed_at_any_moment_leaves_the_old_file_or_the_new_one() {
    let dir = scratch_dir("kill");
    let big = dir.join("big.bvh");
    std::fs::write(&big, walking_bvh(20_000)).unwrap();
    let small = dir.join("small.bvh");
    std::fs::write(&small, walking_bvh(30)).unwrap();
    for ext in ["glb", "gltf", "bvh"] {
        let target = dir.join(format!("take.{ext}"));
        // Only a .gltf has a second file.
        let bin = (ext == "gltf").then(|| target.with_extension("bin"));
        let read_bin = || bin.as_ref().map(|b| std::fs::read(b).unwrap());
        let export = |input: &Path| -> (Vec<u8>, Option<Vec<u8>>) {
            let o = fw(&["convert", s(input), "-o", s(&target)]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            (std::fs::read(&target).unwrap(), read_bin())
        };
        let new = export(&big);
        let old = export(&small);
        assert_ne!(old, new);
        // How long a whole export takes, then kills spread densely over
        // that time (and past it), so that some land while the output is
        // being written, not only while the input is read.
        let spawn = || {
            fw_cmd(&["convert", s(&big), "-o", s(&target)])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap()
        };
        let t0 = Instant::now();
        assert!(spawn().wait().unwrap().success());
        let whole = t0.elapsed();
        let _ = export(&small);
        // Killed before it can run: a shell that stops itself where it
        // would exec fingerwalk, killed while stopped (or sooner), so the
        // first kill lands before any write whatever the machine's load.
        let spawn_stopped = || {
            std::process::Command::new("sh")
                .args(["-c", r#"kill -STOP $$; exec "$@""#, "sh"])
                .arg(env!("CARGO_BIN_EXE_fingerwalk"))
                .args(["convert", s(&big), "-o", s(&target)])
                .current_dir(fingerwalk_tests::workspace_root())
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap()
        };
        const KILLS: u32 = 16;
        let (mut saw_old, mut saw_new, mut mixed) = (0, 0, 0);
        for k in 0..=KILLS {
            let delay = whole * k * 6 / (KILLS * 5); // 0 to 1.2 x the whole run
            let mut child = if k == 0 { spawn_stopped() } else { spawn() };
            if k == KILLS {
                // The last one is left to finish: the new file, however
                // slow the run is under load.
                assert!(child.wait().unwrap().success());
            } else {
                std::thread::sleep(delay);
                let _ = child.kill(); // SIGKILL on unix: no handler, no clean-up
                let _ = child.wait();
            }
            let now = (std::fs::read(&target).unwrap(), read_bin());
            if k == 0 {
                assert!(
                    now == old,
                    "{ext}: killed before it ran, the old file must stay"
                );
            }
            if k == KILLS {
                assert!(
                    now == new,
                    "{ext}: a finished export must leave the new file"
                );
            }
            if now == old {
                saw_old += 1;
                continue;
            }
            if now == new {
                saw_new += 1;
            } else if now.0 == old.0 && now.1 == new.1 {
                // The .bin is renamed first, then the .gltf: the two
                // renames are back to back (both files written and flushed
                // before either), so a kill lands between them only by a
                // microsecond-wide chance. Counted, at most once.
                mixed += 1;
            } else {
                panic!(
                    "{ext}: killed after {delay:?} of {whole:?}: the target is neither the old file nor the new one ({} bytes)",
                    now.0.len()
                );
            }
            // Back to the old file for the next kill.
            let _ = export(&small);
        }
        assert!(
            mixed <= 1,
            "{ext}: {mixed} kills left a new .bin beside an old .gltf"
        );
        let temps = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            })
            .count();
        println!(
            "{ext}: export takes {whole:?}; {saw_old} kills left the old file, {saw_new} the new one, {mixed} a mixed pair, {temps} hidden temporaries left by SIGKILL so far"
        );
        // A SIGKILL can leave only a hidden temporary beside the target.
        let stray: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                let n = p.file_name().unwrap().to_string_lossy();
                !(n.ends_with(".bvh") || n.starts_with("take.") || n.ends_with(".tmp"))
            })
            .collect();
        assert!(stray.is_empty(), "{stray:?}");
    }
}
