//! The humanoid bones retargeting knows about: the ones every walk needs
//! (required) and a few that improve the result when a rig has them.
//! Names are VRM's (`hips`, `leftUpperLeg`, ...), the keys of a map file.

/// One humanoid bone. Declared parent first, so that walking
/// [`Humanoid::ALL`] in order visits a bone after the bones above it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Humanoid {
    Hips,
    Spine,
    Chest,
    Neck,
    Head,
    LeftShoulder,
    LeftUpperArm,
    LeftLowerArm,
    LeftHand,
    RightShoulder,
    RightUpperArm,
    RightLowerArm,
    RightHand,
    LeftUpperLeg,
    LeftLowerLeg,
    LeftFoot,
    LeftToes,
    RightUpperLeg,
    RightLowerLeg,
    RightFoot,
    RightToes,
}

/// Which side a limb bone is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

impl Humanoid {
    /// Every bone, parents before children.
    pub const ALL: [Humanoid; 21] = [
        Self::Hips,
        Self::Spine,
        Self::Chest,
        Self::Neck,
        Self::Head,
        Self::LeftShoulder,
        Self::LeftUpperArm,
        Self::LeftLowerArm,
        Self::LeftHand,
        Self::RightShoulder,
        Self::RightUpperArm,
        Self::RightLowerArm,
        Self::RightHand,
        Self::LeftUpperLeg,
        Self::LeftLowerLeg,
        Self::LeftFoot,
        Self::LeftToes,
        Self::RightUpperLeg,
        Self::RightLowerLeg,
        Self::RightFoot,
        Self::RightToes,
    ];

    /// The feet, left then right (the order of contact flags).
    pub const FEET: [Humanoid; 2] = [Self::LeftFoot, Self::RightFoot];

    /// Position in [`Self::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The VRM name: the key of this bone in a map file.
    pub fn name(self) -> &'static str {
        match self {
            Self::Hips => "hips",
            Self::Spine => "spine",
            Self::Chest => "chest",
            Self::Neck => "neck",
            Self::Head => "head",
            Self::LeftShoulder => "leftShoulder",
            Self::LeftUpperArm => "leftUpperArm",
            Self::LeftLowerArm => "leftLowerArm",
            Self::LeftHand => "leftHand",
            Self::RightShoulder => "rightShoulder",
            Self::RightUpperArm => "rightUpperArm",
            Self::RightLowerArm => "rightLowerArm",
            Self::RightHand => "rightHand",
            Self::LeftUpperLeg => "leftUpperLeg",
            Self::LeftLowerLeg => "leftLowerLeg",
            Self::LeftFoot => "leftFoot",
            Self::LeftToes => "leftToes",
            Self::RightUpperLeg => "rightUpperLeg",
            Self::RightLowerLeg => "rightLowerLeg",
            Self::RightFoot => "rightFoot",
            Self::RightToes => "rightToes",
        }
    }

    /// The bone of a map-file key (exact, case-sensitive as VRM's).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }

    /// Whether a rig must have this bone to be retargeted onto: the bones a
    /// walk cannot be shown without. Chest, neck, shoulders and toes are
    /// optional (their motion then stays with the bone above).
    pub fn is_required(self) -> bool {
        !matches!(
            self,
            Self::Chest
                | Self::Neck
                | Self::LeftShoulder
                | Self::RightShoulder
                | Self::LeftToes
                | Self::RightToes
        )
    }

    /// The side of a limb bone; None for the torso and head.
    pub fn side(self) -> Option<Side> {
        let name = self.name();
        if name.starts_with("left") {
            Some(Side::Left)
        } else if name.starts_with("right") {
            Some(Side::Right)
        } else {
            None
        }
    }

    /// The bone's part without its side (`UpperLeg` for both legs), as
    /// written in the capitalised conventions.
    pub fn part(self) -> &'static str {
        let name = self.name();
        let rest = name
            .strip_prefix("left")
            .or_else(|| name.strip_prefix("right"));
        match rest {
            Some(r) => r,
            None => match self {
                Self::Hips => "Hips",
                Self::Spine => "Spine",
                Self::Chest => "Chest",
                Self::Neck => "Neck",
                _ => "Head",
            },
        }
    }

    /// The bones whose joint, seen from this bone's joint, gives the bone's
    /// direction: the first one a rig has is used (a spine without a chest
    /// points at the neck, or the head).
    pub fn direction_children(self) -> &'static [Humanoid] {
        use Humanoid::*;
        match self {
            Hips => &[Spine],
            Spine => &[Chest, Neck, Head],
            Chest => &[Neck, Head],
            Neck => &[Head],
            LeftShoulder => &[LeftUpperArm],
            LeftUpperArm => &[LeftLowerArm],
            LeftLowerArm => &[LeftHand],
            RightShoulder => &[RightUpperArm],
            RightUpperArm => &[RightLowerArm],
            RightLowerArm => &[RightHand],
            LeftUpperLeg => &[LeftLowerLeg],
            LeftLowerLeg => &[LeftFoot],
            LeftFoot => &[LeftToes],
            RightUpperLeg => &[RightLowerLeg],
            RightLowerLeg => &[RightFoot],
            RightFoot => &[RightToes],
            Head | LeftHand | RightHand | LeftToes | RightToes => &[],
        }
    }

    /// The humanoid bone above this one (None for the hips).
    pub fn parent(self) -> Option<Humanoid> {
        use Humanoid::*;
        Some(match self {
            Hips => return None,
            Spine => Hips,
            Chest => Spine,
            Neck => Chest,
            Head => Neck,
            LeftShoulder | RightShoulder => Chest,
            LeftUpperArm => LeftShoulder,
            LeftLowerArm => LeftUpperArm,
            LeftHand => LeftLowerArm,
            RightUpperArm => RightShoulder,
            RightLowerArm => RightUpperArm,
            RightHand => RightLowerArm,
            LeftUpperLeg | RightUpperLeg => Hips,
            LeftLowerLeg => LeftUpperLeg,
            LeftFoot => LeftLowerLeg,
            LeftToes => LeftFoot,
            RightLowerLeg => RightUpperLeg,
            RightFoot => RightLowerLeg,
            RightToes => RightFoot,
        })
    }
}

impl std::fmt::Display for Humanoid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
