//! The editor's walk-cycle state: the loop region on the timeline (a
//! suggestion for every new synthesis, kept while it still fits the take),
//! the windows its ends snap to, and the preview that plays only the
//! region on repeat, in place or with root motion.

use std::sync::Arc;

use fingerwalk_core::cycle::{RootMode, Window};
use fingerwalk_exporters::render::Scene;

use super::character::LoadedCharacter;
use super::loop_region::{self, LoopPreview};
use super::synth_worker::TakeMotion;

/// The preview and what the viewport needs to draw it.
pub struct PreviewView {
    pub preview: LoopPreview,
    pub motion: Arc<fingerwalk_core::Motion>,
    pub scene: Arc<Scene>,
    pub content_id: u64,
}

#[derive(Default)]
pub struct LoopState {
    /// The region, when the take has a full stride.
    pub region: Option<Window>,
    /// Every loop window of the current take (where the region snaps).
    pub windows: Vec<Window>,
    /// The take the windows were found in (its content id).
    windows_of: Option<u64>,
    /// The user placed or dragged the region: a new synthesis keeps it
    /// when it still fits instead of suggesting another.
    chosen: bool,
    /// Play only the region, on repeat.
    pub playing: bool,
    pub root_mode: RootMode,
    /// Repeats played since the preview started (the root-motion preview
    /// walks on for a few before it starts over).
    pub repeat: usize,
    pub preview: Option<PreviewView>,
    /// Why the region cannot be previewed (shown instead).
    pub error: Option<String>,
    counter: u64,
}

impl LoopState {
    /// The region the playhead goes round, while the preview plays.
    pub fn playing_region(&self) -> Option<Window> {
        self.region.filter(|_| self.playing)
    }

    pub fn set_playing(&mut self, on: bool) {
        self.playing = on && self.region.is_some();
        self.repeat = 0;
    }

    /// The user's region (None removes it).
    pub fn set_region(&mut self, region: Option<Window>) {
        if region.is_none_or(|w| loop_region::still_fits(&self.windows, w)) {
            self.region = region;
            self.chosen = region.is_some();
            self.repeat = 0;
            if region.is_none() {
                self.playing = false;
            }
        }
    }

    /// Forget the user's choice: the next refresh suggests the best loop.
    pub fn suggest_again(&mut self) {
        self.chosen = false;
        self.windows_of = None;
    }

    /// A different take (recorded, opened, new): its own suggestion.
    pub fn new_take(&mut self) {
        self.region = None;
        self.chosen = false;
        self.windows_of = None;
        self.playing = false;
        self.preview = None;
        self.error = None;
    }

    /// Brings the windows, the region and the preview up to date with the
    /// synthesized take (None while there is none, or while recording);
    /// the preview is drawn on `character` when there is one.
    pub fn refresh(
        &mut self,
        take: Option<(u64, &TakeMotion)>,
        character: Option<&LoadedCharacter>,
    ) {
        let Some((content_id, take)) = take else {
            return;
        };
        if self.windows_of != Some(content_id) {
            self.windows_of = Some(content_id);
            self.windows = loop_region::windows(&take.cleaned, &take.contacts);
            let keep = self.chosen
                && self
                    .region
                    .is_some_and(|w| loop_region::still_fits(&self.windows, w));
            if !keep {
                self.region = loop_region::suggest(&take.cleaned, &take.contacts);
                self.chosen = false;
            }
            if self.region.is_none() {
                self.playing = false;
            }
            self.preview = None;
        }
        let Some(region) = self.playing_region() else {
            return;
        };
        let fresh = self
            .preview
            .as_ref()
            .is_some_and(|p| p.preview.region == region && p.preview.root_mode == self.root_mode);
        if fresh {
            return;
        }
        match LoopPreview::new(&take.cleaned, &take.contacts, region, self.root_mode) {
            Ok(preview) => {
                self.counter += 1;
                // On the character: the preview retargeted (the built-in
                // body if that fails).
                let on_character = character.and_then(|c| {
                    c.retarget(&preview.motion, &preview.contacts)
                        .ok()
                        .map(|m| {
                            let scene = Scene::on_character(&m, Some(&preview.contacts), &c.look);
                            (m, scene)
                        })
                });
                let (motion, scene) = on_character.unwrap_or_else(|| {
                    let scene = Scene::new(&preview.motion, Some(&preview.contacts));
                    (preview.motion.clone(), scene)
                });
                self.preview = Some(PreviewView {
                    motion: Arc::new(motion),
                    scene: Arc::new(scene),
                    content_id: 3_000_000 + self.counter,
                    preview,
                });
                self.error = None;
            }
            Err(e) => {
                self.preview = None;
                self.error = Some(e);
                self.playing = false;
            }
        }
    }
}
