//! A model: the two ONNX networks and the metadata that says how to feed
//! them (feature layout and version, skeleton, state layout, styles). The
//! metadata is checked against this code's feature layout at load, so a
//! model trained for other features is refused with a clear message.

use std::path::{Path, PathBuf};

use glam::Vec3;
use serde::Deserialize;

use super::onnx::{NetState, Network};
use crate::features::FEATURE_VERSION;
use crate::pose::StateLayout;
use crate::rig::Rig;
use crate::{Joint, Skeleton};

/// The input layout this code builds (names and sizes, in order); a model
/// must declare exactly this (the style size comes from its vocabulary).
pub const CONTACT_DIM: usize = 6;
pub const TARGET_DIM: usize = 2;

/// Errors of loading a model.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// Model metadata or a network that does not fit: the file and what is wrong.
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
    /// A model file that cannot be read.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

#[derive(Clone, Debug, Deserialize)]
pub struct NetMeta {
    pub file: String,
    pub inputs: std::collections::BTreeMap<String, Vec<usize>>,
    pub outputs: std::collections::BTreeMap<String, Vec<usize>>,
    pub parameters: usize,
    #[serde(default)]
    pub x_layout: Vec<(String, usize)>,
    #[serde(default)]
    pub x_gate_layout: Vec<(String, usize)>,
    #[serde(default)]
    pub experts: usize,
}

#[derive(Clone, Debug, Deserialize)]
pub struct StateMeta {
    pub dim: usize,
    pub joints: Vec<String>,
    pub parents: Vec<Option<usize>>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct JointMeta {
    pub name: String,
    pub parent: Option<usize>,
    pub offset: [f32; 3],
    pub end_site: Option<[f32; 3]>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct SkeletonMeta {
    pub joints: Vec<JointMeta>,
}

/// `model.json`.
#[derive(Clone, Debug, Deserialize)]
pub struct ModelMeta {
    pub format: String,
    pub feature_version: u32,
    pub name: String,
    pub fps: f32,
    pub lookahead_frames: usize,
    pub max_turn_rad: f32,
    pub styles: Vec<String>,
    pub initial_state: Vec<f32>,
    pub state: StateMeta,
    pub skeleton: SkeletonMeta,
    pub movement: NetMeta,
    pub pose: NetMeta,
    #[serde(default)]
    pub training: serde_json::Value,
}

/// The metadata file and the two networks' bytes.
#[derive(Clone, Debug)]
pub struct ModelFiles {
    pub meta_json: Vec<u8>,
    pub movement_onnx: Vec<u8>,
    pub pose_onnx: Vec<u8>,
    /// Where the files came from (a folder, or `<built-in>`), for messages.
    pub origin: PathBuf,
}

/// The model shipped in `models/`, embedded in the binary.
/// The built-in model's `model.json` (read alone by the retargeting, for
/// the model skeleton's standing pose).
pub const BUILTIN_META_JSON: &[u8] = include_bytes!("../../../models/model.json");

pub fn builtin_files() -> ModelFiles {
    ModelFiles {
        meta_json: BUILTIN_META_JSON.to_vec(),
        movement_onnx: include_bytes!("../../../models/movement.onnx").to_vec(),
        pose_onnx: include_bytes!("../../../models/pose.onnx").to_vec(),
        origin: PathBuf::from("<built-in model>"),
    }
}

impl ModelFiles {
    /// Reads `model.json` and the networks it names from a folder.
    pub fn from_dir(dir: &Path) -> Result<Self, ModelError> {
        let read =
            |p: PathBuf| std::fs::read(&p).map_err(|source| ModelError::Io { path: p, source });
        let meta_path = dir.join("model.json");
        let meta_json = read(meta_path.clone())?;
        let meta = parse_meta(&meta_json, &meta_path)?;
        Ok(Self {
            meta_json,
            movement_onnx: read(dir.join(&meta.movement.file))?,
            pose_onnx: read(dir.join(&meta.pose.file))?,
            origin: dir.to_path_buf(),
        })
    }
}

fn parse_meta(bytes: &[u8], path: &Path) -> Result<ModelMeta, ModelError> {
    let invalid = |message: String| ModelError::Invalid {
        path: path.to_path_buf(),
        message,
    };
    let meta: ModelMeta =
        serde_json::from_slice(bytes).map_err(|e| invalid(format!("bad model metadata: {e}")))?;
    if meta.format != "fingerwalk-model" {
        return Err(invalid(format!(
            "not a fingerwalk model (format '{}')",
            meta.format
        )));
    }
    if meta.feature_version != FEATURE_VERSION {
        return Err(invalid(format!(
            "the model was trained for feature layout version {}, this fingerwalk computes version {FEATURE_VERSION}; retrain it or use a matching fingerwalk",
            meta.feature_version
        )));
    }
    Ok(meta)
}

/// What [`ModelMeta::parse_checked`] gives: the metadata and what was built
/// from it while checking it against this code's layout.
#[derive(Debug)]
pub struct CheckedMeta {
    pub meta: ModelMeta,
    pub skeleton: Skeleton,
    pub layout: StateLayout,
    pub rig: Rig,
    pub shapes: MetaShapes,
}

/// The network input shapes named in the metadata (movement `x`, `h`; pose
/// `x_gate`, `h`, `x`).
#[derive(Clone, Debug)]
pub struct MetaShapes {
    pub mx: Vec<usize>,
    pub mh: Vec<usize>,
    pub gx: Vec<usize>,
    pub gh: Vec<usize>,
    pub px: Vec<usize>,
}

impl ModelMeta {
    /// Parses `model.json` and runs every check of [`Model::load`] that comes
    /// before the networks are read: format, feature version, skeleton, rig,
    /// state layout, input layouts and shapes. Pure (no files, no tract), so
    /// it can be fuzzed and tested on its own; `path` is only for messages.
    pub fn parse_checked(json: &[u8], path: &Path) -> Result<CheckedMeta, ModelError> {
        let meta = parse_meta(json, path)?;
        let invalid = |message: String| ModelError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        // Skeleton and state layout, checked against this code's layout.
        let joints: Vec<Joint> = meta
            .skeleton
            .joints
            .iter()
            .map(|j| Joint {
                name: j.name.clone(),
                parent: j.parent,
                offset: Vec3::from(j.offset),
                end_site: j.end_site.map(Vec3::from),
            })
            .collect();
        let skeleton = Skeleton::new(joints).map_err(|e| invalid(e.to_string()))?;
        let rig = Rig::detect(&skeleton).map_err(|e| invalid(e.to_string()))?;
        let layout = StateLayout::new(&skeleton, &rig);
        let names: Vec<&str> = layout
            .joints
            .iter()
            .map(|&j| skeleton.joint(j).name.as_str())
            .collect();
        if meta.state.dim != layout.dim()
            || meta
                .state
                .joints
                .iter()
                .map(String::as_str)
                .ne(names.iter().copied())
            || meta.state.parents != layout.parents
        {
            return Err(invalid(format!(
                "state layout mismatch: the model has {} values over joints {:?}, this code builds {} over {:?}",
                meta.state.dim,
                meta.state.joints,
                layout.dim(),
                names
            )));
        }
        if meta.initial_state.len() != layout.dim()
            || meta.initial_state.iter().any(|v| !v.is_finite())
        {
            return Err(invalid(
                "initial_state has the wrong length or non-finite values".into(),
            ));
        }
        let s = meta.styles.len() + 1;
        let d = layout.dim();
        let expect_move = vec![
            ("root_delta_prev".to_string(), 3),
            ("contact".to_string(), CONTACT_DIM),
            ("target".to_string(), TARGET_DIM),
            ("style".to_string(), s),
        ];
        let expect_gate = vec![
            ("contact".to_string(), CONTACT_DIM),
            ("style".to_string(), s),
        ];
        let expect_pose = vec![
            ("contact".to_string(), CONTACT_DIM),
            ("target".to_string(), TARGET_DIM),
            ("state".to_string(), d),
            ("style".to_string(), s),
            ("root_delta".to_string(), 3),
        ];
        if meta.movement.x_layout != expect_move {
            return Err(invalid(format!(
                "movement input layout {:?} differs from this code's {:?}",
                meta.movement.x_layout, expect_move
            )));
        }
        if meta.pose.x_layout != expect_pose || meta.pose.x_gate_layout != expect_gate {
            return Err(invalid(format!(
                "pose input layout {:?} / {:?} differs from this code's {:?} / {:?}",
                meta.pose.x_layout, meta.pose.x_gate_layout, expect_pose, expect_gate
            )));
        }
        let shape = |net: &NetMeta, which: &str, name: &str| -> Result<Vec<usize>, ModelError> {
            let m = if which == "in" {
                &net.inputs
            } else {
                &net.outputs
            };
            m.get(name).cloned().ok_or_else(|| {
                invalid(format!(
                    "network {} has no {which}put '{name}' in the metadata",
                    net.file
                ))
            })
        };
        let mx = shape(&meta.movement, "in", "x")?;
        let mh = shape(&meta.movement, "in", "h")?;
        let gx = shape(&meta.pose, "in", "x_gate")?;
        let gh = shape(&meta.pose, "in", "h")?;
        let px = shape(&meta.pose, "in", "x")?;
        let sum: fn(&[(String, usize)]) -> usize = |l| l.iter().map(|(_, n)| n).sum();
        // Shapes come from the file: a product that overflows is refused,
        // not wrapped (or panicked on) into a wrong size.
        let size = |v: &[usize], what: &str| -> Result<usize, ModelError> {
            v.iter()
                .try_fold(1usize, |a, &b| a.checked_mul(b))
                .ok_or_else(|| invalid(format!("input shape {what} {v:?} is too large")))
        };
        if size(&mx, "movement x")? != sum(&meta.movement.x_layout)
            || size(&gx, "pose x_gate")? != sum(&meta.pose.x_gate_layout)
            || size(&px, "pose x")? != sum(&meta.pose.x_layout)
        {
            return Err(invalid(
                "input shapes disagree with the input layouts".into(),
            ));
        }
        size(&mh, "movement h")?;
        size(&gh, "pose h")?;
        Ok(CheckedMeta {
            meta,
            skeleton,
            layout,
            rig,
            shapes: MetaShapes { mx, mh, gx, gh, px },
        })
    }
}

/// The two networks called one at a time, with their own run states.
#[derive(Debug)]
pub struct RawNetworks {
    movement: NetState,
    pose: NetState,
}

impl RawNetworks {
    /// One call of the movement network: `(root_delta, h_out)`.
    pub fn run_movement(&mut self, x: &[f32], h: &[f32]) -> Result<(Vec<f32>, Vec<f32>), String> {
        let mut out = [Vec::new(), Vec::new()];
        self.movement.run(&[x, h], &mut out)?;
        let [a, b] = out;
        Ok((a, b))
    }

    /// One call of the pose network: `(state, h_out, weights)`.
    pub fn run_pose(
        &mut self,
        x_gate: &[f32],
        h: &[f32],
        x: &[f32],
    ) -> Result<[Vec<f32>; 3], String> {
        let mut out = [Vec::new(), Vec::new(), Vec::new()];
        self.pose.run(&[x_gate, h, x], &mut out)?;
        Ok(out)
    }
}

/// A loaded, checked model, ready to run.
#[derive(Debug)]
pub struct Model {
    pub meta: ModelMeta,
    pub skeleton: Skeleton,
    pub layout: StateLayout,
    pub rig: Rig,
    pub(super) movement: Network,
    pub(super) pose: Network,
    pub(super) move_hidden: Vec<usize>,
    pub(super) gate_hidden: Vec<usize>,
}

impl Model {
    /// The built-in model.
    pub fn builtin() -> Result<Self, ModelError> {
        Self::load(&builtin_files())
    }

    /// A model folder (`--model DIR`).
    pub fn from_dir(dir: &Path) -> Result<Self, ModelError> {
        Self::load(&ModelFiles::from_dir(dir)?)
    }

    pub fn style_count(&self) -> usize {
        self.meta.styles.len() + 1
    }

    /// Index of a style in the one-hot input (0 = no style).
    pub fn style_index(&self, style: Option<&str>) -> Option<usize> {
        match style {
            None => Some(0),
            Some(s) => self.meta.styles.iter().position(|x| x == s).map(|i| i + 1),
        }
    }

    /// Run states of both networks for raw calls (checks against PyTorch,
    /// the per-network benchmark), outside any stream.
    pub fn raw_networks(&self) -> Result<RawNetworks, String> {
        Ok(RawNetworks {
            movement: self.movement.spawn()?,
            pose: self.pose.spawn()?,
        })
    }

    pub fn load(files: &ModelFiles) -> Result<Self, ModelError> {
        let meta_path = files.origin.join("model.json");
        let CheckedMeta {
            meta,
            skeleton,
            layout,
            rig,
            shapes,
        } = ModelMeta::parse_checked(&files.meta_json, &meta_path)?;
        let MetaShapes { mx, mh, gx, gh, px } = shapes;
        let d = layout.dim();
        // The products cannot overflow: `parse_checked` computed them checked.
        let n = |v: &[usize]| v.iter().product::<usize>();
        let net_err = |file: &str, e: String| ModelError::Invalid {
            path: files.origin.join(file),
            message: e,
        };
        let movement = Network::load(&files.movement_onnx, &[mx, mh.clone()], &[3, n(&mh)])
            .map_err(|e| net_err(&meta.movement.file, e))?;
        let pose = Network::load(
            &files.pose_onnx,
            &[gx, gh.clone(), px],
            &[d, n(&gh), meta.pose.experts.max(1)],
        )
        .map_err(|e| net_err(&meta.pose.file, e))?;
        Ok(Self {
            meta,
            skeleton,
            layout,
            rig,
            movement,
            pose,
            move_hidden: mh,
            gate_hidden: gh,
        })
    }
}
