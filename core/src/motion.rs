use glam::{Quat, Vec3};

use crate::{Error, Result, Rigid, Skeleton};

/// A motion clip: a skeleton and, for every frame, every joint's local
/// translation and rotation. Frame `i` is at `t = i / fps`.
///
/// Local translations are kept per joint (not only for the root) because
/// mocap files such as the Bandai Namco takes carry position channels on
/// every joint and the moving "root" may be a child (`Hips` under
/// `joint_Root`); keeping them makes exports reproduce the file exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    name: String,
    fps: f32,
    skeleton: Skeleton,
    frames: usize,
    translations: Vec<Vec3>,
    rotations: Vec<Quat>,
}

impl Motion {
    /// `translations` and `rotations` are frame-major: `frames * joints` each.
    pub fn new(
        name: impl Into<String>,
        fps: f32,
        skeleton: Skeleton,
        translations: Vec<Vec3>,
        rotations: Vec<Quat>,
    ) -> Result<Self> {
        let joints = skeleton.len();
        if !(fps.is_finite() && fps > 0.0) {
            return Err(Error::Motion(format!("fps must be positive, got {fps}")));
        }
        if translations.len() != rotations.len() || !translations.len().is_multiple_of(joints) {
            return Err(Error::Motion(format!(
                "{} translations and {} rotations do not make whole frames of {joints} joints",
                translations.len(),
                rotations.len()
            )));
        }
        if let Some(i) = translations.iter().position(|t| !t.is_finite()) {
            return Err(Error::Motion(format!(
                "non-finite translation at frame {} joint {}",
                i / joints,
                i % joints
            )));
        }
        if let Some(i) = rotations.iter().position(|q| !q.is_finite()) {
            return Err(Error::Motion(format!(
                "non-finite rotation at frame {} joint {}",
                i / joints,
                i % joints
            )));
        }
        Ok(Self {
            name: name.into(),
            fps,
            frames: translations.len() / joints,
            skeleton,
            translations,
            rotations,
        })
    }

    /// The same clip (name, frame rate, skeleton) with other tracks, as a
    /// clean-up step makes them: `translations` and `rotations` frame-major,
    /// checked as in [`Motion::new`].
    pub fn with_tracks(&self, translations: Vec<Vec3>, rotations: Vec<Quat>) -> Result<Self> {
        Self::new(
            self.name.clone(),
            self.fps,
            self.skeleton.clone(),
            translations,
            rotations,
        )
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn set_name(&mut self, name: impl Into<String>) {
        self.name = name.into();
    }

    pub fn fps(&self) -> f32 {
        self.fps
    }

    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    pub fn frame_count(&self) -> usize {
        self.frames
    }

    pub fn duration_secs(&self) -> f32 {
        self.frames.saturating_sub(1) as f32 / self.fps
    }

    /// Time of frame `i` in seconds.
    pub fn time_of(&self, frame: usize) -> f32 {
        frame as f32 / self.fps
    }

    pub fn translations(&self, frame: usize) -> &[Vec3] {
        let j = self.skeleton.len();
        &self.translations[frame * j..(frame + 1) * j]
    }

    pub fn rotations(&self, frame: usize) -> &[Quat] {
        let j = self.skeleton.len();
        &self.rotations[frame * j..(frame + 1) * j]
    }

    /// True when the joint's local translation is the same at every frame.
    pub fn translation_is_constant(&self, joint: usize) -> bool {
        let j = self.skeleton.len();
        let first = self.translations[joint];
        (0..self.frames).all(|f| self.translations[f * j + joint] == first)
    }

    /// World transform of every joint at one frame.
    pub fn world_transforms(&self, frame: usize, out: &mut Vec<Rigid>) {
        self.skeleton
            .world_from_local(self.translations(frame), self.rotations(frame), out);
    }

    /// World positions of every joint at every frame, frame-major.
    pub fn world_positions(&self) -> Vec<Vec3> {
        let mut out = Vec::with_capacity(self.frames * self.skeleton.len());
        let mut world = Vec::new();
        for f in 0..self.frames {
            self.world_transforms(f, &mut world);
            out.extend(world.iter().map(|w| w.translation));
        }
        out
    }
}
