//! The clean-up after the networks with the shipped model (issue #13): the
//! travel fit makes the body cover the ground the planted feet say, also
//! from the standing start where the networks set off late, and the foot
//! lock holds planted feet without adding pops where it lets go.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::features::{self, contact_flags};
use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::metrics;
use fingerwalk_core::rig::Rig;
use fingerwalk_core::synth::{self, Model, Synthesis};
use fingerwalk_core::{Motion, Rigid};

fn synthesize(params: &GeneratorParams) -> Synthesis {
    let model = Model::builtin().unwrap();
    synth::synthesize(&model, &synth::SynthRequest::new(&generate(params))).unwrap()
}

/// Horizontal distance (m) the hips cover from frame `a` to frame `b`.
fn hips_travel(m: &Motion, a: usize, b: usize) -> f32 {
    let rig = Rig::detect(m.skeleton()).unwrap();
    let mut w: Vec<Rigid> = Vec::new();
    let mut at = |f: usize| {
        m.world_transforms(f, &mut w);
        let p = w[rig.hips].translation;
        glam::Vec2::new(p.x, p.z)
    };
    (at(b) - at(a)).length()
}

/// The largest ankle acceleration (cm/frame^2) within 2 frames of a
/// contact change (the eval's measure).
fn jump(m: &Motion, s: &Synthesis) -> f32 {
    let feats = features::compute(m).unwrap();
    let pool = metrics::measure_motion(m, &feats, &s.inputs).unwrap();
    pool.jumps()[0].near_change_cm.unwrap()
}

/// The eval's foot placement error (cm): where the motion's feet are on
/// the pad (its character frame) against where the session says, over the
/// input's contacts.
fn placement_cm(m: &Motion, s: &Synthesis) -> f32 {
    let feats = features::compute(m).unwrap();
    let sums = metrics::evaluate(m, &s.inputs, m, &feats).unwrap();
    sums.metrics().foot_placement_error_cm as f32
}

/// 8 s walks, straight and turning: the networks keep their pace.
fn walks() -> [GeneratorParams; 2] {
    [GeneratorParams::walk(), GeneratorParams::walk_with_turn()].map(|p| GeneratorParams {
        duration_secs: 8.0,
        ..p
    })
}

#[test]
fn a_run_from_the_standing_pose_covers_the_ground_its_feet_say() {
    let p = GeneratorParams {
        duration_secs: 8.0,
        ..GeneratorParams::run()
    };
    let s = synthesize(&p);
    let fps = s.cleaned.fps();
    let n = s.cleaned.frame_count();
    let want = p.speed_m_per_s() * (n - 1) as f32 / fps;
    let (raw, cleaned) = (
        hips_travel(&s.raw, 0, n - 1),
        hips_travel(&s.cleaned, 0, n - 1),
    );
    eprintln!("run: {want:.2} m by the session, networks {raw:.2} m, cleaned {cleaned:.2} m");
    assert!(
        (cleaned - want).abs() < 0.06 * want,
        "cleaned {cleaned:.2} m, the session says {want:.2} m (networks {raw:.2} m)"
    );
    // Under way at the session's pace within a second of the first step.
    let one_s = fps as usize;
    let pace = hips_travel(&s.cleaned, one_s, 2 * one_s) / 1.0;
    assert!(
        (pace - p.speed_m_per_s()).abs() < 0.15 * p.speed_m_per_s(),
        "second 1-2: {pace:.2} m/s, the session's {:.2} m/s",
        p.speed_m_per_s()
    );
}

/// On walks, where the networks keep the session's pace. (On the
/// generator's run they cover about 60 % of its ground, so the raw feet
/// slide far during each contact and holding them takes large
/// corrections; the validation takes measure runs as they are, see
/// models/README.md.)
#[test]
fn the_foot_lock_adds_no_pop_where_it_lets_go() {
    for p in walks() {
        let s = synthesize(&p);
        // The foot lock alone, on the networks' output (the travel fit
        // before it moves the body, which the lock then has to follow).
        let rig = Rig::detect(s.raw.skeleton()).unwrap();
        let locked = synth::foot_lock(&s.raw, &rig, &contact_flags(&s.inputs)).unwrap();
        let (raw, cleaned) = (jump(&s.raw, &s), jump(&locked, &s));
        eprintln!(
            "{:?}: ankle jump at contact changes: networks {raw:.2}, cleaned {cleaned:.2} cm/frame^2",
            p.gait
        );
        assert!(
            cleaned <= raw * 1.15 + 0.3,
            "{:?}: the foot lock's ankle jump {cleaned:.2} cm/frame^2 against the networks' {raw:.2}",
            p.gait
        );
    }
}

#[test]
fn planted_feet_land_where_the_session_puts_them() {
    for p in walks() {
        let s = synthesize(&p);
        let (raw, cleaned) = (placement_cm(&s.raw, &s), placement_cm(&s.cleaned, &s));
        eprintln!(
            "{:?}: foot placement networks {raw:.2} cm, cleaned {cleaned:.2} cm",
            p.gait
        );
        assert!(
            cleaned < 2.0 && cleaned < raw,
            "{:?}: feet {cleaned:.2} cm from the session's pads (networks {raw:.2} cm)",
            p.gait
        );
    }
}
