//! Which joints play which part (hips, feet, toes, shoulders, head), found
//! by name so that features work on any humanoid skeleton with common
//! naming, not only the dataset's.

use crate::{Error, Result, Skeleton};

/// Joint indices of the parts the features use.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rig {
    pub hips: usize,
    pub head: usize,
    /// Left then right, for each pair below.
    pub upper_legs: [usize; 2],
    pub ankles: [usize; 2],
    pub toes: [usize; 2],
    pub shoulders: [usize; 2],
}

pub use crate::session::Foot;

fn find(sk: &Skeleton, candidates: &[&str]) -> Option<usize> {
    candidates.iter().find_map(|c| {
        sk.joints()
            .iter()
            .position(|j| j.name.eq_ignore_ascii_case(c))
    })
}

fn side(sk: &Skeleton, part: &[&str], what: &str) -> Result<[usize; 2]> {
    let mut out = [0; 2];
    for (k, (prefixes, suffixes)) in [
        (["Left", "L_", "l_", "Left_"], ["_L", "_l", ".L", "Left"]),
        (["Right", "R_", "r_", "Right_"], ["_R", "_r", ".R", "Right"]),
    ]
    .iter()
    .enumerate()
    {
        let mut names = Vec::new();
        for p in part {
            for pre in prefixes {
                names.push(format!("{pre}{p}"));
            }
            for suf in suffixes {
                names.push(format!("{p}{suf}"));
            }
        }
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        out[k] = find(sk, &refs).ok_or_else(|| {
            Error::Skeleton(format!(
                "no {} {what} joint (looked for names like {}{})",
                if k == 0 { "left" } else { "right" },
                part[0],
                suffixes[0]
            ))
        })?;
    }
    Ok(out)
}

impl Rig {
    /// Finds the parts by name (the dataset's names first, then common
    /// alternatives such as Mixamo's and LaFAN1's).
    pub fn detect(sk: &Skeleton) -> Result<Rig> {
        let hips = find(sk, &["Hips", "Pelvis", "mixamorig:Hips", "hip"])
            .ok_or_else(|| Error::Skeleton("no hips joint (looked for Hips, Pelvis)".into()))?;
        let head = find(sk, &["Head", "mixamorig:Head"])
            .ok_or_else(|| Error::Skeleton("no head joint (looked for Head)".into()))?;
        Ok(Rig {
            hips,
            head,
            upper_legs: side(sk, &["UpperLeg", "UpLeg", "Thigh", "Hip"], "upper leg")?,
            ankles: side(sk, &["Foot", "Ankle"], "foot")?,
            toes: side(sk, &["Toes", "Toe", "ToeBase"], "toe")?,
            shoulders: side(sk, &["UpperArm", "Arm", "Shoulder"], "upper arm")?,
        })
    }
}
