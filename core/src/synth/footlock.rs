//! Foot-lock clean-up after the networks: through every input contact the
//! foot's ground point is held in one place (horizontally; its height stays
//! the network's): where the network put it on average ([`foot_lock`]), or
//! where the session's pad puts it ([`foot_lock_to`], what synthesis uses),
//! by two-bone IK on the leg, with the foot
//! keeping its world orientation. Outside the contact the correction
//! fades with a smoothstep, whose velocity and acceleration are zero at
//! both ends, so that engaging and releasing the lock adds no jump (a
//! linear fade starts and stops the correction at once, a pop in
//! acceleration). Two more things keep the foot's motion smooth where the
//! lock lets go: the correction carries on with the velocity it had at the
//! contact's edge (inside, it cancels the network's sliding foot; a fade
//! from a frozen value would start the foot at the network's speed in one
//! frame; the carry fades over [`BLEND_FRAMES`]), and a large correction
//! fades over more frames
//! ([`blend_frames`]: at most [`FADE_CM_PER_FRAME`] a frame, within
//! [`BLEND_FRAMES`]..=[`MAX_BLEND_FRAMES`]).

use glam::{Quat, Vec3};

use crate::features::runs;
use crate::rig::Rig;
use crate::{Motion, Rigid};

/// Fewest frames over which the correction fades in before and out after
/// a contact.
pub const BLEND_FRAMES: usize = 6;
/// Most frames of a fade: a large correction fades over more frames, so
/// that it moves the foot by at most [`FADE_CM_PER_FRAME`] a frame.
pub const MAX_BLEND_FRAMES: usize = 16;
/// Largest mean speed (cm/frame) at which a fading correction moves the foot.
pub const FADE_CM_PER_FRAME: f32 = 1.5;
/// Largest velocity (cm/frame) of the correction that carries on past a
/// contact's edge (a guard: inside a contact it is the network foot's
/// sliding, a few cm a frame where a run's foot lands).
pub const MAX_CARRY_CM_PER_FRAME: f32 = 8.0;

/// Frames over which a correction of `length` metres fades.
fn blend_frames(length: f32) -> usize {
    let frames = (length * 100.0 / FADE_CM_PER_FRAME).ceil() as usize;
    frames.clamp(BLEND_FRAMES, MAX_BLEND_FRAMES)
}

/// Weight of the correction `k` frames outside a contact (k >= 1) for a
/// fade over `frames`: smoothstep from 1 at the contact to 0 at
/// `frames + 1` frames away.
fn fade(k: usize, frames: usize) -> f32 {
    let x = (1.0 - k as f32 / (frames + 1) as f32).max(0.0);
    x * x * (3.0 - 2.0 * x)
}

/// Returns a copy of `motion` with the feet locked through `contacts`
/// (per foot, per frame).
pub fn foot_lock(motion: &Motion, rig: &Rig, contacts: &[Vec<bool>; 2]) -> crate::Result<Motion> {
    foot_lock_to(motion, rig, contacts, None)
}

/// [`foot_lock`], each contact held where the session's pad puts the foot
/// (on average over the contact), so that a foot lands where the finger
/// (or an edit on the timeline) put it: `spots[k][f]` is foot `k`'s pad
/// position at frame `f` in the world (through the body's character frame
/// at `f`). Measured on the validation takes (from the mocap start, the
/// 12-15 model): foot placement error 1.38 cm held where the network put
/// the foot, 0.88 halfway to the pad, 0.62 at the pad; MPJPE 3.25, 3.20,
/// 3.18 cm; the ankle jumps at contact changes the same (0.91x of the
/// mocap's largest).
#[allow(clippy::needless_range_loop)] // frame indices address several arrays
pub fn foot_lock_to(
    motion: &Motion,
    rig: &Rig,
    contacts: &[Vec<bool>; 2],
    spots: Option<&[Vec<Vec3>; 2]>,
) -> crate::Result<Motion> {
    let sk = motion.skeleton();
    let n = motion.frame_count();
    let nj = sk.len();
    let mut rotations: Vec<Quat> = (0..n).flat_map(|f| motion.rotations(f).to_vec()).collect();
    let translations: Vec<Vec3> = (0..n)
        .flat_map(|f| motion.translations(f).to_vec())
        .collect();
    let world: Vec<Vec<Rigid>> = (0..n)
        .map(|f| {
            let mut w = Vec::new();
            motion.world_transforms(f, &mut w);
            w
        })
        .collect();
    for k in 0..2 {
        let (ankle, toe) = (rig.ankles[k], rig.toes[k]);
        let Some(knee) = sk.parent(ankle) else {
            continue;
        };
        let Some(hip) = sk.parent(knee) else { continue };
        let mid = |f: usize| {
            let m = (world[f][ankle].translation + world[f][toe].translation) * 0.5;
            Vec3::new(m.x, 0.0, m.z)
        };
        // Horizontal offset to apply at each frame (weight, offset).
        let mut offset = vec![(0.0f32, Vec3::ZERO); n];
        let spans = runs(&contacts[k][..n.min(contacts[k].len())], true);
        for (i, &(a, b)) in spans.iter().enumerate() {
            let lock = match spots {
                Some(spots) => {
                    let pad = (a..b).map(|f| spots[k][f]).sum::<Vec3>() / (b - a) as f32;
                    Vec3::new(pad.x, 0.0, pad.z)
                }
                None => (a..b).map(mid).sum::<Vec3>() / (b - a) as f32,
            };
            for f in a..b {
                offset[f] = (1.0, lock - mid(f));
            }
            // Outside the contact the correction carries on with the
            // velocity it had at the contact's edge (the foot's velocity
            // stays continuous), that carry fading over BLEND_FRAMES, while
            // the correction itself fades over `blend_frames`, within the
            // frames to the neighbouring contact. Where the fades of two
            // contacts meet (a short swing) they add up; a switch from one
            // to the other would make the foot jump in mid-air.
            // (The take's own ends do not shorten a fade: it is cut there.)
            let before = if i > 0 {
                a - spans[i - 1].1
            } else {
                usize::MAX
            };
            let after = spans.get(i + 1).map_or(usize::MAX, |s| s.0 - b);
            let edges = [
                (a, (a + 1).min(b - 1), -1isize, before),
                (b - 1, b.saturating_sub(2).max(a), 1, after),
            ];
            for (edge, inner, dir, gap) in edges {
                let d = lock - mid(edge);
                let v = (d - (lock - mid(inner))).clamp_length_max(MAX_CARRY_CM_PER_FRAME / 100.0);
                let frames = blend_frames(d.length()).min(gap);
                for kk in 1..=frames {
                    let f = edge as isize + dir * kk as isize;
                    if f < 0 || f >= n as isize {
                        break;
                    }
                    let f = f as usize;
                    let w = fade(kk, frames);
                    let carry = v * kk as f32 * fade(kk, BLEND_FRAMES.min(frames));
                    let (w0, d0) = offset[f];
                    offset[f] = (w0.max(w), d0 + d * w + carry);
                }
            }
        }
        for (f, &(w, d)) in offset.iter().enumerate() {
            if w <= 0.0 {
                continue;
            }
            let wf = &world[f];
            let target = wf[ankle].translation + d;
            let r = &mut rotations[f * nj..(f + 1) * nj];
            two_bone_ik(wf, r, sk.parent(hip), hip, knee, ankle, target);
        }
    }
    motion.with_tracks(translations, rotations)
}

fn angle(a: Vec3, b: Vec3) -> f32 {
    a.normalize_or_zero()
        .dot(b.normalize_or_zero())
        .clamp(-1.0, 1.0)
        .acos()
}

/// Analytic two-bone IK (after Holden): rotates `hip` and `knee` so that the
/// ankle reaches `target`, bending in the leg's current plane; the ankle's
/// world rotation is kept. `world` is the frame's FK before the change.
#[allow(clippy::too_many_arguments)]
fn two_bone_ik(
    world: &[Rigid],
    local_r: &mut [Quat],
    hip_parent: Option<usize>,
    hip: usize,
    knee: usize,
    ankle: usize,
    target: Vec3,
) {
    let (a, b, c) = (
        world[hip].translation,
        world[knee].translation,
        world[ankle].translation,
    );
    let lab = (b - a).length();
    let lcb = (c - b).length();
    if lab < 1e-4 || lcb < 1e-4 {
        return;
    }
    let lat = (target - a).length().clamp(1e-4, (lab + lcb) * 0.9999);
    let ac_ab_0 = angle(c - a, b - a);
    let ba_bc_0 = angle(a - b, c - b);
    let ac_at_0 = angle(c - a, target - a);
    let ac_ab_1 = ((lcb * lcb - lab * lab - lat * lat) / (-2.0 * lab * lat))
        .clamp(-1.0, 1.0)
        .acos();
    let ba_bc_1 = ((lat * lat - lab * lab - lcb * lcb) / (-2.0 * lab * lcb))
        .clamp(-1.0, 1.0)
        .acos();
    let axis0 = (c - a).cross(b - a).normalize_or_zero();
    let axis1 = (c - a).cross(target - a).normalize_or_zero();
    if axis0 == Vec3::ZERO {
        return;
    }
    let a_gr = world[hip].rotation;
    let b_gr = world[knee].rotation;
    let r0 = Quat::from_axis_angle(a_gr.inverse() * axis0, ac_ab_1 - ac_ab_0);
    let r1 = Quat::from_axis_angle(b_gr.inverse() * axis0, ba_bc_1 - ba_bc_0);
    let r2 = if axis1 == Vec3::ZERO {
        Quat::IDENTITY
    } else {
        Quat::from_axis_angle(a_gr.inverse() * axis1, ac_at_0)
    };
    local_r[hip] = (local_r[hip] * (r0 * r2)).normalize();
    local_r[knee] = (local_r[knee] * r1).normalize();
    // New world rotation of the knee; keep the ankle's world rotation.
    let parent_r = hip_parent.map_or(Quat::IDENTITY, |p| world[p].rotation);
    let knee_world = parent_r * local_r[hip] * local_r[knee];
    local_r[ankle] = (knee_world.inverse() * world[ankle].rotation).normalize();
}
