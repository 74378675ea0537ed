//! A 60 s take (1800 frames) rendered at 1280x720 with the default options
//! (follow camera, 2x2 supersampling) and encoded as PNG on every core, as
//! `fingerwalk render` does (without the disk writes). Prints the time.
//! RENDER_BENCH_FRAMES and RENDER_BENCH_THREADS change the frame and
//! thread counts.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::synth::{self, Model};
use fingerwalk_exporters::render::{self, RenderOptions, Scene};

fn main() {
    let frames: usize = std::env::var("RENDER_BENCH_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1800);
    let mut p = GeneratorParams::walk_with_turn();
    p.duration_secs = (frames.max(2) - 1) as f32 / 30.0;
    let session = generate(&p);
    let model = Model::builtin().expect("model");
    let r = synth::synthesize(&model, &synth::SynthRequest::new(&session)).expect("synth");
    let contacts = r.contacts();
    let scene = Scene::new(&r.cleaned, Some(&contacts));
    let opts = RenderOptions::default();
    let n = r.cleaned.frame_count().min(frames);
    let next = AtomicUsize::new(0);
    let bytes = AtomicUsize::new(0);
    // RENDER_BENCH_THREADS=1 gives the time of one core (for a machine
    // whose other core is busy).
    let threads = std::env::var("RENDER_BENCH_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |t| t.get()));
    let start = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let f = next.fetch_add(1, Ordering::Relaxed);
                    if f >= n {
                        break;
                    }
                    let (w, h, px) =
                        render::render_frame(&scene, &r.cleaned, f, &opts).expect("render");
                    let png = render::encode_png(w, h, &px).expect("png");
                    bytes.fetch_add(png.len(), Ordering::Relaxed);
                }
            });
        }
    });
    let secs = start.elapsed().as_secs_f64();
    println!(
        "render: {n} frames {}x{} in {secs:.1} s ({:.1} frames/s, {threads} threads, {:.0} KB/frame PNG)",
        opts.width,
        opts.height,
        n as f64 / secs,
        bytes.load(Ordering::Relaxed) as f64 / n as f64 / 1024.0
    );
}
