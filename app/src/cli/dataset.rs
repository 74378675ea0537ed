//! `fingerwalk dataset --bvh DIR -o OUT [--val-fraction F]`: network inputs
//! and targets for every frame of every clip, in one safetensors file the
//! trainer reads, with a JSON beside it (layout, skeleton, styles, clips).
//!
//! The split into training and validation is by take (a whole file goes to
//! one side), chosen by a stable hash of the file name so that it does not
//! change when files are added.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, bail};
use fingerwalk_core::features::{self, ContactParams, FEATURE_VERSION};
use fingerwalk_core::labels::parse_clip_name;
use fingerwalk_core::pose::StateLayout;
use fingerwalk_core::rig::Rig;
use fingerwalk_core::{Motion, bvh};

use crate::safetensors::Tensors;

/// One clip's arrays.
struct Clip {
    name: String,
    style: Option<String>,
    content: Option<String>,
    frames: usize,
    state: Vec<f32>,
    root_delta: Vec<f32>,
    contact: Vec<f32>,
    foot_pad: Vec<f32>,
    yaw: Vec<f32>,
    motion: Motion,
}

/// The validation fraction of `fingerwalk dataset` and `fingerwalk eval`.
pub const DEFAULT_VAL_FRACTION: f32 = 0.1;

/// FNV-1a: a stable hash for the split (std's hasher may change).
fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf29ce484222325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}

pub fn is_validation(name: &str, fraction: f32) -> bool {
    (fnv1a(name) % 10_000) as f32 / 10_000.0 < fraction
}

fn process(path: &Path) -> anyhow::Result<Clip> {
    let motion = bvh::read_file(path, bvh::ReadOptions::default())?;
    if motion.frame_count() < 2 {
        bail!("{}: fewer than 2 frames", path.display());
    }
    let feats = features::compute(&motion).with_context(|| path.display().to_string())?;
    let rig = Rig::detect(motion.skeleton())?;
    let layout = StateLayout::new(motion.skeleton(), &rig);
    let n = motion.frame_count();
    let labels = parse_clip_name(motion.name());
    let mut root_delta = Vec::with_capacity(n * 3);
    let mut contact = Vec::with_capacity(n * 2);
    let mut foot_pad = Vec::with_capacity(n * 4);
    for i in 0..n {
        root_delta.extend_from_slice(&feats.root_delta(i));
        for k in 0..2 {
            contact.push(if feats.contacts[k][i] { 1.0 } else { 0.0 });
        }
        for k in 0..2 {
            foot_pad.extend_from_slice(&feats.contact_pad[k][i].to_array());
        }
    }
    Ok(Clip {
        name: motion.name().to_string(),
        style: labels.as_ref().map(|l| l.style.clone()),
        content: labels.map(|l| l.content),
        frames: n,
        state: layout.states(&motion, &feats),
        root_delta,
        contact,
        foot_pad,
        yaw: feats.yaw.clone(),
        motion,
    })
}

fn mean_std(
    data: &[f32],
    width: usize,
    rows: impl Iterator<Item = usize> + Clone,
) -> (Vec<f32>, Vec<f32>) {
    let mut sum = vec![0f64; width];
    let mut sq = vec![0f64; width];
    let mut count = 0f64;
    for r in rows {
        for (k, &v) in data[r * width..(r + 1) * width].iter().enumerate() {
            sum[k] += v as f64;
            sq[k] += (v as f64) * (v as f64);
        }
        count += 1.0;
    }
    let count = count.max(1.0);
    let mean: Vec<f32> = sum.iter().map(|s| (s / count) as f32).collect();
    let std: Vec<f32> = sq
        .iter()
        .zip(&mean)
        .map(|(q, m)| ((q / count - (*m as f64).powi(2)).max(0.0).sqrt() as f32).max(1e-3))
        .collect();
    (mean, std)
}

pub fn run(dir: &Path, output: &Path, val_fraction: f32) -> anyhow::Result<()> {
    if !(0.0..1.0).contains(&val_fraction) {
        bail!("--val-fraction must be in [0, 1), got {val_fraction}");
    }
    let start = Instant::now();
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot read the folder", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| fingerwalk_core::FileKind::Bvh.matches(p))
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("{}: no .bvh files", dir.display());
    }
    // Both cores: split the file list in two interleaved halves.
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(4);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = files.len();
    let mut results: Vec<Option<anyhow::Result<Clip>>> = (0..total).map(|_| None).collect();
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let files = &files;
                let done = &done;
                s.spawn(move || {
                    let mut out = Vec::new();
                    for i in (t..files.len()).step_by(threads) {
                        out.push((i, process(&files[i])));
                        let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                        if d.is_multiple_of(100) || d == total {
                            eprintln!("dataset: {d}/{total} clips");
                        }
                    }
                    out
                })
            })
            .collect();
        for h in handles {
            if let Ok(out) = h.join() {
                for (i, r) in out {
                    results[i] = Some(r);
                }
            }
        }
    });
    let mut clips = Vec::with_capacity(total);
    for r in results {
        clips.push(r.ok_or_else(|| anyhow::anyhow!("a worker thread failed"))??);
    }
    let reference = clips[0].motion.skeleton().clone();
    for c in &clips {
        let sk = c.motion.skeleton();
        let same = sk.len() == reference.len()
            && sk
                .joints()
                .iter()
                .zip(reference.joints())
                .all(|(a, b)| a.name == b.name);
        if !same {
            bail!(
                "{}: its skeleton differs from {}'s; one dataset needs one skeleton",
                c.name,
                clips[0].name
            );
        }
    }
    let rig = Rig::detect(&reference)?;
    let layout = StateLayout::new(&reference, &rig);
    let sdim = layout.dim();

    // Style vocabulary: sorted, index 0 reserved for "no style".
    let mut styles: Vec<String> = clips.iter().filter_map(|c| c.style.clone()).collect();
    styles.sort();
    styles.dedup();
    let style_id = |s: &Option<String>| -> i32 {
        s.as_ref()
            .and_then(|s| styles.iter().position(|x| x == s))
            .map_or(0, |i| i as i32 + 1)
    };

    let frames: usize = clips.iter().map(|c| c.frames).sum();
    let mut t = Tensors::default();
    let cat = |f: &dyn Fn(&Clip) -> &Vec<f32>| -> Vec<f32> {
        clips.iter().flat_map(|c| f(c).iter().copied()).collect()
    };
    let state = cat(&|c| &c.state);
    let root_delta = cat(&|c| &c.root_delta);
    let foot_pad = cat(&|c| &c.foot_pad);
    let mut clip_start = vec![0i32];
    for c in &clips {
        clip_start.push(clip_start.last().copied().unwrap_or(0) + c.frames as i32);
    }
    let val: Vec<bool> = clips
        .iter()
        .map(|c| is_validation(&c.name, val_fraction))
        .collect();
    let train_rows = clips
        .iter()
        .enumerate()
        .filter(|(i, _)| !val[*i])
        .flat_map(|(i, c)| (clip_start[i] as usize)..(clip_start[i] as usize + c.frames));
    let (state_mean, state_std) = mean_std(&state, sdim, train_rows.clone());
    let (rd_mean, rd_std) = mean_std(&root_delta, 3, train_rows.clone());
    let (pad_mean, pad_std) = mean_std(&foot_pad, 4, train_rows);
    t.f32("state", &[frames, sdim], state);
    t.f32("root_delta", &[frames, 3], root_delta);
    t.f32("contact", &[frames, 2], cat(&|c| &c.contact));
    t.f32("foot_pad", &[frames, 4], foot_pad);
    t.f32("yaw", &[frames], cat(&|c| &c.yaw));
    t.i32("clip_start", &[clips.len() + 1], clip_start);
    t.i32(
        "clip_style",
        &[clips.len()],
        clips.iter().map(|c| style_id(&c.style)).collect(),
    );
    t.i32(
        "clip_is_val",
        &[clips.len()],
        val.iter().map(|&v| v as i32).collect(),
    );
    t.f32("state_mean", &[sdim], state_mean);
    t.f32("state_std", &[sdim], state_std);
    t.f32("root_delta_mean", &[3], rd_mean);
    t.f32("root_delta_std", &[3], rd_std);
    t.f32("foot_pad_mean", &[4], pad_mean);
    t.f32("foot_pad_std", &[4], pad_std);
    let offsets: Vec<f32> = layout
        .joints
        .iter()
        .flat_map(|&j| reference.joint(j).offset.to_array())
        .collect();
    t.f32("offsets", &[layout.joint_count(), 3], offsets);
    t.i32(
        "parents",
        &[layout.joint_count()],
        layout
            .parents
            .iter()
            .map(|p| p.map_or(-1, |p| p as i32))
            .collect(),
    );

    let state_index = |j: usize| layout.joints.iter().position(|&x| x == j);
    let meta = serde_json::json!({
        "format": "fingerwalk-dataset",
        "feature_version": FEATURE_VERSION,
        "fps": clips[0].motion.fps(),
        "frames": frames,
        "clips": clips.iter().zip(&val).map(|(c, v)| serde_json::json!({
            "name": c.name, "frames": c.frames, "style": c.style, "content": c.content,
            "split": if *v { "val" } else { "train" },
        })).collect::<Vec<_>>(),
        "val_fraction": val_fraction,
        "styles": styles,
        "style_note": "style id 0 is 'no style'; id i > 0 is styles[i - 1]",
        "state": {
            "dim": sdim,
            "segments": layout.segments().iter().map(|(n, o, l)| serde_json::json!({"name": n, "offset": o, "len": l})).collect::<Vec<_>>(),
            "joints": layout.joints.iter().map(|&j| reference.joint(j).name.clone()).collect::<Vec<_>>(),
            "parents": layout.parents,
        },
        "skeleton": {
            "joints": reference.joints().iter().map(|j| serde_json::json!({
                "name": j.name, "parent": j.parent, "offset": j.offset.to_array(), "end_site": j.end_site.map(|e| e.to_array()),
            })).collect::<Vec<_>>(),
        },
        "feet": {
            "ankles": rig.ankles.map(state_index),
            "toes": rig.toes.map(state_index),
            "order": ["left", "right"],
        },
        "contact_params": format!("{:?}", ContactParams::default()),
        "tensors": {
            "state": "[F, dim] character state at each frame (character frame of that frame)",
            "root_delta": "[F, 3] (dx_left, dz_forward, dyaw) from frame t to t+1 in the frame of t",
            "contact": "[F, 2] foot contact flags (left, right)",
            "foot_pad": "[F, 4] foot ground points in pad coordinates (x right, y forward) of that frame, left then right; in contact, the contact's world spot (the mean of its ground points) held as a finger is",
            "yaw": "[F] smoothed facing yaw, world radians, unwrapped per clip",
            "clip_start": "[C + 1] first frame of each clip",
        },
    });
    let (st_path, json_path) = output_paths(output);
    let mut metadata = BTreeMap::new();
    metadata.insert("format".to_string(), "fingerwalk-dataset".to_string());
    metadata.insert("feature_version".to_string(), FEATURE_VERSION.to_string());
    fingerwalk_core::atomic::write_with(&st_path, |w| t.write(w, &metadata))?;
    let mut text = serde_json::to_string_pretty(&meta)?;
    text.push('\n');
    fingerwalk_core::atomic::write(&json_path, text.as_bytes())?;
    let n_val = val.iter().filter(|v| **v).count();
    eprintln!(
        "dataset: {} clips ({} train, {} val), {} frames, state dim {}, {} styles, {:.1} s -> {}",
        clips.len(),
        clips.len() - n_val,
        n_val,
        frames,
        sdim,
        styles.len(),
        start.elapsed().as_secs_f32(),
        st_path.display()
    );
    Ok(())
}

/// `OUT.safetensors` and `OUT.json` from `-o OUT` (with or without the
/// `.safetensors` extension).
pub fn output_paths(output: &Path) -> (PathBuf, PathBuf) {
    let base = if fingerwalk_core::FileKind::Safetensors.matches(output) {
        output.with_extension("")
    } else {
        output.to_path_buf()
    };
    let name = base
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    (
        base.with_file_name(format!("{name}.safetensors")),
        base.with_file_name(format!("{name}.json")),
    )
}
