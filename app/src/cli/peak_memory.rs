//! Peak resident memory of this process, for `--stats` lines: the figure
//! that shows a long take or a batch of takes does not pile up in memory.

/// The high-water mark of resident memory in MiB (`VmHWM` of
/// `/proc/self/status`); None where there is no such file (not Linux).
pub fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// `peak memory 123.4 MiB`, or `peak memory unknown` off Linux.
pub fn describe() -> String {
    match peak_mib() {
        Some(m) => format!("peak memory {m:.1} MiB"),
        None => "peak memory unknown".into(),
    }
}
