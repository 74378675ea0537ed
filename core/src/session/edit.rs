//! Edit commands and the undo history (rerun's command pattern: the UI
//! reads the session and pushes [`Edit`]s; [`Editor::apply`] is the one
//! place that mutates, so that is where undo steps are cut).
//!
//! Each applied edit is recorded as the before and after state of the one
//! thing it changed (a contact, the steering curve, the style), not as an
//! inverse command: undo puts back the exact previous values, with no float
//! round-off from subtracting a delta again.

use glam::Vec2;

use super::model::{
    Contact, ContactId, Foot, PadSample, Session, TakeSettings, check_contact, check_key,
    check_loop_region, check_no_overlap, check_style, check_time,
};
use super::steering::{Interpolation, SteeringCurve, SteeringKey};

/// Which end of a contact [`Edit::ResizeContact`] moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactEdge {
    Start,
    End,
}

/// How [`Edit::MoveFootPosition`] changes a contact's pad positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FootPositionChange {
    /// Shift every sample of the contact by `delta_m` (ground metres): drag
    /// the whole footprint.
    Offset { delta_m: Vec2 },
    /// Put one sample at `pad_position`.
    SetSample { index: usize, pad_position: Vec2 },
}

/// One edit command. Contacts are named by [`ContactId`] (stable under
/// other edits); steering keys by index (stable, since moves may not cross
/// a neighbour).
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Add `contact` to `foot`. Its id must be unused: take
    /// [`Session::next_contact_id`].
    AddContact {
        foot: Foot,
        contact: Contact,
    },
    DeleteContact {
        id: ContactId,
    },
    /// Shift a contact and its samples in time by `delta_secs`.
    MoveContact {
        id: ContactId,
        delta_secs: f32,
    },
    /// Move one end of a contact to `time_secs`. Samples beyond a shrunk end
    /// are dropped and a sample interpolated at the new end keeps the path;
    /// a lengthened end holds the nearest sample's position.
    ResizeContact {
        id: ContactId,
        edge: ContactEdge,
        time_secs: f32,
    },
    MoveFootPosition {
        id: ContactId,
        change: FootPositionChange,
    },
    /// Insert a key; refused if a key already has that time.
    AddSteeringKey {
        key: SteeringKey,
    },
    /// Move key `index` to a new time and yaw, strictly between its
    /// neighbours' times (so indices do not change during a drag).
    MoveSteeringKey {
        index: usize,
        time_secs: f32,
        yaw_rad: f32,
    },
    DeleteSteeringKey {
        index: usize,
    },
    SetKeyInterpolation {
        index: usize,
        interpolation: Interpolation,
    },
    SetStyle {
        style: Option<String>,
    },
    /// The take's loop region and root-motion choice (not read by
    /// synthesis: [`Editor::content_revision`] does not change).
    SetTakeSettings {
        settings: TakeSettings,
    },
    /// Replace the whole session (a new recording, a session made from a
    /// BVH, an import), as one undo step of its own: an open group is
    /// closed first. The session is valid by construction.
    ReplaceSession {
        session: Box<Session>,
    },
}

/// Why an edit was refused (or, inside a validation message, what is wrong
/// with a part of a session). A refused edit changes nothing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EditRefused {
    /// No contact has this id.
    #[error("there is no contact {0}")]
    UnknownContact(ContactId),
    /// An added contact's id is taken (use [`Session::next_contact_id`]).
    #[error("contact id {0} is already in use")]
    DuplicateId(ContactId),
    /// A time, offset or position is NaN or infinite.
    #[error("{field} = {value} is not a finite number")]
    NotFinite { field: &'static str, value: f32 },
    /// A value outside the range the session allows.
    #[error("{field} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        field: &'static str,
        value: f32,
        min: f32,
        max: f32,
    },
    /// A contact whose start is not before its end.
    #[error("the contact would be empty: start {start_secs} s is not before end {end_secs} s")]
    EmptyInterval { start_secs: f32, end_secs: f32 },
    /// Two contacts of one foot would overlap or touch.
    #[error("{foot} contact {id} would overlap (or touch) {foot} contact {other}")]
    Overlap {
        foot: Foot,
        id: ContactId,
        other: ContactId,
    },
    /// A contact without any pad position.
    #[error("contact {id} has no pad position samples")]
    NoSamples { id: ContactId },
    /// A pad sample outside its contact's interval.
    #[error(
        "contact {id}: sample {index} at {time_secs} s is outside the contact \
         [{start_secs}, {end_secs}] s"
    )]
    SampleOutsideContact {
        id: ContactId,
        index: usize,
        time_secs: f32,
        start_secs: f32,
        end_secs: f32,
    },
    /// Pad samples out of time order.
    #[error("contact {id}: sample {index} is earlier than the sample before it")]
    SamplesOutOfOrder { id: ContactId, index: usize },
    /// A sample index past the contact's samples.
    #[error("contact {id} has {len} samples, there is no sample {index}")]
    UnknownSample {
        id: ContactId,
        index: usize,
        len: usize,
    },
    /// A steering key index past the curve's keys.
    #[error("there is no steering key {index} (the curve has {len})")]
    UnknownKey { index: usize, len: usize },
    /// Two steering keys at the same time.
    #[error("a steering key already exists at {time_secs} s")]
    KeyTimeTaken { time_secs: f32 },
    /// A key moved onto or past a neighbour (indices would change).
    #[error(
        "steering key {index} can only move strictly between its neighbours' times \
         (to {time_secs} s refused)"
    )]
    KeyOrder { index: usize, time_secs: f32 },
    /// A style that is not a short lower-case label.
    #[error(
        "style {0:?} is not a label: use 1 to 64 characters of a-z, 0-9, '-' or '_' \
         (e.g. \"normal\")"
    )]
    BadStyle(String),
    /// A loop region that is empty, past the take's last frame or of no
    /// stride.
    #[error(
        "the loop region (frames {start_frame} to {end_frame}, {strides} strides) is not in \
         the take of {frames} frames"
    )]
    BadLoopRegion {
        start_frame: usize,
        end_frame: usize,
        strides: usize,
        frames: usize,
    },
}

impl Edit {
    /// What the edit does, in a few words, for "Undo move a contact".
    pub fn label(&self) -> &'static str {
        match self {
            Edit::AddContact { .. } => "add a contact",
            Edit::DeleteContact { .. } => "delete a contact",
            Edit::MoveContact { .. } => "move a contact",
            Edit::ResizeContact { .. } => "resize a contact",
            Edit::MoveFootPosition { .. } => "move a footprint",
            Edit::AddSteeringKey { .. } => "add a steering key",
            Edit::MoveSteeringKey { .. } => "move a steering key",
            Edit::DeleteSteeringKey { .. } => "delete a steering key",
            Edit::SetKeyInterpolation { .. } => "change a key's interpolation",
            Edit::SetStyle { .. } => "change the style",
            Edit::SetTakeSettings { .. } => "change the loop settings",
            Edit::ReplaceSession { .. } => "replace the take",
        }
    }
}

/// The recorded effect of one edit: the before and after state of what it
/// changed. `Contact` with `before: None` is an addition, `after: None` a
/// deletion.
#[derive(Clone, Debug, PartialEq)]
enum Change {
    Contact {
        foot: Foot,
        before: Option<Contact>,
        after: Option<Contact>,
    },
    Steering {
        before: SteeringCurve,
        after: SteeringCurve,
    },
    Style {
        before: Option<String>,
        after: Option<String>,
    },
    Session {
        before: Box<Session>,
        after: Box<Session>,
    },
    TakeSettings {
        before: TakeSettings,
        after: TakeSettings,
    },
}

impl Change {
    /// Whether the change is to what synthesis reads (everything but the
    /// take's settings).
    fn changes_content(&self) -> bool {
        !matches!(self, Change::TakeSettings { .. })
    }

    fn is_noop(&self) -> bool {
        match self {
            Change::Contact { before, after, .. } => before == after,
            Change::Steering { before, after } => before == after,
            Change::Style { before, after } => before == after,
            Change::Session { before, after } => before == after,
            Change::TakeSettings { before, after } => before == after,
        }
    }

    /// Folds `next` (which happened right after `self`) into `self` when
    /// both change the same thing, so a drag of 100 moves is one change.
    fn merge(&mut self, next: &Change) -> bool {
        match (self, next) {
            (
                Change::Contact {
                    foot: f0,
                    after: a0,
                    ..
                },
                Change::Contact {
                    foot: f1,
                    before: b1,
                    after: a1,
                },
            ) if f0 == f1 && a0.is_some() && a0 == b1 => {
                a0.clone_from(a1);
                true
            }
            (Change::Steering { after: a0, .. }, Change::Steering { after: a1, .. }) => {
                a0.clone_from(a1);
                true
            }
            (Change::Style { after: a0, .. }, Change::Style { after: a1, .. }) => {
                a0.clone_from(a1);
                true
            }
            (Change::TakeSettings { after: a0, .. }, Change::TakeSettings { after: a1, .. }) => {
                *a0 = *a1;
                true
            }
            _ => false,
        }
    }
}

/// One undo step: the changes of one edit, or of one group of edits, and
/// what it did (the first edit's label, or one the app gave it).
#[derive(Clone, Debug, Default)]
struct Step {
    changes: Vec<Change>,
    label: String,
}

impl Step {
    fn changes_content(&self) -> bool {
        self.changes.iter().any(Change::changes_content)
    }

    fn push(&mut self, change: Change) {
        if let Some(last) = self.changes.last_mut()
            && last.merge(&change)
        {
            if last.is_noop() {
                self.changes.pop();
            }
            return;
        }
        self.changes.push(change);
    }
}

/// Holds the session being edited and its undo history.
///
/// Every edit goes through [`Editor::apply`], which either changes the
/// session so that it stays valid, or refuses and changes nothing. Edits
/// between [`Editor::begin_group`] and [`Editor::end_group`] (one mouse
/// drag) become one undo step.
#[derive(Clone, Debug)]
pub struct Editor {
    session: Session,
    undo: Vec<Step>,
    redo: Vec<Step>,
    group: Option<Step>,
    group_depth: u32,
    revision: u64,
    content_revision: u64,
}

impl Editor {
    pub fn new(session: Session) -> Self {
        Self {
            session,
            undo: Vec::new(),
            redo: Vec::new(),
            group: None,
            group_depth: 0,
            revision: 0,
            content_revision: 0,
        }
    }

    pub fn session(&self) -> &Session {
        &self.session
    }

    pub fn into_session(self) -> Session {
        self.session
    }

    /// Increases on every change of the session (edit, undo, redo), so that
    /// views and synthesis caches can tell when to recompute.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Increases on every change of what synthesis reads: like
    /// [`Editor::revision`], but not for the take's settings (its loop
    /// region, in place or root motion), so that choosing a loop does not
    /// re-synthesize.
    pub fn content_revision(&self) -> u64 {
        self.content_revision
    }

    /// What Undo would undo ("move a contact"), if anything.
    pub fn undo_label(&self) -> Option<&str> {
        match &self.group {
            Some(step) if !step.changes.is_empty() => Some(&step.label),
            _ => self.undo.last().map(|s| s.label.as_str()),
        }
    }

    /// What Redo would redo, if anything.
    pub fn redo_label(&self) -> Option<&str> {
        self.redo.last().map(|s| s.label.as_str())
    }

    /// Names the last undo step (e.g. "record take-3" for the replacement
    /// a recording made), instead of its edit's own label.
    pub fn set_last_label(&mut self, label: impl Into<String>) {
        if let Some(step) = self.group.as_mut().or(self.undo.last_mut()) {
            step.label = label.into();
        }
    }

    /// Applies `edit`, or refuses it with the reason and leaves the session
    /// as it was. An edit that changes nothing records no undo step. A new
    /// change clears the redo list.
    pub fn apply(&mut self, edit: Edit) -> Result<(), EditRefused> {
        let label = edit.label();
        let change = plan(&self.session, edit)?;
        if change.is_noop() {
            return Ok(());
        }
        if matches!(change, Change::Session { .. }) {
            self.close_group();
        }
        perform(&mut self.session, &change, Direction::Forward);
        self.revision += 1;
        if change.changes_content() {
            self.content_revision += 1;
        }
        self.redo.clear();
        match &mut self.group {
            Some(step) => {
                if step.changes.is_empty() {
                    step.label = label.to_owned();
                }
                step.push(change);
            }
            None => {
                let mut step = Step {
                    label: label.to_owned(),
                    ..Step::default()
                };
                step.push(change);
                self.undo.push(step);
            }
        }
        Ok(())
    }

    /// Starts collecting edits into one undo step (e.g. on drag start).
    /// Groups nest: only the outermost `end_group` closes the step.
    pub fn begin_group(&mut self) {
        self.group_depth += 1;
        if self.group.is_none() {
            self.group = Some(Step::default());
        }
    }

    /// Closes the group started by [`Editor::begin_group`]. A group whose
    /// edits cancel out (or that had none) leaves no undo step. Without an
    /// open group this does nothing.
    pub fn end_group(&mut self) {
        self.group_depth = self.group_depth.saturating_sub(1);
        if self.group_depth == 0 {
            self.close_group();
        }
    }

    pub fn in_group(&self) -> bool {
        self.group.is_some()
    }

    fn close_group(&mut self) {
        self.group_depth = 0;
        if let Some(step) = self.group.take()
            && !step.changes.is_empty()
        {
            self.undo.push(step);
        }
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty() || self.group.as_ref().is_some_and(|s| !s.changes.is_empty())
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Undoes the last step (closing an open group first). Returns false
    /// when there was nothing to undo.
    pub fn undo(&mut self) -> bool {
        self.close_group();
        let Some(step) = self.undo.pop() else {
            return false;
        };
        for change in step.changes.iter().rev() {
            perform(&mut self.session, change, Direction::Backward);
        }
        self.revision += 1;
        if step.changes_content() {
            self.content_revision += 1;
        }
        self.redo.push(step);
        true
    }

    /// Redoes the last undone step. Returns false when there was none.
    pub fn redo(&mut self) -> bool {
        self.close_group();
        let Some(step) = self.redo.pop() else {
            return false;
        };
        for change in &step.changes {
            perform(&mut self.session, change, Direction::Forward);
        }
        self.revision += 1;
        if step.changes_content() {
            self.content_revision += 1;
        }
        self.undo.push(step);
        true
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Direction {
    Forward,
    Backward,
}

/// Puts a planned (already checked) change into the session.
fn perform(session: &mut Session, change: &Change, dir: Direction) {
    fn pick<T>(dir: Direction, before: T, after: T) -> (T, T) {
        match dir {
            Direction::Forward => (before, after),
            Direction::Backward => (after, before),
        }
    }
    match change {
        Change::Contact {
            foot,
            before,
            after,
        } => {
            let (from, to) = pick(dir, before, after);
            let list = session.contacts.foot_mut(*foot);
            if let Some(old) = from {
                list.retain(|c| c.id != old.id);
            }
            if let Some(new) = to {
                // Contacts of a foot never overlap, so the position by start
                // time is unique and undo restores the exact order.
                let at = list.partition_point(|c| c.start_secs < new.start_secs);
                list.insert(at, new.clone());
            }
        }
        Change::Steering { before, after } => {
            let (_, to) = pick(dir, before, after);
            session.steering.clone_from(to);
        }
        Change::Style { before, after } => {
            let (_, to) = pick(dir, before, after);
            session.style.clone_from(to);
        }
        Change::Session { before, after } => {
            let (_, to) = pick(dir, before, after);
            session.clone_from(to);
        }
        Change::TakeSettings { before, after } => {
            let (_, to) = pick(dir, before, after);
            session.take = *to;
        }
    }
}

fn find(session: &Session, id: ContactId) -> Result<(Foot, &Contact), EditRefused> {
    session.contact(id).ok_or(EditRefused::UnknownContact(id))
}

fn finite(field: &'static str, value: f32) -> Result<f32, EditRefused> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EditRefused::NotFinite { field, value })
    }
}

/// A contact change after checking the new contact against the take and
/// the other contacts of its foot.
fn contact_change(
    session: &Session,
    foot: Foot,
    before: Option<&Contact>,
    after: Contact,
) -> Result<Change, EditRefused> {
    check_contact(&after, session.duration_secs)?;
    check_no_overlap(session.contacts(foot), foot, &after)?;
    Ok(Change::Contact {
        foot,
        before: before.cloned(),
        after: Some(after),
    })
}

/// Works out what `edit` would change, refusing it if the result would
/// break an invariant. Does not touch the session.
fn plan(session: &Session, edit: Edit) -> Result<Change, EditRefused> {
    let duration = session.duration_secs;
    match edit {
        Edit::AddContact { foot, contact } => {
            if session.contact(contact.id).is_some() {
                return Err(EditRefused::DuplicateId(contact.id));
            }
            contact_change(session, foot, None, contact)
        }
        Edit::DeleteContact { id } => {
            let (foot, c) = find(session, id)?;
            Ok(Change::Contact {
                foot,
                before: Some(c.clone()),
                after: None,
            })
        }
        Edit::MoveContact { id, delta_secs } => {
            let (foot, c) = find(session, id)?;
            let d = finite("delta_secs", delta_secs)?;
            let mut moved = c.clone();
            moved.start_secs += d;
            moved.end_secs += d;
            for s in &mut moved.samples {
                s.time_secs += d;
            }
            contact_change(session, foot, Some(c), moved)
        }
        Edit::ResizeContact {
            id,
            edge,
            time_secs,
        } => {
            let (foot, c) = find(session, id)?;
            check_time("time_secs", time_secs, duration)?;
            contact_change(session, foot, Some(c), resized(c, edge, time_secs)?)
        }
        Edit::MoveFootPosition { id, change } => {
            let (foot, c) = find(session, id)?;
            let mut moved = c.clone();
            match change {
                FootPositionChange::Offset { delta_m } => {
                    for s in &mut moved.samples {
                        s.pad_position += delta_m;
                    }
                }
                FootPositionChange::SetSample {
                    index,
                    pad_position,
                } => {
                    let len = moved.samples.len();
                    let s = moved
                        .samples
                        .get_mut(index)
                        .ok_or(EditRefused::UnknownSample { id, index, len })?;
                    s.pad_position = pad_position;
                }
            }
            contact_change(session, foot, Some(c), moved)
        }
        Edit::AddSteeringKey { key } => {
            check_key(&key, duration)?;
            let keys = session.steering.keys();
            let at = keys.partition_point(|k| k.time_secs < key.time_secs);
            if keys.get(at).is_some_and(|k| k.time_secs == key.time_secs) {
                return Err(EditRefused::KeyTimeTaken {
                    time_secs: key.time_secs,
                });
            }
            steering_change(session, |keys| keys.insert(at, key))
        }
        Edit::MoveSteeringKey {
            index,
            time_secs,
            yaw_rad,
        } => {
            let keys = session.steering.keys();
            let old = *key_at(keys, index)?;
            let key = SteeringKey {
                time_secs,
                yaw_rad,
                ..old
            };
            check_key(&key, duration)?;
            let after_prev = index == 0 || keys[index - 1].time_secs < time_secs;
            let before_next = keys.get(index + 1).is_none_or(|k| time_secs < k.time_secs);
            if !(after_prev && before_next) {
                return Err(EditRefused::KeyOrder { index, time_secs });
            }
            steering_change(session, |keys| keys[index] = key)
        }
        Edit::DeleteSteeringKey { index } => {
            key_at(session.steering.keys(), index)?;
            steering_change(session, |keys| {
                keys.remove(index);
            })
        }
        Edit::SetKeyInterpolation {
            index,
            interpolation,
        } => {
            key_at(session.steering.keys(), index)?;
            steering_change(session, |keys| keys[index].interpolation = interpolation)
        }
        Edit::SetStyle { style } => {
            if let Some(s) = &style {
                check_style(s)?;
            }
            Ok(Change::Style {
                before: session.style.clone(),
                after: style,
            })
        }
        Edit::SetTakeSettings { settings } => {
            if let Some(r) = &settings.loop_region {
                check_loop_region(r, session.frame_count())?;
            }
            Ok(Change::TakeSettings {
                before: session.take,
                after: settings,
            })
        }
        Edit::ReplaceSession { session: after } => Ok(Change::Session {
            before: Box::new(session.clone()),
            after,
        }),
    }
}

fn key_at(keys: &[SteeringKey], index: usize) -> Result<&SteeringKey, EditRefused> {
    keys.get(index).ok_or(EditRefused::UnknownKey {
        index,
        len: keys.len(),
    })
}

fn steering_change(
    session: &Session,
    edit: impl FnOnce(&mut Vec<SteeringKey>),
) -> Result<Change, EditRefused> {
    let before = session.steering.clone();
    let mut after = before.clone();
    edit(after.keys_mut());
    Ok(Change::Steering { before, after })
}

/// `c` with one end moved to `t`. Shrinking drops the samples past the new
/// end and adds one interpolated at it, so the foot's path is kept.
fn resized(c: &Contact, edge: ContactEdge, t: f32) -> Result<Contact, EditRefused> {
    let (start, end) = match edge {
        ContactEdge::Start => (t, c.end_secs),
        ContactEdge::End => (c.start_secs, t),
    };
    if start >= end {
        return Err(EditRefused::EmptyInterval {
            start_secs: start,
            end_secs: end,
        });
    }
    let boundary = PadSample {
        time_secs: t,
        pad_position: c.position_at(t),
    };
    let mut samples: Vec<PadSample> = c
        .samples
        .iter()
        .copied()
        .filter(|s| start <= s.time_secs && s.time_secs <= end)
        .collect();
    match edge {
        ContactEdge::Start
            if t > c.start_secs && samples.first().is_none_or(|s| s.time_secs != t) =>
        {
            samples.insert(0, boundary);
        }
        ContactEdge::End if t < c.end_secs && samples.last().is_none_or(|s| s.time_secs != t) => {
            samples.push(boundary);
        }
        _ => {}
    }
    Ok(Contact {
        id: c.id,
        start_secs: start,
        end_secs: end,
        samples,
    })
}
