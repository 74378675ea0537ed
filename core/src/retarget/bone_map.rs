//! Which joint of a skeleton plays which humanoid bone: found from the
//! names of the common conventions (this project's own, Mixamo, the Unreal
//! mannequin, Rigify's `DEF-` bones, VRoid's `J_Bip_`, VRM's own names), or
//! given by a map file (JSON: humanoid bone -> node name).

use std::collections::BTreeMap;
use std::path::Path;

use super::RetargetError;
use super::humanoid::{Humanoid, Side};
use crate::Skeleton;

/// Joint index of every humanoid bone a skeleton has.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoneMap {
    joints: [Option<usize>; Humanoid::ALL.len()],
}

/// A naming convention: the node name of each bone, or None where the
/// convention has no such bone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// This project's (and the dataset's) names: `Hips`, `UpperLeg_L`, ...
    Fingerwalk,
    /// Mixamo: `mixamorig:LeftUpLeg` (any `mixamorigN:` prefix).
    Mixamo,
    /// The Unreal mannequin: `pelvis`, `thigh_l`, `calf_l`, `ball_l`, ...
    Unreal,
    /// Blender Rigify's deform bones: `DEF-spine`, `DEF-thigh.L`, ...
    Rigify,
    /// VRoid Studio's VRM exports: `J_Bip_C_Hips`, `J_Bip_L_UpperLeg`, ...
    Vroid,
    /// The humanoid names themselves (`hips`, `leftUpperLeg`).
    Vrm,
}

impl Convention {
    /// Every convention, in the order ties are broken.
    pub const ALL: [Convention; 6] = [
        Self::Fingerwalk,
        Self::Mixamo,
        Self::Unreal,
        Self::Rigify,
        Self::Vroid,
        Self::Vrm,
    ];

    /// The node name of `bone` in this convention, compared without case
    /// and after [`strip_namespace`].
    pub fn name_of(self, bone: Humanoid) -> Option<String> {
        use Humanoid::*;
        let side = bone.side();
        let lr = |l: &str, r: &str| match side {
            Some(Side::Right) => r.to_owned(),
            _ => l.to_owned(),
        };
        let part = bone.part();
        Some(match self {
            Self::Fingerwalk => match bone {
                Hips | Spine | Chest | Neck | Head => part.to_owned(),
                LeftShoulder | RightShoulder => format!("Shoulder{}", lr("_L", "_R")),
                _ => format!("{part}{}", lr("_L", "_R")),
            },
            Self::Mixamo => {
                let mixamo_part = match bone {
                    Hips | Spine | Neck | Head => return Some(part.to_owned()),
                    Chest => return Some("Spine1".to_owned()),
                    LeftShoulder | RightShoulder => "Shoulder",
                    LeftUpperArm | RightUpperArm => "Arm",
                    LeftLowerArm | RightLowerArm => "ForeArm",
                    LeftHand | RightHand => "Hand",
                    LeftUpperLeg | RightUpperLeg => "UpLeg",
                    LeftLowerLeg | RightLowerLeg => "Leg",
                    LeftFoot | RightFoot => "Foot",
                    LeftToes | RightToes => "ToeBase",
                };
                format!("{}{mixamo_part}", lr("Left", "Right"))
            }
            Self::Unreal => {
                let unreal = match bone {
                    Hips => return Some("pelvis".to_owned()),
                    Spine => return Some("spine_01".to_owned()),
                    Chest => return Some("spine_02".to_owned()),
                    Neck => return Some("neck_01".to_owned()),
                    Head => return Some("head".to_owned()),
                    LeftShoulder | RightShoulder => "clavicle",
                    LeftUpperArm | RightUpperArm => "upperarm",
                    LeftLowerArm | RightLowerArm => "lowerarm",
                    LeftHand | RightHand => "hand",
                    LeftUpperLeg | RightUpperLeg => "thigh",
                    LeftLowerLeg | RightLowerLeg => "calf",
                    LeftFoot | RightFoot => "foot",
                    LeftToes | RightToes => "ball",
                };
                format!("{unreal}{}", lr("_l", "_r"))
            }
            Self::Rigify => {
                let rigify = match bone {
                    Hips => return Some("DEF-spine".to_owned()),
                    Spine => return Some("DEF-spine.001".to_owned()),
                    Chest => return Some("DEF-spine.002".to_owned()),
                    Neck => return Some("DEF-spine.004".to_owned()),
                    Head => return Some("DEF-spine.006".to_owned()),
                    LeftShoulder | RightShoulder => "shoulder",
                    LeftUpperArm | RightUpperArm => "upper_arm",
                    LeftLowerArm | RightLowerArm => "forearm",
                    LeftHand | RightHand => "hand",
                    LeftUpperLeg | RightUpperLeg => "thigh",
                    LeftLowerLeg | RightLowerLeg => "shin",
                    LeftFoot | RightFoot => "foot",
                    LeftToes | RightToes => "toe",
                };
                format!("DEF-{rigify}{}", lr(".L", ".R"))
            }
            Self::Vroid => {
                let vroid = match bone {
                    LeftToes | RightToes => "ToeBase",
                    _ => part,
                };
                let c = match side {
                    None => "C",
                    Some(Side::Left) => "L",
                    Some(Side::Right) => "R",
                };
                format!("J_Bip_{c}_{vroid}")
            }
            Self::Vrm => bone.name().to_owned(),
        })
    }
}

/// A node name without a namespace: `mixamorig7:LeftUpLeg` ->
/// `LeftUpLeg`, and `mixamorig_LeftUpLeg` (exports that replace the
/// colon) -> `LeftUpLeg`.
pub fn strip_namespace(name: &str) -> &str {
    if let Some((_, rest)) = name.rsplit_once(':') {
        return rest;
    }
    if let Some(rest) = name.strip_prefix("mixamorig") {
        let rest = rest.trim_start_matches(|c: char| c.is_ascii_digit());
        if let Some(rest) = rest.strip_prefix('_') {
            return rest;
        }
    }
    name
}

impl BoneMap {
    /// A map with no bones.
    pub fn empty() -> Self {
        Self {
            joints: [None; Humanoid::ALL.len()],
        }
    }

    /// The joint of `bone`, if the skeleton has one.
    pub fn get(&self, bone: Humanoid) -> Option<usize> {
        self.joints[bone.index()]
    }

    /// Sets (or clears) the joint of `bone`.
    pub fn set(&mut self, bone: Humanoid, joint: Option<usize>) {
        self.joints[bone.index()] = joint;
    }

    /// The bones mapped, with their joints, in [`Humanoid::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Humanoid, usize)> + '_ {
        Humanoid::ALL
            .into_iter()
            .filter_map(|b| self.get(b).map(|j| (b, j)))
    }

    /// The required bones this map lacks.
    pub fn missing_required(&self) -> Vec<Humanoid> {
        Humanoid::ALL
            .into_iter()
            .filter(|b| b.is_required() && self.get(*b).is_none())
            .collect()
    }

    /// The bones of `skeleton` in one convention (no check of what is
    /// missing).
    pub fn from_convention(skeleton: &Skeleton, convention: Convention) -> Self {
        let mut map = Self::empty();
        for bone in Humanoid::ALL {
            let Some(want) = convention.name_of(bone) else {
                continue;
            };
            map.set(
                bone,
                skeleton
                    .joints()
                    .iter()
                    .position(|j| strip_namespace(&j.name).eq_ignore_ascii_case(&want)),
            );
        }
        map
    }

    /// The bones found by name: the convention that names the most bones
    /// of `skeleton` (ties go to the earlier one in [`Convention::ALL`]).
    /// No check of what is missing: see [`Self::detect`].
    pub fn guess(skeleton: &Skeleton) -> (Convention, Self) {
        let mut best = (Convention::Fingerwalk, Self::empty(), 0);
        for convention in Convention::ALL {
            let map = Self::from_convention(skeleton, convention);
            let found = map.iter().count();
            if found > best.2 {
                best = (convention, map, found);
            }
        }
        (best.0, best.1)
    }

    /// [`Self::guess`], refusing a skeleton without every required bone
    /// ([`RetargetError::MissingBones`], naming them). `what` names the rig
    /// in the message (a file name, "the source motion").
    pub fn detect(skeleton: &Skeleton, what: &str) -> Result<Self, RetargetError> {
        let (_, map) = Self::guess(skeleton);
        map.require(what)
    }

    /// This map if it has every required bone, else
    /// [`RetargetError::MissingBones`].
    pub fn require(self, what: &str) -> Result<Self, RetargetError> {
        let missing = self.missing_required();
        if missing.is_empty() {
            Ok(self)
        } else {
            Err(RetargetError::MissingBones {
                rig: what.to_owned(),
                bones: missing
                    .iter()
                    .map(|b| b.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
        }
    }

    /// The map of a map file's text (`{"hips": "pelvis", "leftFoot":
    /// "foot_l", ...}`) over the guessed one: the file's bones win, the
    /// others are still found by name. `path` names the file in messages.
    pub fn with_map_json(
        skeleton: &Skeleton,
        text: &str,
        path: &Path,
    ) -> Result<Self, RetargetError> {
        let (_, mut map) = Self::guess(skeleton);
        map.apply_map_json(skeleton, text, path)?;
        map.require(&path.display().to_string())
    }

    /// Sets the bones a map file's text names (no check of what is
    /// missing). `path` names the file in messages.
    pub fn apply_map_json(
        &mut self,
        skeleton: &Skeleton,
        text: &str,
        path: &Path,
    ) -> Result<(), RetargetError> {
        let entries: BTreeMap<String, String> =
            serde_json::from_str(text).map_err(|e| RetargetError::MapFile {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        for (key, node) in entries {
            let bone = Humanoid::from_name(&key).ok_or_else(|| RetargetError::MapUnknownBone {
                path: path.to_path_buf(),
                key: key.clone(),
                known: Humanoid::ALL
                    .iter()
                    .map(|b| b.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
            let joint = skeleton
                .find(&node)
                .ok_or_else(|| RetargetError::MapUnknownNode {
                    path: path.to_path_buf(),
                    bone: key.clone(),
                    node: node.clone(),
                })?;
            self.set(bone, Some(joint));
        }
        Ok(())
    }

    /// Reads a map file's text from disk for [`Self::apply_map_json`].
    pub fn read_map_file(path: &Path) -> Result<String, RetargetError> {
        std::fs::read_to_string(path).map_err(|source| RetargetError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// [`Self::with_map_json`] of a map file on disk.
    pub fn load_with_map(skeleton: &Skeleton, path: &Path) -> Result<Self, RetargetError> {
        let text = std::fs::read_to_string(path).map_err(|source| RetargetError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::with_map_json(skeleton, &text, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn namespaces_are_stripped() {
        assert_eq!(strip_namespace("mixamorig:Hips"), "Hips");
        assert_eq!(strip_namespace("mixamorig7:LeftUpLeg"), "LeftUpLeg");
        assert_eq!(strip_namespace("mixamorig12_LeftFoot"), "LeftFoot");
        assert_eq!(strip_namespace("thigh_l"), "thigh_l");
        assert_eq!(strip_namespace("DEF-thigh.L"), "DEF-thigh.L");
    }

    #[test]
    fn convention_names() {
        use Humanoid::*;
        assert_eq!(
            Convention::Mixamo.name_of(LeftUpperLeg).as_deref(),
            Some("LeftUpLeg")
        );
        assert_eq!(
            Convention::Unreal.name_of(RightToes).as_deref(),
            Some("ball_r")
        );
        assert_eq!(
            Convention::Rigify.name_of(LeftLowerArm).as_deref(),
            Some("DEF-forearm.L")
        );
        assert_eq!(
            Convention::Fingerwalk.name_of(RightShoulder).as_deref(),
            Some("Shoulder_R")
        );
        assert_eq!(
            Convention::Vroid.name_of(Hips).as_deref(),
            Some("J_Bip_C_Hips")
        );
    }
}
