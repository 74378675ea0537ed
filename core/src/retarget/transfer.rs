//! The rotation transfer: for each humanoid bone both rigs have, the
//! source bone's world rotation away from its canonical frame,
//! `world_from_bone(t) * canonical⁻¹`, applied to the target bone's
//! canonical frame ([`canonical_frames`]: each rig as it stands turned to
//! one T-pose, [`rest_turns`]). The whole rotation goes across, the twist
//! of a bone about itself too (a vertical neck's is its yaw): every bone's
//! canonical frame carries the twist of the bone above it, so a rig's
//! bones agree with its hips on where forward is. Working in world space
//! makes the rigs' local frames (rolls, rest rotations, extra joints
//! between the mapped ones) irrelevant; the turns make a T-pose, an
//! A-pose, a slouched rest and the dataset's skeleton (which rests with
//! every bone along +X and is read standing in the model's standing pose)
//! agree.

use glam::{Mat3, Quat, Vec3};

use super::{Character, Humanoid, RetargetError};
use crate::{Motion, Rigid};

/// Local translations and rotations of every target joint, frame-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    pub joints: usize,
    pub translations: Vec<Vec3>,
    pub rotations: Vec<Quat>,
}

impl Pose {
    /// One frame's local translations and rotations.
    pub fn frame(&self, f: usize) -> (&[Vec3], &[Quat]) {
        let r = f * self.joints..(f + 1) * self.joints;
        (&self.translations[r.clone()], &self.rotations[r])
    }

    /// One frame's local rotations, to change.
    pub fn rotations_mut(&mut self, f: usize) -> &mut [Quat] {
        &mut self.rotations[f * self.joints..(f + 1) * self.joints]
    }
}

/// Where the source's world positions land on the target: about the
/// point under the hips at rest, scaled by the ratio of hip heights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Travel {
    /// Target hip height / source hip height.
    pub scale: f32,
    source_ground: Vec3,
    target_ground: Vec3,
}

impl Travel {
    pub fn new(source: &Character, target: &Character) -> Self {
        let ground = |c: &Character| {
            let h = c.standing_world()[c.required(Humanoid::Hips)].translation;
            Vec3::new(h.x, 0.0, h.z)
        };
        Self {
            scale: target.hip_height() / source.hip_height(),
            source_ground: ground(source),
            target_ground: ground(target),
        }
    }

    /// A source world position as a target world position.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        (p - self.source_ground) * self.scale + self.target_ground
    }
}

/// One bone both rigs have.
struct BonePair {
    source: usize,
    target: usize,
    /// Target rest world rotation turned to the canonical pose:
    /// `turn * target_rest_world`.
    target_rest: Quat,
    /// Inverse of the source's, likewise turned.
    source_rest_inv: Quat,
}

/// The bone's direction in the canonical T-pose (facing +Z, Y up, the
/// character's left towards +X), towards its first direction child.
fn canonical_direction(bone: Humanoid) -> Vec3 {
    use Humanoid::*;
    match bone {
        Hips | Spine | Chest | Neck | Head => Vec3::Y,
        LeftShoulder | LeftUpperArm | LeftLowerArm | LeftHand => Vec3::X,
        RightShoulder | RightUpperArm | RightLowerArm | RightHand => Vec3::NEG_X,
        LeftFoot | RightFoot | LeftToes | RightToes => Vec3::Z,
        LeftUpperLeg | RightUpperLeg | LeftLowerLeg | RightLowerLeg => Vec3::NEG_Y,
    }
}

/// The pair of bones whose joints, left minus right, give the side axis
/// of a torso bone: the legs for the hips, the arms above.
fn side_pair(bone: Humanoid) -> Option<[[Humanoid; 2]; 2]> {
    use Humanoid::*;
    match bone {
        Hips => Some([[LeftUpperLeg, RightUpperLeg], [LeftUpperLeg, RightUpperLeg]]),
        Spine | Chest => Some([[LeftShoulder, RightShoulder], [LeftUpperArm, RightUpperArm]]),
        _ => None,
    }
}

/// The rest turn of each humanoid bone of a rig: the rotation that takes
/// the bone, as the rig stands ([`Character::standing_world`]), onto the
/// canonical T-pose, its twist about itself included: for the hips, spine
/// and chest a whole frame (up and side, so the facing is fixed too); for
/// the neck and the limbs the turn of the bone above carried on, then the
/// shortest arc onto the bone's direction ([`carried_turn`]). A bone
/// without a direction (hands, head, toes, or a missing child) takes the
/// turn of the bone above. Turning both rigs to the same canonical pose is
/// what makes their rest poses (T, A, the dataset's all-along-X) and bone
/// rolls irrelevant.
pub fn rest_turns(rig: &Character) -> [Quat; Humanoid::ALL.len()] {
    let map = rig.map();
    let pos = |j: usize| rig.standing_world()[j].translation;
    let mut turns = [Quat::IDENTITY; Humanoid::ALL.len()];
    for bone in Humanoid::ALL {
        let inherited = bone.parent().map_or(Quat::IDENTITY, |p| turns[p.index()]);
        let Some(j) = map.get(bone) else {
            turns[bone.index()] = inherited;
            continue;
        };
        let dir = bone
            .direction_children()
            .iter()
            .find_map(|&c| map.get(c))
            .and_then(|c| (pos(c) - pos(j)).try_normalize());
        let Some(dir) = dir else {
            turns[bone.index()] = inherited;
            continue;
        };
        let side = side_pair(bone).and_then(|pairs| {
            pairs.iter().find_map(|[l, r]| {
                let v = pos(map.get(*l)?) - pos(map.get(*r)?);
                (v - dir * v.dot(dir)).try_normalize()
            })
        });
        turns[bone.index()] = match side {
            // The frame (side, up, forward) onto (X, Y, Z).
            Some(side) => {
                let frame = Mat3::from_cols(side, dir, side.cross(dir));
                Quat::from_mat3(&frame.transpose()).normalize()
            }
            None => match flat_foot_turn(bone, dir) {
                Some(turn) => turn,
                None => carried_turn(inherited, dir, canonical_direction(bone)),
            },
        };
    }
    turns
}

/// A foot's turn: only about the vertical, its heading (`dir`, in the
/// world, the rig standing) onto the facing (+Z), so that the foot keeps
/// how it stands: flat, its ankle above its toes by as much as its build
/// has it. Carrying the leg's turn instead would tilt it by as much as the
/// shin leans (the model's standing pose has its knees bent: 37 degrees),
/// and two rigs whose feet slope differently would disagree on what stands
/// flat. None for a bone that is no foot, or a foot standing straight
/// along its leg (a rest with no standing pose).
fn flat_foot_turn(bone: Humanoid, dir: Vec3) -> Option<Quat> {
    if !matches!(bone, Humanoid::LeftFoot | Humanoid::RightFoot) {
        return None;
    }
    let flat = Vec3::new(dir.x, 0.0, dir.z);
    (flat.length() > 0.2).then(|| Quat::from_rotation_y(-flat.x.atan2(flat.z)))
}

/// Each humanoid bone's canonical frame on a rig: the world rotation of
/// its joint standing ([`Character::standing_world`]) turned by its rest
/// turn ([`rest_turns`]) onto the canonical T-pose; the identity for a
/// bone the rig lacks. A bone's motion is its world rotation times the
/// inverse of this, the same on every rig.
pub fn canonical_frames(rig: &Character) -> [Quat; Humanoid::ALL.len()] {
    let turns = rest_turns(rig);
    Humanoid::ALL.map(|bone| match rig.map().get(bone) {
        Some(j) => (turns[bone.index()] * rig.standing_world()[j].rotation).normalize(),
        None => Quat::IDENTITY,
    })
}

/// The turn of a bone without a frame of its own (neck, head, limbs):
/// the turn of the bone above (`inherited`), which carries the bone's
/// twist along, then the shortest arc from where that leaves the bone's
/// rest direction `dir` onto its canonical direction `to`. A neck that
/// rests along the chest's up gets the chest's turn, its yaw included,
/// whatever its roll or the rig's rest (the shortest arc in world space
/// alone fixes the direction and leaves the twist to the rest pose: the
/// dataset's neck, resting along +X, faced 90 degrees off its chest).
/// Where the bone above turns it straight against its canonical direction
/// (the dataset's legs, resting along the hips' up), that arc is no
/// rotation in particular: the shortest arc in world space is taken
/// instead.
fn carried_turn(inherited: Quat, dir: Vec3, to: Vec3) -> Quat {
    let from = inherited * dir;
    if from.dot(to) > ANTIPARALLEL_DOT {
        (Quat::from_rotation_arc(from, to) * inherited).normalize()
    } else {
        Quat::from_rotation_arc(dir, to)
    }
}

/// Below this cosine a carried direction counts as turned against its
/// canonical one ([`carried_turn`]).
const ANTIPARALLEL_DOT: f32 = -0.5;

/// A mapped bone that does not hang below the humanoid bone above it in
/// the hierarchy (IK-control rigs: a foot under the root, legs beside the
/// hips): it is placed where it would be if it did, its rest offset from
/// that bone carried along.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detached {
    pub joint: usize,
    /// The joint of the humanoid bone above.
    pub above: usize,
    /// The joint's rest position in the frame of `above`.
    pub offset: Vec3,
}

/// The detached bones of a rig, parents first.
pub fn detached_bones(rig: &Character) -> Vec<Detached> {
    let sk = rig.skeleton();
    let is_below = |child: usize, ancestor: usize| {
        let mut j = sk.parent(child);
        while let Some(k) = j {
            if k == ancestor {
                return true;
            }
            j = sk.parent(k);
        }
        false
    };
    let mut out = Vec::new();
    for bone in Humanoid::ALL {
        let Some(joint) = rig.map().get(bone) else {
            continue;
        };
        let mut up = bone.parent();
        while let Some(p) = up {
            if let Some(above) = rig.map().get(p) {
                if !is_below(joint, above) {
                    let rest = rig.rest_world();
                    out.push(Detached {
                        joint,
                        above,
                        offset: rest[above]
                            .inverse()
                            .transform_point(rest[joint].translation),
                    });
                }
                break;
            }
            up = p.parent();
        }
    }
    out
}

/// Moves each detached bone of frame `f` to where the bone above carries
/// it (see [`Detached`]); `w` is scratch.
pub fn place_detached(
    pose: &mut Pose,
    f: usize,
    rig: &Character,
    detached: &[Detached],
    w: &mut Vec<Rigid>,
) {
    let sk = rig.skeleton();
    for d in detached {
        let (t, r) = pose.frame(f);
        sk.world_from_local(t, r, w);
        let at = w[d.above].transform_point(d.offset);
        let local = match sk.parent(d.joint) {
            Some(p) => w[p].inverse().transform_point(at),
            None => at,
        };
        pose.translations[f * pose.joints + d.joint] = local;
    }
}

/// A joint that carries the hips: the top joint strictly between the
/// skeleton's root and the hips, when the hips hang below one (a `Body` or
/// centre-of-gravity control that holds the pelvis mesh, the legs or the
/// torso besides the hips). It moves rigidly with the hips, so that what
/// hangs on it (a mesh parented to it, legs beside the hips) walks along;
/// the joints between it and the hips keep their rest pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Carrier {
    pub joint: usize,
    /// The carrier's rest transform in the frame of the hips.
    pub hips_from_carrier: Rigid,
}

/// The [`Carrier`] of a rig's hips, if any: None when the hips are the
/// root or a child of the root (the root, at the ground or an `Armature`
/// joint, stays where it is, as before).
pub fn hips_carrier(rig: &Character) -> Option<Carrier> {
    let sk = rig.skeleton();
    let hips = rig.required(Humanoid::Hips);
    let mut top = None;
    let mut j = sk.parent(hips)?;
    while let Some(p) = sk.parent(j) {
        top = Some(j);
        j = p;
    }
    let joint = top?;
    let rest = rig.rest_world();
    Some(Carrier {
        joint,
        hips_from_carrier: rest[hips].inverse().mul(&rest[joint]),
    })
}

/// The joint that moves the hips through the world: the [`Carrier`], else
/// the hips.
pub fn travel_joint(rig: &Character) -> usize {
    hips_carrier(rig).map_or(rig.required(Humanoid::Hips), |c| c.joint)
}

/// The transferred pose of every frame of `motion` (on `source`) on
/// `target`, before any foot IK.
pub fn transfer(
    motion: &Motion,
    source: &Character,
    target: &Character,
) -> Result<Pose, RetargetError> {
    if motion.skeleton().len() != source.skeleton().len() {
        return Err(RetargetError::SourceMismatch {
            motion: motion.skeleton().len(),
            rig: source.skeleton().len(),
        });
    }
    let tsk = target.skeleton();
    let nj = tsk.len();
    let (frames_s, frames_t) = (canonical_frames(source), canonical_frames(target));
    // Which bone pair drives each target joint.
    let mut driver: Vec<Option<BonePair>> = (0..nj).map(|_| None).collect();
    for bone in Humanoid::ALL {
        if let (Some(js), Some(jt)) = (source.map().get(bone), target.map().get(bone)) {
            driver[jt] = Some(BonePair {
                source: js,
                target: jt,
                target_rest: frames_t[bone.index()],
                source_rest_inv: frames_s[bone.index()].conjugate(),
            });
        }
    }
    let hips_s = source.required(Humanoid::Hips);
    let hips_t = target.required(Humanoid::Hips);
    let travel = Travel::new(source, target);
    let offsets: Vec<Vec3> = tsk.joints().iter().map(|j| j.offset).collect();
    let detached = detached_bones(target);
    let carrier = hips_carrier(target);

    let frames = motion.frame_count();
    let mut pose = Pose {
        joints: nj,
        translations: Vec::with_capacity(frames * nj),
        rotations: Vec::with_capacity(frames * nj),
    };
    let mut world_s: Vec<Rigid> = Vec::new();
    let mut world_t: Vec<Rigid> = Vec::with_capacity(nj);
    let world_rotation = |d: &BonePair, world_s: &[Rigid]| {
        let delta = world_s[d.source].rotation * d.source_rest_inv;
        (delta * d.target_rest).normalize()
    };
    for f in 0..frames {
        motion.world_transforms(f, &mut world_s);
        world_t.clear();
        for j in 0..nj {
            let parent = tsk.parent(j).map(|p| world_t[p]);
            let parent_rot = parent.map_or(Quat::IDENTITY, |p| p.rotation);
            if let Some(c) = carrier.filter(|c| c.joint == j)
                && let Some(d) = &driver[hips_t]
            {
                // Where the hips go, carried rigidly.
                let hips = Rigid::new(
                    world_rotation(d, &world_s),
                    travel.apply(world_s[hips_s].translation),
                );
                let world = hips.mul(&c.hips_from_carrier);
                let local = parent.map_or(world, |p| p.inverse().mul(&world));
                let local = Rigid::new(local.rotation.normalize(), local.translation);
                world_t.push(parent.map_or(local, |p| p.mul(&local)));
                pose.translations.push(local.translation);
                pose.rotations.push(local.rotation);
                continue;
            }
            let rotation = match &driver[j] {
                Some(d) => {
                    debug_assert_eq!(d.target, j);
                    (parent_rot.conjugate() * world_rotation(d, &world_s)).normalize()
                }
                None => target.rest_rotations()[j],
            };
            let translation = if j == hips_t && carrier.is_none() {
                let p = travel.apply(world_s[hips_s].translation);
                parent.map_or(p, |w| w.inverse().transform_point(p))
            } else {
                offsets[j]
            };
            let local = Rigid::new(rotation, translation);
            world_t.push(parent.map_or(local, |p| p.mul(&local)));
            pose.translations.push(translation);
            pose.rotations.push(rotation);
        }
        place_detached(&mut pose, f, target, &detached, &mut world_t);
    }
    Ok(pose)
}
