use glam::{Quat, Vec3};

use crate::{Error, Result, Rigid};

/// One joint of a [`Skeleton`].
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name from the source file; becomes the glTF node name.
    pub name: String,
    /// Index of the parent joint; parents always come before their children.
    pub parent: Option<usize>,
    /// Rest translation relative to the parent, in metres.
    pub offset: Vec3,
    /// BVH "End Site" offset below this joint, in metres, if the file had one.
    pub end_site: Option<Vec3>,
}

/// A joint hierarchy in topological order (every parent before its children).
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    joints: Vec<Joint>,
}

impl Skeleton {
    /// Checks the ordering invariant: exactly one root, at index 0, and every
    /// parent index smaller than its child's.
    pub fn new(joints: Vec<Joint>) -> Result<Self> {
        if joints.is_empty() {
            return Err(Error::Skeleton("no joints".into()));
        }
        for (i, j) in joints.iter().enumerate() {
            match (i, j.parent) {
                (0, None) => {}
                (0, Some(_)) => return Err(Error::Skeleton("joint 0 must be the root".into())),
                (_, None) => {
                    return Err(Error::Skeleton(format!(
                        "joint {:?} has no parent: only one root is allowed",
                        j.name
                    )));
                }
                (_, Some(p)) if p >= i => {
                    return Err(Error::Skeleton(format!(
                        "joint {:?} comes before its parent",
                        j.name
                    )));
                }
                _ => {}
            }
            if !j.offset.is_finite() {
                return Err(Error::Skeleton(format!(
                    "joint {:?} has a non-finite offset",
                    j.name
                )));
            }
        }
        Ok(Self { joints })
    }

    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    pub fn len(&self) -> usize {
        self.joints.len()
    }

    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    pub fn joint(&self, index: usize) -> &Joint {
        &self.joints[index]
    }

    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    pub fn parent(&self, index: usize) -> Option<usize> {
        self.joints[index].parent
    }

    /// Whether `joint` is `top` or lies below it (walking up its parents).
    pub fn is_in_subtree(&self, joint: usize, top: usize) -> bool {
        let mut k = Some(joint);
        while let Some(i) = k {
            if i == top {
                return true;
            }
            k = self.parent(i);
        }
        false
    }

    /// Children of a joint, in order.
    pub fn children(&self, index: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(move |(_, j)| j.parent == Some(index))
            .map(|(i, _)| i)
    }

    /// Forward kinematics: world transform of every joint from local
    /// translations and rotations (one per joint). `out` is reused.
    pub fn world_from_local(
        &self,
        translations: &[Vec3],
        rotations: &[Quat],
        out: &mut Vec<Rigid>,
    ) {
        debug_assert_eq!(translations.len(), self.joints.len());
        debug_assert_eq!(rotations.len(), self.joints.len());
        out.clear();
        out.reserve(self.joints.len());
        for (i, j) in self.joints.iter().enumerate() {
            let local = Rigid::new(rotations[i], translations[i]);
            let world = match j.parent {
                Some(p) => out[p].mul(&local),
                None => local,
            };
            out.push(world);
        }
    }

    /// World transforms of the rest pose (offsets, no rotation): the bind
    /// pose of the glTF skin.
    pub fn rest_world(&self) -> Vec<Rigid> {
        let t: Vec<Vec3> = self.joints.iter().map(|j| j.offset).collect();
        let r = vec![Quat::IDENTITY; self.joints.len()];
        let mut out = Vec::new();
        self.world_from_local(&t, &r, &mut out);
        out
    }
}
