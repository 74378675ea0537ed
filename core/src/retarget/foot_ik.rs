//! Planted feet on the target: through each contact the ankle is held at
//! one point, the mean of where the scaled source ankle was over the
//! contact, at the target's own rest ankle height (no sliding, floating or
//! sinking, whatever the proportions), by analytic two-bone IK on the leg;
//! the foot keeps its world orientation. The hold fades in before and out
//! after the contact over [`BLEND_FRAMES`] with a smoothstep, so engaging
//! it adds no jump.

use glam::{Quat, Vec3};

use super::transfer::{Detached, Pose, Travel, detached_bones, place_detached, rest_turns};
use super::{Character, Humanoid};
use crate::features::runs;
use crate::window::centred_mean;
use crate::{Motion, Rigid, Skeleton};

/// Frames over which the hold fades in before and out after a contact.
pub const BLEND_FRAMES: usize = 6;

/// Below this distance (metres) the ankle is where it should be and the leg
/// is left alone (so that retargeting onto the same rig changes nothing).
const REACHED_M: f32 = 1e-5;

/// Contacts on the source when the take gives none: the ankle within a
/// twentieth of the hip height of its lowest point in the take (rest poses
/// need not stand) and slower than a third of the hip height per second,
/// for at least three frames.
pub fn detect_contacts(motion: &Motion, source: &Character) -> [Vec<bool>; 2] {
    let hip = source.hip_height();
    let feet = Humanoid::FEET.map(|f| source.required(f));
    let n = motion.frame_count();
    let positions = motion.world_positions();
    let nj = motion.skeleton().len();
    let dt = 1.0 / motion.fps();
    [0, 1].map(|k| {
        let p = |f: usize| positions[f * nj + feet[k]];
        let ground = (0..n).map(|f| p(f).y).fold(f32::INFINITY, f32::min);
        let mut flags: Vec<bool> = (0..n)
            .map(|f| {
                let (a, b) = (p(f.saturating_sub(1)), p((f + 1).min(n - 1)));
                let span = ((f + 1).min(n - 1) - f.saturating_sub(1)).max(1) as f32 * dt;
                let speed = Vec3::new(b.x - a.x, 0.0, b.z - a.z).length() / span;
                p(f).y < ground + 0.05 * hip && speed < hip / 3.0
            })
            .collect();
        for (s, e) in runs(&flags, true) {
            if e - s < 3 {
                flags[s..e].iter_mut().for_each(|c| *c = false);
            }
        }
        flags
    })
}

/// Weight of the hold `k` frames outside a contact (k >= 1).
fn fade(k: usize) -> f32 {
    if k > BLEND_FRAMES {
        return 0.0;
    }
    crate::blend::smoothstep(1.0 - k as f32 / (BLEND_FRAMES + 1) as f32)
}

/// An axis of the canonical pose (X side, Y up, Z forward) in the frame of
/// `target`'s hips joint: with the hips' world rotation of a frame, that
/// axis in the world then.
fn hips_axis(target: &Character, canonical: Vec3) -> Vec3 {
    let hips = target.required(Humanoid::Hips);
    let turn = rest_turns(target)[Humanoid::Hips.index()];
    (turn * target.rest_world()[hips].rotation).conjugate() * canonical
}

fn world(sk: &Skeleton, pose: &Pose, f: usize, out: &mut Vec<Rigid>) {
    let (t, r) = pose.frame(f);
    sk.world_from_local(t, r, out);
}

/// Holds the target's planted feet (see the module): changes the rotations
/// of the upper legs, lower legs and feet of `pose`, and lowers the hips
/// (smoothly) where a leg could not reach its planted point.
pub fn plant_feet(
    pose: &mut Pose,
    motion: &Motion,
    source: &Character,
    target: &Character,
    contacts: &[Vec<bool>; 2],
) {
    let sk = target.skeleton();
    let n = motion.frame_count();
    let legs = [
        [
            Humanoid::LeftUpperLeg,
            Humanoid::LeftLowerLeg,
            Humanoid::LeftFoot,
        ],
        [
            Humanoid::RightUpperLeg,
            Humanoid::RightLowerLeg,
            Humanoid::RightFoot,
        ],
    ]
    .map(|leg| leg.map(|b| target.required(b)));
    let goals = hold_points(motion, source, target, contacts, pose);
    let detached = detached_bones(target);
    lower_hips(pose, target, &legs, &goals, &detached);
    // A foot that is no child of its leg: where the leg carries it.
    let carried = legs.map(|[_, knee, ankle]| {
        detached
            .iter()
            .find(|d| d.joint == ankle && d.above == knee)
            .map(|d| d.offset)
    });
    // The way a knee bends.
    let hips = target.required(Humanoid::Hips);
    let forward_in_hips = hips_axis(target, Vec3::Z);
    let mut w = Vec::new();
    #[allow(clippy::needless_range_loop)] // a frame index into both feet's goals
    for f in 0..n {
        for (k, leg) in legs.iter().enumerate() {
            let Some((weight, point)) = goals[k][f] else {
                continue;
            };
            world(sk, pose, f, &mut w);
            let current = w[leg[2]].translation;
            let goal = current.lerp(point, weight);
            if current.distance(goal) < REACHED_M {
                continue;
            }
            let forward = w[hips].rotation * forward_in_hips;
            let ik = Leg {
                joints: *leg,
                carried: carried[k],
                forward,
            };
            two_bone_ik(sk, pose, f, &ik, goal, &mut w);
            if carried[k].is_none() {
                // Detached bones below the leg (toes of an IK rig) follow.
                place_detached(pose, f, target, &detached, &mut w);
            }
        }
    }
}

/// Per foot, per frame: the weight of the hold and its point: the mean over
/// the contact of the scaled source ankle, moved sideways (across the
/// hips' facing) to where the target's own leg puts it (a wide robot keeps
/// its wide stance, the stride still follows the source), at the rest
/// ankle height.
fn hold_points(
    motion: &Motion,
    source: &Character,
    target: &Character,
    contacts: &[Vec<bool>; 2],
    pose: &Pose,
) -> [Vec<Option<(f32, Vec3)>>; 2] {
    let travel = Travel::new(source, target);
    let rest_ankle = target.rest_ankle_heights();
    let n = motion.frame_count();
    let src_positions = motion.world_positions();
    let nj_s = motion.skeleton().len();
    let sk = target.skeleton();
    let hips = target.required(Humanoid::Hips);
    let feet = Humanoid::FEET.map(|b| target.required(b));
    let side_in_hips = hips_axis(target, Vec3::X);
    let mut w = Vec::new();
    let target_feet: Vec<([Vec3; 2], Vec3)> = (0..n)
        .map(|f| {
            world(sk, pose, f, &mut w);
            let side = w[hips].rotation * side_in_hips;
            let side = Vec3::new(side.x, 0.0, side.z).normalize_or_zero();
            (feet.map(|j| w[j].translation), side)
        })
        .collect();
    [0, 1].map(|k| {
        let src_ankle = source.required(Humanoid::FEET[k]);
        let mut goal: Vec<Option<(f32, Vec3)>> = vec![None; n];
        for (a, b) in runs(&contacts[k], true) {
            let mean = (a..b)
                .map(|f| {
                    let s = travel.apply(src_positions[f * nj_s + src_ankle]);
                    let (own, side) = target_feet[f];
                    s + side * (own[k] - s).dot(side)
                })
                .sum::<Vec3>()
                / (b - a) as f32;
            let point = Vec3::new(mean.x, rest_ankle[k], mean.z);
            let first = a.saturating_sub(BLEND_FRAMES);
            let last = (b + BLEND_FRAMES).min(n);
            for (f, g) in goal.iter_mut().enumerate().take(last).skip(first) {
                let weight = if f < a {
                    fade(a - f)
                } else if f >= b {
                    fade(f + 1 - b)
                } else {
                    1.0
                };
                if g.is_none_or(|(w0, _)| weight > w0) {
                    *g = Some((weight, point));
                }
            }
        }
        goal
    })
}

/// One leg for [`two_bone_ik`]: its hip, knee and ankle joints, the
/// ankle's offset in the knee's frame for a foot that is no child of the
/// leg, and the hips' forward direction (world) this frame.
struct Leg {
    joints: [usize; 3],
    carried: Option<Vec3>,
    forward: Vec3,
}

/// How far (a share of the thigh's length) the bend direction is pulled
/// toward the hips' forward: a knee bent by more keeps its own plane.
const POLE_SHARE: f32 = 0.3;

/// The share of a leg's full length IK may use: a leg locked fully straight
/// snaps (the knee's angle changes fastest there).
const REACH: f32 = 0.995;

/// Lowers the hips on the frames where a held foot is out of the leg's
/// reach, by as much as the farthest one needs, smoothed over time (a
/// running maximum, then a running mean, over [`BLEND_FRAMES`] each side:
/// never less than needed, and no jump).
fn lower_hips(
    pose: &mut Pose,
    target: &Character,
    legs: &[[usize; 3]; 2],
    goals: &[Vec<Option<(f32, Vec3)>>; 2],
    detached: &[Detached],
) {
    let sk = target.skeleton();
    // The hips are lowered through the joint that carries them.
    let hips = super::transfer::travel_joint(target);
    let n = goals[0].len();
    let mut w = Vec::new();
    let mut drop = vec![0f32; n];
    for (f, d) in drop.iter_mut().enumerate() {
        world(sk, pose, f, &mut w);
        for (k, [hip, knee, ankle]) in legs.iter().enumerate() {
            let Some((weight, point)) = goals[k][f] else {
                continue;
            };
            let (a, c) = (w[*hip].translation, w[*ankle].translation);
            let reach =
                (a.distance(w[*knee].translation) + w[*knee].translation.distance(c)) * REACH;
            let goal = c.lerp(point, weight);
            if a.distance(goal) <= reach {
                continue;
            }
            let flat = Vec3::new(a.x - goal.x, 0.0, a.z - goal.z).length();
            let need = if flat < reach {
                (a.y - goal.y) - (reach * reach - flat * flat).sqrt()
            } else {
                a.y - goal.y
            };
            *d = d.max(need);
        }
    }
    if drop.iter().all(|&d| d <= 0.0) {
        return;
    }
    let window = |f: usize| f.saturating_sub(BLEND_FRAMES)..(f + BLEND_FRAMES + 1).min(n);
    let peak: Vec<f32> = (0..n)
        .map(|f| drop[window(f)].iter().copied().fold(0.0, f32::max))
        .collect();
    for (f, mean) in centred_mean(&peak, BLEND_FRAMES).into_iter().enumerate() {
        if mean <= 0.0 {
            continue;
        }
        world(sk, pose, f, &mut w);
        let parent_rot = sk.parent(hips).map_or(Quat::IDENTITY, |p| w[p].rotation);
        let local = &mut pose.translations[f * pose.joints + hips];
        *local -= parent_rot.conjugate() * Vec3::new(0.0, mean, 0.0);
        place_detached(pose, f, target, detached, &mut w);
    }
}

/// Analytic two-bone IK: turns the upper and lower leg so the ankle reaches
/// `goal` (as near as the leg's length allows), the knee staying in its
/// bend plane; the foot keeps its world rotation. `carried`: the ankle's
/// offset in the knee's frame for a foot that is no child of the leg (it is
/// then moved there). `w` is scratch.
fn two_bone_ik(
    sk: &Skeleton,
    pose: &mut Pose,
    f: usize,
    leg: &Leg,
    goal: Vec3,
    w: &mut Vec<Rigid>,
) {
    let [hip, knee, ankle] = leg.joints;
    let carried = leg.carried;
    let parent_rot = |w: &[Rigid], j: usize| sk.parent(j).map_or(Quat::IDENTITY, |p| w[p].rotation);
    let ankle_at = |w: &[Rigid]| match carried {
        Some(offset) => w[knee].transform_point(offset),
        None => w[ankle].translation,
    };
    world(sk, pose, f, w);
    let foot_world = w[ankle].rotation;
    let (a, b, c) = (w[hip].translation, w[knee].translation, ankle_at(w));
    let (l1, l2) = (a.distance(b), b.distance(c));
    let to_goal = goal - a;
    let Some(u) = to_goal.try_normalize() else {
        return;
    };
    let d = to_goal
        .length()
        .clamp((l1 - l2).abs() + 1e-5, l1 + l2 - 1e-5);
    // The bend direction: the knee away from the hip-goal line, pulled
    // toward the hips' forward by [`POLE_SHARE`] of the thigh: a bent knee
    // keeps its own plane, a nearly straight one (whose plane is noise)
    // bends forward instead of flipping sideways from frame to frame.
    let bend = (b - a) - u * (b - a).dot(u);
    let pole = (leg.forward - u * leg.forward.dot(u)).normalize_or_zero();
    let v = (bend + pole * (POLE_SHARE * l1))
        .try_normalize()
        .or_else(|| (Vec3::Z - u * u.z).try_normalize())
        .unwrap_or(Vec3::X);
    let cos_a = ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d)).clamp(-1.0, 1.0);
    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
    let new_knee = a + (u * cos_a + v * sin_a) * l1;
    let reach = a + u * d;
    if let (Some(from), Some(to)) = ((b - a).try_normalize(), (new_knee - a).try_normalize()) {
        let turned = (Quat::from_rotation_arc(from, to) * w[hip].rotation).normalize();
        pose.rotations_mut(f)[hip] = (parent_rot(w, hip).conjugate() * turned).normalize();
    }
    world(sk, pose, f, w);
    let (b1, c1) = (w[knee].translation, ankle_at(w));
    if let (Some(from), Some(to)) = ((c1 - b1).try_normalize(), (reach - b1).try_normalize()) {
        let turned = (Quat::from_rotation_arc(from, to) * w[knee].rotation).normalize();
        pose.rotations_mut(f)[knee] = (parent_rot(w, knee).conjugate() * turned).normalize();
    }
    world(sk, pose, f, w);
    if carried.is_some() {
        let at = ankle_at(w);
        pose.translations[f * pose.joints + ankle] = match sk.parent(ankle) {
            Some(p) => w[p].inverse().transform_point(at),
            None => at,
        };
    }
    pose.rotations_mut(f)[ankle] = (parent_rot(w, ankle).conjugate() * foot_world).normalize();
}
