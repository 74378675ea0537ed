//! `fingerwalk synth SESSION -o OUT.glb|.gltf|.bvh [--model DIR] [--stats]`

use std::path::Path;
use std::time::Instant;

use fingerwalk_core::session::Session;
use fingerwalk_core::synth::{self, SynthOptions};

use super::{export, model_arg};

pub struct Args<'a> {
    pub session: &'a Path,
    pub output: &'a Path,
    pub model: Option<&'a Path>,
    pub stats: bool,
    pub raw: bool,
}

pub fn run(a: Args<'_>) -> anyhow::Result<()> {
    export::Format::from_path(a.output)?;
    let session = Session::load(a.session)?;
    let load_start = Instant::now();
    let mut model = model_arg::load(a.model)?;
    let load_time = load_start.elapsed();
    let result = synth::synthesize(&mut model, &session, SynthOptions { foot_lock: !a.raw })
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.session.display()))?;
    let motion = if a.raw { &result.raw } else { &result.cleaned };
    export::write_motion(motion, a.output)?;
    let frames = motion.frame_count();
    if a.stats {
        let secs = result.total_time.as_secs_f64();
        println!(
            "frames {frames}  synthesis {secs:.3} s  {:.1} us/frame  (networks {:.3} s, model load {:.3} s)",
            secs * 1e6 / frames.max(1) as f64,
            result.network_time.as_secs_f64(),
            load_time.as_secs_f64()
        );
    }
    eprintln!("wrote {} ({frames} frames)", a.output.display());
    Ok(())
}
