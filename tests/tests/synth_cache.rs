//! Instant edits (issue #17): after an edit, the synthesis cache re-runs
//! the networks only from the last kept state before the first changed
//! step, and the result equals a synthesis from scratch exactly, foot lock
//! included.

use fingerwalk_core::generator::{GeneratorParams, generate};
use fingerwalk_core::session::{Edit, Editor, Foot, Session};
use fingerwalk_core::synth::{
    self, CHECKPOINT_FRAMES, Model, SynthCache, SynthError, SynthRequest,
};

fn take(secs: f32) -> Session {
    generate(&GeneratorParams {
        duration_secs: secs,
        ..GeneratorParams::walk_with_turn()
    })
}

fn edited(s: &Session, edit: Edit) -> Session {
    let mut e = Editor::new(s.clone());
    e.apply(edit).expect("the edit applies");
    e.session().clone()
}

/// The contact of `foot` nearest `t`.
fn contact_near(s: &Session, foot: Foot, t: f32) -> fingerwalk_core::session::ContactId {
    s.contacts(foot)
        .iter()
        .min_by(|a, b| {
            (a.start_secs - t)
                .abs()
                .total_cmp(&(b.start_secs - t).abs())
        })
        .map(|c| c.id)
        .expect("a contact")
}

#[test]
fn an_edit_in_the_middle_reruns_only_what_follows_and_equals_a_full_synthesis() {
    let model = Model::builtin().expect("model");
    let s = take(12.0);
    let n = s.frame_count();
    let mut cache = SynthCache::default();
    let first = cache
        .synthesize(&model, &SynthRequest::new(&s))
        .expect("first");
    assert_eq!(cache.last_steps, n - 1, "the first run makes every frame");
    assert_eq!(
        first.cleaned,
        synth::synthesize(&model, &SynthRequest::new(&s))
            .expect("full")
            .cleaned
    );

    // Move a contact around 8 s by 2 frames.
    let id = contact_near(&s, Foot::Left, 8.0);
    let b = edited(
        &s,
        Edit::MoveContact {
            id,
            delta_secs: 2.0 / 30.0,
        },
    );
    let again = cache
        .synthesize(&model, &SynthRequest::new(&b))
        .expect("incremental");
    let full = synth::synthesize(&model, &SynthRequest::new(&b)).expect("full");
    assert_eq!(
        again.raw, full.raw,
        "the networks' output equals a full run"
    );
    assert_eq!(again.cleaned, full.cleaned, "the foot lock too");
    let edit_frame = (s.contact(id).map(|(_, c)| c.start_secs).unwrap_or(8.0) * 30.0) as usize;
    let lookahead = model.meta.lookahead_frames;
    let most = n - edit_frame.saturating_sub(lookahead + 1 + CHECKPOINT_FRAMES);
    assert!(
        cache.last_steps <= most && cache.last_steps < n / 2,
        "{} of {n} steps re-run for an edit at frame {edit_frame}",
        cache.last_steps
    );

    // Nothing changed: nothing re-runs.
    cache
        .synthesize(&model, &SynthRequest::new(&b))
        .expect("same");
    assert_eq!(cache.last_steps, 0);

    // A steering key early on: from near the start.
    let k = edited(
        &b,
        Edit::AddSteeringKey {
            key: fingerwalk_core::session::SteeringKey::new(
                0.5,
                0.3,
                fingerwalk_core::session::Interpolation::Smooth,
            ),
        },
    );
    let early = cache
        .synthesize(&model, &SynthRequest::new(&k))
        .expect("early edit");
    assert_eq!(
        early.cleaned,
        synth::synthesize(&model, &SynthRequest::new(&k))
            .expect("full")
            .cleaned
    );

    // Another style changes every frame.
    let styled = edited(
        &k,
        Edit::SetStyle {
            style: Some(model.meta.styles[0].clone()),
        },
    );
    let st = cache
        .synthesize(&model, &SynthRequest::new(&styled))
        .expect("style");
    assert_eq!(cache.last_steps, n - 1);
    assert_eq!(
        st.cleaned,
        synth::synthesize(&model, &SynthRequest::new(&styled))
            .expect("full")
            .cleaned
    );
}

#[test]
fn a_cancelled_run_leaves_a_cache_that_still_gives_the_right_take() {
    let model = Model::builtin().expect("model");
    let s = take(6.0);
    let mut cache = SynthCache::default();
    let stop_at = |done: usize, _: usize| done < 70;
    let e = cache
        .synthesize(&model, &SynthRequest::new(&s).progress(&stop_at))
        .expect_err("cancelled");
    assert!(matches!(e, SynthError::Cancelled), "{e}");
    let done = cache
        .synthesize(&model, &SynthRequest::new(&s))
        .expect("resumed");
    assert_eq!(
        done.cleaned,
        synth::synthesize(&model, &SynthRequest::new(&s))
            .expect("full")
            .cleaned
    );
    // A longer take reuses the shorter one's frames.
    let longer = take(8.0);
    let l = cache
        .synthesize(&model, &SynthRequest::new(&longer))
        .expect("longer");
    assert_eq!(
        l.cleaned,
        synth::synthesize(&model, &SynthRequest::new(&longer))
            .expect("full")
            .cleaned
    );
}
