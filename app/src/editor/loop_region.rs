//! The loop region: the part of the take that becomes the walk cycle. It
//! always is one of the take's loop windows (a foot's contact onset to a
//! later onset of the same foot, see `core::cycle`), so dragging its ends
//! snaps to contact onsets and whatever the user picks can be closed into
//! a seamless loop. Kept pure (no egui): the timeline's drag and the
//! suggestion are unit-tested here.

use fingerwalk_core::Motion;
use fingerwalk_core::cycle::{self, CycleOptions, RootMode, Selection, Window};

/// The most strides a region may span (the export dialog's limit too).
pub const MAX_STRIDES: usize = 8;

/// Every loop window of 1 to [`MAX_STRIDES`] strides in a take, by start
/// frame: the places a region's ends can snap to. Empty when the take has
/// no full stride (a standing take, a take still being synthesized).
pub fn windows(motion: &Motion, contacts: &[Vec<bool>; 2]) -> Vec<Window> {
    let mut out: Vec<Window> = (1..=MAX_STRIDES)
        .map_while(|strides| cycle::find_candidates(motion, contacts, strides).ok())
        .flatten()
        .map(|c| c.window)
        .collect();
    out.sort_by_key(|w| (w.start_frame, w.end_frame));
    out
}

/// The region suggested for a new take: the loop `make_cycle` chooses (the
/// best seam of one stride), or None when the take has no full stride.
pub fn suggest(motion: &Motion, contacts: &[Vec<bool>; 2]) -> Option<Window> {
    cycle::make_cycle(motion, contacts, &CycleOptions::default())
        .ok()
        .map(|c| c.window)
}

/// Which part of the region a drag holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RegionGrip {
    Start,
    End,
    /// The middle: the whole region moves, keeping its strides.
    Whole,
}

/// The window a drag of `grip` to `frame` (fractional, unsnapped) asks for,
/// starting from `region`: the start moves among the windows that end where
/// the region ends, the end among those that start where it starts, and the
/// whole region among the windows of the same foot and strides; each to the
/// one nearest `frame`. None when no window fits (the region stays).
pub fn drag_to(windows: &[Window], region: Window, grip: RegionGrip, frame: f32) -> Option<Window> {
    let nearest = |key: fn(&Window) -> usize, keep: &dyn Fn(&Window) -> bool| {
        windows
            .iter()
            .filter(|w| keep(w))
            .min_by(|a, b| {
                let da = (key(a) as f32 - frame).abs();
                let db = (key(b) as f32 - frame).abs();
                da.total_cmp(&db)
            })
            .copied()
    };
    match grip {
        RegionGrip::Start => nearest(|w| w.start_frame, &|w| w.end_frame == region.end_frame),
        RegionGrip::End => nearest(|w| w.end_frame, &|w| w.start_frame == region.start_frame),
        RegionGrip::Whole => nearest(|w| w.start_frame, &|w| {
            w.foot == region.foot && w.strides == region.strides
        }),
    }
}

/// The region still fits the take: it is one of its windows (after an edit
/// or a new synthesis it may not be).
pub fn still_fits(windows: &[Window], region: Window) -> bool {
    windows.contains(&region)
}

/// The core's selection of exactly this region.
pub fn selection(region: Window) -> Selection {
    Selection::Window {
        start_frame: region.start_frame,
        end_frame: region.end_frame,
    }
}

/// The loop as the preview plays it: the region closed into a cycle and,
/// with root motion, played [`PREVIEW_REPEATS`] times so that the travel
/// shows.
pub struct LoopPreview {
    pub region: Window,
    pub root_mode: RootMode,
    pub cycle: cycle::Cycle,
    /// `repeats * N + 1` frames.
    pub motion: Motion,
    pub contacts: [Vec<bool>; 2],
    pub repeats: usize,
}

/// Repeats a root-motion preview walks before it starts over.
pub const PREVIEW_REPEATS: usize = 4;

impl LoopPreview {
    pub fn new(
        motion: &Motion,
        contacts: &[Vec<bool>; 2],
        region: Window,
        root_mode: RootMode,
    ) -> Result<Self, String> {
        let options = CycleOptions {
            strides: region.strides,
            selection: selection(region),
            root_mode,
        };
        let cycle = cycle::make_cycle(motion, contacts, &options).map_err(|e| e.to_string())?;
        let repeats = match root_mode {
            RootMode::InPlace => 1,
            RootMode::RootMotion => PREVIEW_REPEATS,
        };
        let (motion, contacts) = cycle.repeated(repeats).map_err(|e| e.to_string())?;
        Ok(Self {
            region,
            root_mode,
            cycle,
            motion,
            contacts,
            repeats,
        })
    }

    /// The preview's frame for the playhead at `time_secs` of the take
    /// (inside the region) in repeat `repeat` (counted by the playback).
    pub fn frame(&self, time_secs: f32, repeat: usize) -> usize {
        let n = self.cycle.frames().max(1);
        let fps = self.cycle.fps();
        let into = (time_secs * fps - self.region.start_frame as f32).round();
        let f = (into.max(0.0) as usize) % n;
        f + n * (repeat % self.repeats)
    }

    /// Whether `frame` of the preview is a seam: the first frame of a
    /// repeat, where the loop wraps.
    pub fn is_seam(&self, frame: usize) -> bool {
        frame.is_multiple_of(self.cycle.frames().max(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fingerwalk_core::session::Foot;

    fn w(foot: Foot, start_frame: usize, end_frame: usize, strides: usize) -> Window {
        Window {
            start_frame,
            end_frame,
            foot,
            strides,
        }
    }

    /// Left onsets at 10, 40, 70, 100; right at 25, 55, 85.
    fn take_windows() -> Vec<Window> {
        let mut v = Vec::new();
        let left = [10, 40, 70, 100];
        let right = [25, 55, 85];
        for (foot, on) in [(Foot::Left, &left[..]), (Foot::Right, &right[..])] {
            for i in 0..on.len() {
                for j in i + 1..on.len() {
                    v.push(w(foot, on[i], on[j], j - i));
                }
            }
        }
        v.sort_by_key(|w| (w.start_frame, w.end_frame));
        v
    }

    #[test]
    fn the_end_snaps_to_a_later_onset_of_the_same_foot() {
        let ws = take_windows();
        let r = w(Foot::Left, 10, 40, 1);
        assert_eq!(
            drag_to(&ws, r, RegionGrip::End, 66.0),
            Some(w(Foot::Left, 10, 70, 2))
        );
        // Dragged before its start: the shortest loop from there.
        assert_eq!(
            drag_to(&ws, r, RegionGrip::End, 0.0),
            Some(w(Foot::Left, 10, 40, 1))
        );
    }

    #[test]
    fn the_start_snaps_among_windows_that_end_where_the_region_ends() {
        let ws = take_windows();
        let r = w(Foot::Left, 40, 100, 2);
        assert_eq!(
            drag_to(&ws, r, RegionGrip::Start, 14.0),
            Some(w(Foot::Left, 10, 100, 3))
        );
        assert_eq!(
            drag_to(&ws, r, RegionGrip::Start, 99.0),
            Some(w(Foot::Left, 70, 100, 1))
        );
    }

    #[test]
    fn the_whole_region_moves_keeping_foot_and_strides() {
        let ws = take_windows();
        let r = w(Foot::Right, 25, 55, 1);
        assert_eq!(
            drag_to(&ws, r, RegionGrip::Whole, 50.0),
            Some(w(Foot::Right, 55, 85, 1))
        );
        assert_eq!(drag_to(&[], r, RegionGrip::Whole, 50.0), None);
    }

    #[test]
    fn a_region_that_is_no_window_no_longer_fits() {
        let ws = take_windows();
        assert!(still_fits(&ws, w(Foot::Left, 10, 70, 2)));
        assert!(!still_fits(&ws, w(Foot::Left, 11, 70, 2)));
    }
}
