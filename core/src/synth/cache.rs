//! Re-synthesis after an edit. Synthesis runs forward in time: the step
//! that makes frame `i + 1` reads the finger input of `i + 1` and the
//! steering target `lookahead_frames` ahead, so an edit changes nothing
//! before its first changed step. [`SynthCache`] keeps a take's inputs,
//! every synthesized frame and the stream's state every
//! [`CHECKPOINT_FRAMES`]; the next request re-runs the networks only from
//! the last checkpoint before the first step whose inputs differ. The
//! result equals a synthesis from scratch exactly (the stream resumes bit
//! for bit), foot lock included.
//!
//! Everything after the edit must be re-made (the networks are recurrent
//! and feed their pose back), which for an edit in the middle of a minute
//! takes about a third of a second on one core. So that the edit shows at
//! once, a request with a [`super::Preview`] callback gets an early result
//! when the networks have run [`PREVIEW_FRAMES`] past the first changed
//! step: the new frames up to there, then the previous take's frames moved
//! rigidly onto the new path ([`Synthesis::exact_until`] says where the
//! two meet). The exact whole take follows as the call's result.

use std::time::Instant;

use super::stream::{Stream, StreamState, SynthFrame};
use super::{
    Model, Progress, Start, SynthError, SynthOptions, SynthRequest, Synthesis, clean_up,
    motion_from_frames, target_ahead,
};
use crate::features::InputFrame;
use crate::mocap_session::session_inputs;

/// Frames between two kept stream states (one second at 30 fps).
pub const CHECKPOINT_FRAMES: usize = 30;

/// Frames past the first changed step that a preview holds exactly: the
/// edited step, the steering look-ahead and the steps that follow, three
/// seconds at 30 fps. A preview is only made when at least as many frames
/// are still to run after it (otherwise the whole take is nearly there).
pub const PREVIEW_FRAMES: usize = 90;

/// What the frames of a cache were made with, besides the inputs.
#[derive(Clone, Debug, PartialEq)]
struct Made {
    /// The model's address: the worker keeps one model for its lifetime.
    model: usize,
    style: usize,
    start: Option<Start>,
}

/// A take's synthesis, kept for the next request (see the module docs).
#[derive(Debug, Default)]
pub struct SynthCache {
    made: Option<Made>,
    inputs: Vec<InputFrame>,
    /// `frames[0]` is the start; valid up to its length.
    frames: Vec<SynthFrame>,
    /// `checkpoints[k]`: the stream when it stood at frame
    /// `k * CHECKPOINT_FRAMES`.
    checkpoints: Vec<StreamState>,
    /// Network steps the last request ran (the rest came from the cache).
    pub last_steps: usize,
}

/// Given the frames of a preview, the inputs, and the frame from which the
/// frames are the previous take's.
type ShowFrames<'a> = &'a dyn Fn(&[SynthFrame], &[InputFrame], usize);

/// The inputs of the step that makes frame `i + 1`.
fn step_inputs(inputs: &[InputFrame], i: usize, lookahead: usize) -> (InputFrame, f32) {
    (inputs[i + 1], target_ahead(inputs, i, lookahead))
}

impl SynthCache {
    /// [`super::synthesize`], reusing what the last request made.
    pub fn synthesize(
        &mut self,
        model: &Model,
        request: &SynthRequest<'_>,
    ) -> Result<Synthesis, SynthError> {
        let start_time = Instant::now();
        let session = request.session;
        if (session.fps() - model.meta.fps).abs() > 1e-3 {
            return Err(SynthError::Fps {
                session: session.fps(),
                model: model.meta.fps,
            });
        }
        let style = model.session_style(session)?;
        let inputs = session_inputs(session);
        let n = inputs.len();
        if n < 2 {
            return Err(SynthError::TooShort(n));
        }
        let made = Made {
            model: std::ptr::from_ref(model) as usize,
            style,
            start: request.start.cloned(),
        };
        let name = if session.metadata().name.is_empty() {
            "take".to_string()
        } else {
            session.metadata().name.clone()
        };
        let take = Take {
            name: &name,
            options: request.options,
            from_standing: request.start.is_none(),
        };
        let finish = |frames: &[SynthFrame], inputs: &[InputFrame], exact_until: Option<usize>| {
            result(model, frames, inputs, &take, start_time, exact_until)
        };
        let preview = request.preview.map(|show| {
            move |frames: &[SynthFrame], inputs: &[InputFrame], exact: usize| {
                // A preview that cannot be made is left out; the exact
                // result reports the error.
                if let Ok(early) = finish(frames, inputs, Some(exact)) {
                    show(early);
                }
            }
        });
        let preview = preview
            .as_ref()
            .map(|p| p as &dyn Fn(&[SynthFrame], &[InputFrame], usize));
        let run = self.run(model, made, inputs, request.progress, preview);
        if run.is_err() {
            // Whatever is left is not known to be right.
            *self = Self::default();
        }
        run?;
        finish(&self.frames, &self.inputs, None)
    }

    /// The first step whose inputs differ from the cached ones (every
    /// step when the take was made otherwise), limited to the frames the
    /// cache holds.
    fn first_changed_step(&self, made: &Made, inputs: &[InputFrame], lookahead: usize) -> usize {
        if self.made.as_ref() != Some(made) || self.frames.is_empty() {
            return 0;
        }
        let common = inputs.len().min(self.inputs.len());
        let same = (0..common.saturating_sub(1))
            .take_while(|&i| {
                step_inputs(inputs, i, lookahead) == step_inputs(&self.inputs, i, lookahead)
            })
            .count();
        same.min(self.frames.len() - 1)
    }

    fn run(
        &mut self,
        model: &Model,
        made: Made,
        inputs: Vec<InputFrame>,
        progress: Option<Progress<'_>>,
        preview: Option<ShowFrames<'_>>,
    ) -> Result<(), SynthError> {
        let n = inputs.len();
        let lookahead = model.meta.lookahead_frames;
        let changed = self.first_changed_step(&made, &inputs, lookahead);
        let mut stream = Stream::new(model, made.style, inputs[0].target_yaw)?;
        let resume = changed / CHECKPOINT_FRAMES;
        // The previous take's frames, kept for a preview.
        let mut previous = Vec::new();
        match self.checkpoints.get(resume).filter(|_| changed > 0) {
            Some(state) => {
                stream.restore(state);
                let kept = resume * CHECKPOINT_FRAMES + 1;
                if preview.is_some() {
                    previous = self.frames.split_off(kept.min(self.frames.len()));
                }
                self.frames.truncate(kept);
                self.checkpoints.truncate(resume + 1);
            }
            None => {
                if let Some(s) = &made.start {
                    stream = stream.with_start(&s.state, s.root_delta)?;
                }
                self.frames.clear();
                self.frames.push(stream.current().clone());
                self.checkpoints.clear();
                self.checkpoints.push(stream.snapshot());
            }
        }
        self.made = Some(made);
        self.inputs = inputs;
        let first = self.frames.len() - 1;
        // The frame after which the preview is made (never, without one or
        // without previous frames to follow it, or near the end).
        let preview_at = changed + PREVIEW_FRAMES;
        let preview = preview.filter(|_| !previous.is_empty() && preview_at + PREVIEW_FRAMES < n);
        self.last_steps = 0;
        for i in first..n - 1 {
            if let Some(show) = preview.filter(|_| i == preview_at) {
                let mut frames = self.frames.clone();
                let now = frames[i].clone();
                let at = i + 1 - (first + 1);
                frames.extend(moved_onto(&now, &previous, at, n - (i + 1)));
                show(&frames, &self.inputs, i + 1);
            }
            if progress.is_some_and(|p| !p(i, n)) {
                return Err(SynthError::Cancelled);
            }
            let (next, target) = step_inputs(&self.inputs, i, lookahead);
            let f = stream
                .step(&next, target)
                .map_err(|message| SynthError::Network {
                    frame: i + 1,
                    message,
                })?;
            self.frames.push(f.clone());
            self.last_steps += 1;
            if (i + 1).is_multiple_of(CHECKPOINT_FRAMES) {
                self.checkpoints.push(stream.snapshot());
            }
        }
        self.frames.truncate(n);
        Ok(())
    }
}

/// What a take's result is made with, besides its frames and inputs.
struct Take<'a> {
    name: &'a str,
    options: SynthOptions,
    /// The take starts from the model's standing pose (not a clip's
    /// frame), so its first frames are eased in ([`super::eased_start`]).
    from_standing: bool,
}

/// The synthesis result of `frames` (raw, posed, and cleaned when asked).
fn result(
    model: &Model,
    frames: &[SynthFrame],
    inputs: &[InputFrame],
    take: &Take<'_>,
    start_time: Instant,
    exact_until: Option<usize>,
) -> Result<Synthesis, SynthError> {
    let name = take.name;
    let raw = motion_from_frames(model, frames, name, model.meta.fps);
    let network_time = start_time.elapsed();
    let cleaned = if take.options.foot_lock {
        clean_up(model, frames, inputs, &raw, take.from_standing)?
    } else {
        raw.clone()
    };
    Ok(Synthesis {
        raw,
        cleaned,
        inputs: inputs.to_vec(),
        network_time,
        total_time: start_time.elapsed(),
        exact_until,
    })
}

/// `count` frames that follow `now`: the previous take's frames after its
/// own frame `previous[at - 1]` (the one made at the time of `now`), moved
/// rigidly (a turn about +Y and a shift) so that that frame lands on `now`;
/// the last one is repeated where the previous take was shorter. The
/// states are in the character frame, so they are kept as they were.
fn moved_onto(
    now: &SynthFrame,
    previous: &[SynthFrame],
    at: usize,
    count: usize,
) -> impl Iterator<Item = SynthFrame> {
    let then = previous.get(at.wrapping_sub(1)).unwrap_or(now).clone();
    let turn = now.yaw - then.yaw;
    let rotation = glam::Quat::from_rotation_y(turn);
    let last = previous.len().saturating_sub(1);
    (0..count).map(move |k| {
        let mut f = previous
            .get((at + k).min(last))
            .cloned()
            .unwrap_or_else(|| now.clone());
        f.origin = now.origin + rotation * (f.origin - then.origin);
        f.yaw += turn;
        f
    })
}
