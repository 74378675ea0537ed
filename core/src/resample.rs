//! Frame-rate conversion of a motion clip, for exports at a rate other than
//! the take's (24 fps for film, 60 for games): the clip is sampled at the
//! new frame times, translations interpolated linearly and rotations by
//! slerp (shortest arc), so the motion keeps its timing and duration.

use crate::{Error, Motion, Result};

/// Highest frame rate accepted (well above any exporter's use).
pub const MAX_FPS: f32 = 1000.0;

/// Position of output frame `i` (at `fps`) in the source clip's frames:
/// `(frame a, frame b, weight of b)`; the last output frame never reads
/// past the clip's end.
pub fn source_position(
    i: usize,
    fps: f32,
    source_fps: f32,
    source_frames: usize,
) -> (usize, usize, f32) {
    let last = source_frames.saturating_sub(1);
    let u = (i as f64 * source_fps as f64 / fps as f64).min(last as f64);
    let a = (u.floor() as usize).min(last);
    let b = (a + 1).min(last);
    (a, b, (u - a as f64) as f32)
}

/// Frames a clip of `source_frames` at `source_fps` has at `fps`: every
/// frame time within the clip's duration, the first at 0.
pub fn frame_count(source_frames: usize, source_fps: f32, fps: f32) -> usize {
    if source_frames == 0 {
        return 0;
    }
    let duration = (source_frames - 1) as f64 / source_fps as f64;
    // A hair of slack so that 30 -> 60 fps keeps the last source frame.
    (duration * fps as f64 + 1e-6).floor() as usize + 1
}

/// `motion` resampled at `fps`. The same rate returns a copy.
pub fn resample(motion: &Motion, fps: f32) -> Result<Motion> {
    if !(fps.is_finite() && fps > 0.0 && fps <= MAX_FPS) {
        return Err(Error::Motion(format!(
            "frame rate {fps} is invalid (must be above 0 and at most {MAX_FPS})"
        )));
    }
    if fps == motion.fps() {
        return Ok(motion.clone());
    }
    let n = frame_count(motion.frame_count(), motion.fps(), fps);
    let joints = motion.skeleton().len();
    let mut translations = Vec::with_capacity(n * joints);
    let mut rotations = Vec::with_capacity(n * joints);
    for i in 0..n {
        let (a, b, w) = source_position(i, fps, motion.fps(), motion.frame_count());
        let (ta, tb) = (motion.translations(a), motion.translations(b));
        let (ra, rb) = (motion.rotations(a), motion.rotations(b));
        for j in 0..joints {
            translations.push(ta[j].lerp(tb[j], w));
            rotations.push(ra[j].slerp(rb[j], w).normalize());
        }
    }
    Motion::new(
        motion.name(),
        fps,
        motion.skeleton().clone(),
        translations,
        rotations,
    )
}

/// Per-frame flags (foot contacts) at `fps`: each output frame takes its
/// nearest source frame.
pub fn resample_flags(flags: &[bool], source_fps: f32, fps: f32) -> Vec<bool> {
    let n = frame_count(flags.len(), source_fps, fps);
    (0..n)
        .map(|i| {
            let (a, b, w) = source_position(i, fps, source_fps, flags.len());
            flags[if w < 0.5 { a } else { b }]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Joint, Quat, Skeleton, Vec3};

    fn clip(frames: usize, fps: f32) -> Motion {
        let sk = Skeleton::new(vec![
            Joint {
                name: "Hips".into(),
                parent: None,
                offset: Vec3::ZERO,
                end_site: None,
            },
            Joint {
                name: "Spine".into(),
                parent: Some(0),
                offset: Vec3::Y * 0.2,
                end_site: None,
            },
        ])
        .expect("skeleton");
        let mut t = Vec::new();
        let mut r = Vec::new();
        for f in 0..frames {
            // 1 m/s forward; the spine turns 90 degrees per second.
            let time = f as f32 / fps;
            t.extend([Vec3::new(0.0, 1.0, time), Vec3::Y * 0.2]);
            r.extend([
                Quat::IDENTITY,
                Quat::from_rotation_y(time * std::f32::consts::FRAC_PI_2),
            ]);
        }
        Motion::new("clip", fps, sk, t, r).expect("motion")
    }

    #[test]
    fn resampling_keeps_duration_and_motion() {
        let m = clip(31, 30.0);
        for fps in [24.0, 25.0, 60.0, 12.5] {
            let r = resample(&m, fps).expect("resample");
            assert_eq!(r.fps(), fps);
            assert!(
                (r.duration_secs() - m.duration_secs()).abs() <= 1.0 / fps,
                "{fps} fps: {} s vs {} s",
                r.duration_secs(),
                m.duration_secs()
            );
            for f in 0..r.frame_count() {
                let time = f as f32 / fps;
                let root = r.translations(f)[0];
                assert!((root.z - time).abs() < 1e-5, "{fps} fps frame {f}: {root}");
                let want = Quat::from_rotation_y(time * std::f32::consts::FRAC_PI_2);
                assert!(r.rotations(f)[1].angle_between(want) < 1e-3);
            }
        }
        assert_eq!(resample(&m, 60.0).expect("60").frame_count(), 61);
        assert_eq!(resample(&m, 24.0).expect("24").frame_count(), 25);
    }

    #[test]
    fn same_rate_is_a_copy_and_bad_rates_are_refused() {
        let m = clip(5, 30.0);
        assert_eq!(resample(&m, 30.0).expect("same"), m);
        for bad in [0.0, -24.0, f32::NAN, f32::INFINITY, 5000.0] {
            let e = resample(&m, bad).expect_err("bad fps");
            assert!(e.to_string().contains("frame rate"), "{e}");
        }
        let one = clip(1, 30.0);
        assert_eq!(resample(&one, 24.0).expect("one frame").frame_count(), 1);
    }

    #[test]
    fn flags_take_the_nearest_frame() {
        let flags = [true, true, false, false, true, true, true];
        assert_eq!(
            resample_flags(&flags, 30.0, 15.0),
            vec![true, false, true, true]
        );
        assert_eq!(resample_flags(&flags, 30.0, 60.0).len(), 13);
        assert!(resample_flags(&[], 30.0, 24.0).is_empty());
    }
}
