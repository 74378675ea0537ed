//! `fingerwalk eval --bvh DIR [--model DIR] [--json OUT]`: each clip's
//! session is taken from the mocap, re-synthesized and compared with the
//! mocap (DESIGN.md "Metrics"). The mocap's own row is the reference; the
//! raw network output and the foot-locked output are both reported.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, bail};
use fingerwalk_core::metrics::{self, Metrics, Sums};
use fingerwalk_core::synth::{self, SynthOptions};
use fingerwalk_core::{bvh, features, mocap_session};

use super::{dataset, model_arg};

pub struct Args<'a> {
    pub bvh: &'a Path,
    pub model: Option<&'a Path>,
    pub json: Option<&'a Path>,
    /// Only the validation takes of the dataset split.
    pub validation_only: bool,
    pub limit: Option<usize>,
}

struct ClipResult {
    name: String,
    frames: usize,
    reference: Sums,
    raw: Sums,
    cleaned: Sums,
    secs: f64,
}

fn eval_clip(model: &mut synth::Model, path: &Path) -> anyhow::Result<ClipResult> {
    let start = Instant::now();
    let mocap = bvh::read_file(path, bvh::ReadOptions::default())?;
    let feats = features::compute(&mocap).with_context(|| path.display().to_string())?;
    // Errors of the later steps do not know the file: name it here.
    let named = |e: &dyn std::fmt::Display| anyhow::anyhow!("{}: {e}", path.display());
    let session = mocap_session::session_from_motion(&mocap, &feats).map_err(|e| named(&e))?;
    // Start from the clip's own first frame (pose and speed), as training
    // windows do: a run clip starts mid-stride, not from standing.
    let rig = fingerwalk_core::rig::Rig::detect(mocap.skeleton()).map_err(|e| named(&e))?;
    let layout = fingerwalk_core::pose::StateLayout::new(mocap.skeleton(), &rig);
    let dim = layout.dim();
    let first = synth::Start {
        state: layout.states(&mocap, &feats)[..dim].to_vec(),
        root_delta: feats.root_delta(0),
    };
    let result = synth::synthesize_from(
        model,
        &session,
        SynthOptions { foot_lock: true },
        Some(&first),
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let inputs = &result.inputs;
    Ok(ClipResult {
        name: mocap.name().to_string(),
        frames: inputs.len(),
        reference: metrics::evaluate(&mocap, inputs, &mocap, &feats).map_err(|e| named(&e))?,
        raw: metrics::evaluate(&result.raw, inputs, &mocap, &feats).map_err(|e| named(&e))?,
        cleaned: metrics::evaluate(&result.cleaned, inputs, &mocap, &feats)
            .map_err(|e| named(&e))?,
        secs: start.elapsed().as_secs_f64(),
    })
}

fn row(label: &str, m: &Metrics) -> String {
    let v = m.values();
    format!(
        "{label:<44} {:>8.3} {:>8.3} {:>9.2} {:>8.2} {:>8.2} {:>8.2}",
        v[0], v[1], v[2], v[3], v[4], v[5]
    )
}

pub fn run(a: Args<'_>) -> anyhow::Result<()> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(a.bvh)
        .with_context(|| format!("{}: cannot read the folder", a.bvh.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| fingerwalk_core::FileKind::Bvh.matches(p))
        .filter(|p| {
            !a.validation_only
                || p.file_stem().is_some_and(|s| {
                    dataset::is_validation(&s.to_string_lossy(), dataset::DEFAULT_VAL_FRACTION)
                })
        })
        .collect();
    files.sort();
    if let Some(n) = a.limit {
        files.truncate(n);
    }
    if files.is_empty() {
        bail!(
            "{}: no {}.bvh files",
            a.bvh.display(),
            if a.validation_only { "validation " } else { "" }
        );
    }
    let start = Instant::now();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(files.len());
    let mut results: Vec<Option<anyhow::Result<ClipResult>>> =
        (0..files.len()).map(|_| None).collect();
    let model_dir = a.model.map(Path::to_path_buf);
    std::thread::scope(|s| -> anyhow::Result<()> {
        let mut handles = Vec::new();
        for t in 0..threads {
            let files = &files;
            let model_dir = model_dir.clone();
            handles.push(s.spawn(
                move || -> anyhow::Result<Vec<(usize, anyhow::Result<ClipResult>)>> {
                    let mut model = model_arg::load(model_dir.as_deref())?;
                    Ok((t..files.len())
                        .step_by(threads)
                        .map(|i| {
                            let r = eval_clip(&mut model, &files[i]);
                            eprintln!(
                                "eval: {}",
                                files[i]
                                    .file_name()
                                    .map(|n| n.to_string_lossy())
                                    .unwrap_or_default()
                            );
                            (i, r)
                        })
                        .collect())
                },
            ));
        }
        for h in handles {
            let out = h
                .join()
                .map_err(|_| anyhow::anyhow!("an eval thread panicked"))??;
            for (i, r) in out {
                results[i] = Some(r);
            }
        }
        Ok(())
    })?;
    let mut clips = Vec::new();
    for r in results {
        clips.push(r.ok_or_else(|| anyhow::anyhow!("a clip was not evaluated"))??);
    }
    let (mut reference, mut raw, mut cleaned) = (Sums::default(), Sums::default(), Sums::default());
    for c in &clips {
        reference.add(&c.reference);
        raw.add(&c.raw);
        cleaned.add(&c.cleaned);
    }
    let frames: usize = clips.iter().map(|c| c.frames).sum();
    println!(
        "{:<44} {:>8} {:>8} {:>9} {:>8} {:>8} {:>8}",
        "clip (synth, foot-locked)", "skate", "F1", "place", "facing", "drift", "mpjpe"
    );
    println!(
        "{:<44} {:>8} {:>8} {:>9} {:>8} {:>8} {:>8}",
        "", "cm/frame", "", "cm", "deg", "cm/m", "cm"
    );
    for c in &clips {
        println!("{}", row(&c.name, &c.cleaned.metrics()));
    }
    println!("{}", "-".repeat(44 + 6 * 9 + 1));
    println!("{}", row("reference (mocap)", &reference.metrics()));
    println!("{}", row("synth_raw (networks only)", &raw.metrics()));
    println!("{}", row("synth (foot-locked)", &cleaned.metrics()));
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{} clips, {} frames, {:.1} s ({:.0} frames/s over {} threads)",
        clips.len(),
        frames,
        secs,
        frames as f64 / secs,
        threads
    );
    if let Some(path) = a.json {
        let obj = |m: &Metrics| {
            let mut o = serde_json::Map::new();
            for (k, v) in metrics::KEYS.iter().zip(m.values()) {
                o.insert(k.to_string(), serde_json::json!(v));
            }
            serde_json::Value::Object(o)
        };
        let json = serde_json::json!({
            "clips": clips.len(),
            "frames": frames,
            "synth": obj(&cleaned.metrics()),
            "synth_raw": obj(&raw.metrics()),
            "reference": obj(&reference.metrics()),
            "per_clip": clips.iter().map(|c| serde_json::json!({
                "name": c.name, "frames": c.frames, "seconds": c.secs,
                "synth": obj(&c.cleaned.metrics()), "synth_raw": obj(&c.raw.metrics()),
                "reference": obj(&c.reference.metrics()),
            })).collect::<Vec<_>>(),
        });
        let mut text = serde_json::to_string_pretty(&json)?;
        text.push('\n');
        fingerwalk_core::atomic::write(path, text.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
