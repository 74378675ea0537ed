//! Finding a loop window: every span from one foot's contact onset to a
//! later onset of the same foot, `strides` strides long, scored by how well
//! the motion around its end continues the motion around its start.
//!
//! The score is Kovar and Gleicher's (motion graphs, 2002): the joint
//! positions of a few frames around the start and around the end, the end's
//! brought onto the start's by the planar motion (turn about +Y and ground
//! translation) that fits them best, which is the window's travel and turn;
//! the mean distance left is the pose part, and the joint velocities
//! compared the same way are the velocity part.

use glam::Vec3;

use super::planar::Planar;
use super::{CycleError, Selection};
use crate::features::runs;
use crate::rig::Foot;

/// Frames on each side of the start and of the end that the score compares.
pub const SEAM_FRAMES: usize = 2;
/// Seconds that turn a velocity difference (m/s) into a distance (m) in the
/// score: a 0.1 m/s mismatch weighs as much as a 1 cm one.
pub const VELOCITY_WEIGHT_SECS: f32 = 0.1;
/// The shortest loop worth closing, in frames.
pub const MIN_LOOP_FRAMES: usize = 6;

/// A loop window: source frames `start_frame..end_frame` are the loop's
/// frames `0..N`, and source frame `end_frame` is where the next repeat
/// begins (it is matched to `start_frame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    pub start_frame: usize,
    pub end_frame: usize,
    /// The foot whose contact onsets bound the window.
    pub foot: Foot,
    pub strides: usize,
}

impl Window {
    /// N: the loop's length in frames.
    pub fn frames(&self) -> usize {
        self.end_frame - self.start_frame
    }
}

/// How far the motion at a window's end is from continuing its start.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SeamScore {
    /// Root mean square joint position distance, metres.
    pub pose_m: f32,
    /// Root mean square joint velocity difference, metres per second.
    pub velocity_m_per_s: f32,
    /// `pose_m + VELOCITY_WEIGHT_SECS * velocity_m_per_s`: what is ranked.
    pub cost: f32,
}

/// A scored window and the planar motion from its start to its end (the
/// cycle's travel and turn, in the take's world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    pub window: Window,
    pub score: SeamScore,
    pub travel: Planar,
}

/// Frames where a foot's contact begins (a run's first frame, not frame 0:
/// a contact already under way when the take starts has no known onset).
pub fn onsets(contacts: &[bool]) -> Vec<usize> {
    runs(contacts, true)
        .into_iter()
        .map(|(a, _)| a)
        .filter(|&a| a > 0)
        .collect()
}

/// World positions of a take, frame-major, with what the score needs.
pub struct Positions<'a> {
    pub world: &'a [Vec3],
    pub joints: usize,
    pub frames: usize,
    /// The joints compared (the body: the hips and below).
    pub body: &'a [usize],
}

impl Positions<'_> {
    fn at(&self, f: usize, j: usize) -> Vec3 {
        self.world[f * self.joints + j]
    }

    /// Velocity in metres per frame by central differences (one-sided at
    /// the take's ends).
    fn velocity(&self, f: usize, j: usize) -> Vec3 {
        let a = f.saturating_sub(1);
        let b = (f + 1).min(self.frames - 1);
        if a == b {
            return Vec3::ZERO;
        }
        (self.at(b, j) - self.at(a, j)) / (b - a) as f32
    }
}

/// The seam score of the window `start..end` and its travel.
pub fn score(p: &Positions<'_>, start: usize, end: usize, fps: f32) -> (SeamScore, Planar) {
    let k = SEAM_FRAMES as isize;
    let mut pairs = Vec::new();
    for d in -k..=k {
        let (a, b) = (start as isize + d, end as isize + d);
        if a < 0 || b < 0 || a as usize >= p.frames || b as usize >= p.frames {
            continue;
        }
        pairs.push((a as usize, b as usize));
    }
    let mut from = Vec::with_capacity(pairs.len() * p.body.len());
    let mut to = Vec::with_capacity(from.capacity());
    for &(a, b) in &pairs {
        for &j in p.body {
            from.push(p.at(a, j));
            to.push(p.at(b, j));
        }
    }
    let travel = Planar::align(&from, &to);
    let count = from.len().max(1) as f32;
    let pose = from
        .iter()
        .zip(&to)
        .map(|(&a, &b)| travel.transform_point(a).distance_squared(b))
        .sum::<f32>();
    let mut vel = 0.0;
    for &(a, b) in &pairs {
        for &j in p.body {
            let d = travel.transform_vector(p.velocity(a, j)) - p.velocity(b, j);
            vel += (d * fps).length_squared();
        }
    }
    let pose_m = (pose / count).sqrt();
    let velocity_m_per_s = (vel / count).sqrt();
    (
        SeamScore {
            pose_m,
            velocity_m_per_s,
            cost: pose_m + VELOCITY_WEIGHT_SECS * velocity_m_per_s,
        },
        travel,
    )
}

/// Every window of `strides` strides: from an onset of one foot to the
/// `strides`-th next onset of the same foot, where the other foot lands as
/// many times in between and both feet's contact state at the end equals
/// the start's (so that the loop's wrap continues its first frame).
pub fn candidates(
    p: &Positions<'_>,
    contacts: &[Vec<bool>; 2],
    strides: usize,
    fps: f32,
) -> Result<Vec<Candidate>, CycleError> {
    let on = [onsets(&contacts[0]), onsets(&contacts[1])];
    let steps_at_all = contacts
        .iter()
        .any(|c| c.contains(&true) && c.contains(&false));
    if on[0].is_empty() && on[1].is_empty() && !steps_at_all {
        return Err(CycleError::StandingOnly);
    }
    let mut out = Vec::new();
    for foot in Foot::BOTH {
        let (k, o) = (foot.index(), foot.other().index());
        for (i, &start) in on[k].iter().enumerate() {
            let Some(&end) = on[k].get(i + strides) else {
                break;
            };
            if end - start < MIN_LOOP_FRAMES || end >= p.frames {
                continue;
            }
            let other_steps = on[o].iter().filter(|&&f| start <= f && f < end).count();
            if other_steps != strides {
                continue;
            }
            if (0..2).any(|f| contacts[f][start] != contacts[f][end]) {
                continue;
            }
            let (score, travel) = score(p, start, end, fps);
            out.push(Candidate {
                window: Window {
                    start_frame: start,
                    end_frame: end,
                    foot,
                    strides,
                },
                score,
                travel,
            });
        }
    }
    if out.is_empty() {
        return Err(CycleError::NoFullStride {
            strides,
            left_onsets: on[0].len(),
            right_onsets: on[1].len(),
        });
    }
    out.sort_by_key(|c| c.window.start_frame);
    Ok(out)
}

/// The candidates the selection allows, best first (lowest cost; ties go
/// to the earlier): every one, or those that hold the given time.
pub fn eligible(
    candidates: &[Candidate],
    selection: Selection,
    fps: f32,
    frames: usize,
) -> Result<Vec<Candidate>, CycleError> {
    let mut out: Vec<Candidate> = match selection {
        Selection::Best => candidates.to_vec(),
        Selection::At(at_secs) => {
            let duration_secs = frames.saturating_sub(1) as f32 / fps;
            if !(at_secs.is_finite() && (0.0..=duration_secs).contains(&at_secs)) {
                return Err(CycleError::OutsideTake {
                    at_secs,
                    duration_secs,
                });
            }
            let f = (at_secs * fps).round() as usize;
            candidates
                .iter()
                .filter(|c| c.window.start_frame <= f && f < c.window.end_frame)
                .copied()
                .collect()
        }
        Selection::Window {
            start_frame,
            end_frame,
        } => {
            let exact: Vec<Candidate> = candidates
                .iter()
                .filter(|c| c.window.start_frame == start_frame && c.window.end_frame == end_frame)
                .copied()
                .collect();
            if exact.is_empty() {
                return Err(CycleError::NotAWindow {
                    start_frame,
                    end_frame,
                });
            }
            exact
        }
    };
    if out.is_empty() {
        let (first, last) = candidates.iter().fold((usize::MAX, 0), |(a, b), c| {
            (a.min(c.window.start_frame), b.max(c.window.end_frame))
        });
        return Err(match selection {
            Selection::At(at_secs) => CycleError::NoStrideAt {
                at_secs,
                first_secs: first.min(last) as f32 / fps,
                last_secs: last as f32 / fps,
            },
            Selection::Window { .. } | Selection::Best => CycleError::NoFullStride {
                strides: 0,
                left_onsets: 0,
                right_onsets: 0,
            },
        });
    }
    out.sort_by(|a, b| {
        a.score
            .cost
            .total_cmp(&b.score.cost)
            .then(a.window.start_frame.cmp(&b.window.start_frame))
    });
    Ok(out)
}

/// The candidate the selection asks for: the first of [`eligible`].
pub fn choose(
    candidates: &[Candidate],
    selection: Selection,
    fps: f32,
    frames: usize,
) -> Result<Candidate, CycleError> {
    eligible(candidates, selection, fps, frames).map(|c| c[0])
}
