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

#[test]
fn an_edit_far_from_the_end_shows_a_preview_exact_up_to_the_edit_and_then_the_whole_take() {
    let model = Model::builtin().expect("model");
    let s = take(20.0);
    let n = s.frame_count();
    let previews = std::cell::RefCell::new(Vec::new());
    let keep = |p: synth::Synthesis| previews.borrow_mut().push(p);
    let mut cache = SynthCache::default();
    cache
        .synthesize(&model, &SynthRequest::new(&s).preview(&keep))
        .expect("first");
    assert!(
        previews.borrow().is_empty(),
        "a first synthesis has nothing to preview with"
    );

    let id = contact_near(&s, Foot::Right, 6.0);
    let b = edited(
        &s,
        Edit::MoveContact {
            id,
            delta_secs: -2.0 / 30.0,
        },
    );
    let done = cache
        .synthesize(&model, &SynthRequest::new(&b).preview(&keep))
        .expect("edit");
    assert_eq!(
        done.exact_until, None,
        "the call's result is the whole take"
    );
    let full = synth::synthesize(&model, &SynthRequest::new(&b)).expect("full");
    assert_eq!(
        done.cleaned, full.cleaned,
        "a preview changes nothing in the result"
    );

    let previews = previews.into_inner();
    assert_eq!(previews.len(), 1, "one preview per edit");
    let p = &previews[0];
    let exact = p.exact_until.expect("a preview says where it is exact");
    let edit_frame = (s.contact(id).map(|(_, c)| c.start_secs).expect("contact") * 30.0) as usize;
    assert!(
        exact > edit_frame + synth::PREVIEW_FRAMES / 2 && exact < n - synth::PREVIEW_FRAMES,
        "exact up to {exact} for an edit at frame {edit_frame} of {n}"
    );
    assert_eq!(p.raw.frame_count(), n, "the preview covers the whole take");
    for i in 0..exact {
        assert_eq!(
            (p.raw.translations(i), p.raw.rotations(i)),
            (full.raw.translations(i), full.raw.rotations(i)),
            "frame {i} of the preview is the final one"
        );
    }
    // The previous take follows on from the new frames without a jump:
    // the hips move no more than a running step's distance.
    let hips = |m: &fingerwalk_core::Motion, i: usize| {
        let mut w = Vec::new();
        m.world_transforms(i, &mut w);
        w[0].translation
    };
    let jump = hips(&p.raw, exact).distance(hips(&p.raw, exact - 1));
    assert!(
        jump < 0.15,
        "the hips jump {jump} m where the preview meets the previous take"
    );

    // An edit near the end re-runs a few steps: no preview.
    let late = contact_near(&b, Foot::Left, 19.0);
    let c = edited(
        &b,
        Edit::MoveContact {
            id: late,
            delta_secs: 1.0 / 30.0,
        },
    );
    let called = std::cell::Cell::new(false);
    let flag = |_: synth::Synthesis| called.set(true);
    cache
        .synthesize(&model, &SynthRequest::new(&c).preview(&flag))
        .expect("late edit");
    assert!(
        !called.get(),
        "no preview when the whole take is nearly there"
    );
}
