//! Atomic file writes: a crash or a full disk never leaves a partial file
//! where the user expects their output (write a temporary file beside it,
//! flush it, then rename over the target).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::{Error, Result};

/// Writes `bytes` to `path` atomically.
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    write_with(path, |f| f.write_all(bytes))
}

/// Writes through `fill` into a temporary file beside `path`, then renames
/// it over `path`. On any error, or a panic inside `fill`, the temporary
/// file is removed and `path` is left as it was.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let tmp_path = temp_path(path);
    let mut guard = TempFile(Some(tmp_path.clone()));
    let result = (|| {
        let file = std::fs::File::create(&tmp_path)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp_path, path)
    })();
    match result {
        Ok(()) => {
            guard.0 = None; // renamed: nothing left to remove
            sync_parent(path);
            Ok(())
        }
        Err(e) => Err(Error::io(path, e)), // the guard removes the temporary
    }
}

/// Shows that [`write`] can write `path`: creates and removes a temporary
/// file beside it, of the name and in the folder that the write's own
/// temporary takes. A missing or read-only folder is then found before a
/// long recording (the phone pad's take), not when its end is written.
pub fn check_writable(path: &Path) -> Result<()> {
    let tmp_path = temp_path(path);
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp_path)
        .map_err(|e| Error::io(path, e))?;
    std::fs::remove_file(&tmp_path).map_err(|e| Error::io(&tmp_path, e))
}

/// Writes several files that belong together (a `.gltf` and its `.bin`):
/// every temporary is written and flushed first, then they are renamed
/// over their targets one right after the other. A failure before the
/// renames leaves every target as it was; a crash can only land between
/// two renames (microseconds, not the time it takes to write the data),
/// which a pair written with two separate [`write`] calls widened to a
/// whole fsync.
pub fn write_files(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut guards = Vec::with_capacity(files.len());
    for &(path, bytes) in files {
        let tmp_path = temp_path(path);
        guards.push(TempFile(Some(tmp_path.clone())));
        let staged = (|| {
            let mut file = std::fs::File::create(&tmp_path)?;
            file.write_all(bytes)?;
            file.sync_all()
        })();
        staged.map_err(|e| Error::io(path, e))?;
    }
    // The renames back to back; the folders are synced after all of them
    // (a sync between two renames would widen the window to a disk flush).
    for (guard, &(path, _)) in guards.iter_mut().zip(files) {
        let tmp_path = guard.0.clone().unwrap_or_default();
        std::fs::rename(&tmp_path, path).map_err(|e| Error::io(path, e))?;
        guard.0 = None;
    }
    for &(path, _) in files {
        sync_parent(path);
    }
    Ok(())
}

/// Removes the temporary file when a write does not reach its rename:
/// on an error return and also when `fill` panics (a guard, because an
/// unwinding panic skips the cleanup code after the call).
struct TempFile(Option<PathBuf>);

impl Drop for TempFile {
    fn drop(&mut self) {
        if let Some(p) = &self.0 {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Makes the rename itself durable: without syncing the folder, a power cut
/// right after a save can bring back the old directory entry (or none).
/// Best effort: not every platform or file system lets a folder be opened.
fn sync_parent(path: &Path) {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// `.NAME.PID-N.tmp` beside the target: hidden, and unique per process and
/// per call, so two threads saving the same path never share a temporary.
fn temp_path(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}-{n}.tmp", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir()
            .join("fingerwalk-core-atomic")
            .join(format!("{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("scratch dir");
        d
    }

    /// Every name in `dir` (temporary files included).
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .expect("read dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn check_writable_leaves_nothing_and_names_a_missing_folder() {
        let dir = scratch("check");
        check_writable(&dir.join("take.fwalk.json")).expect("writable");
        assert!(names(&dir).is_empty(), "{:?}", names(&dir));
        let missing = dir.join("missing-folder").join("t.fwalk.json");
        let err = check_writable(&missing).expect_err("no folder");
        assert!(err.to_string().contains("missing-folder"), "{err}");
    }

    #[test]
    fn a_fill_that_fails_midway_leaves_the_old_file_and_no_temporary() {
        let dir = scratch("fail");
        let path = dir.join("take.glb");
        std::fs::write(&path, b"old take, complete").expect("old file");
        let err = write_with(&path, |w| {
            w.write_all(&[7u8; 100_000])?; // more than BufWriter's buffer
            Err(std::io::Error::other("disk full"))
        })
        .expect_err("the fill failed");
        assert!(err.to_string().contains("take.glb"), "{err}");
        assert_eq!(std::fs::read(&path).expect("read"), b"old take, complete");
        assert_eq!(names(&dir), ["take.glb"]);
    }

    #[test]
    fn a_fill_that_panics_midway_leaves_the_old_file_and_no_temporary() {
        let dir = scratch("panic");
        let path = dir.join("take.fwalk.json");
        std::fs::write(&path, b"{\"old\": true}").expect("old file");
        let r = std::panic::catch_unwind(|| {
            let _ = write_with(&path, |w| {
                w.write_all(&[b' '; 100_000])?;
                panic!("a bug in the exporter");
            });
        });
        assert!(r.is_err(), "the panic came through");
        assert_eq!(std::fs::read(&path).expect("read"), b"{\"old\": true}");
        assert_eq!(names(&dir), ["take.fwalk.json"]);
    }

    #[test]
    fn a_complete_write_replaces_the_file_and_leaves_nothing_else() {
        let dir = scratch("ok");
        let path = dir.join("out.bvh");
        std::fs::write(&path, b"old").expect("old file");
        write(&path, b"new contents").expect("write");
        assert_eq!(std::fs::read(&path).expect("read"), b"new contents");
        assert_eq!(names(&dir), ["out.bvh"]);
        // A missing folder is an error naming the target, not a panic.
        let e = write(&dir.join("no/such/dir.bvh"), b"x").expect_err("no folder");
        assert!(e.to_string().contains("dir.bvh"), "{e}");
    }

    #[test]
    fn a_pair_is_written_whole_or_not_at_all() {
        let dir = scratch("pair");
        let (gltf, bin) = (dir.join("a.gltf"), dir.join("a.bin"));
        std::fs::write(&gltf, b"old json").expect("old");
        std::fs::write(&bin, b"old bin").expect("old");
        // The second target cannot be written (its folder is missing):
        // neither target changes and no temporary is left.
        let e = write_files(&[(&bin, b"new bin"), (&dir.join("no/a.gltf"), b"x")])
            .expect_err("missing folder");
        assert!(e.to_string().contains("a.gltf"), "{e}");
        assert_eq!(std::fs::read(&bin).expect("read"), b"old bin");
        assert_eq!(names(&dir), ["a.bin", "a.gltf"]);
        write_files(&[(&bin, b"new bin"), (&gltf, b"new json")]).expect("write");
        assert_eq!(std::fs::read(&bin).expect("read"), b"new bin");
        assert_eq!(std::fs::read(&gltf).expect("read"), b"new json");
        assert_eq!(names(&dir), ["a.bin", "a.gltf"]);
    }

    #[test]
    fn temporaries_are_unique_per_call() {
        let p = Path::new("/x/y.glb");
        assert_ne!(temp_path(p), temp_path(p));
        let name = temp_path(p)
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        assert!(
            name.starts_with(".y.glb.") && name.ends_with(".tmp"),
            "{name}"
        );
    }
}
