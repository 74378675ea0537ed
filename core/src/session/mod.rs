//! The session (a take): per-foot contact intervals with the pad positions
//! of the planted fingers, the steering curve, style and pad scale, the raw
//! touch log and metadata; its `.fwalk.json` file format; the edit
//! commands with undo that the editor drives; and the [`recorder`] that
//! turns pad input into a take.
//!
//! A [`Session`] is always valid: it is built by [`Session::from_parts`] or
//! [`Session::load`] (both run [`Session::validate`]) and changed only
//! through [`Editor::apply`], which refuses edits that would break an
//! invariant. Synthesis can therefore read it without re-checking.
//!
//! Times are seconds (f32); frame `i` is at `i / fps`. Pad positions are in
//! the character frame's ground plane (x right, y forward, metres on the
//! ground), see [`PadSample`].

mod edit;
mod json;
mod model;
pub mod pauses;
pub mod recorder;
mod steering;
pub mod trim;

pub use edit::{ContactEdge, Edit, EditRefused, Editor, FootPositionChange};
pub use json::{FILE_EXTENSION, FORMAT, VERSION};
pub use model::{
    Contact, ContactId, Contacts, DEFAULT_FPS, Foot, Invalid, KNOWN_STYLES, LoopRegion,
    MAX_DURATION_SECS, MAX_FPS, MAX_PAD_COORD_M, MAX_PAD_TO_GROUND_SCALE, MAX_STYLE_LEN,
    MAX_YAW_RAD, Metadata, PadSample, Session, SessionParts, TakeSettings, TouchEvent, TouchPhase,
    check_style, time_of_frame,
};
pub use steering::{Interpolation, SteeringCurve, SteeringKey, facing_at_keys, thin_keys};
