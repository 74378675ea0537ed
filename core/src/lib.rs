//! fingerwalk's motion core: the skeleton and motion clip types, forward
//! kinematics, and BVH reading and writing.
//!
//! Units are metres and seconds, Y up, right-handed (as glTF). BVH files are
//! in centimetres and are scaled on import (see [`bvh::ReadOptions`]).

pub mod atomic;
pub mod bvh;
pub mod compare;
pub mod cycle;
mod error;
pub mod features;
pub mod file_kind;
pub mod generator;
pub mod labels;
pub mod metrics;
pub mod mocap_session;
pub mod motion;
pub mod pose;
pub mod resample;
pub mod rig;
pub mod session;
pub mod skeleton;
pub mod synth;
pub mod transform;
pub mod work_queue;

pub use error::{Error, Result};
pub use file_kind::FileKind;
pub use motion::Motion;
pub use skeleton::{Joint, Skeleton};
pub use transform::Rigid;

pub use glam::{Quat, Vec3};
