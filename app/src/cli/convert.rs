//! `fingerwalk convert IN.bvh -o OUT.glb|.gltf|.bvh`

use std::path::Path;

use fingerwalk_core::bvh;

use super::export;

pub fn run(input: &Path, output: &Path) -> anyhow::Result<()> {
    // Check the output format before reading, so a typo fails fast.
    export::Format::from_path(output)?;
    let motion = bvh::read_file(input, bvh::ReadOptions::default())?;
    export::write_motion(&motion, output)?;
    eprintln!(
        "wrote {} ({} frames, {} joints, {:.2} s)",
        output.display(),
        motion.frame_count(),
        motion.skeleton().len(),
        motion.duration_secs()
    );
    Ok(())
}
