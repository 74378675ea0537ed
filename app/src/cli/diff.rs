//! `fingerwalk diff A B [--tolerance T]`: compares two exports (glTF or BVH)
//! by evaluated joint positions and rotations frame by frame. Exit status 1
//! when the worst position difference is over the tolerance (metres).

use std::path::Path;

use fingerwalk_core::compare::compare;
use fingerwalk_core::{Motion, bvh};

/// Reads an export of any supported format.
pub fn read_any(path: &Path) -> anyhow::Result<Motion> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("bvh") => Ok(bvh::read_file(path, bvh::ReadOptions::default())?),
        Some("glb") => {
            check_glb_magic(path)?;
            Ok(fingerwalk_exporters::gltf_reader::read_file(path)?)
        }
        Some("gltf") => Ok(fingerwalk_exporters::gltf_reader::read_file(path)?),
        _ => anyhow::bail!(
            "{}: unknown format (expected .glb, .gltf or .bvh)",
            path.display()
        ),
    }
}

/// A `.glb` that does not start with the `glTF` magic is not a binary glTF
/// at all (a PNG renamed, a truncated download): say so, rather than let
/// the reader fall back to JSON and report "expected value at line 1".
fn check_glb_magic(path: &Path) -> anyhow::Result<()> {
    use std::io::Read as _;
    let mut magic = [0u8; 4];
    let read = std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut magic))
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::UnexpectedEof => {
                anyhow::anyhow!(
                    "{}: not a binary glTF file (shorter than its header)",
                    path.display()
                )
            }
            _ => anyhow::anyhow!("{}: {e}", path.display()),
        });
    read?;
    if &magic != b"glTF" {
        anyhow::bail!(
            "{}: not a binary glTF file (it does not start with \"glTF\")",
            path.display()
        );
    }
    Ok(())
}

pub fn run(a: &Path, b: &Path, tolerance: f32) -> anyhow::Result<bool> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        anyhow::bail!("--tolerance must be a non-negative number of metres, got {tolerance}");
    }
    let ma = read_any(a)?;
    let mb = read_any(b)?;
    let r = compare(&ma, &mb)
        .map_err(|e| anyhow::anyhow!("{} vs {}: {e}", a.display(), b.display()))?;
    let ok = r.max_position_m <= tolerance;
    println!(
        "{} frames, {} joints: worst position {:.3e} m ({} at frame {}), worst rotation {:.3e} rad ({} at frame {}), mean position {:.3e} m; tolerance {:.1e} m: {}",
        r.frames,
        r.joints,
        r.max_position_m,
        r.max_position_at.1,
        r.max_position_at.0,
        r.max_rotation_rad,
        r.max_rotation_at.1,
        r.max_rotation_at.0,
        r.mean_position_m,
        tolerance,
        if ok { "same" } else { "DIFFERENT" }
    );
    Ok(ok)
}
