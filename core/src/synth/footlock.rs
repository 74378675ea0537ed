//! Foot-lock clean-up after the networks: through every input contact the
//! foot's ground point is held where it was on average (horizontally; its
//! height stays the network's), by two-bone IK on the leg, with the foot
//! keeping its world orientation. The correction fades in before and out
//! after the contact over [`BLEND_FRAMES`] frames with a smoothstep, whose
//! velocity and acceleration are zero at both ends, so that engaging and
//! releasing the lock adds no jump (a linear fade starts and stops the
//! correction at once, a pop in acceleration).

use glam::{Quat, Vec3};

use crate::features::runs;
use crate::rig::Rig;
use crate::{Motion, Rigid};

/// Frames over which the correction fades in before and out after a contact.
pub const BLEND_FRAMES: usize = 6;

/// Weight of the correction `k` frames outside a contact (k >= 1):
/// smoothstep from 1 at the contact to 0 at `BLEND_FRAMES + 1` frames away.
fn fade(k: usize) -> f32 {
    let x = 1.0 - k as f32 / (BLEND_FRAMES + 1) as f32;
    x * x * (3.0 - 2.0 * x)
}

/// Weight of the lock at frame `f` for a contact over frames `a..b`: 1
/// inside it, fading outside it over [`BLEND_FRAMES`].
fn lock_weight(f: usize, a: usize, b: usize) -> f32 {
    if f < a {
        fade(a - f)
    } else if f >= b {
        fade(f + 1 - b)
    } else {
        1.0
    }
}

/// Returns a copy of `motion` with the feet locked through `contacts`
/// (per foot, per frame).
#[allow(clippy::needless_range_loop)] // frame indices address several arrays
pub fn foot_lock(motion: &Motion, rig: &Rig, contacts: &[Vec<bool>; 2]) -> crate::Result<Motion> {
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
        for (a, b) in runs(&contacts[k][..n.min(contacts[k].len())], true) {
            let lock = (a..b).map(mid).sum::<Vec3>() / (b - a) as f32;
            for f in a.saturating_sub(BLEND_FRAMES)..(b + BLEND_FRAMES).min(n) {
                let w = lock_weight(f, a, b);
                // Frames inside a contact win over fades of a neighbour.
                if w > offset[f].0 {
                    let anchor = mid(f.clamp(a, b - 1));
                    offset[f] = (w, (lock - anchor) * w);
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
