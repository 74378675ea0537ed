//! The pad as the server sees it: which pointers are down (so that a lost
//! phone can lift every one of them) and which feet they make (sent back
//! to the page).
//!
//! Which finger is which foot is the [`Recorder`]'s decision, so a shadow
//! recorder is fed the same events and asked; it is started afresh
//! whenever no pointer is down (a role only depends on the fingers down),
//! so it never grows however long the server runs.

use std::collections::BTreeMap;

use fingerwalk_core::session::Foot;
use fingerwalk_core::session::recorder::{PadEvent, PointerPhase, Recorder, RecorderConfig};
use glam::Vec2;

/// Which feet and whether the steering finger are down.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Feet {
    pub left: bool,
    pub right: bool,
    pub steer: bool,
}

#[derive(Clone, Copy, Debug)]
struct Down {
    position: Vec2,
    in_strip: bool,
}

/// Pointers down and the shadow recorder.
#[derive(Debug, Default)]
pub struct PadState {
    down: BTreeMap<u64, Down>,
    shadow: Option<Recorder>,
}

impl PadState {
    /// Whether `pointer` is down.
    pub fn is_down(&self, pointer: u64) -> bool {
        self.down.contains_key(&pointer)
    }

    /// Takes an event that is about to be handed out.
    pub fn apply(&mut self, event: &PadEvent) {
        match event.phase {
            PointerPhase::Down { .. } => {
                self.down.insert(
                    event.pointer,
                    Down {
                        position: event.position,
                        in_strip: event.in_strip(),
                    },
                );
            }
            PointerPhase::Move => {
                if let Some(d) = self.down.get_mut(&event.pointer) {
                    d.position = event.position;
                }
            }
            PointerPhase::Up | PointerPhase::Cancel => {
                self.down.remove(&event.pointer);
            }
        }
        let shadow = self.shadow.get_or_insert_with(|| {
            Recorder::new(RecorderConfig {
                fps: 60.0,
                pad_to_ground_scale: 1.0,
                style: None,
                start_yaw_rad: 0.0,
                name: String::new(),
                origin_secs: event.time_secs,
                follow_fingers: false,
            })
        });
        shadow.handle(event);
        if self.down.is_empty() {
            self.shadow = None;
        }
    }

    /// Cancel events for every pointer down, at `time_secs` (where each
    /// last was). Apply them to empty the pad.
    pub fn cancel_all(&self, time_secs: f64) -> Vec<PadEvent> {
        self.down
            .iter()
            .map(|(&pointer, d)| PadEvent {
                pointer,
                phase: PointerPhase::Cancel,
                position: d.position,
                time_secs,
            })
            .collect()
    }

    pub fn feet(&self) -> Feet {
        let (left, right) = self.shadow.as_ref().map_or((false, false), |r| {
            (
                r.open_since(Foot::Left).is_some(),
                r.open_since(Foot::Right).is_some(),
            )
        });
        Feet {
            left,
            right,
            steer: self.down.values().any(|d| d.in_strip),
        }
    }

    #[cfg(test)]
    pub fn pointers_down(&self) -> usize {
        self.down.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(pointer: u64, phase: PointerPhase, x: f32, y: f32, t: f64) -> PadEvent {
        PadEvent {
            pointer,
            phase,
            position: Vec2::new(x, y),
            time_secs: t,
        }
    }

    #[test]
    fn feet_follow_the_recorder_and_cancel_lifts_all() {
        let mut s = PadState::default();
        let down = PointerPhase::Down { foot: None };
        s.apply(&ev(1, down, -0.2, 0.0, 0.0));
        assert_eq!(
            s.feet(),
            Feet {
                left: true,
                right: false,
                steer: false
            }
        );
        s.apply(&ev(2, down, -0.3, 0.1, 0.1)); // left is taken: right foot
        s.apply(&ev(3, down, 0.0, -0.55, 0.1));
        assert_eq!(
            s.feet(),
            Feet {
                left: true,
                right: true,
                steer: true
            }
        );
        let cancels = s.cancel_all(0.2);
        assert_eq!(cancels.len(), 3);
        for c in &cancels {
            s.apply(c);
        }
        assert_eq!(s.feet(), Feet::default());
        assert_eq!(s.pointers_down(), 0);
        assert!(s.shadow.is_none());
    }
}
