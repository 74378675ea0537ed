//! Finding and closing a walk cycle in a 60 s take (1800 frames), the
//! synthesis excluded: the target is 50 ms. The take is a walk
//! with a turn, synthesized once with the built-in model; then the whole of
//! `cycle::make_cycle` (every candidate window scored, the best closed,
//! feet locked over three repeats, the seam measured) is timed, in both
//! root modes, as the median of several runs.

use std::time::Instant;

use fingerwalk_core::cycle::{CycleOptions, RootMode, make_cycle};
use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::synth::{self, Model};

/// The budget for finding and closing a cycle in a 60 s take.
const TARGET_MS: f64 = 50.0;
const RUNS: usize = 15;

fn main() {
    let model = Model::builtin().expect("built-in model");
    let mut p = GeneratorParams::walk_with_turn();
    p.duration_secs = 60.0;
    let session = generate(&p);
    let s = synth::synthesize(&model, &synth::SynthRequest::new(&session)).expect("synth");
    let contacts = s.contacts();
    let motion = s.cleaned;
    for root_mode in [RootMode::InPlace, RootMode::RootMotion] {
        let options = CycleOptions {
            root_mode,
            ..Default::default()
        };
        let mut times = Vec::with_capacity(RUNS);
        let mut cycle = None;
        for _ in 0..RUNS {
            let t = Instant::now();
            let c = make_cycle(&motion, &contacts, &options).expect("a cycle");
            times.push(t.elapsed().as_secs_f64() * 1e3);
            cycle = Some(c);
        }
        times.sort_by(f64::total_cmp);
        let median = times[RUNS / 2];
        let c = cycle.expect("ran");
        println!(
            "cycle {}: {} frames take, window {}..{} ({} frames): median {median:.2} ms, min {:.2} ms, max {:.2} ms over {RUNS} runs (target <= {TARGET_MS} ms)",
            root_mode.name(),
            motion.frame_count(),
            c.window.start_frame,
            c.window.end_frame,
            c.frames(),
            times[0],
            times[RUNS - 1],
        );
        println!(
            "{{\"cycle_ms\": {{\"mode\": \"{}\", \"median\": {median:.3}, \"frames\": {}}}}}",
            root_mode.name(),
            motion.frame_count()
        );
    }
}
