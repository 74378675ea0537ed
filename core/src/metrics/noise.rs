//! Finger-like noise on a session, for measuring how synthesis copes with
//! what a person's fingers give rather than the mocap's exact contacts:
//! every contact start and end moved by -1, 0 or +1 frame, every step's pad
//! positions off by 3 cm in a random direction, and the whole take's stride
//! (pad positions) scaled by one factor in 0.85..1.15. Deterministic: the
//! random numbers come from a seed (for `fingerwalk eval`, derived from the
//! take's name), so a run can be repeated.

use glam::Vec2;

use crate::hash::SplitMix64;
use crate::session::{Contact, Foot, Invalid, PadSample, Session};

/// How much noise, and the seed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseParams {
    /// Largest shift of a contact start or end, in frames.
    pub timing_frames: i64,
    /// Placement error of each step (metres on the ground).
    pub placement_m: f32,
    /// The take's stride factor lies in `1 -+ stride_range`.
    pub stride_range: f32,
    pub seed: u64,
}

impl NoiseParams {
    /// Issue 13's finger-like noise (+-1 frame, 3 cm, stride +-15 %) with a
    /// seed from the take's name.
    pub fn finger_like(take: &str) -> Self {
        Self {
            timing_frames: 1,
            placement_m: 0.03,
            stride_range: 0.15,
            seed: seed_of(take),
        }
    }
}

/// A seed from a name (FNV-1a, 64 bit): stable across platforms and runs.
pub fn seed_of(name: &str) -> u64 {
    crate::hash::fnv1a(name.as_bytes())
}

/// Uniform integer in `-r..=r`.
fn shift(rng: &mut SplitMix64, r: i64) -> i64 {
    if r <= 0 {
        return 0;
    }
    (rng.next_u64() % (2 * r as u64 + 1)) as i64 - r
}

/// `v + shift` kept in `lo..=hi`; `v` itself when that range is empty or
/// does not hold `v` (nothing to choose from without breaking a neighbour).
fn shifted_within(v: i64, shift: i64, lo: i64, hi: i64) -> i64 {
    if lo > hi || v < lo || v > hi {
        v
    } else {
        (v + shift).clamp(lo, hi)
    }
}

/// The first frame at or after `t` (a time that is a frame's, to within
/// rounding, gives that frame).
fn frame_at_or_after(t: f32, fps: f32) -> i64 {
    let x = t * fps;
    if (x - x.round()).abs() < 1e-3 {
        x.round() as i64
    } else {
        x.ceil() as i64
    }
}

fn frame_at_or_before(t: f32, fps: f32) -> i64 {
    let x = t * fps;
    if (x - x.round()).abs() < 1e-3 {
        x.round() as i64
    } else {
        x.floor() as i64
    }
}

/// What the noise did to a take (for reports and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseApplied {
    pub stride_factor: f32,
    /// Contact ends (starts and ends) moved.
    pub shifted_ends: usize,
}

/// The session with noise on its contacts. Contacts keep their order and
/// never overlap (a shift that would make a contact empty or touch its
/// neighbour is cut short); samples outside a shortened contact are
/// dropped, and positions are held where a contact grew. The touch log,
/// which no longer matches, is dropped; steering and style are kept. An
/// error only if the noisy session breaks an invariant (a bug, reported
/// rather than measured as if noisy).
pub fn with_noise(session: &Session, p: &NoiseParams) -> Result<(Session, NoiseApplied), Invalid> {
    let mut rng = SplitMix64::new(p.seed);
    let fps = session.fps();
    let last = session.frame_count().saturating_sub(1) as i64;
    let stride = 1.0 + p.stride_range * (2.0 * rng.unit_f32() - 1.0);
    let mut parts = session.clone().into_parts();
    let mut shifted = 0;
    for foot in Foot::BOTH {
        let list = match foot {
            Foot::Left => &mut parts.contacts.left,
            Foot::Right => &mut parts.contacts.right,
        };
        // Frame ranges first: the noise is in whole frames.
        let frames: Vec<(i64, i64)> = list
            .iter()
            .map(|c| {
                (
                    frame_at_or_after(c.start_secs, fps),
                    frame_at_or_before(c.end_secs, fps),
                )
            })
            .collect();
        let mut prev_end = -1i64;
        let mut out = Vec::with_capacity(list.len());
        for (i, c) in list.iter().enumerate() {
            let (a, b) = frames[i];
            let next_start = frames.get(i + 1).map_or(last + 1, |f| f.0);
            // Earliest start: after the previous contact's (noisy) end;
            // latest end: before the next contact's original start (its own
            // start is then kept after this end).
            let a2 = shifted_within(
                a,
                shift(&mut rng, p.timing_frames),
                (prev_end + 1).max(0),
                b - 1,
            );
            let b2 = shifted_within(
                b,
                shift(&mut rng, p.timing_frames),
                a2 + 1,
                (next_start - 1).min(last),
            );
            if a2 >= b2 {
                // A contact shorter than a frame: keep it as it is.
                out.push(c.clone());
                prev_end = b;
                continue;
            }
            shifted += usize::from(a2 != a) + usize::from(b2 != b);
            let angle = rng.unit_f32() * std::f32::consts::TAU;
            let offset = Vec2::new(angle.cos(), angle.sin()) * p.placement_m;
            // An end that did not move keeps its exact time.
            let start_secs = if a2 == a {
                c.start_secs
            } else {
                a2 as f32 / fps
            };
            let end_secs = if b2 == b { c.end_secs } else { b2 as f32 / fps };
            let mut samples: Vec<PadSample> = c
                .samples
                .iter()
                .filter(|s| start_secs <= s.time_secs && s.time_secs <= end_secs)
                .copied()
                .collect();
            if samples.is_empty() {
                samples.push(PadSample {
                    time_secs: start_secs,
                    pad_position: c.position_at(start_secs),
                });
            }
            for s in &mut samples {
                s.pad_position = s.pad_position * stride + offset;
            }
            out.push(Contact {
                id: c.id,
                start_secs,
                end_secs,
                samples,
            });
            prev_end = b2;
        }
        *list = out;
    }
    parts.touch_log = None;
    let noisy = Session::from_parts(parts)?;
    Ok((
        noisy,
        NoiseApplied {
            stride_factor: stride,
            shifted_ends: shifted,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::{ContactId, Contacts, SessionParts};

    /// A 10 s take: each foot steps every second for 0.5 s, the left at
    /// whole seconds, the right half a second later, pads 0.3 m ahead.
    fn take() -> Session {
        let mut parts = SessionParts::empty(10.0);
        let mut id = 0;
        let mut steps = |offset: f32, x: f32| -> Vec<Contact> {
            (0..9)
                .map(|i| {
                    id += 1;
                    let s = i as f32 + offset;
                    Contact::stationary(ContactId(id), s, s + 0.5, Vec2::new(x, 0.3))
                })
                .collect()
        };
        parts.contacts = Contacts {
            left: steps(0.0, 0.1),
            right: steps(0.5 + 1.0 / 30.0, -0.1),
        };
        Session::from_parts(parts).unwrap()
    }

    #[test]
    fn the_noise_is_deterministic_and_as_large_as_asked() {
        let s = take();
        let p = NoiseParams::finger_like("dataset-2_walk_normal_001");
        let (a, info) = with_noise(&s, &p).unwrap();
        let (b, _) = with_noise(&s, &p).unwrap();
        assert_eq!(a, b, "same seed, same noise");
        let (c, _) = with_noise(&s, &NoiseParams::finger_like("another take")).unwrap();
        assert_ne!(a, c);
        assert!((0.85..=1.15).contains(&info.stride_factor));
        assert!(info.shifted_ends > 0, "{info:?}");
        a.validate().unwrap();
        let fps = s.fps();
        for foot in Foot::BOTH {
            assert_eq!(a.contacts(foot).len(), s.contacts(foot).len());
            for (n, o) in a.contacts(foot).iter().zip(s.contacts(foot)) {
                assert_eq!(n.id, o.id);
                for (x, y) in [(n.start_secs, o.start_secs), (n.end_secs, o.end_secs)] {
                    assert!(((x - y) * fps).abs() < 1.0 + 1e-3, "{x} vs {y}");
                }
                // Placement: 3 cm from the scaled position.
                let want = o.samples[0].pad_position * info.stride_factor;
                let d = (n.position_at(n.start_secs) - want).length();
                assert!((d - 0.03).abs() < 1e-4, "{d}");
            }
        }
    }

    #[test]
    fn no_noise_keeps_the_contacts() {
        let s = take();
        let p = NoiseParams {
            timing_frames: 0,
            placement_m: 0.0,
            stride_range: 0.0,
            seed: 7,
        };
        let (a, info) = with_noise(&s, &p).unwrap();
        assert_eq!(info.shifted_ends, 0);
        assert_eq!(info.stride_factor, 1.0);
        assert_eq!(a.all_contacts(), s.all_contacts());
    }

    #[test]
    fn neighbouring_contacts_never_overlap() {
        // Contacts one frame apart: any shift towards each other is cut.
        let fps = 30.0;
        let mut parts = SessionParts::empty(2.0);
        parts.contacts.left = (0..20)
            .map(|i| {
                let a = (3 * i) as f32 / fps;
                Contact::stationary(ContactId(i + 1), a, a + 1.0 / fps, Vec2::ZERO)
            })
            .collect();
        let s = Session::from_parts(parts).unwrap();
        for seed in 0..50 {
            let p = NoiseParams {
                seed,
                ..NoiseParams::finger_like("")
            };
            let (a, _) = with_noise(&s, &p).unwrap();
            assert_eq!(a.contacts(Foot::Left).len(), 20);
        }
    }
}
