//! The session data model: contact intervals with pad positions, the
//! steering curve, style, scale, the raw touch log and metadata, plus the
//! validation that every loaded or edited session passes.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::RangeInclusive;

use glam::Vec2;
use serde::{Deserialize, Serialize};

use super::edit::EditRefused;
use super::steering::{SteeringCurve, SteeringKey};

/// Frames per second of a new session: the training data is 30 fps.
pub const DEFAULT_FPS: f32 = 30.0;
/// Highest fps a session may have; more is a typo, not a take.
pub const MAX_FPS: f32 = 1000.0;
/// Longest take (24 hours): longer durations are corrupt files, and f32
/// seconds lose frame precision far beyond this.
pub const MAX_DURATION_SECS: f32 = 86_400.0;
/// Largest pad coordinate (metres on the ground, relative to the root)
/// that a contact sample may have. A foot 100 m from the hips is corrupt
/// data, and the bound keeps the networks' inputs in a sane range.
pub const MAX_PAD_COORD_M: f32 = 100.0;
/// Largest pad-to-ground scale accepted (ground metres per pad metre).
pub const MAX_PAD_TO_GROUND_SCALE: f32 = 1000.0;
/// Largest magnitude of an unwrapped facing angle (radians, about 16 000
/// turns): the curve is continuous, so long turning takes grow it, but f32
/// angles lose precision past this.
pub const MAX_YAW_RAD: f32 = 100_000.0;
/// Longest style label.
pub const MAX_STYLE_LEN: usize = 64;
/// The style labels of the training data (dataset-2 of the Bandai Namco
/// takes); any label passing [`check_style`] is accepted, these are the
/// ones the shipped model knows.
pub const KNOWN_STYLES: [&str; 7] = [
    "active",
    "elderly",
    "exhausted",
    "feminine",
    "masculine",
    "normal",
    "youthful",
];

/// One of the character's feet (one finger on the pad each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Foot {
    Left,
    Right,
}

impl Foot {
    pub const BOTH: [Foot; 2] = [Foot::Left, Foot::Right];

    /// 0 for the left foot, 1 for the right: the order of every per-foot
    /// array in features, datasets and network inputs.
    pub fn index(self) -> usize {
        match self {
            Foot::Left => 0,
            Foot::Right => 1,
        }
    }

    pub fn other(self) -> Foot {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Foot::Left => "left",
            Foot::Right => "right",
        }
    }
}

impl fmt::Display for Foot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Stable identity of a contact interval. Indices shift when contacts are
/// added or deleted; the editor selects and drags contacts by id instead.
/// Ids are unique across both feet of a session.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct ContactId(pub u64);

impl fmt::Display for ContactId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// Where a planted foot was on the pad at one instant.
///
/// Pad coordinates are the character frame's ground plane at that instant
/// (DESIGN "Character frame"): origin at the root, x right, y forward, in
/// metres on the ground (the pad-to-ground scale already applied). A planted
/// foot therefore slides backwards (decreasing y) while the body walks on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadSample {
    pub time_secs: f32,
    pub pad_position: Vec2,
}

/// One foot contact: the foot is on the ground from `start_secs` to
/// `end_secs` (both inclusive), with the pad positions sampled meanwhile.
///
/// Invariants (checked by [`Session::validate`] and by every edit):
/// `0 <= start_secs < end_secs <= duration`, at least one sample, sample
/// times in non-decreasing order inside `[start_secs, end_secs]`. Samples
/// need not reach the ends: positions are held before the first and after
/// the last sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    pub id: ContactId,
    pub start_secs: f32,
    pub end_secs: f32,
    pub samples: Vec<PadSample>,
}

impl Contact {
    /// A contact whose foot stays at one pad position (samples at both ends).
    pub fn stationary(id: ContactId, start_secs: f32, end_secs: f32, pad_position: Vec2) -> Self {
        Self {
            id,
            start_secs,
            end_secs,
            samples: vec![
                PadSample {
                    time_secs: start_secs,
                    pad_position,
                },
                PadSample {
                    time_secs: end_secs,
                    pad_position,
                },
            ],
        }
    }

    pub fn duration_secs(&self) -> f32 {
        self.end_secs - self.start_secs
    }

    /// True when `t` lies in the contact (ends included).
    pub fn contains(&self, t: f32) -> bool {
        self.start_secs <= t && t <= self.end_secs
    }

    /// The pad position at `t`, linearly interpolated between samples and
    /// held constant before the first and after the last one. Does not check
    /// that `t` is inside the contact.
    pub fn position_at(&self, t: f32) -> Vec2 {
        let s = &self.samples;
        let (Some(first), Some(last)) = (s.first(), s.last()) else {
            return Vec2::ZERO;
        };
        if t <= first.time_secs {
            return first.pad_position;
        }
        if t >= last.time_secs {
            return last.pad_position;
        }
        // First sample strictly after t; exists and is > 0 by the checks above.
        let i = s.partition_point(|p| p.time_secs <= t);
        let (a, b) = (s[i - 1], s[i]);
        let span = b.time_secs - a.time_secs;
        if span <= 0.0 {
            return b.pad_position;
        }
        a.pad_position
            .lerp(b.pad_position, (t - a.time_secs) / span)
    }

    /// The frames (at `fps`) whose times `i / fps` lie inside the contact,
    /// or None when no frame does. Computed with the same predicate as
    /// [`Session::is_contact`], so the two always agree.
    pub fn frame_range(&self, fps: f32) -> Option<RangeInclusive<usize>> {
        let first = first_frame_at_or_after(self.start_secs, fps);
        let last = last_frame_at_or_before(self.end_secs, fps)?;
        (first <= last).then_some(first..=last)
    }
}

/// Time of frame `i` at `fps`: `i / fps` (DESIGN "Time").
pub fn time_of_frame(frame: usize, fps: f32) -> f32 {
    frame as f32 / fps
}

fn first_frame_at_or_after(t: f32, fps: f32) -> usize {
    let mut i = (t * fps).ceil().max(0.0) as usize;
    // The product rounds; step to the exact boundary of the predicate.
    while i > 0 && time_of_frame(i - 1, fps) >= t {
        i -= 1;
    }
    while time_of_frame(i, fps) < t {
        i += 1;
    }
    i
}

fn last_frame_at_or_before(t: f32, fps: f32) -> Option<usize> {
    if t < 0.0 {
        return None;
    }
    let mut i = (t * fps).floor().max(0.0) as usize;
    while time_of_frame(i + 1, fps) <= t {
        i += 1;
    }
    while time_of_frame(i, fps) > t {
        if i == 0 {
            return None;
        }
        i -= 1;
    }
    Some(i)
}

/// The contact intervals of both feet, each list in time order.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contacts {
    pub left: Vec<Contact>,
    pub right: Vec<Contact>,
}

impl Contacts {
    pub fn foot(&self, foot: Foot) -> &[Contact] {
        match foot {
            Foot::Left => &self.left,
            Foot::Right => &self.right,
        }
    }

    pub(crate) fn foot_mut(&mut self, foot: Foot) -> &mut Vec<Contact> {
        match foot {
            Foot::Left => &mut self.left,
            Foot::Right => &mut self.right,
        }
    }
}

/// What a finger did in one raw touch event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TouchPhase {
    Down,
    Move,
    Up,
}

/// One raw event from the touch pad, kept so that a take can be
/// re-interpreted later (other finger assignment, other scale).
///
/// `pad_position` is on the pad surface, in pad metres, origin at the pad
/// centre, x right, y up (= forward): multiply by the session's
/// pad-to-ground scale to get ground metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TouchEvent {
    pub time_secs: f32,
    pub finger: u32,
    pub phase: TouchPhase,
    pub pad_position: Vec2,
}

/// Free-form description of a take. Not used by synthesis.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metadata {
    pub name: String,
    pub created_by: String,
    pub notes: String,
    /// Anything else; a BTreeMap so that files are written in one order.
    pub extra: BTreeMap<String, String>,
}

/// The loop region the user chose on the editor's timeline: frames of the
/// take (at its fps) from a contact onset of `foot` to a later onset of the
/// same foot, `strides` strides apart (as `cycle::Window`, which the
/// session does not depend on). Kept in the file so that saving, opening
/// and recovering a take keep the user's loop instead of suggesting one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopRegion {
    pub start_frame: usize,
    /// The frame where the next repeat begins (exclusive end of the loop).
    pub end_frame: usize,
    pub foot: Foot,
    pub strides: usize,
}

/// The take's own settings, which synthesis does not read but the editor
/// shows and exports with (file version 2): its loop region and whether it
/// is exported in place. The default is what `fingerwalk synth` writes:
/// the whole take with its root motion, and the loop the editor suggests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TakeSettings {
    /// The loop region chosen by the user; None: the editor suggests the
    /// best loop of each synthesis.
    pub loop_region: Option<LoopRegion>,
    /// Exported (and the loop previewed) in place: the horizontal root
    /// motion removed. False: with root motion.
    pub in_place: bool,
}

/// The plain, unvalidated contents of a session: build one, then turn it
/// into a [`Session`] with [`Session::from_parts`], which validates it.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionParts {
    pub fps: f32,
    pub duration_secs: f32,
    pub pad_to_ground_scale: f32,
    pub style: Option<String>,
    pub metadata: Metadata,
    pub contacts: Contacts,
    pub steering: Vec<SteeringKey>,
    pub touch_log: Option<Vec<TouchEvent>>,
    pub take: TakeSettings,
}

impl SessionParts {
    /// An empty take of `duration_secs` at the default fps, scale 1.
    pub fn empty(duration_secs: f32) -> Self {
        Self {
            fps: DEFAULT_FPS,
            duration_secs,
            pad_to_ground_scale: 1.0,
            style: None,
            metadata: Metadata::default(),
            contacts: Contacts::default(),
            steering: Vec::new(),
            touch_log: None,
            take: TakeSettings::default(),
        }
    }
}

/// Why a session is not valid: the field (a path such as
/// `contacts.left[3]`) and what is wrong with it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct Invalid {
    pub field: String,
    pub message: String,
}

impl Invalid {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// A finger-walking take: what synthesis turns into motion and what the
/// editor edits.
///
/// Fields are private so that a `Session` is always valid (see
/// [`Session::validate`]): it is made by [`Session::from_parts`] or
/// [`Session::load`], and changed through [`super::Editor`], whose commands
/// refuse anything that would break an invariant.
#[derive(Clone, Debug, PartialEq)]
pub struct Session {
    pub(crate) fps: f32,
    pub(crate) duration_secs: f32,
    pub(crate) pad_to_ground_scale: f32,
    pub(crate) style: Option<String>,
    pub(crate) metadata: Metadata,
    pub(crate) contacts: Contacts,
    pub(crate) steering: SteeringCurve,
    pub(crate) touch_log: Option<Vec<TouchEvent>>,
    pub(crate) take: TakeSettings,
}

impl Session {
    /// An empty take (no contacts, no steering keys) at `fps`.
    pub fn new(fps: f32, duration_secs: f32) -> Result<Self, Invalid> {
        Self::from_parts(SessionParts {
            fps,
            ..SessionParts::empty(duration_secs)
        })
    }

    /// Validates `parts` and makes a session of them.
    pub fn from_parts(parts: SessionParts) -> Result<Self, Invalid> {
        let session = Self {
            fps: parts.fps,
            duration_secs: parts.duration_secs,
            pad_to_ground_scale: parts.pad_to_ground_scale,
            style: parts.style,
            metadata: parts.metadata,
            contacts: parts.contacts,
            steering: SteeringCurve::from_keys_unchecked(parts.steering),
            touch_log: parts.touch_log,
            take: parts.take,
        };
        session.validate()?;
        Ok(session)
    }

    pub fn into_parts(self) -> SessionParts {
        SessionParts {
            fps: self.fps,
            duration_secs: self.duration_secs,
            pad_to_ground_scale: self.pad_to_ground_scale,
            style: self.style,
            metadata: self.metadata,
            contacts: self.contacts,
            steering: self.steering.into_keys(),
            touch_log: self.touch_log,
            take: self.take,
        }
    }

    pub fn fps(&self) -> f32 {
        self.fps
    }

    pub fn duration_secs(&self) -> f32 {
        self.duration_secs
    }

    /// Ground metres per pad metre (how far the character steps for a
    /// finger step).
    pub fn pad_to_ground_scale(&self) -> f32 {
        self.pad_to_ground_scale
    }

    pub fn style(&self) -> Option<&str> {
        self.style.as_deref()
    }

    pub fn metadata(&self) -> &Metadata {
        &self.metadata
    }

    /// Metadata has no invariants and is not part of the undo history.
    pub fn metadata_mut(&mut self) -> &mut Metadata {
        &mut self.metadata
    }

    pub fn contacts(&self, foot: Foot) -> &[Contact] {
        self.contacts.foot(foot)
    }

    pub fn all_contacts(&self) -> &Contacts {
        &self.contacts
    }

    /// The contact with `id` and its foot.
    pub fn contact(&self, id: ContactId) -> Option<(Foot, &Contact)> {
        Foot::BOTH.into_iter().find_map(|foot| {
            self.contacts(foot)
                .iter()
                .find(|c| c.id == id)
                .map(|c| (foot, c))
        })
    }

    /// An id no contact uses yet (one more than the largest), for
    /// [`super::Edit::AddContact`].
    pub fn next_contact_id(&self) -> ContactId {
        let max = Foot::BOTH
            .iter()
            .flat_map(|&f| self.contacts(f).iter().map(|c| c.id.0))
            .max();
        ContactId(max.map_or(1, |m| m.saturating_add(1)))
    }

    pub fn steering(&self) -> &SteeringCurve {
        &self.steering
    }

    /// Target facing (world yaw, radians, unwrapped) at `t`.
    pub fn facing_at(&self, t: f32) -> f32 {
        self.steering.facing_at(t)
    }

    pub fn touch_log(&self) -> Option<&[TouchEvent]> {
        self.touch_log.as_deref()
    }

    /// The take's loop region and root-motion choice (changed with
    /// [`super::Edit::SetTakeSettings`]).
    pub fn take_settings(&self) -> &TakeSettings {
        &self.take
    }

    /// Number of frames: frame `i` is at `i / fps`, the last one at (or just
    /// before) the duration, so a 10 s take at 30 fps has 301 frames (as a
    /// [`crate::Motion`] of that duration).
    pub fn frame_count(&self) -> usize {
        last_frame_at_or_before(self.duration_secs, self.fps).map_or(0, |i| i + 1)
    }

    pub fn time_of_frame(&self, frame: usize) -> f32 {
        time_of_frame(frame, self.fps)
    }

    /// The frame nearest to `t`, clamped to the take.
    pub fn frame_at(&self, t: f32) -> usize {
        let last = self.frame_count().saturating_sub(1);
        ((t * self.fps).round().max(0.0) as usize).min(last)
    }

    /// The contact of `foot` that contains `t`, if any.
    pub fn contact_at_time(&self, foot: Foot, t: f32) -> Option<&Contact> {
        let list = self.contacts(foot);
        let i = list.partition_point(|c| c.start_secs <= t);
        let c = list.get(i.checked_sub(1)?)?;
        (t <= c.end_secs).then_some(c)
    }

    /// The pad position of `foot` at `t` if the foot is in contact then.
    pub fn contact_at(&self, foot: Foot, t: f32) -> Option<Vec2> {
        self.contact_at_time(foot, t).map(|c| c.position_at(t))
    }

    /// True when `foot` is in contact at frame `frame` (time `frame / fps`).
    pub fn is_contact(&self, foot: Foot, frame: usize) -> bool {
        self.contact_at_time(foot, self.time_of_frame(frame))
            .is_some()
    }

    /// Checks every invariant; the first problem found is returned with the
    /// field it is in. Loading and [`Session::from_parts`] call this, and
    /// every edit keeps it true.
    pub fn validate(&self) -> Result<(), Invalid> {
        let in_range = |field: &str, v: f32, min: f32, max: f32| {
            if !v.is_finite() {
                Err(Invalid::new(field, format!("{v} is not a finite number")))
            } else if !(min < v && v <= max) {
                Err(Invalid::new(
                    field,
                    format!("{v} is outside the allowed range ({min}, {max}]"),
                ))
            } else {
                Ok(())
            }
        };
        in_range("fps", self.fps, 0.0, MAX_FPS)?;
        in_range("duration_secs", self.duration_secs, 0.0, MAX_DURATION_SECS)?;
        in_range(
            "pad_to_ground_scale",
            self.pad_to_ground_scale,
            0.0,
            MAX_PAD_TO_GROUND_SCALE,
        )?;
        if let Some(style) = &self.style {
            check_style(style).map_err(|e| Invalid::new("style", e.to_string()))?;
        }
        let mut ids = std::collections::BTreeSet::new();
        for foot in Foot::BOTH {
            let list = self.contacts(foot);
            for (i, c) in list.iter().enumerate() {
                let field = format!("contacts.{foot}[{i}]");
                check_contact(c, self.duration_secs)
                    .map_err(|e| Invalid::new(&field, e.to_string()))?;
                if !ids.insert(c.id) {
                    return Err(Invalid::new(
                        format!("{field}.id"),
                        format!("contact id {} is used twice", c.id.0),
                    ));
                }
                if let Some(prev) = i.checked_sub(1).map(|p| &list[p]) {
                    if c.start_secs < prev.start_secs {
                        return Err(Invalid::new(
                            field,
                            format!(
                                "starts at {} s, before the contact before it ({} s): \
                                 contacts of a foot are stored in time order",
                                c.start_secs, prev.start_secs
                            ),
                        ));
                    }
                    if c.start_secs <= prev.end_secs {
                        return Err(Invalid::new(
                            field,
                            EditRefused::Overlap {
                                foot,
                                id: c.id,
                                other: prev.id,
                            }
                            .to_string(),
                        ));
                    }
                }
            }
        }
        let keys = self.steering.keys();
        for (i, k) in keys.iter().enumerate() {
            let field = format!("steering[{i}]");
            check_key(k, self.duration_secs).map_err(|e| Invalid::new(&field, e.to_string()))?;
            if let Some(prev) = i.checked_sub(1).map(|p| &keys[p])
                && k.time_secs <= prev.time_secs
            {
                return Err(Invalid::new(
                    format!("{field}.time_secs"),
                    format!(
                        "{} s is not after the key before it ({} s): keys must have \
                         distinct times in increasing order",
                        k.time_secs, prev.time_secs
                    ),
                ));
            }
        }
        if let Some(r) = &self.take.loop_region {
            check_loop_region(r, self.frame_count())
                .map_err(|e| Invalid::new("take.loop_region", e.to_string()))?;
        }
        if let Some(log) = &self.touch_log {
            let mut prev_t = 0.0;
            for (i, e) in log.iter().enumerate() {
                let field = format!("touch_log[{i}]");
                check_time("time_secs", e.time_secs, self.duration_secs)
                    .map_err(|r| Invalid::new(&field, r.to_string()))?;
                if e.time_secs < prev_t {
                    return Err(Invalid::new(
                        format!("{field}.time_secs"),
                        format!(
                            "{} s is earlier than the event before it ({prev_t} s)",
                            e.time_secs
                        ),
                    ));
                }
                prev_t = e.time_secs;
                check_position("pad_position", e.pad_position)
                    .map_err(|r| Invalid::new(&field, r.to_string()))?;
            }
        }
        Ok(())
    }
}

/// A loop region must be at least one frame long, end on a frame of the
/// take (a take of `frames` frames) and span at least one stride.
pub(crate) fn check_loop_region(r: &LoopRegion, frames: usize) -> Result<(), EditRefused> {
    if r.start_frame >= r.end_frame || r.end_frame >= frames || r.strides == 0 {
        return Err(EditRefused::BadLoopRegion {
            start_frame: r.start_frame,
            end_frame: r.end_frame,
            strides: r.strides,
            frames,
        });
    }
    Ok(())
}

/// A time must be finite and inside the take `[0, duration_secs]`.
pub(crate) fn check_time(
    field: &'static str,
    t: f32,
    duration_secs: f32,
) -> Result<(), EditRefused> {
    if !t.is_finite() {
        return Err(EditRefused::NotFinite { field, value: t });
    }
    if !(0.0..=duration_secs).contains(&t) {
        return Err(EditRefused::OutOfRange {
            field,
            value: t,
            min: 0.0,
            max: duration_secs,
        });
    }
    Ok(())
}

pub(crate) fn check_position(field: &'static str, p: Vec2) -> Result<(), EditRefused> {
    for v in [p.x, p.y] {
        if !v.is_finite() {
            return Err(EditRefused::NotFinite { field, value: v });
        }
        if v.abs() > MAX_PAD_COORD_M {
            return Err(EditRefused::OutOfRange {
                field,
                value: v,
                min: -MAX_PAD_COORD_M,
                max: MAX_PAD_COORD_M,
            });
        }
    }
    Ok(())
}

/// Everything about one contact that does not depend on the other contacts.
pub(crate) fn check_contact(c: &Contact, duration_secs: f32) -> Result<(), EditRefused> {
    check_time("start_secs", c.start_secs, duration_secs)?;
    check_time("end_secs", c.end_secs, duration_secs)?;
    if c.start_secs >= c.end_secs {
        return Err(EditRefused::EmptyInterval {
            start_secs: c.start_secs,
            end_secs: c.end_secs,
        });
    }
    if c.samples.is_empty() {
        return Err(EditRefused::NoSamples { id: c.id });
    }
    let mut prev = c.start_secs;
    for (index, s) in c.samples.iter().enumerate() {
        if !s.time_secs.is_finite() {
            return Err(EditRefused::NotFinite {
                field: "samples.time_secs",
                value: s.time_secs,
            });
        }
        if !c.contains(s.time_secs) {
            return Err(EditRefused::SampleOutsideContact {
                id: c.id,
                index,
                time_secs: s.time_secs,
                start_secs: c.start_secs,
                end_secs: c.end_secs,
            });
        }
        if s.time_secs < prev {
            return Err(EditRefused::SamplesOutOfOrder { id: c.id, index });
        }
        prev = s.time_secs;
        check_position("samples.pad_position", s.pad_position)?;
    }
    Ok(())
}

/// The contact would not overlap (or touch) any other contact of the foot
/// (`candidate`'s own id is skipped, so a moved contact is checked against
/// the others only).
pub(crate) fn check_no_overlap(
    list: &[Contact],
    foot: Foot,
    candidate: &Contact,
) -> Result<(), EditRefused> {
    match list.iter().find(|o| {
        o.id != candidate.id
            && !(o.end_secs < candidate.start_secs || candidate.end_secs < o.start_secs)
    }) {
        Some(o) => Err(EditRefused::Overlap {
            foot,
            id: candidate.id,
            other: o.id,
        }),
        None => Ok(()),
    }
}

pub(crate) fn check_key(k: &SteeringKey, duration_secs: f32) -> Result<(), EditRefused> {
    check_time("time_secs", k.time_secs, duration_secs)?;
    if !k.yaw_rad.is_finite() {
        return Err(EditRefused::NotFinite {
            field: "yaw_rad",
            value: k.yaw_rad,
        });
    }
    if k.yaw_rad.abs() > MAX_YAW_RAD {
        return Err(EditRefused::OutOfRange {
            field: "yaw_rad",
            value: k.yaw_rad,
            min: -MAX_YAW_RAD,
            max: MAX_YAW_RAD,
        });
    }
    Ok(())
}

/// A style label is 1 to 64 characters of `a-z`, `0-9`, `-` or `_`, like
/// the labels in the dataset's file names ("normal", "not-confident").
pub fn check_style(style: &str) -> Result<(), EditRefused> {
    let ok = !style.is_empty()
        && style.len() <= MAX_STYLE_LEN
        && style
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-' || b == b'_');
    if ok {
        Ok(())
    } else {
        Err(EditRefused::BadStyle(style.to_owned()))
    }
}
