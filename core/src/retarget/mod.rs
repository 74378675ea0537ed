//! Retargeting: a motion of one humanoid rig shown on another (the user's
//! character), whatever its bone names, rest pose, bone rolls and size.
//!
//! 1. [`BoneMap`]: which joint plays which [`Humanoid`] bone, on each rig
//!    (by name, [`bone_map::Convention`], or from a map file).
//! 2. [`transfer`]: each mapped bone's whole rotation (its twist about
//!    itself included) away from its canonical frame, taken in world space
//!    on the source and applied in world space on the target: each rig as
//!    it stands ([`Character::standing_world`]) turned onto one T-pose,
//!    every bone carrying the twist of the bone above, so that a T-pose, an
//!    A-pose or a slouched rig, any bone roll, and the dataset's skeleton
//!    (resting with every bone along +X) show the same motion. The hips
//!    travel scaled by the ratio of the hip heights; bones without a match
//!    keep their rest pose; every target bone keeps its own length (only
//!    the hips are translated).
//! 3. [`foot_ik`]: on every frame each ankle at the target's rest ankle
//!    height plus the source's above its standing height, scaled, raised so
//!    that no point of the foot ([`Character::sole_points`]) goes below the
//!    ground; through the contacts (the take's, or detected on the source)
//!    the ankle follows the scaled source's, by analytic two-bone IK on the
//!    leg.
//!
//! Everything here is pure: rigs come in as [`Character`]s (a skeleton,
//! its rest rotations, its bone map), read from files by the exporters.

pub mod bone_map;
pub mod foot_ik;
pub mod humanoid;
pub mod transfer;

use std::path::PathBuf;

use glam::Quat;

pub use bone_map::BoneMap;
pub use humanoid::Humanoid;

use crate::{Motion, Rigid, Skeleton};

/// What can go wrong when retargeting; messages say what to do.
#[derive(Debug, thiserror::Error)]
pub enum RetargetError {
    /// A rig lacks required humanoid bones (named); a map file names them.
    #[error(
        "{rig}: no joint found for the humanoid bones {bones}; name them in a map file (--map MAP.json: {{\"leftFoot\": \"node name\", ...}})"
    )]
    MissingBones { rig: String, bones: String },
    /// A map file that cannot be read.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A map file that is not a JSON object of strings.
    #[error("{}: not a bone map (a JSON object: humanoid bone -> node name): {message}", path.display())]
    MapFile { path: PathBuf, message: String },
    /// A map file key that is no humanoid bone.
    #[error("{}: `{key}` is not a humanoid bone (known: {known})", path.display())]
    MapUnknownBone {
        path: PathBuf,
        key: String,
        known: String,
    },
    /// A map file naming a node the rig does not have.
    #[error("{}: `{bone}` names the node \"{node}\", which the character does not have", path.display())]
    MapUnknownNode {
        path: PathBuf,
        bone: String,
        node: String,
    },
    /// Rest rotations that do not fit the skeleton, or a rig whose hips are
    /// not above its ground.
    #[error("{rig}: {message}")]
    RestPose { rig: String, message: String },
    /// The motion's skeleton is not the source rig's.
    #[error("the motion has {motion} joints but the source rig has {rig}")]
    SourceMismatch { motion: usize, rig: usize },
    /// Contact flags that do not cover the motion's frames.
    #[error("contact flags cover {flags} frames, the motion has {frames}")]
    Contacts { flags: usize, frames: usize },
    /// The retargeted motion could not be built (a bug, or NaN input).
    #[error(transparent)]
    Core(#[from] crate::Error),
}

/// A rig: its skeleton, the rest rotation of every joint (glTF nodes have
/// them; BVH rests at identity) and which joint is which humanoid bone.
#[derive(Clone, Debug, PartialEq)]
pub struct Character {
    skeleton: Skeleton,
    rest_rotations: Vec<Quat>,
    map: BoneMap,
    rest_world: Vec<Rigid>,
    /// World transform of every joint in the pose the rig stands in
    /// facing forward, feet flat: its rest, or for a rig on the synthesis
    /// model's skeleton resting in the dataset's form (every bone along
    /// +X, no standing pose at all) the model's standing pose
    /// ([`model_standing`]).
    standing_world: Vec<Rigid>,
    /// The same pose as local translations and rotations.
    standing_local: (Vec<glam::Vec3>, Vec<Quat>),
    /// Per foot (left, right): the points of the foot that must stay above
    /// the ground, each a joint (the foot, the toes, or a joint below
    /// them) and a point in its frame.
    soles: [Vec<(usize, glam::Vec3)>; 2],
}

/// The synthesis model's standing pose (the first frame of a standing
/// take, the model's initial state): each state joint's name, its
/// parent's name and its local rotation, and the hips' position (the
/// first joint's, in the character frame); None when the built-in
/// model's metadata cannot be read (never, for a build that passed its
/// tests).
struct ModelStanding {
    joints: Vec<(String, Option<String>, Quat)>,
    hips: glam::Vec3,
}

fn model_standing() -> Option<&'static ModelStanding> {
    static STANDING: std::sync::OnceLock<Option<ModelStanding>> = std::sync::OnceLock::new();
    STANDING
        .get_or_init(|| {
            let checked = crate::synth::ModelMeta::parse_checked(
                crate::synth::BUILTIN_META_JSON,
                std::path::Path::new("models/model.json"),
            )
            .ok()?;
            let (rotations, hips) = checked.layout.decode(&checked.meta.initial_state);
            let sk = &checked.skeleton;
            let joints = checked
                .layout
                .joints
                .iter()
                .zip(rotations)
                .map(|(&j, q)| {
                    let parent = sk.parent(j).map(|p| sk.joint(p).name.clone());
                    (sk.joint(j).name.clone(), parent, q.normalize())
                })
                .collect();
            Some(ModelStanding { joints, hips })
        })
        .as_ref()
}

/// Whether a rest pose stands: the head above the hips and each foot
/// below its upper leg (a rest in the dataset's form, every bone along
/// +X, does not).
fn stands(map: &BoneMap, world: &[Rigid]) -> bool {
    let at = |b: Humanoid| map.get(b).map(|j| world[j].translation);
    let up = |a: Humanoid, b: Humanoid| match (at(a), at(b)) {
        (Some(a), Some(b)) => (b - a).try_normalize().map_or(0.0, |d| d.y),
        _ => 0.0,
    };
    up(Humanoid::Hips, Humanoid::Head) > 0.7
        && up(Humanoid::LeftFoot, Humanoid::LeftUpperLeg) > 0.7
        && up(Humanoid::RightFoot, Humanoid::RightUpperLeg) > 0.7
}

/// The model's standing pose on `skeleton` (local translations and
/// rotations, the rest's for the joints it does not name) when the
/// skeleton is the model's: every joint of the pose found by name, under
/// the parent of that name.
fn standing_pose(skeleton: &Skeleton, rest: &[Quat]) -> Option<(Vec<glam::Vec3>, Vec<Quat>)> {
    let pose = model_standing()?;
    let mut translations: Vec<glam::Vec3> = skeleton.joints().iter().map(|j| j.offset).collect();
    let mut rotations = rest.to_vec();
    for (k, (name, parent, q)) in pose.joints.iter().enumerate() {
        let j = skeleton.find(name)?;
        let p = skeleton.parent(j).map(|p| skeleton.joint(p).name.as_str());
        if p != parent.as_deref() {
            return None;
        }
        rotations[j] = *q;
        // The hips, in the character frame: under a root at the origin.
        if k == 0 && skeleton.parent(j) == Some(0) && skeleton.joint(0).offset == glam::Vec3::ZERO {
            translations[j] = pose.hips;
        }
    }
    Some((translations, rotations))
}

/// The joint points of foot `k` (0 left, 1 right) that must stay above
/// the ground: the ankle, the toes and the toes' end where the rig has
/// them (see [`Character::sole_points`]).
fn joint_sole_points(skeleton: &Skeleton, map: &BoneMap, k: usize) -> Vec<(usize, glam::Vec3)> {
    let [foot, toes] = [
        Humanoid::FEET[k],
        [Humanoid::LeftToes, Humanoid::RightToes][k],
    ];
    let mut out = Vec::new();
    if let Some(j) = map.get(foot) {
        out.push((j, glam::Vec3::ZERO));
    }
    if let Some(t) = map.get(toes) {
        out.push((t, glam::Vec3::ZERO));
        let end = skeleton
            .children(t)
            .next()
            .map(|c| skeleton.joint(c).offset)
            .or(skeleton.joint(t).end_site);
        if let Some(end) = end {
            out.push((t, end));
        }
    }
    out
}

impl Character {
    /// A rig; `name` names it in messages. Its hips must be above the
    /// ground (y = 0) in the rest pose: the hip height scales the travel.
    pub fn new(
        name: &str,
        skeleton: Skeleton,
        rest_rotations: Vec<Quat>,
        map: BoneMap,
    ) -> Result<Self, RetargetError> {
        let rest_pose = |message: String| RetargetError::RestPose {
            rig: name.to_owned(),
            message,
        };
        if rest_rotations.len() != skeleton.len() {
            return Err(rest_pose(format!(
                "{} rest rotations for {} joints",
                rest_rotations.len(),
                skeleton.len()
            )));
        }
        if rest_rotations.iter().any(|q| !q.is_finite()) {
            return Err(rest_pose("a rest rotation is not finite".into()));
        }
        let map = map.require(name)?;
        let rest_rotations: Vec<Quat> = rest_rotations.iter().map(|q| q.normalize()).collect();
        let offsets: Vec<_> = skeleton.joints().iter().map(|j| j.offset).collect();
        let mut rest_world = Vec::new();
        skeleton.world_from_local(&offsets, &rest_rotations, &mut rest_world);
        let rest_local = (offsets.clone(), rest_rotations.clone());
        let standing_local = match stands(&map, &rest_world) {
            true => rest_local,
            false => standing_pose(&skeleton, &rest_rotations).unwrap_or(rest_local),
        };
        let mut standing_world = Vec::new();
        skeleton.world_from_local(&standing_local.0, &standing_local.1, &mut standing_world);
        let soles = [0, 1].map(|k| joint_sole_points(&skeleton, &map, k));
        let character = Self {
            skeleton,
            rest_rotations,
            map,
            rest_world,
            standing_world,
            standing_local,
            soles,
        };
        let height = character.hip_height();
        if height.is_nan() || height <= 1e-4 {
            return Err(rest_pose(format!(
                "the hips are at height {} m in the rest pose; a rig must stand on y = 0",
                character.hip_height()
            )));
        }
        Ok(character)
    }

    /// A BVH-style rig (rest at identity rotations), its bones found by
    /// name.
    /// The rig of a take on the synthesis model's (the dataset's)
    /// skeleton, its bones found by name.
    pub fn of_model(motion: &Motion) -> Result<Self, RetargetError> {
        Self::detect("the synthesis model's skeleton", motion.skeleton().clone())
    }

    pub fn detect(name: &str, skeleton: Skeleton) -> Result<Self, RetargetError> {
        let map = BoneMap::detect(&skeleton, name)?;
        let rest = vec![Quat::IDENTITY; skeleton.len()];
        Self::new(name, skeleton, rest, map)
    }

    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    pub fn rest_rotations(&self) -> &[Quat] {
        &self.rest_rotations
    }

    pub fn map(&self) -> &BoneMap {
        &self.map
    }

    /// World transform of every joint in the rest pose.
    pub fn rest_world(&self) -> &[Rigid] {
        &self.rest_world
    }

    /// World transform of every joint in the pose the rig stands in,
    /// facing forward with its feet flat: the rest, unless the rest does
    /// not stand and the rig is the synthesis model's (the model's
    /// standing pose). The rotation transfer's canonical pose is read from
    /// it ([`transfer::canonical_frames`]).
    pub fn standing_world(&self) -> &[Rigid] {
        &self.standing_world
    }

    /// Per foot (left, right): the points that must stay above the
    /// ground, each a joint and a point in its frame: the ankle, the toes
    /// and the toes' end (a joint below them or their end site) where the
    /// rig has them, and what [`Self::with_sole_points`] added.
    pub fn sole_points(&self) -> &[Vec<(usize, glam::Vec3)>; 2] {
        &self.soles
    }

    /// The rig with more points of each foot to keep above the ground (a
    /// mesh's lowest vertices of the foot, read by the exporters), each a
    /// joint and a point in its frame; points on joints the rig lacks are
    /// left out.
    pub fn with_sole_points(mut self, points: [Vec<(usize, glam::Vec3)>; 2]) -> Self {
        for (sole, more) in self.soles.iter_mut().zip(points) {
            sole.extend(
                more.into_iter()
                    .filter(|(j, p)| *j < self.skeleton.len() && p.is_finite()),
            );
        }
        self
    }

    /// The standing pose ([`Self::standing_world`]) as local translations
    /// and rotations: what a live view shows before the take has a pose.
    pub fn standing_local(&self) -> (&[glam::Vec3], &[Quat]) {
        (&self.standing_local.0, &self.standing_local.1)
    }

    /// The joint of a required bone (always mapped: checked by [`Self::new`]).
    fn required(&self, bone: Humanoid) -> usize {
        self.map.get(bone).unwrap_or(0)
    }

    /// Height of the hips above y = 0 in the rest pose, metres: with the
    /// legs straight (the dataset's skeleton rests with every bone along
    /// +X, its hips at their straight-legged height; its standing pose
    /// bends the knees), so that the ratio of two rigs' is that of their
    /// legs.
    pub fn hip_height(&self) -> f32 {
        self.rest_world[self.required(Humanoid::Hips)].translation.y
    }

    /// Height of each ankle (the foot joint), left then right, in the rest
    /// pose: where a planted foot's ankle is.
    pub fn rest_ankle_heights(&self) -> [f32; 2] {
        Humanoid::FEET.map(|f| self.rest_world[self.required(f)].translation.y)
    }
}

/// How to retarget.
#[derive(Clone, Debug, PartialEq)]
pub struct RetargetOptions {
    /// Hold planted feet with IK ([`foot_ik`]).
    pub foot_ik: bool,
    /// Per foot (left, right), per frame of the source: whether the foot is
    /// down; None: detected on the source ([`foot_ik::detect_contacts`]).
    pub contacts: Option<[Vec<bool>; 2]>,
}

impl Default for RetargetOptions {
    fn default() -> Self {
        Self {
            foot_ik: true,
            contacts: None,
        }
    }
}

/// `motion` (on the `source` rig) on the `target` rig: [`transfer`], then
/// [`foot_ik`] when `options.foot_ik`. The result has the target's
/// skeleton, its frame rate and name are the source's.
pub fn retarget(
    motion: &Motion,
    source: &Character,
    target: &Character,
    options: &RetargetOptions,
) -> Result<Motion, RetargetError> {
    let mut pose = transfer::transfer(motion, source, target)?;
    if options.foot_ik {
        let contacts = match &options.contacts {
            Some(c) => {
                for flags in c {
                    if flags.len() != motion.frame_count() {
                        return Err(RetargetError::Contacts {
                            flags: flags.len(),
                            frames: motion.frame_count(),
                        });
                    }
                }
                c.clone()
            }
            None => foot_ik::detect_contacts(motion, source),
        };
        foot_ik::plant_feet(&mut pose, motion, source, target, &contacts);
    }
    Ok(Motion::new(
        motion.name(),
        motion.fps(),
        target.skeleton().clone(),
        pose.translations,
        pose.rotations,
    )?)
}

/// `motion` with frame `f` moved by `by(f)` in world space: the root when
/// it moves in `motion`, else (a still root, at the ground or an armature
/// joint) every child of the root that moves (the hips or their carrier,
/// feet that are IK controls; not a still pole target), so that the
/// character moves and what stands still stays. `frames` of the motion are
/// kept (the first ones).
fn moved_by(
    motion: &Motion,
    frames: usize,
    by: impl Fn(usize) -> Rigid,
) -> Result<Motion, RetargetError> {
    let sk = motion.skeleton();
    let movers: Vec<usize> = if motion.translation_is_constant(0) {
        (1..sk.len())
            .filter(|&j| sk.parent(j) == Some(0) && !motion.translation_is_constant(j))
            .collect()
    } else {
        vec![0]
    };
    let mut translations = Vec::with_capacity(frames * sk.len());
    let mut rotations = Vec::with_capacity(frames * sk.len());
    let mut w = Vec::new();
    for f in 0..frames {
        let (mut t, mut r) = (
            motion.translations(f).to_vec(),
            motion.rotations(f).to_vec(),
        );
        let p = by(f);
        if p != Rigid::IDENTITY {
            motion.world_transforms(f, &mut w);
            for &j in &movers {
                let world = p.mul(&w[j]);
                let local = if j == 0 {
                    world
                } else {
                    w[0].inverse().mul(&world)
                };
                t[j] = local.translation;
                r[j] = local.rotation.normalize();
            }
        }
        translations.extend(t);
        rotations.extend(r);
    }
    Ok(motion.with_tracks(translations, rotations)?)
}

/// A walk cycle (on the `source` rig) on the `target` rig, still a loop.
/// The feet are held as in [`retarget`] on the cycle travelling (an
/// in-place cycle gets its travel back first, so that a planted foot is
/// held where it is planted rather than where it slides in place; the
/// contacts of key N are those of key 0); the target's own travel per
/// cycle is fitted to how its key N lies against its key 0 (the hips'
/// scaling is in it); then an in-place cycle loses that travel again, and
/// key N is made key 0 (in place) or key 0 moved by the travel (root
/// motion), what moves moved ([`moved_by`]). The window, seam figures
/// and contacts are the source cycle's; the travel is the target's.
pub fn retarget_cycle(
    cycle: &crate::cycle::Cycle,
    source: &Character,
    target: &Character,
    foot_ik: bool,
) -> Result<crate::cycle::Cycle, RetargetError> {
    use crate::cycle::{Planar, RootMode};
    let n = cycle.frames();
    let along = |travel: Planar, f: usize| travel.fraction(f as f32 / n as f32);
    let travelling = match cycle.root_mode {
        RootMode::InPlace => moved_by(&cycle.motion, n + 1, |f| along(cycle.travel, f).rigid())?,
        RootMode::RootMotion => cycle.motion.clone(),
    };
    let contacts = cycle.contacts.clone().map(|mut flags| {
        let first = flags.first().copied().unwrap_or(false);
        flags.resize(n, false);
        flags.push(first);
        flags
    });
    let options = RetargetOptions {
        foot_ik,
        contacts: Some(contacts),
    };
    let moved = retarget(&travelling, source, target, &options)?;
    let (mut w0, mut wn) = (Vec::new(), Vec::new());
    moved.world_transforms(0, &mut w0);
    moved.world_transforms(n, &mut wn);
    // Fitted to the joints that travel (not a still root or pole target).
    let travels: Vec<usize> = (0..w0.len())
        .filter(|&j| w0[j].translation.distance(wn[j].translation) > 1e-5)
        .collect();
    let points = |w: &[Rigid]| {
        travels
            .iter()
            .map(|&j| w[j].translation)
            .collect::<Vec<_>>()
    };
    let travel = Planar::align(&points(&w0), &points(&wn));
    // Frames 0..N as the loop has them; key N from key 0.
    let per_repeat = match cycle.root_mode {
        RootMode::InPlace => Rigid::IDENTITY,
        RootMode::RootMotion => travel.rigid(),
    };
    let looped = moved_by(&moved, n + 1, |f| match (cycle.root_mode, f) {
        (RootMode::InPlace, f) if f < n => along(travel, f).inverse().rigid(),
        _ => Rigid::IDENTITY,
    })?;
    let first = moved_by(&looped, 1, |_| per_repeat)?;
    let nj = looped.skeleton().len();
    let mut translations = Vec::with_capacity((n + 1) * nj);
    let mut rotations = Vec::with_capacity((n + 1) * nj);
    for f in 0..n {
        translations.extend_from_slice(looped.translations(f));
        rotations.extend_from_slice(looped.rotations(f));
    }
    translations.extend_from_slice(first.translations(0));
    rotations.extend_from_slice(first.rotations(0));
    let motion = Motion::new(
        looped.name(),
        looped.fps(),
        looped.skeleton().clone(),
        translations,
        rotations,
    )?;
    Ok(crate::cycle::Cycle {
        motion,
        travel,
        ..cycle.clone()
    })
}
