//! Trimming a take to a part of it: what the timeline's trim handles do.
//! Everything is moved so that the new start is time 0; contacts that
//! cross a cut end there (their foot path sampled at the cut), the
//! steering curve keeps its shape (a key is added at a cut that falls
//! between keys), the touch log keeps the events inside, and the loop
//! region moves with its frames (dropped when a cut runs through it).

use super::{Contact, Contacts, Invalid, PadSample, Session, SteeringKey, facing_at_keys};

/// The shortest take a trim may leave, in frames.
pub const MIN_TRIMMED_FRAMES: usize = 2;

/// `session` cut to `start_secs..end_secs` (snapped to frames, clamped to
/// the take), with time 0 at the cut start. An empty or too short range
/// is an error that says so.
pub fn trimmed(session: &Session, start_secs: f32, end_secs: f32) -> Result<Session, Invalid> {
    let fps = session.fps();
    let d = session.duration_secs();
    let snap = |t: f32| ((t * fps).round() / fps).clamp(0.0, d);
    let (a, b) = (snap(start_secs), snap(end_secs));
    if !(a.is_finite() && b.is_finite()) || b - a < (MIN_TRIMMED_FRAMES as f32 - 0.5) / fps {
        return Err(Invalid::new(
            "trim",
            format!(
                "{start_secs} s to {end_secs} s leaves less than {MIN_TRIMMED_FRAMES} frames of the {d:.2} s take"
            ),
        ));
    }
    let mut parts = session.clone().into_parts();
    let cut = |cs: &[Contact]| -> Vec<Contact> {
        cs.iter()
            .filter(|c| c.end_secs > a && c.start_secs < b)
            .map(|c| cut_contact(c, a, b))
            .collect()
    };
    parts.contacts = Contacts {
        left: cut(&parts.contacts.left),
        right: cut(&parts.contacts.right),
    };
    parts.steering = cut_keys(&parts.steering, a, b);
    if let Some(log) = &mut parts.touch_log {
        log.retain(|e| (a..=b).contains(&e.time_secs));
        for e in log.iter_mut() {
            e.time_secs -= a;
        }
    }
    parts.duration_secs = b - a;
    // The loop region moves with the frames; one the cut runs through is
    // dropped (the editor suggests one again).
    let first = (a * fps).round() as usize;
    let region = parts.take.loop_region.take().and_then(|r| {
        Some(super::LoopRegion {
            start_frame: r.start_frame.checked_sub(first)?,
            end_frame: r.end_frame - first,
            ..r
        })
    });
    let mut trimmed = Session::from_parts(parts)?;
    trimmed.take.loop_region = region.filter(|r| r.end_frame < trimmed.frame_count());
    Ok(trimmed)
}

/// A contact cut to `a..b` and moved by `-a`; its foot path sampled at a
/// cut end.
fn cut_contact(c: &Contact, a: f32, b: f32) -> Contact {
    let start = c.start_secs.max(a);
    let end = c.end_secs.min(b);
    let mut samples: Vec<PadSample> = Vec::with_capacity(c.samples.len() + 2);
    if start > c.start_secs {
        samples.push(PadSample {
            time_secs: start,
            pad_position: c.position_at(start),
        });
    }
    samples.extend(
        c.samples
            .iter()
            .filter(|s| s.time_secs >= start && s.time_secs <= end)
            .copied(),
    );
    if end < c.end_secs || samples.is_empty() {
        samples.push(PadSample {
            time_secs: end,
            pad_position: c.position_at(end),
        });
    }
    for s in &mut samples {
        s.time_secs -= a;
    }
    Contact {
        id: c.id,
        start_secs: start - a,
        end_secs: end - a,
        samples,
    }
}

/// The keys inside `a..b`, moved by `-a`, with a key at each cut that
/// falls inside the curve so that its shape between the cuts is kept as
/// closely as keys allow.
fn cut_keys(keys: &[SteeringKey], a: f32, b: f32) -> Vec<SteeringKey> {
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return Vec::new();
    };
    let interpolation_at = |t: f32| {
        keys.iter()
            .rev()
            .find(|k| k.time_secs <= t)
            .unwrap_or(first)
            .interpolation
    };
    let mut out = Vec::with_capacity(keys.len() + 2);
    if a > first.time_secs && !keys.iter().any(|k| k.time_secs == a) {
        out.push(SteeringKey::new(
            a,
            facing_at_keys(keys, a),
            interpolation_at(a),
        ));
    }
    out.extend(
        keys.iter()
            .filter(|k| (a..=b).contains(&k.time_secs))
            .copied(),
    );
    if b < last.time_secs && !keys.iter().any(|k| k.time_secs == b) {
        out.push(SteeringKey::new(
            b,
            facing_at_keys(keys, b),
            interpolation_at(b),
        ));
    }
    if out.is_empty() {
        // The whole range lies before the first key or after the last: the
        // facing there is held.
        out.push(SteeringKey::new(
            a,
            facing_at_keys(keys, a),
            first.interpolation,
        ));
    }
    for k in &mut out {
        k.time_secs -= a;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::{GeneratorParams, generate};
    use crate::session::Foot;

    #[test]
    fn a_trim_keeps_what_is_inside_and_starts_at_zero() {
        let s = generate(&GeneratorParams::walk_with_turn());
        let (a, b) = (1.0, 4.0);
        let t = trimmed(&s, a, b).expect("trim");
        assert!((t.duration_secs() - 3.0).abs() < 1e-4);
        for foot in Foot::BOTH {
            for c in t.contacts(foot) {
                assert!(c.start_secs >= 0.0 && c.end_secs <= t.duration_secs() + 1e-5);
                // Where the foot was, it still is.
                let mid = 0.5 * (c.start_secs + c.end_secs);
                let (_, orig) = s.contact(c.id).expect("the same contact");
                assert!((c.position_at(mid) - orig.position_at(mid + a)).length() < 1e-4);
            }
        }
        // The steering curve keeps its shape.
        for i in 0..=30 {
            let u = i as f32 * 0.1;
            let d = (t.facing_at(u) - s.facing_at(u + a)).abs();
            assert!(d < 0.02, "facing off by {d} rad at {u} s");
        }
    }

    #[test]
    fn the_loop_region_moves_with_a_trim_or_goes() {
        let mut s = generate(&GeneratorParams::walk());
        let region = crate::session::LoopRegion {
            start_frame: 40,
            end_frame: 70,
            foot: Foot::Left,
            strides: 1,
        };
        s.take.loop_region = Some(region);
        let t = trimmed(&s, 1.0, 3.0).expect("trim");
        let moved = t.take_settings().loop_region.expect("kept");
        assert_eq!((moved.start_frame, moved.end_frame), (10, 40));
        // A cut through the region drops it.
        let t = trimmed(&s, 1.5, 3.0).expect("trim");
        assert_eq!(t.take_settings().loop_region, None);
        let t = trimmed(&s, 0.0, 2.0).expect("trim");
        assert_eq!(t.take_settings().loop_region, None);
    }

    #[test]
    fn a_trim_to_nothing_is_refused() {
        let s = generate(&GeneratorParams::walk());
        assert!(trimmed(&s, 2.0, 2.0).is_err());
        assert!(trimmed(&s, 3.0, 1.0).is_err());
        assert!(trimmed(&s, 0.0, f32::NAN).is_err());
        let whole = trimmed(&s, -5.0, 1e6).expect("clamped to the take");
        assert_eq!(whole.duration_secs(), s.duration_secs());
    }
}
