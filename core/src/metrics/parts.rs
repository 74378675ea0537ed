//! The joints the motion measures look at: the rig's hips, ankles and toes,
//! plus the hands and the chest, which the rig does not need and which are
//! found here by name (the dataset's names first, then common alternatives).

use crate::pose::StateLayout;
use crate::rig::Rig;
use crate::{Error, Result, Skeleton};

/// Joint indices of one skeleton, left then right for each pair.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Parts {
    pub hips: usize,
    pub chest: usize,
    pub ankles: [usize; 2],
    pub toes: [usize; 2],
    pub hands: [usize; 2],
    /// The hips and every joint below them (a placeholder root above the
    /// hips says nothing about the motion).
    pub body: Vec<usize>,
}

fn find(sk: &Skeleton, names: &[&str]) -> Option<usize> {
    names.iter().find_map(|n| {
        sk.joints()
            .iter()
            .position(|j| j.name.eq_ignore_ascii_case(n))
    })
}

impl Parts {
    pub fn detect(sk: &Skeleton) -> Result<Parts> {
        let rig = Rig::detect(sk)?;
        let hand = |names: &[&str], side: &str| {
            find(sk, names).ok_or_else(|| {
                Error::Skeleton(format!(
                    "no {side} hand joint (looked for {})",
                    names.join(", ")
                ))
            })
        };
        let hands = [
            hand(
                &[
                    "Hand_L",
                    "LeftHand",
                    "Left_Hand",
                    "L_Hand",
                    "mixamorig:LeftHand",
                    "Hand.L",
                ],
                "left",
            )?,
            hand(
                &[
                    "Hand_R",
                    "RightHand",
                    "Right_Hand",
                    "R_Hand",
                    "mixamorig:RightHand",
                    "Hand.R",
                ],
                "right",
            )?,
        ];
        let chest_names = [
            "Chest",
            "UpperChest",
            "Spine2",
            "mixamorig:Spine2",
            "Spine1",
        ];
        let chest = find(sk, &chest_names).ok_or_else(|| {
            Error::Skeleton(format!(
                "no chest joint (looked for {})",
                chest_names.join(", ")
            ))
        })?;
        Ok(Parts {
            hips: rig.hips,
            chest,
            ankles: rig.ankles,
            toes: rig.toes,
            hands,
            body: StateLayout::new(sk, &rig).joints,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::testing::skeleton;

    #[test]
    fn finds_the_dataset_names() {
        let sk = skeleton();
        let p = Parts::detect(&sk).unwrap();
        assert_eq!(sk.joint(p.hands[0]).name, "Hand_L");
        assert_eq!(sk.joint(p.hands[1]).name, "Hand_R");
        assert_eq!(sk.joint(p.chest).name, "Chest");
        assert_eq!(sk.joint(p.toes[1]).name, "Toes_R");
        assert_eq!(p.body.len(), sk.len() - 1, "all but the placeholder root");
    }

    #[test]
    fn a_skeleton_without_hands_is_a_clear_error() {
        let mut joints = skeleton().joints().to_vec();
        joints.iter_mut().for_each(|j| {
            if j.name == "Hand_L" {
                j.name = "Paw_L".into();
            }
        });
        let e = Parts::detect(&Skeleton::new(joints).unwrap()).unwrap_err();
        assert!(e.to_string().contains("no left hand joint"), "{e}");
    }
}
