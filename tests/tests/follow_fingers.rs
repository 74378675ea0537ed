//! The pad that follows the fingers (`RecorderConfig::follow_fingers`,
//! issue #25): scripted "new user" walks, table-style (each new contact
//! further up the pad, planted fingers still) and treadmill-style (a
//! planted finger slides back), recorded with and without follow mode and
//! synthesized with the built-in model. Run with `--nocapture` for the
//! figures (travel per step, foot sliding).

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use fingerwalk_core::session::Foot;
use fingerwalk_core::session::Session;
use fingerwalk_core::session::recorder::{
    PAD_HEIGHT_M, PadEvent, PointerPhase, Recorder, RecorderConfig,
};
use fingerwalk_core::synth::{self, Model};
use glam::Vec2;

/// Seconds between landings, and how long each foot stays down.
const STEP_SECS: f64 = 0.4;
const STANCE_SECS: f64 = 0.55;
const STEPS: usize = 7;
/// Normalised pad units between the feet's x positions.
const HALF_WIDTH: f32 = 0.08;
/// Move events every this many seconds while a finger is down.
const MOVE_SECS: f64 = 1.0 / 60.0;

/// Normalised units each step covers: on the table the landings move
/// up by this; on the treadmill a planted finger slides back by this.
const STEP_UNITS: f32 = 0.12;

#[derive(Clone, Copy, Debug)]
enum Style {
    /// Each new contact lands further up; planted fingers stay put.
    Table,
    /// Each contact lands ahead of the centre and slides back.
    Treadmill,
}

fn events(style: Style) -> Vec<PadEvent> {
    let mut out = Vec::new();
    for n in 0..STEPS {
        let pointer = n as u64 + 1;
        let x = if n % 2 == 0 { -HALF_WIDTH } else { HALF_WIDTH };
        let t0 = 0.2 + n as f64 * STEP_SECS;
        let (y0, y1) = match style {
            Style::Table => {
                let y = -0.4 + n as f32 * STEP_UNITS;
                (y, y)
            }
            Style::Treadmill => {
                // Down over one stance the finger slides back by the
                // distance the body covers in that time.
                let slide = STEP_UNITS * (STANCE_SECS / STEP_SECS) as f32;
                (0.5 * slide, -0.5 * slide)
            }
        };
        let at = |s: f64| {
            let y = y0 + (y1 - y0) * (s / STANCE_SECS) as f32;
            Vec2::new(x, y)
        };
        out.push(PadEvent {
            pointer,
            phase: PointerPhase::Down { foot: None },
            position: at(0.0),
            time_secs: t0,
        });
        let mut s = MOVE_SECS;
        while s < STANCE_SECS {
            out.push(PadEvent {
                pointer,
                phase: PointerPhase::Move,
                position: at(s),
                time_secs: t0 + s,
            });
            s += MOVE_SECS;
        }
        out.push(PadEvent {
            pointer,
            phase: PointerPhase::Up,
            position: at(STANCE_SECS),
            time_secs: t0 + STANCE_SECS,
        });
    }
    out.sort_by(|a, b| a.time_secs.total_cmp(&b.time_secs));
    out
}

fn record(style: Style, follow_fingers: bool) -> Session {
    let mut rec = Recorder::new(RecorderConfig {
        fps: 30.0,
        pad_to_ground_scale: 10.0,
        style: None,
        start_yaw_rad: 0.0,
        name: format!("{style:?} follow={follow_fingers}"),
        origin_secs: 0.0,
        follow_fingers,
    });
    let events = events(style);
    let end = events.last().unwrap().time_secs + 0.5;
    for e in &events {
        rec.handle(e);
        rec.advance(e.time_secs);
    }
    rec.finish(end).expect("a valid session")
}

/// What one take did.
#[derive(Debug)]
struct Figures {
    /// Ground metres the session's planted feet slide back per step.
    session_slide_per_step_m: f32,
    /// The synthesized hips' horizontal travel per step (metres).
    travel_per_step_m: f32,
    /// Mean horizontal ankle speed while a foot is down (middle half of
    /// each contact), cm per frame: raw network output, then cleaned.
    raw_slide_cm_per_frame: f32,
    cleaned_slide_cm_per_frame: f32,
}

fn measure(model: &Model, session: &Session) -> Figures {
    let contacts: Vec<_> = [Foot::Left, Foot::Right]
        .into_iter()
        .flat_map(|f| session.contacts(f).iter().map(move |c| (f, c.clone())))
        .collect();
    assert_eq!(contacts.len(), STEPS, "every step recorded");
    let slide: f32 = contacts
        .iter()
        .map(|(_, c)| {
            let first = c.samples.first().unwrap().pad_position;
            let last = c.samples.last().unwrap().pad_position;
            first.y - last.y
        })
        .sum();
    let r = synth::synthesize(model, &synth::SynthRequest::new(session)).expect("synthesizes");
    let hips = model.rig.hips;
    let mut world = Vec::new();
    let mut hips_at = |m: &fingerwalk_core::Motion, f: usize| {
        m.world_transforms(f, &mut world);
        let p = world[hips].translation;
        Vec2::new(p.x, p.z)
    };
    let last = r.cleaned.frame_count() - 1;
    let travel = hips_at(&r.cleaned, 0).distance(hips_at(&r.cleaned, last));
    let fps = session.fps();
    let ankle_slide = |m: &fingerwalk_core::Motion| {
        let mut world = Vec::new();
        let (mut sum, mut n) = (0.0f32, 0usize);
        for (foot, c) in &contacts {
            let ankle = model.rig.ankles[foot.index()];
            let len = c.end_secs - c.start_secs;
            let a = ((c.start_secs + 0.25 * len) * fps).ceil() as usize;
            let b = ((c.end_secs - 0.25 * len) * fps).floor() as usize;
            let mut prev: Option<Vec2> = None;
            for f in a..=b.min(m.frame_count() - 1) {
                m.world_transforms(f, &mut world);
                let p = world[ankle].translation;
                let p = Vec2::new(p.x, p.z);
                if let Some(q) = prev {
                    sum += p.distance(q) * 100.0;
                    n += 1;
                }
                prev = Some(p);
            }
        }
        sum / n.max(1) as f32
    };
    Figures {
        session_slide_per_step_m: slide / STEPS as f32,
        travel_per_step_m: travel / STEPS as f32,
        raw_slide_cm_per_frame: ankle_slide(&r.raw),
        cleaned_slide_cm_per_frame: ankle_slide(&r.cleaned),
    }
}

/// A step's ground length as the fingers moved it (metres).
fn finger_step_m() -> f32 {
    STEP_UNITS * PAD_HEIGHT_M * 10.0
}

#[test]
fn a_table_walk_walks_forward_only_when_the_pad_follows_the_fingers() {
    let model = Model::builtin().expect("the built-in model loads");
    let follow = measure(&model, &record(Style::Table, true));
    let plain = measure(&model, &record(Style::Table, false));
    eprintln!("finger step {:.3} m", finger_step_m());
    eprintln!("table walk, follow mode: {follow:.3?}");
    eprintln!("table walk, plain pad:   {plain:.3?}");
    // Follow mode: the still fingers read as planted feet sliding back,
    // and the body covers most of the fingers' steps.
    assert!(
        follow.session_slide_per_step_m > 0.5 * finger_step_m(),
        "{follow:?}"
    );
    assert!(
        follow.travel_per_step_m > 0.5 * finger_step_m(),
        "{follow:?}"
    );
    // With the travel in the inputs the networks' feet skate less.
    assert!(
        follow.raw_slide_cm_per_frame < plain.raw_slide_cm_per_frame,
        "{follow:?} against {plain:?}"
    );
    assert!(follow.cleaned_slide_cm_per_frame < 0.5, "{follow:?}");
    // The plain pad: the same events march in place.
    assert!(plain.session_slide_per_step_m.abs() < 1e-4, "{plain:?}");
    assert!(
        plain.travel_per_step_m < 0.3 * follow.travel_per_step_m,
        "{plain:?} against {follow:?}"
    );
}

#[test]
fn a_treadmill_walk_walks_forward_in_both_modes() {
    let model = Model::builtin().expect("the built-in model loads");
    let plain = measure(&model, &record(Style::Treadmill, false));
    let follow = measure(&model, &record(Style::Treadmill, true));
    eprintln!("treadmill walk, plain pad:   {plain:.3?}");
    eprintln!("treadmill walk, follow mode: {follow:.3?}");
    assert!(plain.travel_per_step_m > 0.5 * finger_step_m(), "{plain:?}");
    // Follow mode keeps a treadmill walk walking: the feet's midpoint
    // stays near the centre, so the origin only sways about it.
    assert!(
        follow.travel_per_step_m > 0.5 * plain.travel_per_step_m,
        "{follow:?} against {plain:?}"
    );
}
