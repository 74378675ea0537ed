//! Recording a take from the pad server's events without the editor (the
//! `fingerwalk pad-server` command, and the tests that compare a phone's
//! take with the same events fed directly): the take starts at the first
//! touch, is advanced frame by frame as the editor's recording is (that is
//! when steering keys are written), and ends at the last event.

use fingerwalk_core::session::recorder::{PadEvent, Recorder, RecorderConfig};
use fingerwalk_core::session::{Invalid, Session};

/// Frame rate of a take (the shipped model's).
pub const TAKE_FPS: f32 = 30.0;
/// Ground metres per pad metre: the editor's, so a phone take plays the
/// same in both.
pub const PAD_TO_GROUND_SCALE: f32 = 10.0;

/// A take being recorded from pad events.
#[derive(Debug)]
pub struct Take {
    name: String,
    recorder: Option<Recorder>,
    /// Time of the first event (the take's start).
    first_secs: Option<f64>,
    last_secs: f64,
    events: u64,
}

impl Take {
    /// A take named `name` (the session's metadata).
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            recorder: None,
            first_secs: None,
            last_secs: 0.0,
            events: 0,
        }
    }

    /// Records one event; the first one starts the take.
    pub fn push(&mut self, event: &PadEvent) {
        let recorder = self.recorder.get_or_insert_with(|| {
            Recorder::new(RecorderConfig {
                fps: TAKE_FPS,
                pad_to_ground_scale: PAD_TO_GROUND_SCALE,
                style: None,
                start_yaw_rad: 0.0,
                name: self.name.clone(),
                origin_secs: event.time_secs,
                follow_fingers: false,
            })
        });
        recorder.handle(event);
        recorder.advance(event.time_secs);
        self.first_secs.get_or_insert(event.time_secs);
        self.last_secs = self.last_secs.max(event.time_secs);
        self.events += 1;
    }

    /// Events recorded so far.
    pub fn events(&self) -> u64 {
        self.events
    }

    /// When the take started (its first event), on the events' clock.
    pub fn start_secs(&self) -> Option<f64> {
        self.first_secs
    }

    /// The take so far, as [`Take::finish`] would make it now (feet still
    /// down are lifted at the last event), leaving the take going on: what
    /// a recovery file holds.
    pub fn snapshot(&self) -> Option<Result<Session, Invalid>> {
        let recorder = self.recorder.clone()?;
        Some(recorder.finish(self.last_secs))
    }

    /// The session, ending at the last event (feet still down are lifted
    /// there); `None` if no event came.
    pub fn finish(self) -> Option<Result<Session, Invalid>> {
        let recorder = self.recorder?;
        Some(recorder.finish(self.last_secs))
    }
}

/// Records `events` in order: the session a stream of pad events makes.
pub fn record(name: &str, events: &[PadEvent]) -> Option<Result<Session, Invalid>> {
    let mut take = Take::new(name);
    for e in events {
        take.push(e);
    }
    take.finish()
}
