//! Per-frame cost of the two networks in tract (one thread, batch 1), and a
//! 60 s take (1800 frames) synthesized whole. Compare with onnxruntime on
//! the same files: `tools/bench-synth.sh` runs both and prints the ratio.

use std::time::Instant;

use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::synth::{self, Model};

fn main() {
    let model = Model::builtin().expect("built-in model");
    let mx = model.meta.movement.inputs["x"].iter().product::<usize>();
    let mh = model.meta.movement.inputs["h"].iter().product::<usize>();
    let gx = model.meta.pose.inputs["x_gate"].iter().product::<usize>();
    let gh = model.meta.pose.inputs["h"].iter().product::<usize>();
    let px = model.meta.pose.inputs["x"].iter().product::<usize>();
    let x_m: Vec<f32> = (0..mx)
        .map(|i| ((i * 7919) % 13) as f32 * 0.1 - 0.6)
        .collect();
    let x_g: Vec<f32> = (0..gx)
        .map(|i| ((i * 104729) % 11) as f32 * 0.1 - 0.5)
        .collect();
    let x_p: Vec<f32> = (0..px)
        .map(|i| ((i * 1299709) % 17) as f32 * 0.1 - 0.8)
        .collect();
    let mut nets = model.raw_networks().expect("run states");
    let mut h_m = vec![0.0; mh];
    let mut h_g = vec![0.0; gh];
    let frames = 3000;
    for _ in 0..200 {
        h_m = nets.run_movement(&x_m, &h_m).expect("movement").1;
        h_g = nets.run_pose(&x_g, &h_g, &x_p).expect("pose")[1].clone();
    }
    let t0 = Instant::now();
    for _ in 0..frames {
        h_m = nets.run_movement(&x_m, &h_m).expect("movement").1;
    }
    let t1 = Instant::now();
    for _ in 0..frames {
        h_g = nets.run_pose(&x_g, &h_g, &x_p).expect("pose")[1].clone();
    }
    let t2 = Instant::now();
    let m_us = (t1 - t0).as_secs_f64() / frames as f64 * 1e6;
    let p_us = (t2 - t1).as_secs_f64() / frames as f64 * 1e6;
    println!(
        "tract 0.23, 1 thread: movement {m_us:.1} us/frame, pose {p_us:.1} us/frame, both {:.1} us/frame",
        m_us + p_us
    );
    println!(
        "parameters: movement {}, pose {}",
        model.meta.movement.parameters, model.meta.pose.parameters
    );
    let mut p = GeneratorParams::walk_with_turn();
    p.duration_secs = 60.0;
    let session = generate(&p);
    let t = Instant::now();
    let r = synth::synthesize(&model, &synth::SynthRequest::new(&session)).expect("synth");
    let secs = t.elapsed().as_secs_f64();
    println!(
        "60 s take: {} frames in {secs:.3} s ({:.1} us/frame, foot lock included)",
        r.cleaned.frame_count(),
        secs * 1e6 / r.cleaned.frame_count() as f64
    );
    // An edit in the middle of the take, re-synthesized through the cache
    // (the editor's path): the networks re-run from the last kept state
    // before the edit; posing and the foot lock run over the whole take.
    let mut cache = synth::SynthCache::default();
    cache
        .synthesize(&model, &synth::SynthRequest::new(&session))
        .expect("synth");
    let mut edit_ms = Vec::new();
    let mut preview_ms = Vec::new();
    for k in 0..5 {
        let id = session
            .contacts(fingerwalk_core::session::Foot::Left)
            .iter()
            .min_by(|a, b| {
                (a.start_secs - 30.0)
                    .abs()
                    .total_cmp(&(b.start_secs - 30.0).abs())
            })
            .map(|c| c.id)
            .expect("a contact");
        let mut editor = fingerwalk_core::session::Editor::new(session.clone());
        let delta = if k % 2 == 0 { 2.0 } else { -2.0 } / 30.0;
        editor
            .apply(fingerwalk_core::session::Edit::MoveContact {
                id,
                delta_secs: delta,
            })
            .expect("edit");
        let edited = editor.session().clone();
        let t = Instant::now();
        // What the editor shows first: the preview, exact from the start
        // to 3 s past the edit.
        let shown = std::cell::Cell::new(None);
        let preview = |_: synth::Synthesis| shown.set(Some(t.elapsed().as_secs_f64() * 1000.0));
        cache
            .synthesize(&model, &synth::SynthRequest::new(&edited).preview(&preview))
            .expect("synth");
        edit_ms.push(t.elapsed().as_secs_f64() * 1000.0);
        preview_ms.push(shown.get().expect("an edit in the middle is previewed"));
        let steps = cache.last_steps;
        if k == 0 {
            println!(
                "edit in the middle of the 60 s take: {steps} of {} network steps re-run",
                r.cleaned.frame_count() - 1
            );
        }
    }
    edit_ms.sort_by(f64::total_cmp);
    preview_ms.sort_by(f64::total_cmp);
    println!(
        "edit in the middle of the 60 s take: shown (preview exact to 3 s past the edit, whole take posed and foot-locked) in {:.1} ms (median of 5, min {:.1}, max {:.1})",
        preview_ms[2], preview_ms[0], preview_ms[4]
    );
    println!(
        "edit in the middle of the 60 s take: result in {:.1} ms (median of 5, min {:.1}, max {:.1}; full re-synthesis {:.0} ms)",
        edit_ms[2],
        edit_ms[0],
        edit_ms[4],
        secs * 1000.0
    );
    println!(
        "{{\"tract_us_per_frame\": {{\"movement\": {m_us:.2}, \"pose\": {p_us:.2}, \"both\": {:.2}}}}}",
        m_us + p_us
    );
}
