//! Determinism across machines, as the README states it to golden-file
//! users: the same session gives the same bytes on the same machine; on
//! another CPU the export is within `CROSS_CPU_TOLERANCE_M` of it
//! (`fingerwalk diff --tolerance 1e-4`); with `--portable` it is the same
//! bytes on every x86-64 CPU.
//!
//! Another CPU is played on this one: tract picks its kernels from the
//! CPU's instruction-set features and vendor, and its knobs
//! `TRACT_CPU_ISA` (features taken away) and `TRACT_X86_KIND` (the vendor's
//! cost model) make it pick another machine's: AVX-512, FMA, AVX without
//! FMA, the generic kernels, Intel's or AMD's tiles.

#![cfg(target_arch = "x86_64")]
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};

use fingerwalk_tests::{scratch_dir, workspace_root};

mod common;
use common::{assert_ok, fw_cmd, s};

/// What the README promises between CPUs, metres (the golden tests use
/// the same): measured here at most 3.9e-5 m on a 60 s take.
const CROSS_CPU_TOLERANCE_M: &str = "1e-4";

const WITHOUT_AVX512: &str = "-avx512f,-avx512vnni,-avx512fp16,-avxvnni,-amx-int8,-amx-bf16";

/// Machines to play: a name and the tract knobs that make this CPU pick
/// that machine's kernels.
fn machines() -> Vec<(&'static str, Vec<(&'static str, String)>)> {
    let isa = |s: &str| vec![("TRACT_CPU_ISA", s.to_string())];
    vec![
        ("fma", isa(WITHOUT_AVX512)),
        ("avx", isa(&format!("{WITHOUT_AVX512},-fma,-avx2,-f16c"))),
        (
            "generic",
            isa(&format!("{WITHOUT_AVX512},-fma,-avx2,-f16c,-avx")),
        ),
        ("intel", vec![("TRACT_X86_KIND", "intel".to_string())]),
        ("amd", vec![("TRACT_X86_KIND", "amd".to_string())]),
    ]
}

/// The sample sessions, each with its name.
fn samples() -> Vec<(String, PathBuf)> {
    let mut v: Vec<(String, PathBuf)> = std::fs::read_dir(workspace_root().join("samples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let name = p
                .file_name()?
                .to_string_lossy()
                .strip_suffix(".fwalk.json")?
                .to_string();
            Some((name, p))
        })
        .collect();
    v.sort();
    assert!(v.len() >= 4, "the sample sessions");
    v
}

/// `fingerwalk [--portable] synth SESSION -o OUT` with `env`.
fn synth(session: &Path, out: &Path, env: &[(&str, String)], portable: bool) -> Vec<u8> {
    let mut c = fw_cmd(&["synth", s(session), "-o", s(out)]);
    if portable {
        c.arg("--portable");
    }
    // The machine's own kernels unless `env` says otherwise.
    c.env_remove("TRACT_CPU_ISA")
        .env_remove("TRACT_X86_KIND")
        .env_remove("FINGERWALK_PORTABLE");
    for (k, v) in env {
        c.env(k, v);
    }
    assert_ok(
        &format!("synth {} with {env:?}", session.display()),
        &c.output().unwrap(),
    );
    std::fs::read(out).unwrap()
}

#[test]
fn exports_on_other_cpus_stay_within_the_stated_tolerance() {
    let dir = scratch_dir("determinism-cross-cpu");
    let mut differed = 0;
    for (stem, session) in samples() {
        let here = dir.join(format!("{stem}_here.glb"));
        let first = synth(&session, &here, &[], false);
        let again = synth(&session, &dir.join(format!("{stem}_again.glb")), &[], false);
        assert!(
            first == again,
            "{stem}: two runs on this machine gave different bytes"
        );
        for (name, env) in machines() {
            let there = dir.join(format!("{stem}_{name}.glb"));
            let bytes = synth(&session, &there, &env, false);
            differed += usize::from(bytes != first);
            let d = fw_cmd(&[
                "diff",
                s(&here),
                s(&there),
                "--tolerance",
                CROSS_CPU_TOLERANCE_M,
            ])
            .output()
            .unwrap();
            let report = String::from_utf8_lossy(&d.stdout);
            eprintln!("{stem} on {name}: {}", report.trim());
            assert!(
                d.status.success(),
                "{stem} on the {name} kernels is not within {CROSS_CPU_TOLERANCE_M} m: {report}"
            );
        }
    }
    // Where this CPU has FMA, the other families are other arithmetic: if
    // no export differed, the knobs did not reach tract and nothing above
    // was tested.
    if std::arch::is_x86_feature_detected!("fma") {
        assert!(differed > 0, "every kernel family gave the same bytes");
    }
}

#[test]
fn portable_exports_are_the_same_bytes_whatever_the_cpu() {
    let dir = scratch_dir("determinism-portable");
    for (stem, session) in samples() {
        let want = synth(&session, &dir.join(format!("{stem}_p.glb")), &[], true);
        for (name, env) in machines() {
            let got = synth(
                &session,
                &dir.join(format!("{stem}_p_{name}.glb")),
                &env,
                true,
            );
            assert!(
                got == want,
                "{stem}: --portable on the {name} machine gave other bytes"
            );
        }
        // The environment variable is the same switch.
        let by_env = synth(
            &session,
            &dir.join(format!("{stem}_p_env.glb")),
            &[("FINGERWALK_PORTABLE", "1".to_string())],
            false,
        );
        assert!(
            by_env == want,
            "{stem}: FINGERWALK_PORTABLE=1 is not --portable"
        );
    }
}
