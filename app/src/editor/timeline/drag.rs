//! The timeline's drag-to-edit rules, pure (no widgets): where a press grabs
//! a contact bar, and which edit a drag by some seconds (and, for a
//! steering key, some yaw) asks for. The timeline turns pointer motion
//! into seconds and pushes what these return.

use fingerwalk_core::session::{Contact, ContactEdge, ContactId, Edit, SteeringKey};

use super::super::loop_region::RegionGrip;
use super::super::timeline_map::snap_to_frame;

/// Pointer distance (points) from a bar's end that grabs the end.
pub const EDGE_GRAB_PT: f32 = 6.0;

/// What a drag on the timeline holds, with the values at the press.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DragKind {
    Move {
        id: ContactId,
        orig_start: f32,
    },
    Resize {
        id: ContactId,
        edge: ContactEdge,
        orig: f32,
    },
    Key {
        index: usize,
        orig_time: f32,
        orig_yaw: f32,
    },
    /// A trim handle (`end`: the take's end, else its start), with the
    /// kept range at the press.
    Trim {
        end: bool,
        orig: (f32, f32),
    },
    /// The walk-cycle loop region: a grip and the frame it stood on.
    Loop {
        grip: RegionGrip,
        orig_frame: usize,
    },
}

/// A drag under way: what it holds and where the pointer was pressed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drag {
    pub kind: DragKind,
    pub press: egui::Pos2,
}

/// Whether a bar drawn from `min_x` to `max_x` is wide enough to have
/// grabbable ends.
fn has_ends(min_x: f32, max_x: f32) -> bool {
    max_x - min_x > 2.5 * EDGE_GRAB_PT
}

/// Whether the pointer at `x` is over one of the bar's ends (the cursor
/// shows a resize arrow there).
pub fn near_edge(min_x: f32, max_x: f32, x: f32) -> bool {
    has_ends(min_x, max_x)
        && ((x - min_x).abs() <= EDGE_GRAB_PT || (x - max_x).abs() <= EDGE_GRAB_PT)
}

/// The drag a press at `press_x` on `contact`'s bar (drawn from `min_x` to
/// `max_x`) starts: resizing the end it is near, else moving the contact.
pub fn grab_contact(contact: &Contact, min_x: f32, max_x: f32, press_x: f32) -> DragKind {
    if has_ends(min_x, max_x) && (press_x - min_x).abs() <= EDGE_GRAB_PT {
        DragKind::Resize {
            id: contact.id,
            edge: ContactEdge::Start,
            orig: contact.start_secs,
        }
    } else if has_ends(min_x, max_x) && (press_x - max_x).abs() <= EDGE_GRAB_PT {
        DragKind::Resize {
            id: contact.id,
            edge: ContactEdge::End,
            orig: contact.end_secs,
        }
    } else {
        DragKind::Move {
            id: contact.id,
            orig_start: contact.start_secs,
        }
    }
}

/// The edit that brings `contact` (as it is now) to where a drag of `kind`
/// by `dt_secs` since the press wants it: snapped to frames, inside the
/// take. None when it is there already or the drag holds another contact.
pub fn contact_edit(
    kind: DragKind,
    contact: &Contact,
    dt_secs: f32,
    fps: f32,
    duration_secs: f32,
) -> Option<Edit> {
    match kind {
        DragKind::Move { id, orig_start } if id == contact.id => {
            let len = contact.duration_secs();
            let want =
                snap_to_frame(orig_start + dt_secs, fps).clamp(0.0, (duration_secs - len).max(0.0));
            let delta = want - contact.start_secs;
            (delta.abs() > 1e-6).then_some(Edit::MoveContact {
                id,
                delta_secs: delta,
            })
        }
        DragKind::Resize { id, edge, orig } if id == contact.id => {
            let want = snap_to_frame(orig + dt_secs, fps).clamp(0.0, duration_secs);
            let current = match edge {
                ContactEdge::Start => contact.start_secs,
                ContactEdge::End => contact.end_secs,
            };
            ((want - current).abs() > 1e-6).then_some(Edit::ResizeContact {
                id,
                edge,
                time_secs: want,
            })
        }
        _ => None,
    }
}

/// The edit that moves steering key `index` to where a drag of `kind` by
/// `dt_secs` and `dyaw_rad` since the press wants it: snapped to frames,
/// never past its neighbours (so indices stay stable during the drag).
pub fn key_edit(
    kind: DragKind,
    keys: &[SteeringKey],
    index: usize,
    dt_secs: f32,
    dyaw_rad: f32,
    fps: f32,
    duration_secs: f32,
) -> Option<Edit> {
    let DragKind::Key {
        index: held,
        orig_time,
        orig_yaw,
    } = kind
    else {
        return None;
    };
    let key = keys.get(index).filter(|_| held == index)?;
    let lo = if index == 0 {
        0.0
    } else {
        keys[index - 1].time_secs + 1e-3
    };
    let hi = keys
        .get(index + 1)
        .map_or(duration_secs, |k| k.time_secs - 1e-3);
    let t = snap_to_frame(orig_time + dt_secs, fps).clamp(lo, hi.max(lo));
    let yaw = orig_yaw + dyaw_rad;
    ((t - key.time_secs).abs() > 1e-6 || (yaw - key.yaw_rad).abs() > 1e-6).then_some(
        Edit::MoveSteeringKey {
            index,
            time_secs: t,
            yaw_rad: yaw,
        },
    )
}

/// The range a drag of a trim handle by `dt_secs` keeps: the dragged end
/// moves, snapped to frames, inside the take, and at least two frames from
/// the other end.
pub fn trim_range(
    end: bool,
    orig: (f32, f32),
    dt_secs: f32,
    fps: f32,
    duration_secs: f32,
) -> (f32, f32) {
    let (a, b) = orig;
    let min = 2.0 / fps;
    if end {
        let want = snap_to_frame(b + dt_secs, fps);
        (a, want.clamp((a + min).min(duration_secs), duration_secs))
    } else {
        let want = snap_to_frame(a + dt_secs, fps);
        (want.clamp(0.0, (b - min).max(0.0)), b)
    }
}

#[cfg(test)]
mod tests {
    use fingerwalk_core::session::Interpolation;
    use glam::Vec2;

    use super::*;

    fn contact() -> Contact {
        Contact::stationary(ContactId(7), 1.0, 1.5, Vec2::ZERO)
    }

    #[test]
    fn a_press_near_an_end_resizes_elsewhere_moves() {
        let c = contact();
        let at = |x| grab_contact(&c, 100.0, 140.0, x);
        assert!(matches!(
            at(103.0),
            DragKind::Resize {
                edge: ContactEdge::Start,
                ..
            }
        ));
        assert!(matches!(
            at(138.0),
            DragKind::Resize {
                edge: ContactEdge::End,
                orig,
                ..
            } if orig == 1.5
        ));
        assert!(matches!(at(120.0), DragKind::Move { orig_start, .. } if orig_start == 1.0));
        // A bar too narrow for ends only moves.
        assert!(matches!(
            grab_contact(&c, 100.0, 110.0, 100.0),
            DragKind::Move { .. }
        ));
        assert!(near_edge(100.0, 140.0, 145.0));
        assert!(!near_edge(100.0, 140.0, 120.0));
    }

    #[test]
    fn a_move_snaps_to_frames_and_stays_in_the_take() {
        let c = contact();
        let kind = grab_contact(&c, 100.0, 140.0, 120.0);
        // 0.26 s at 10 fps snaps to 0.3 s.
        match contact_edit(kind, &c, 0.26, 10.0, 4.0) {
            Some(Edit::MoveContact { delta_secs, .. }) => assert!((delta_secs - 0.3).abs() < 1e-5),
            other => panic!("{other:?}"),
        }
        // Past the end: the contact ends at the take's end.
        match contact_edit(kind, &c, 10.0, 10.0, 4.0) {
            Some(Edit::MoveContact { delta_secs, .. }) => assert!((delta_secs - 2.5).abs() < 1e-5),
            other => panic!("{other:?}"),
        }
        assert_eq!(contact_edit(kind, &c, 0.01, 10.0, 4.0), None, "no move");
        let other = Contact::stationary(ContactId(8), 1.0, 1.5, Vec2::ZERO);
        assert_eq!(contact_edit(kind, &other, 0.5, 10.0, 4.0), None);
    }

    #[test]
    fn a_resize_moves_one_end_to_a_frame() {
        let c = contact();
        let kind = grab_contact(&c, 100.0, 140.0, 139.0);
        assert_eq!(
            contact_edit(kind, &c, 0.52, 10.0, 4.0),
            Some(Edit::ResizeContact {
                id: c.id,
                edge: ContactEdge::End,
                time_secs: 2.0
            })
        );
        let start = grab_contact(&c, 100.0, 140.0, 101.0);
        match contact_edit(start, &c, -5.0, 10.0, 4.0) {
            Some(Edit::ResizeContact { time_secs, .. }) => assert_eq!(time_secs, 0.0),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_trim_handle_snaps_and_keeps_two_frames() {
        assert_eq!(trim_range(true, (0.0, 4.0), -1.04, 10.0, 4.0), (0.0, 3.0));
        assert_eq!(trim_range(true, (0.0, 4.0), 3.0, 10.0, 4.0), (0.0, 4.0));
        assert_eq!(trim_range(false, (0.0, 4.0), 1.26, 10.0, 4.0), (1.3, 4.0));
        let (a, b) = trim_range(false, (0.0, 1.0), 5.0, 10.0, 4.0);
        assert!((b - a - 0.2).abs() < 1e-5, "{a}..{b}");
        assert_eq!(trim_range(false, (1.0, 4.0), -3.0, 10.0, 4.0), (0.0, 4.0));
    }

    #[test]
    fn a_key_never_passes_its_neighbours() {
        let keys = [
            SteeringKey::new(0.0, 0.0, Interpolation::Smooth),
            SteeringKey::new(1.0, 0.5, Interpolation::Smooth),
            SteeringKey::new(2.0, 0.0, Interpolation::Smooth),
        ];
        let kind = DragKind::Key {
            index: 1,
            orig_time: 1.0,
            orig_yaw: 0.5,
        };
        match key_edit(kind, &keys, 1, 5.0, 0.25, 10.0, 3.0) {
            Some(Edit::MoveSteeringKey {
                index,
                time_secs,
                yaw_rad,
            }) => {
                assert_eq!(index, 1);
                assert!(time_secs < 2.0 && time_secs > 1.9, "{time_secs}");
                assert!((yaw_rad - 0.75).abs() < 1e-6);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(key_edit(kind, &keys, 1, 0.0, 0.0, 10.0, 3.0), None);
        assert_eq!(key_edit(kind, &keys, 2, 0.5, 0.0, 10.0, 3.0), None);
    }
}
