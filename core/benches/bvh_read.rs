//! Reads every BVH file of the training folder and reports the throughput.
//!
//! `cargo bench -p fingerwalk-core --bench bvh_read`
//!
//! The folder is `$FINGERWALK_DATA/bandai-namco-locomotion/train`, by default
//! `../shared/data` relative to the workspace root. Skips with a message when
//! it is absent. Single-threaded: the target is under 2 s for the 981 files.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use fingerwalk_core::bvh::{self, ReadOptions};

fn train_dir() -> PathBuf {
    let base = std::env::var_os("FINGERWALK_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    base.join("bandai-namco-locomotion/train")
}

fn main() -> ExitCode {
    let dir = train_dir();
    let Ok(entries) = std::fs::read_dir(&dir) else {
        println!(
            "bvh_read: SKIPPED, dataset not found at {} (set FINGERWALK_DATA)",
            dir.display()
        );
        return ExitCode::SUCCESS;
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")))
        .collect();
    files.sort();
    if files.is_empty() {
        println!("bvh_read: SKIPPED, no .bvh file in {}", dir.display());
        return ExitCode::SUCCESS;
    }
    let bytes: u64 = files
        .iter()
        .filter_map(|p| std::fs::metadata(p).ok())
        .map(|m| m.len())
        .sum();
    let mb = bytes as f64 / 1e6;

    // A few passes; the first also warms the page cache. The best pass is
    // the figure (it is the least disturbed by other processes).
    let passes: usize = std::env::var("BVH_BENCH_PASSES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3)
        .max(1);
    let mut best = Duration::MAX;
    let mut frames = 0usize;
    for pass in 0..passes {
        frames = 0;
        let start = Instant::now();
        for path in &files {
            match bvh::read_file(path, ReadOptions::default()) {
                Ok(m) => frames += m.frame_count(),
                Err(e) => {
                    eprintln!("bvh_read: {e}");
                    return ExitCode::FAILURE;
                }
            }
        }
        let t = start.elapsed();
        println!(
            "pass {}: {:.3} s ({:.1} MB/s)",
            pass + 1,
            t.as_secs_f64(),
            mb / t.as_secs_f64()
        );
        best = best.min(t);
    }
    let secs = best.as_secs_f64();
    println!(
        "bvh_read: {} files, {:.1} MB, {} frames, {:.3} s, {:.1} MB/s (best of {passes}, one thread)",
        files.len(),
        mb,
        frames,
        secs,
        mb / secs
    );
    if secs > 2.0 {
        println!("bvh_read: over the 2 s target");
    }
    ExitCode::SUCCESS
}
