//! Motion features: the one definition shared by training (the dataset) and
//! synthesis (network inputs from a session).
//!
//! Coordinate frames (all right-handed, Y up, metres):
//!
//! | frame      | origin                      | axes                                   |
//! |------------|-----------------------------|----------------------------------------|
//! | world      | the clip's                  | as the clip                            |
//! | character  | hips projected to the floor | rotated by the smoothed facing yaw: +Z forward, +X left |
//! | pad        | the character origin        | 2D: +x right, +y forward (the touch pad) |
//!
//! `yaw` is the angle about +Y from world +Z to the facing direction, so the
//! character frame is `world_from_character = (Ry(yaw), origin)`.

use glam::{Mat3, Quat, Vec2, Vec3};

use crate::rig::{Foot, Rig};
use crate::{Motion, Result, Rigid};

/// Version of the feature layout below. Any change to what is computed or
/// in which order bumps it; models record the version they were trained on.
/// 2: a planted foot's pad holds the contact's world spot
/// ([`MotionFeatures::contact_pad`]) instead of following the rolling
/// mid-foot.
pub const FEATURE_VERSION: u32 = 2;

/// Contact detector settings. Heights are above a per-clip floor (a low
/// percentile of the joint's height), so the detector adapts to the
/// skeleton's ankle and toe heights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactParams {
    /// A foot enters contact when ankle or toe is this close to its floor...
    pub on_height_m: f32,
    /// ...and stays in contact until it rises above this (hysteresis).
    pub off_height_m: f32,
    /// Speed below which a joint may enter contact.
    pub on_speed_m_per_s: f32,
    /// Speed above which a joint leaves contact.
    pub off_speed_m_per_s: f32,
    /// Contacts shorter than this are dropped.
    pub min_contact_frames: usize,
    /// Gaps shorter than this between two contacts are filled.
    pub max_gap_frames: usize,
    /// Percentile (0..1) of a joint's height taken as its floor level.
    pub floor_percentile: f32,
    /// Gaussian smoothing of the facing direction, in seconds.
    pub facing_sigma_secs: f32,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            on_height_m: 0.035,
            off_height_m: 0.06,
            on_speed_m_per_s: 0.45,
            off_speed_m_per_s: 0.9,
            min_contact_frames: 3,
            max_gap_frames: 2,
            floor_percentile: 0.03,
            facing_sigma_secs: 0.25,
        }
    }
}

/// The per-frame signals the contact detector reads, kept for plotting.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FootSignals {
    pub ankle_height_m: Vec<f32>,
    pub toe_height_m: Vec<f32>,
    pub ankle_speed_m_per_s: Vec<f32>,
    pub toe_speed_m_per_s: Vec<f32>,
    pub ankle_floor_m: f32,
    pub toe_floor_m: f32,
}

/// Features of a motion clip, one value per frame.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionFeatures {
    pub fps: f32,
    /// Hips projected to the floor (y = 0), world.
    pub origin: Vec<Vec3>,
    /// Smoothed, unwrapped facing yaw (radians), world.
    pub yaw: Vec<f32>,
    /// Contact flags per foot (index [`Foot::index`]).
    pub contacts: [Vec<bool>; 2],
    /// Each foot's ground point (midway between ankle and toe, y = 0), world.
    pub foot_world: [Vec<Vec3>; 2],
    /// Each foot's ground point on the pad: the character frame of its own
    /// frame, as pad coordinates (x right, y forward).
    pub foot_pad: [Vec<Vec2>; 2],
    /// Each foot's pad input, what a finger gives: in contact, the
    /// contact's world spot (the mean of its ground points) in each frame's
    /// character frame, so that it slides back on the pad exactly as the
    /// body moves on, as a finger that stays put does; elsewhere
    /// `foot_pad`. The mid-foot rolls forward while planted (heel off, the
    /// ankle rises over the toes): its own pad slides back only 90-95 % of
    /// the root's travel on the locomotion takes, so pads that followed it
    /// told the network and the travel fit of less travel than the body
    /// covers.
    pub contact_pad: [Vec<Vec2>; 2],
    pub signals: [FootSignals; 2],
}

/// What a finger-walker gives at one frame: the network inputs, computed
/// the same way from mocap (here) and from a session (`session::inputs`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputFrame {
    pub contact: [bool; 2],
    /// Pad position of each foot; zero where not in contact.
    pub pad: [Vec2; 2],
    /// Target facing yaw (world radians).
    pub target_yaw: f32,
}

/// The contact flags of every frame, per foot (what the foot lock, walk
/// cycles and footprints read).
pub fn contact_flags(inputs: &[InputFrame]) -> [Vec<bool>; 2] {
    [0, 1].map(|k| inputs.iter().map(|f| f.contact[k]).collect())
}

/// Pad coordinates (x right, y forward) of a character-frame vector.
pub fn to_pad(local: Vec3) -> Vec2 {
    Vec2::new(-local.x, local.z)
}

/// Character-frame vector (on the floor) of pad coordinates.
pub fn from_pad(pad: Vec2) -> Vec3 {
    Vec3::new(-pad.x, 0.0, pad.y)
}

/// `world_from_character` for an origin and a yaw.
pub fn character_frame(origin: Vec3, yaw: f32) -> Rigid {
    Rigid::new(Quat::from_rotation_y(yaw), origin)
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f32) -> f32 {
    let t = std::f32::consts::TAU;
    let mut x = (a + std::f32::consts::PI).rem_euclid(t) - std::f32::consts::PI;
    if x <= -std::f32::consts::PI {
        x += t;
    }
    x
}

impl MotionFeatures {
    pub fn frame_count(&self) -> usize {
        self.origin.len()
    }

    /// `world_from_character` at a frame.
    pub fn frame(&self, i: usize) -> Rigid {
        character_frame(self.origin[i], self.yaw[i])
    }

    /// Network inputs of every frame, as a finger-walker would give them.
    pub fn inputs(&self) -> Vec<InputFrame> {
        (0..self.frame_count())
            .map(|i| {
                let mut f = InputFrame {
                    target_yaw: self.yaw[i],
                    ..Default::default()
                };
                for foot in Foot::BOTH {
                    let k = foot.index();
                    f.contact[k] = self.contacts[k][i];
                    if f.contact[k] {
                        f.pad[k] = self.contact_pad[k][i];
                    }
                }
                f
            })
            .collect()
    }

    /// Root motion from frame `i` to `i + 1` in the character frame of `i`:
    /// `[dx_left, dz_forward, dyaw]` (the last frame repeats the one before).
    pub fn root_delta(&self, i: usize) -> [f32; 3] {
        let n = self.frame_count();
        if n < 2 {
            return [0.0; 3];
        }
        let i = i.min(n - 2);
        let d = self.frame(i).inverse().transform_point(self.origin[i + 1]);
        [d.x, d.z, self.yaw[i + 1] - self.yaw[i]]
    }
}

/// Computes the features of a motion with the default detector.
pub fn compute(motion: &Motion) -> Result<MotionFeatures> {
    compute_with(motion, &ContactParams::default())
}

pub fn compute_with(motion: &Motion, params: &ContactParams) -> Result<MotionFeatures> {
    let rig = Rig::detect(motion.skeleton())?;
    let world = motion.world_positions();
    Ok(compute_from_positions(
        &world,
        motion.skeleton().len(),
        motion.fps(),
        &rig,
        params,
    ))
}

/// Features from world joint positions (frame-major).
pub fn compute_from_positions(
    world: &[Vec3],
    joints: usize,
    fps: f32,
    rig: &Rig,
    params: &ContactParams,
) -> MotionFeatures {
    let n = world.len() / joints;
    let at = |f: usize, j: usize| world[f * joints + j];
    let origin: Vec<Vec3> = (0..n)
        .map(|f| {
            let h = at(f, rig.hips);
            Vec3::new(h.x, 0.0, h.z)
        })
        .collect();
    let yaw = facing_yaw(n, fps, params.facing_sigma_secs, |f| {
        let across = (at(f, rig.upper_legs[0]) - at(f, rig.upper_legs[1]))
            + (at(f, rig.shoulders[0]) - at(f, rig.shoulders[1]));
        across.cross(Vec3::Y)
    });
    let mut contacts: [Vec<bool>; 2] = Default::default();
    let mut foot_world: [Vec<Vec3>; 2] = Default::default();
    let mut foot_pad: [Vec<Vec2>; 2] = Default::default();
    let mut contact_pad: [Vec<Vec2>; 2] = Default::default();
    let mut signals: [FootSignals; 2] = Default::default();
    for foot in Foot::BOTH {
        let k = foot.index();
        let ankle: Vec<Vec3> = (0..n).map(|f| at(f, rig.ankles[k])).collect();
        let toe: Vec<Vec3> = (0..n).map(|f| at(f, rig.toes[k])).collect();
        let s = foot_signals(&ankle, &toe, fps, params.floor_percentile);
        contacts[k] = detect_contacts(&s, params);
        foot_world[k] = ankle
            .iter()
            .zip(&toe)
            .map(|(a, t)| {
                let m = (*a + *t) * 0.5;
                Vec3::new(m.x, 0.0, m.z)
            })
            .collect();
        let on_pad = |f: usize, spot: Vec3| {
            to_pad(
                character_frame(origin[f], yaw[f])
                    .inverse()
                    .transform_point(spot),
            )
        };
        foot_pad[k] = (0..n).map(|f| on_pad(f, foot_world[k][f])).collect();
        contact_pad[k] = foot_pad[k].clone();
        for (a, b) in runs(&contacts[k], true) {
            let spot = foot_world[k][a..b].iter().sum::<Vec3>() / (b - a) as f32;
            for (f, p) in contact_pad[k].iter_mut().enumerate().take(b).skip(a) {
                *p = on_pad(f, spot);
            }
        }
        signals[k] = s;
    }
    MotionFeatures {
        fps,
        origin,
        yaw,
        contacts,
        foot_world,
        foot_pad,
        contact_pad,
        signals,
    }
}

/// Smoothed, unwrapped yaw of a per-frame forward direction: a Gaussian
/// filter over the unit vectors (so the wrap at +-pi cannot bias it), then
/// unwrapped so that it is continuous.
fn facing_yaw(n: usize, fps: f32, sigma_secs: f32, forward: impl Fn(usize) -> Vec3) -> Vec<f32> {
    let dirs: Vec<Vec2> = (0..n)
        .map(|f| {
            let v = forward(f);
            Vec2::new(v.x, v.z).normalize_or(Vec2::Y)
        })
        .collect();
    let sigma = (sigma_secs * fps).max(1e-3);
    let radius = (3.0 * sigma).ceil() as isize;
    let weights: Vec<f32> = (-radius..=radius)
        .map(|k| (-(k as f32).powi(2) / (2.0 * sigma * sigma)).exp())
        .collect();
    let mut out = Vec::with_capacity(n);
    let mut prev = 0.0f32;
    for f in 0..n as isize {
        let mut acc = Vec2::ZERO;
        for (w, k) in weights.iter().zip(-radius..=radius) {
            let g = (f + k).clamp(0, n as isize - 1) as usize;
            acc += dirs[g] * *w;
        }
        let a = acc.x.atan2(acc.y);
        let y = if f == 0 {
            a
        } else {
            prev + wrap_angle(a - prev)
        };
        out.push(y);
        prev = y;
    }
    out
}

fn percentile(values: &[f32], p: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() - 1) as f32 * p.clamp(0.0, 1.0)).round() as usize]
}

/// Speed by central differences (one-sided at the ends), m/s.
fn speeds(p: &[Vec3], fps: f32) -> Vec<f32> {
    let n = p.len();
    (0..n)
        .map(|i| {
            if n < 2 {
                return 0.0;
            }
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            p[b].distance(p[a]) * fps / (b - a) as f32
        })
        .collect()
}

fn foot_signals(ankle: &[Vec3], toe: &[Vec3], fps: f32, floor_percentile: f32) -> FootSignals {
    let ankle_height_m: Vec<f32> = ankle.iter().map(|p| p.y).collect();
    let toe_height_m: Vec<f32> = toe.iter().map(|p| p.y).collect();
    FootSignals {
        ankle_floor_m: percentile(&ankle_height_m, floor_percentile),
        toe_floor_m: percentile(&toe_height_m, floor_percentile),
        ankle_speed_m_per_s: speeds(ankle, fps),
        toe_speed_m_per_s: speeds(toe, fps),
        ankle_height_m,
        toe_height_m,
    }
}

/// Hysteresis on height and speed of ankle or toe, then clean-up of short
/// gaps and short contacts.
pub fn detect_contacts(s: &FootSignals, p: &ContactParams) -> Vec<bool> {
    let n = s.ankle_height_m.len();
    let mut out = vec![false; n];
    let mut on = false;
    for (i, flag) in out.iter_mut().enumerate() {
        let ah = s.ankle_height_m[i] - s.ankle_floor_m;
        let th = s.toe_height_m[i] - s.toe_floor_m;
        let (av, tv) = (s.ankle_speed_m_per_s[i], s.toe_speed_m_per_s[i]);
        let enter = (ah < p.on_height_m && av < p.on_speed_m_per_s)
            || (th < p.on_height_m && tv < p.on_speed_m_per_s);
        let stay = (ah < p.off_height_m && av < p.off_speed_m_per_s)
            || (th < p.off_height_m && tv < p.off_speed_m_per_s);
        on = if on { stay } else { enter };
        *flag = on;
    }
    // Fill short gaps, then drop short contacts.
    for (start, end) in runs(&out, false) {
        if start > 0 && end < n && end - start <= p.max_gap_frames {
            out[start..end].iter_mut().for_each(|c| *c = true);
        }
    }
    for (start, end) in runs(&out, true) {
        if end - start < p.min_contact_frames {
            out[start..end].iter_mut().for_each(|c| *c = false);
        }
    }
    out
}

/// Maximal runs `[start, end)` of `value` in `flags`.
pub fn runs(flags: &[bool], value: bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < flags.len() {
        if flags[i] == value {
            let s = i;
            while i < flags.len() && flags[i] == value {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// The continuous 6D form of a rotation: its matrix's first two columns.
pub fn rotation_to_6d(q: Quat) -> [f32; 6] {
    let m = Mat3::from_quat(q);
    [
        m.x_axis.x, m.x_axis.y, m.x_axis.z, m.y_axis.x, m.y_axis.y, m.y_axis.z,
    ]
}

/// Back from 6D by Gram-Schmidt (any 6 numbers give a rotation).
pub fn rotation_from_6d(v: &[f32]) -> Quat {
    let a = Vec3::new(v[0], v[1], v[2]);
    let b = Vec3::new(v[3], v[4], v[5]);
    let x = a.normalize_or(Vec3::X);
    let y = (b - x * x.dot(b)).normalize_or(x.any_orthonormal_vector());
    let z = x.cross(y);
    Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize()
}
