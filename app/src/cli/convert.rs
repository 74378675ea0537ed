//! `fingerwalk convert IN.bvh -o OUT.glb|.gltf|.bvh [--stats]`

use std::path::Path;
use std::time::Instant;

use fingerwalk_core::bvh;

use super::{export, peak_memory};

pub fn run(input: &Path, output: &Path, fps: Option<f32>, stats: bool) -> anyhow::Result<()> {
    // Check the output format before reading, so a typo fails fast.
    export::Format::from_path(output)?;
    export::refuse_overwriting_input(input, output)?;
    let start = Instant::now();
    let motion = bvh::read_file(input, bvh::ReadOptions::default())?;
    if motion.frame_count() == 0 {
        anyhow::bail!(
            "{}: the take has no frames: nothing to export",
            input.display()
        );
    }
    let written = export::write_motion(&motion, output, fps)?;
    if stats {
        println!(
            "frames {}  seconds {:.3}  {}",
            motion.frame_count(),
            start.elapsed().as_secs_f64(),
            peak_memory::describe()
        );
    }
    eprintln!(
        "wrote {} ({written} frames at {} fps, {} joints, {:.2} s)",
        output.display(),
        fps.unwrap_or(motion.fps()),
        motion.skeleton().len(),
        motion.duration_secs()
    );
    Ok(())
}
