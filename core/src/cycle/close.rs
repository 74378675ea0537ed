//! Closing a loop window's seam, and putting the loop in a root mode.
//!
//! The seam is closed by inertialization-style offsets (after Holden's 2022
//! article on looping mocap): the difference in value and in velocity
//! between the window's end and its start is split in two, half added to
//! the first frames and half taken from the last, each decaying to zero
//! over [`BLEND_SECS`] with a quintic falloff (zero slope and curvature
//! where it ends). Spreading the difference over the whole clip instead
//! would make every planted foot slide a little. Offsets go on the local
//! rotations (and animated translations) of the body's joints and on the
//! hips' world transform, the end's brought onto the start's by the cycle's
//! travel and turn.
//!
//! Then the feet are locked again ([`super::relock`]) on three
//! repeats of the loop, so that a contact that runs across the seam is one
//! contact, and the middle repeat is kept: it is periodic because the three
//! are, and nothing of the edges reaches it.
//!
//! Root modes: the loop is re-anchored so that its start stands at the
//! origin facing +Z. With root motion the ground-level root joint (joint 0,
//! when the hips are below it) follows the cycle's constant-turn path from
//! the identity to the cycle's travel, so every repeat moves by the same
//! vector and turns by the same angle; in place that joint stays at the
//! origin and the body walks on the spot (the hips carry the path when
//! there is no ground-level root).

use glam::{Quat, Vec3};

use super::find::Candidate;
use super::planar::Planar;
use super::relock::relock;
use super::{RootMode, across_yaw};
use crate::rig::Rig;
use crate::{Motion, Rigid};

/// Seconds over which the seam offsets decay on each side of the seam.
pub const BLEND_SECS: f32 = 0.25;

/// Quintic falloff of a value: 1 at 0, 0 at 1, zero slope and curvature at
/// both ends.
fn decay_value(u: f32) -> f32 {
    let u = u.clamp(0.0, 1.0);
    1.0 - u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
}

/// Quintic falloff of a slope: 0 at 0 with slope 1, 0 at 1 with zero slope,
/// zero curvature at both ends.
fn decay_slope(u: f32) -> f32 {
    let u = u.clamp(0.0, 1.0);
    u - 6.0 * u.powi(3) + 8.0 * u.powi(4) - 3.0 * u.powi(5)
}

/// Rotation vector of a unit quaternion (shortest arc).
fn log(q: Quat) -> Vec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = Vec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-9 {
        return v * 2.0;
    }
    v * (2.0 * s.atan2(q.w) / s)
}

fn exp(v: Vec3) -> Quat {
    Quat::from_scaled_axis(v)
}

/// The offset curve of one channel: half the value difference `d` and half
/// the velocity difference `dv` (per frame) at each side of the seam.
#[derive(Clone, Copy)]
struct Seam {
    d: Vec3,
    dv: Vec3,
    blend: f32,
    frames: usize,
}

impl Seam {
    /// Offset at loop frame `i` (0..=N): `+d/2` at 0, `-d/2` at N, with
    /// slopes `dv/2` and `-dv/2`; zero from `blend` frames away.
    fn at(&self, i: usize) -> Vec3 {
        let (start, end) = self.split(i);
        start + end
    }

    /// The offset at loop frame `i` from the start's side and from the
    /// end's.
    fn split(&self, i: usize) -> (Vec3, Vec3) {
        let w = self.blend;
        let u0 = i as f32 / w;
        let u1 = (self.frames - i) as f32 / w;
        let start = self.d * 0.5 * decay_value(u0) + self.dv * 0.5 * w * decay_slope(u0);
        let end = -self.d * 0.5 * decay_value(u1) + self.dv * 0.5 * w * decay_slope(u1);
        (start, end)
    }
}

/// The source frames a channel reads: clamped neighbours for velocities.
struct Span {
    frames: usize,
}

impl Span {
    fn neighbours(&self, f: usize) -> (usize, usize) {
        (f.saturating_sub(1), (f + 1).min(self.frames - 1))
    }
}

/// What the closing produced, before the root mode is applied.
pub(crate) struct Closed {
    /// The loop, N + 1 frames, key N equal to key 0 (after `per_cycle`).
    pub motion: Motion,
    /// The cycle's travel and turn in the loop's coordinates.
    pub travel: Planar,
    /// The loop's contacts, N frames.
    pub contacts: [Vec<bool>; 2],
    /// World positions of the window cut straight from the take, anchored
    /// like the loop: N + 1 frames, the last the take's frame at the end.
    pub cut_positions: Vec<Vec3>,
}

/// The anchor of a window: its start's hips on the ground, facing the
/// window's mean facing with the cycle's turn taken out.
fn anchor(world: &[Vec<Rigid>], rig: &Rig, start: usize, n: usize, turn: f32) -> Planar {
    let (mut s, mut c) = (0.0f32, 0.0f32);
    for i in 0..n {
        let yaw = across_yaw(&world[start + i], rig) - turn * i as f32 / n as f32;
        s += yaw.sin();
        c += yaw.cos();
    }
    let hips = world[start][rig.hips].translation;
    Planar::new(s.atan2(c), hips.x, hips.z)
}

/// Closes the seam of `candidate`'s window in `motion` and puts the loop in
/// `mode`. `contacts` are the take's, per foot and frame.
pub(crate) fn close(
    motion: &Motion,
    rig: &Rig,
    contacts: &[Vec<bool>; 2],
    candidate: &Candidate,
    mode: RootMode,
) -> Closed {
    let sk = motion.skeleton();
    let nj = sk.len();
    let take = Span {
        frames: motion.frame_count(),
    };
    let (s, e) = (candidate.window.start_frame, candidate.window.end_frame);
    let n = e - s;
    let hips = rig.hips;
    let blend = (BLEND_SECS * motion.fps())
        .round()
        .clamp(1.0, ((n - 1) / 2) as f32);
    let world: Vec<Vec<Rigid>> = (0..take.frames)
        .map(|f| {
            if f + 1 >= s && f <= e + 1 {
                let mut w = Vec::new();
                motion.world_transforms(f, &mut w);
                w
            } else {
                Vec::new()
            }
        })
        .collect();
    let cycle = candidate.travel;
    let back = cycle.inverse();

    // The body below the hips: local rotations, and translations where
    // they move.
    let below: Vec<usize> = (hips + 1..nj)
        .filter(|&j| sk.is_in_subtree(j, hips))
        .collect();
    let moving_t: Vec<usize> = below
        .iter()
        .copied()
        .filter(|&j| !motion.translation_is_constant(j))
        .collect();

    let seam = |d: Vec3, dv: Vec3| Seam {
        d,
        dv,
        blend,
        frames: n,
    };
    // Rotation channel: value at a frame, as read from the start's side.
    let rot_seam = |q: &dyn Fn(usize) -> Quat| {
        let omega = |f: usize| {
            let (a, b) = take.neighbours(f);
            if a == b {
                Vec3::ZERO
            } else {
                log(q(a).inverse() * q(b)) / (b - a) as f32
            }
        };
        seam(log(q(s).inverse() * q(e)), omega(e) - omega(s))
    };
    let vec_seam = |x: &dyn Fn(usize) -> Vec3| {
        let vel = |f: usize| {
            let (a, b) = take.neighbours(f);
            if a == b {
                Vec3::ZERO
            } else {
                (x(b) - x(a)) / (b - a) as f32
            }
        };
        seam(x(e) - x(s), vel(e) - vel(s))
    };
    let rot_seams: Vec<Seam> = below
        .iter()
        .map(|&j| rot_seam(&|f| motion.rotations(f)[j]))
        .collect();
    let t_seams: Vec<Seam> = moving_t
        .iter()
        .map(|&j| vec_seam(&|f| motion.translations(f)[j]))
        .collect();
    // The hips in the world, the end's side brought back by the travel.
    let hips_at = |f: usize| {
        let w = world[f][hips];
        if f + 1 >= e { back.rigid().mul(&w) } else { w }
    };
    let hips_r_seam = rot_seam(&|f| hips_at(f).rotation);
    let hips_t_seam = vec_seam(&|f| hips_at(f).translation);

    // The closed frames 0..N: locals, and the hips' world transform.
    let mut locals_t: Vec<Vec3> = Vec::with_capacity(n * nj);
    let mut locals_r: Vec<Quat> = Vec::with_capacity(n * nj);
    let mut hips_world: Vec<Rigid> = Vec::with_capacity(n);
    for i in 0..n {
        let f = s + i;
        let mut t = motion.translations(f).to_vec();
        let mut r = motion.rotations(f).to_vec();
        for (k, &j) in below.iter().enumerate() {
            r[j] = (r[j] * exp(rot_seams[k].at(i))).normalize();
        }
        for (k, &j) in moving_t.iter().enumerate() {
            t[j] += t_seams[k].at(i);
        }
        // Offsets are in the start's space: on the end's side they turn
        // with the travel (p = C p', so p + dp' becomes p + R_C dp').
        let h = world[f][hips];
        let (start_side, end_side) = hips_t_seam.split(i);
        hips_world.push(Rigid::new(
            (h.rotation * exp(hips_r_seam.at(i))).normalize(),
            h.translation + start_side + cycle.transform_vector(end_side),
        ));
        locals_t.extend(t);
        locals_r.extend(r);
    }

    // Re-anchor: the loop starts at the origin facing +Z.
    let a = anchor(&world, rig, s, n, cycle.yaw);
    let a_inv = a.inverse();
    let travel = a_inv.then_after(&cycle.then_after(&a));
    let hips_world: Vec<Rigid> = hips_world.iter().map(|h| a_inv.rigid().mul(h)).collect();

    let placer = Placer {
        motion,
        hips,
        start: s,
        n,
        travel,
    };
    // Three repeats with root motion, feet locked, the middle kept.
    let repeats = 3;
    let mut ext_t = Vec::with_capacity((repeats * n + 1) * nj);
    let mut ext_r = Vec::with_capacity((repeats * n + 1) * nj);
    for f in 0..=repeats * n {
        let (k, i) = (f / n, f % n);
        let (t, r) = placer.frame(
            &locals_t[i * nj..(i + 1) * nj],
            &locals_r[i * nj..(i + 1) * nj],
            &hips_world[i],
            k,
            i,
            RootMode::RootMotion,
        );
        ext_t.extend(t);
        ext_r.extend(r);
    }
    let loop_contacts: [Vec<bool>; 2] = [0, 1].map(|k| contacts[k][s..e].to_vec());
    let ext_contacts: [Vec<bool>; 2] =
        [0, 1].map(|k| (0..=repeats * n).map(|f| loop_contacts[k][f % n]).collect());
    let ext = Motion::new(motion.name(), motion.fps(), sk.clone(), ext_t, ext_r)
        .unwrap_or_else(|_| motion.clone());
    let locked = relock(&ext, rig, &ext_contacts);

    let mut out_t = Vec::with_capacity((n + 1) * nj);
    let mut out_r = Vec::with_capacity((n + 1) * nj);
    for f in 0..=n {
        let i = f % n;
        let (k, i_ext) = (f / n, n + i);
        let (t, r) = placer.frame(
            locked.translations(i_ext),
            locked.rotations(i_ext),
            &hips_world[i],
            k,
            i,
            mode,
        );
        out_t.extend(t);
        out_r.extend(r);
    }
    let name = if motion.name().is_empty() {
        "take_loop".to_string()
    } else {
        format!("{}_loop", motion.name())
    };
    let motion_out = Motion::new(name, motion.fps(), sk.clone(), out_t, out_r)
        .unwrap_or_else(|_| motion.clone());

    // The straight cut, anchored the same way, for the seam numbers before.
    let mut cut_positions = Vec::with_capacity((n + 1) * nj);
    for frame in &world[s..=e] {
        cut_positions.extend(frame.iter().map(|w| a_inv.transform_point(w.translation)));
    }
    let cut_positions = match mode {
        RootMode::RootMotion => cut_positions,
        RootMode::InPlace => cut_positions
            .chunks(nj)
            .enumerate()
            .flat_map(|(i, frame)| {
                let p = travel.fraction(i as f32 / n as f32).inverse();
                frame.iter().map(move |&x| p.transform_point(x))
            })
            .collect(),
    };
    Closed {
        motion: motion_out,
        travel,
        contacts: loop_contacts,
        cut_positions,
    }
}

/// Puts the closed frames on the skeleton in a root mode.
struct Placer<'a> {
    motion: &'a Motion,
    hips: usize,
    start: usize,
    n: usize,
    travel: Planar,
}

impl Placer<'_> {
    /// Local translations and rotations of loop frame `i` of repeat `k`:
    /// `t`, `r` for every joint below the hips, the hips' local made from
    /// `hips_world` (the loop's coordinates, repeat 0) and the joints above
    /// it (the take's at that frame, joint 0 replaced by the root's path).
    fn frame(
        &self,
        t: &[Vec3],
        r: &[Quat],
        hips_world: &Rigid,
        k: usize,
        i: usize,
        mode: RootMode,
    ) -> (Vec<Vec3>, Vec<Quat>) {
        let sk = self.motion.skeleton();
        let mut t = t.to_vec();
        let mut r = r.to_vec();
        let along = self.travel.fraction(i as f32 / self.n as f32);
        let carrier = self.travel.power(k).then_after(&along);
        let target = match mode {
            RootMode::RootMotion => self.travel.power(k).rigid().mul(hips_world),
            // The path taken out: every repeat on the spot.
            RootMode::InPlace => along.inverse().rigid().mul(hips_world),
        };
        if self.hips == 0 {
            t[0] = target.translation;
            r[0] = target.rotation;
            return (t, r);
        }
        let root = match mode {
            RootMode::RootMotion => carrier.rigid(),
            RootMode::InPlace => Rigid::IDENTITY,
        };
        t[0] = root.translation;
        r[0] = root.rotation;
        // The hips' parent in the world with the new root.
        let f = self.start + i;
        let (src_t, src_r) = (self.motion.translations(f), self.motion.rotations(f));
        let mut chain = Vec::new();
        let mut p = sk.parent(self.hips);
        while let Some(j) = p {
            if j == 0 {
                break;
            }
            chain.push(j);
            p = sk.parent(j);
        }
        let mut parent = root;
        for &j in chain.iter().rev() {
            t[j] = src_t[j];
            r[j] = src_r[j];
            parent = parent.mul(&Rigid::new(src_r[j], src_t[j]));
        }
        let local = parent.inverse().mul(&target);
        t[self.hips] = local.translation;
        r[self.hips] = local.rotation;
        (t, r)
    }
}
