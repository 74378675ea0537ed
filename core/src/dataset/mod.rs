//! The training-data contract: network inputs and targets for every frame
//! of every BVH take of a folder, in one safetensors file the trainer
//! reads, with a JSON beside it (layout, skeleton, styles, clips). It sits
//! beside the inference inputs ([`crate::synth::inputs`]) and computes its
//! features with the same code ([`crate::features`], [`crate::pose`]), so
//! that what the networks learn from is what they are given.
//!
//! The split into training and validation is by take (a whole file goes to
//! one side), chosen by a stable hash of the take's name
//! ([`crate::hash::fnv1a`]) so that it does not change when files are
//! added.

mod safetensors;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::features::{self, ContactParams, FEATURE_VERSION};
use crate::labels::parse_clip_name;
use crate::pose::StateLayout;
use crate::rig::Rig;
use crate::work_queue::{self, WorkerPanicked};
use crate::{Motion, atomic, bvh};

use safetensors::Tensors;

/// The validation fraction of `fingerwalk dataset` and `fingerwalk eval`.
pub const DEFAULT_VAL_FRACTION: f32 = 0.1;

/// Why no dataset was written. Each message names the file or take.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The validation fraction is outside `[0, 1)`.
    #[error("--val-fraction must be in [0, 1), got {0}")]
    BadFraction(f32),
    /// The input folder cannot be listed.
    #[error("{}: cannot read the folder: {source}", path.display())]
    ReadDir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The input folder holds no `.bvh` file.
    #[error("{}: no .bvh files", .0.display())]
    NoTakes(PathBuf),
    /// A take with fewer than two frames has no motion to learn.
    #[error("{}: fewer than 2 frames", .0.display())]
    TooShort(PathBuf),
    /// A take that does not parse, or whose skeleton has no feet to find.
    #[error("{}: {source}", path.display())]
    Clip {
        path: PathBuf,
        #[source]
        source: crate::Error,
    },
    /// Two takes on different skeletons.
    #[error("{clip}: its skeleton differs from {first}'s; one dataset needs one skeleton")]
    SkeletonDiffers { clip: String, first: String },
    /// An output that cannot be written.
    #[error(transparent)]
    Write(crate::Error),
    /// A worker thread panicked (a bug).
    #[error(transparent)]
    Worker(#[from] WorkerPanicked),
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    pub clips: usize,
    pub validation_clips: usize,
    pub frames: usize,
    pub state_dim: usize,
    pub styles: usize,
    pub safetensors: PathBuf,
    pub json: PathBuf,
}

/// Whether the take `name` belongs to the validation side of a split that
/// keeps `fraction` of the takes for validation.
pub fn is_validation(name: &str, fraction: f32) -> bool {
    (crate::hash::fnv1a(name.as_bytes()) % 10_000) as f32 / 10_000.0 < fraction
}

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

fn process(path: &Path) -> Result<Clip, DatasetError> {
    let clip_error = |source: crate::Error| DatasetError::Clip {
        path: path.to_path_buf(),
        source,
    };
    let motion = bvh::read_file(path, bvh::ReadOptions::default()).map_err(clip_error)?;
    if motion.frame_count() < 2 {
        return Err(DatasetError::TooShort(path.to_path_buf()));
    }
    let feats = features::compute(&motion).map_err(clip_error)?;
    let rig = Rig::detect(motion.skeleton()).map_err(clip_error)?;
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

/// Writes the dataset of every `.bvh` take in `dir` to `output`
/// ([`output_paths`]), on `threads` threads (one per core when `None`).
/// `progress(done, total)` is called after each take.
pub fn write(
    dir: &Path,
    output: &Path,
    val_fraction: f32,
    threads: Option<usize>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Written, DatasetError> {
    if !(0.0..1.0).contains(&val_fraction) {
        return Err(DatasetError::BadFraction(val_fraction));
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|source| DatasetError::ReadDir {
            path: dir.to_path_buf(),
            source,
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| crate::FileKind::Bvh.matches(p))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(DatasetError::NoTakes(dir.to_path_buf()));
    }
    let total = files.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Clip>>> = Mutex::new((0..total).map(|_| None).collect());
    work_queue::run(
        total,
        work_queue::threads_for(total, threads),
        "dataset",
        || Ok::<(), DatasetError>(()),
        |_, i| {
            let clip = process(&files[i])?;
            if let Ok(mut s) = slots.lock() {
                s[i] = Some(clip);
            }
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                total,
            );
            Ok(())
        },
    )?;
    let clips: Vec<Clip> = slots
        .into_inner()
        .unwrap_or_default()
        .into_iter()
        .collect::<Option<_>>()
        .ok_or_else(|| WorkerPanicked {
            what: "dataset".to_owned(),
        })?;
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
            return Err(DatasetError::SkeletonDiffers {
                clip: c.name.clone(),
                first: clips[0].name.clone(),
            });
        }
    }
    let rig = Rig::detect(&reference).map_err(|source| DatasetError::Clip {
        path: files[0].clone(),
        source,
    })?;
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
    atomic::write_with(&st_path, |w| t.write(w, &metadata)).map_err(DatasetError::Write)?;
    let mut text = serde_json::to_string_pretty(&meta).unwrap_or_default();
    text.push('\n');
    atomic::write(&json_path, text.as_bytes()).map_err(DatasetError::Write)?;
    let n_val = val.iter().filter(|v| **v).count();
    Ok(Written {
        clips: clips.len(),
        validation_clips: n_val,
        frames,
        state_dim: sdim,
        styles: styles.len(),
        safetensors: st_path,
        json: json_path,
    })
}

/// `OUT.safetensors` and `OUT.json` from `-o OUT` (with or without the
/// `.safetensors` extension).
pub fn output_paths(output: &Path) -> (PathBuf, PathBuf) {
    let base = if crate::FileKind::Safetensors.matches(output) {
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
