//! The `.fwalk.json` session file: versioned, strict, deterministic.
//!
//! Reading happens in three passes so that each kind of mistake gets the
//! clearest message: the header (`format`, `version`) first, so a file of a
//! newer version is reported as that and not as a missing field; then the
//! typed fields (serde names the field and the line); then
//! [`Session::validate`] for everything a type cannot say (ranges, order,
//! overlaps), naming the field path.
//!
//! Version 2 added the take's own settings (`take`: its loop region, in
//! place or root motion); version 1 files are still read, with the
//! default settings.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::model::{Contacts, Metadata, Session, SessionParts, TakeSettings, TouchEvent};
use super::steering::SteeringKey;
use crate::{Error, Result};

/// The value of the top-level `"format"` field.
pub const FORMAT: &str = "fingerwalk-session";
/// The file version this build writes; it reads this one and every older
/// one ([`OLDEST_VERSION`] on).
pub const VERSION: u64 = 2;
/// The oldest file version this build reads.
pub const OLDEST_VERSION: u64 = 1;
/// The conventional file name ending.
pub const FILE_EXTENSION: &str = ".fwalk.json";

/// Version 2 of the file, field for field. Field order here is the order
/// in the file; every map is a BTreeMap, so output is byte-identical for
/// equal sessions.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileV2 {
    format: String,
    version: u64,
    fps: f32,
    duration_secs: f32,
    pad_to_ground_scale: f32,
    style: Option<String>,
    metadata: Metadata,
    /// The take's settings (new in version 2).
    take: TakeSettings,
    contacts: Contacts,
    steering: Vec<SteeringKey>,
    touch_log: Option<Vec<TouchEvent>>,
}

/// Version 1: version 2 without the take's settings.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileV1 {
    format: String,
    version: u64,
    fps: f32,
    duration_secs: f32,
    pad_to_ground_scale: f32,
    style: Option<String>,
    metadata: Metadata,
    contacts: Contacts,
    steering: Vec<SteeringKey>,
    touch_log: Option<Vec<TouchEvent>>,
}

/// Only the fields that say what the file is; everything else is ignored
/// in this first pass.
#[derive(Deserialize)]
struct Header {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
}

impl Session {
    /// Reads and validates a session file.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        // A binary file (a BVH export, an image) given as a session: say
        // what it is not, rather than the I/O layer's "invalid UTF-8".
        let text = String::from_utf8(bytes).map_err(|e| Error::SessionFormat {
            path: path.to_path_buf(),
            message: format!(
                "not a session file: not UTF-8 text (byte {} is invalid); sessions are .fwalk.json files",
                e.utf8_error().valid_up_to()
            ),
        })?;
        Self::from_json_str(&text, path)
    }

    /// Writes the session atomically (a crash never leaves half a file).
    pub fn save(&self, path: &Path) -> Result<()> {
        crate::atomic::write(path, self.to_json_string().as_bytes())
    }

    /// Parses a session from JSON text; `path` only names the source in
    /// error messages.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        let header: Header = serde_json::from_str(text).map_err(|e| parse_error(path, &e))?;
        let format_error = |message: String| Error::SessionFormat {
            path: path.to_path_buf(),
            message,
        };
        match header.format {
            None => {
                return Err(format_error(format!(
                    "not a fingerwalk session: no \"format\" field (expected \"{FORMAT}\")"
                )));
            }
            Some(serde_json::Value::String(f)) if f == FORMAT => {}
            Some(other) => {
                return Err(format_error(format!(
                    "not a fingerwalk session: \"format\" is {other}, expected \"{FORMAT}\""
                )));
            }
        }
        let version = match header.version {
            None => {
                return Err(format_error(format!(
                    "no \"version\" field (this build reads versions {OLDEST_VERSION} to {VERSION})"
                )));
            }
            Some(v) => match v.as_u64() {
                Some(n @ OLDEST_VERSION..=VERSION) => n,
                Some(found) => {
                    return Err(Error::SessionVersion {
                        path: path.to_path_buf(),
                        found,
                        supported: VERSION,
                    });
                }
                None => {
                    return Err(format_error(format!(
                        "\"version\" is {v}, expected a whole number (this build reads \
                         versions {OLDEST_VERSION} to {VERSION})"
                    )));
                }
            },
        };
        let file: FileV2 = if version == 1 {
            let v1: FileV1 = serde_json::from_str(text).map_err(|e| parse_error(path, &e))?;
            FileV2 {
                format: v1.format,
                version: v1.version,
                fps: v1.fps,
                duration_secs: v1.duration_secs,
                pad_to_ground_scale: v1.pad_to_ground_scale,
                style: v1.style,
                metadata: v1.metadata,
                take: TakeSettings::default(),
                contacts: v1.contacts,
                steering: v1.steering,
                touch_log: v1.touch_log,
            }
        } else {
            serde_json::from_str(text).map_err(|e| parse_error(path, &e))?
        };
        Session::from_parts(SessionParts {
            fps: file.fps,
            duration_secs: file.duration_secs,
            pad_to_ground_scale: file.pad_to_ground_scale,
            style: file.style,
            metadata: file.metadata,
            contacts: file.contacts,
            steering: file.steering,
            touch_log: file.touch_log,
            take: file.take,
        })
        .map_err(|e| Error::SessionInvalid {
            path: path.to_path_buf(),
            field: e.field,
            message: e.message,
        })
    }

    /// The file contents: pretty JSON with a trailing newline. Equal
    /// sessions give identical bytes.
    pub fn to_json_string(&self) -> String {
        let file = FileV2 {
            format: FORMAT.to_owned(),
            version: VERSION,
            fps: self.fps,
            duration_secs: self.duration_secs,
            pad_to_ground_scale: self.pad_to_ground_scale,
            style: self.style.clone(),
            metadata: self.metadata.clone(),
            take: self.take,
            contacts: self.contacts.clone(),
            steering: self.steering.keys().to_vec(),
            touch_log: self.touch_log.clone(),
        };
        // Plain structs with string keys and finite floats (a session is
        // always valid) cannot fail to serialize.
        let mut text = serde_json::to_string_pretty(&file)
            .expect("serializing plain session structs cannot fail");
        text.push('\n');
        text
    }
}

/// serde_json's message names the field; its Display appends " at line L
/// column C", which we split into our `path:line:` form.
fn parse_error(path: &Path, e: &serde_json::Error) -> Error {
    let full = e.to_string();
    let message = match full.rfind(" at line ") {
        Some(i) if e.line() > 0 => format!("{} (column {})", &full[..i], e.column()),
        _ => full,
    };
    Error::Parse {
        path: path.to_path_buf(),
        line: e.line(),
        message,
    }
}
