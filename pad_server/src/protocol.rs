//! The messages between the page and the server: JSON text frames, one
//! object each with a `type`.
//!
//! | from   | type     | fields                                                      |
//! | ------ | -------- | ----------------------------------------------------------- |
//! | phone  | `touch`  | `phase` (start, move, end, cancel), `t` (ms, the phone's `performance.now()` clock), `touches`: `[{id, x, y}]` normalised pad positions |
//! | phone  | `pong`   | `id` (the ping's), `t` (ms, phone clock)                    |
//! | phone  | `hidden` | the page was hidden: every finger is lifted                  |
//! | phone  | `stop`   | end the take (the page asked the user to confirm)            |
//! | server | `ping`   | `id`                                                        |
//! | server | `feet`   | `left`, `right`, `steer`: which are down                     |
//! | server | `take`   | `recording` (bool), `secs`: the take's length so far, `null` until its first touch (sent on a change and every second) |
//! | server | `replaced` | another phone took the pad over (the page stops reconnecting) |
//! | server | `ended`  | `reason`: the server is stopping; the session is over (the page stops reconnecting and asks for the new code) |

use serde::{Deserialize, Serialize};

/// Most touches in one message (fingers of two hands and then some).
pub const MAX_TOUCHES: usize = 20;
/// Normalised positions beyond this are not on any pad: the message is
/// malformed.
pub const MAX_ABS_POSITION: f32 = 10.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TouchPhase {
    Start,
    Move,
    End,
    Cancel,
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
pub struct TouchPoint {
    /// The browser's `Touch.identifier`.
    pub id: u32,
    pub x: f32,
    pub y: f32,
}

/// What the page sends.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum PhoneMessage {
    Touch {
        phase: TouchPhase,
        /// Milliseconds on the phone's clock.
        t: f64,
        touches: Vec<TouchPoint>,
    },
    Pong {
        id: u64,
        t: f64,
    },
    Hidden,
    Stop,
}

/// What the server sends.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ServerMessage {
    Ping {
        id: u64,
    },
    Feet {
        left: bool,
        right: bool,
        steer: bool,
    },
    Take {
        recording: bool,
        secs: Option<f64>,
    },
    Replaced,
    Ended {
        reason: String,
    },
}

/// What the page shows about the take ([`crate::PadServer::set_take`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum TakeStatus {
    /// Not recording (the editor between takes).
    #[default]
    Idle,
    /// Recording; the take starts at the first touch.
    Armed,
    /// Recording, this many seconds long so far.
    Recording { secs: f64 },
}

/// Why a text frame was not used (logged, then ignored).
#[derive(Debug, thiserror::Error)]
pub enum Malformed {
    /// Not JSON, or not one of the messages.
    #[error("not a pad message: {0}")]
    Json(#[from] serde_json::Error),
    /// A timestamp that is not a finite number.
    #[error("timestamp {0} is not a finite number")]
    Time(f64),
    /// No touches, or more than a hand's worth.
    #[error("{0} touches in one message (1 to {MAX_TOUCHES})")]
    TouchCount(usize),
    /// A position that is not on any pad.
    #[error("touch {id} at ({x}, {y}) is not on the pad")]
    Position { id: u32, x: f32, y: f32 },
}

/// Parses and checks one text frame.
pub fn parse(text: &str) -> Result<PhoneMessage, Malformed> {
    let msg: PhoneMessage = serde_json::from_str(text)?;
    match &msg {
        PhoneMessage::Touch { t, touches, .. } => {
            if !t.is_finite() {
                return Err(Malformed::Time(*t));
            }
            if touches.is_empty() || touches.len() > MAX_TOUCHES {
                return Err(Malformed::TouchCount(touches.len()));
            }
            for p in touches {
                let on_pad = |v: f32| v.is_finite() && v.abs() <= MAX_ABS_POSITION;
                if !(on_pad(p.x) && on_pad(p.y)) {
                    return Err(Malformed::Position {
                        id: p.id,
                        x: p.x,
                        y: p.y,
                    });
                }
            }
        }
        PhoneMessage::Pong { t, .. } if !t.is_finite() => return Err(Malformed::Time(*t)),
        PhoneMessage::Pong { .. } | PhoneMessage::Hidden | PhoneMessage::Stop => {}
    }
    Ok(msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touch_messages_parse_and_bad_ones_do_not() {
        let m = parse(
            r#"{"type":"touch","phase":"start","t":12.5,"touches":[{"id":3,"x":0.1,"y":-0.2}]}"#,
        )
        .expect("valid");
        assert_eq!(
            m,
            PhoneMessage::Touch {
                phase: TouchPhase::Start,
                t: 12.5,
                touches: vec![TouchPoint {
                    id: 3,
                    x: 0.1,
                    y: -0.2
                }],
            }
        );
        assert_eq!(
            parse(r#"{"type":"hidden"}"#).expect("valid"),
            PhoneMessage::Hidden
        );
        assert_eq!(
            parse(r#"{"type":"stop"}"#).expect("valid"),
            PhoneMessage::Stop
        );
        for bad in [
            "",
            "not json",
            "{}",
            r#"{"type":"touch","phase":"start","t":1,"touches":[]}"#,
            r#"{"type":"touch","phase":"jump","t":1,"touches":[{"id":1,"x":0,"y":0}]}"#,
            r#"{"type":"touch","phase":"move","t":1,"touches":[{"id":1,"x":1e9,"y":0}]}"#,
            r#"{"type":"touch","phase":"move","t":1,"touches":[{"id":-1,"x":0,"y":0}]}"#,
            r#"{"type":"pong","id":1}"#,
        ] {
            assert!(parse(bad).is_err(), "{bad}");
        }
    }
}

#[cfg(test)]
mod wire {
    use super::ServerMessage;

    #[test]
    fn server_messages_on_the_wire() {
        let j = |m: &ServerMessage| serde_json::to_string(m).expect("json");
        assert_eq!(
            j(&ServerMessage::Take {
                recording: true,
                secs: None
            }),
            r#"{"type":"take","recording":true,"secs":null}"#
        );
        assert_eq!(
            j(&ServerMessage::Ended {
                reason: "stopped".into()
            }),
            r#"{"type":"ended","reason":"stopped"}"#
        );
    }
}
