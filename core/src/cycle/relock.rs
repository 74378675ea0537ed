//! Locking the feet again after a seam was closed: through each contact
//! the foot's ground point is held at its mean, fading linearly over
//! [`BLEND_FRAMES`] on either side, by two-bone IK with the foot keeping
//! its world orientation, solved in double precision. It is simpler than
//! [`crate::synth::foot_lock`] (no rolling sole, no velocity-carrying
//! smoothstep fades): the two are to become one foot lock with options. The loop's feet are already locked almost
//! everywhere, so most corrections are a fraction of a millimetre, and in
//! single precision the `acos` of a nearly straight leg would turn them
//! into jitter of the same size (foot skate the source did not have).

use glam::{DQuat, DVec3, Quat, Vec3};

use crate::features::runs;
use crate::rig::Rig;
use crate::synth::BLEND_FRAMES;
use crate::{Motion, Rigid};

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

fn dq(q: Quat) -> DQuat {
    DQuat::from_xyzw(
        f64::from(q.x),
        f64::from(q.y),
        f64::from(q.z),
        f64::from(q.w),
    )
}

fn fq(q: DQuat) -> Quat {
    let q = q.normalize();
    Quat::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32).normalize()
}

/// `motion` with the feet locked through `contacts` (per foot, per frame).
#[allow(clippy::needless_range_loop)] // frame indices address several arrays
pub(crate) fn relock(motion: &Motion, rig: &Rig, contacts: &[Vec<bool>; 2]) -> Motion {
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
            let m = (d(world[f][ankle].translation) + d(world[f][toe].translation)) * 0.5;
            DVec3::new(m.x, 0.0, m.z)
        };
        let mut offset = vec![(0.0f64, DVec3::ZERO); n];
        for (a, b) in runs(&contacts[k][..n.min(contacts[k].len())], true) {
            let lock = (a..b).map(mid).sum::<DVec3>() / (b - a) as f64;
            for f in a.saturating_sub(BLEND_FRAMES)..(b + BLEND_FRAMES).min(n) {
                let w = if f < a {
                    1.0 - (a - f) as f64 / (BLEND_FRAMES + 1) as f64
                } else if f >= b {
                    1.0 - (f + 1 - b) as f64 / (BLEND_FRAMES + 1) as f64
                } else {
                    1.0
                };
                if w > offset[f].0 {
                    let anchor = mid(f.clamp(a, b - 1));
                    offset[f] = (w, (lock - anchor) * w);
                }
            }
        }
        for (f, &(w, off)) in offset.iter().enumerate() {
            if w <= 0.0 {
                continue;
            }
            let wf = &world[f];
            let target = d(wf[ankle].translation) + off;
            let r = &mut rotations[f * nj..(f + 1) * nj];
            two_bone_ik(wf, r, sk.parent(hip), [hip, knee, ankle], target);
        }
    }
    motion
        .with_tracks(translations, rotations)
        .unwrap_or_else(|_| motion.clone())
}

fn angle(a: DVec3, b: DVec3) -> f64 {
    a.normalize_or_zero()
        .dot(b.normalize_or_zero())
        .clamp(-1.0, 1.0)
        .acos()
}

/// Analytic two-bone IK (after Holden), as in the synthesis' foot lock, in
/// double precision: hip and knee turn so that the ankle reaches `target`
/// in the leg's plane; the ankle keeps its world rotation.
fn two_bone_ik(
    world: &[Rigid],
    local_r: &mut [Quat],
    hip_parent: Option<usize>,
    [hip, knee, ankle]: [usize; 3],
    target: DVec3,
) {
    let (a, b, c) = (
        d(world[hip].translation),
        d(world[knee].translation),
        d(world[ankle].translation),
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
    if axis0 == DVec3::ZERO {
        return;
    }
    let a_gr = dq(world[hip].rotation);
    let b_gr = dq(world[knee].rotation);
    let r0 = DQuat::from_axis_angle(a_gr.inverse() * axis0, ac_ab_1 - ac_ab_0);
    let r1 = DQuat::from_axis_angle(b_gr.inverse() * axis0, ba_bc_1 - ba_bc_0);
    let r2 = if axis1 == DVec3::ZERO {
        DQuat::IDENTITY
    } else {
        DQuat::from_axis_angle(a_gr.inverse() * axis1, ac_at_0)
    };
    let hip_local = (dq(local_r[hip]) * (r0 * r2)).normalize();
    let knee_local = (dq(local_r[knee]) * r1).normalize();
    let parent_r = hip_parent.map_or(DQuat::IDENTITY, |p| dq(world[p].rotation));
    let knee_world = parent_r * hip_local * knee_local;
    local_r[hip] = fq(hip_local);
    local_r[knee] = fq(knee_local);
    local_r[ankle] = fq(knee_world.inverse() * dq(world[ankle].rotation));
}
