//! Re-synthesis after an edit. Synthesis runs forward in time: the step
//! that makes frame `i + 1` reads the finger input of `i + 1` and the
//! steering target `lookahead_frames` ahead, so an edit changes nothing
//! before its first changed step. [`SynthCache`] keeps a take's inputs,
//! every synthesized frame and the stream's state every
//! [`CHECKPOINT_FRAMES`]; the next request re-runs the networks only from
//! the last checkpoint before the first step whose inputs differ. The
//! result equals a synthesis from scratch exactly (the stream resumes bit
//! for bit), foot lock included.

use std::time::Instant;

use super::stream::{Stream, StreamState, SynthFrame};
use super::{
    Model, Progress, Start, SynthError, SynthRequest, Synthesis, foot_lock, motion_from_frames,
    target_ahead,
};
use crate::features::InputFrame;
use crate::mocap_session::session_inputs;

/// Frames between two kept stream states (one second at 30 fps).
pub const CHECKPOINT_FRAMES: usize = 30;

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
        let run = self.run(model, made, inputs, request.progress);
        if run.is_err() {
            // Whatever is left is not known to be right.
            *self = Self::default();
        }
        run?;
        let name = if session.metadata().name.is_empty() {
            "take".to_string()
        } else {
            session.metadata().name.clone()
        };
        let raw = motion_from_frames(model, &self.frames, &name, model.meta.fps);
        let network_time = start_time.elapsed();
        let cleaned = if request.options.foot_lock {
            let contacts = crate::features::contact_flags(&self.inputs);
            foot_lock(&raw, &model.rig, &contacts).map_err(SynthError::FootLock)?
        } else {
            raw.clone()
        };
        Ok(Synthesis {
            raw,
            cleaned,
            inputs: self.inputs.clone(),
            network_time,
            total_time: start_time.elapsed(),
        })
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
    ) -> Result<(), SynthError> {
        let n = inputs.len();
        let lookahead = model.meta.lookahead_frames;
        let changed = self.first_changed_step(&made, &inputs, lookahead);
        let mut stream = Stream::new(model, made.style, inputs[0].target_yaw)?;
        let resume = changed / CHECKPOINT_FRAMES;
        match self.checkpoints.get(resume).filter(|_| changed > 0) {
            Some(state) => {
                stream.restore(state);
                self.frames.truncate(resume * CHECKPOINT_FRAMES + 1);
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
        self.last_steps = 0;
        for i in first..n - 1 {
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
