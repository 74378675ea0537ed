//! Rendered frames of a take: the character (the same body mesh as the glTF
//! export, skinned and shaded), the ground grid, footprints coloured per
//! foot (left green, right red) and optionally the root path, to RGBA
//! images. Software only (no GPU, no display), anti-aliased by
//! supersampling, deterministic. The editor viewport draws with this too,
//! so what the animator sees is what the frames show.

pub mod camera;
mod raster;

use std::path::{Path, PathBuf};

use fingerwalk_core::features::{self, runs};
use fingerwalk_core::retarget::BoneMap;
use fingerwalk_core::rig::Rig;
use fingerwalk_core::{Motion, Quat, Rigid, Vec3};
use glam::Mat4;

pub use camera::{Camera, CameraPreset};
use raster::{GroundLook, Target};

use crate::body::{self, BodyMesh};

/// Background of the frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Background {
    /// Sky and floor transparent; grid, footprints, shadow and character drawn.
    Transparent,
    /// A solid sky colour (sRGB) above a light floor.
    Solid([u8; 3]),
}

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    pub camera: CameraPreset,
    /// 35 mm-equivalent focal length.
    pub focal_mm: f32,
    pub background: Background,
    pub show_path: bool,
    /// Samples per pixel along each axis (2 = 4 samples).
    pub supersample: u32,
    /// A camera placed by the caller (the editor's orbit and pan), used
    /// instead of the preset when set.
    pub camera_override: Option<Camera>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            camera: CameraPreset::Follow,
            focal_mm: 35.0,
            background: Background::Solid([236, 239, 243]),
            show_path: true,
            supersample: 2,
            camera_override: None,
        }
    }
}

/// Largest image side accepted (the issue asks for at least 1920x1080).
pub const MAX_SIDE: u32 = 8192;

/// Why rendering cannot start.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RenderError {
    /// An image side of 0 or above [`MAX_SIDE`].
    #[error("image size {0}x{1} is invalid (each side 1..={MAX_SIDE})")]
    Size(u32, u32),
    /// A focal length outside 5 to 500 mm.
    #[error("focal length {0} mm is invalid (must be 5..=500)")]
    Focal(f32),
    /// Supersampling outside 1 to 4.
    #[error("supersampling {0} is invalid (1..=4)")]
    Supersample(u32),
}

impl RenderOptions {
    pub fn check(&self) -> Result<(), RenderError> {
        if self.width == 0 || self.height == 0 || self.width > MAX_SIDE || self.height > MAX_SIDE {
            return Err(RenderError::Size(self.width, self.height));
        }
        if !(5.0..=500.0).contains(&self.focal_mm) {
            return Err(RenderError::Focal(self.focal_mm));
        }
        if !(1..=4).contains(&self.supersample) {
            return Err(RenderError::Supersample(self.supersample));
        }
        Ok(())
    }
}

/// A footprint on the floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Ground point (y = 0).
    pub position: Vec3,
    /// Direction the foot points (heel to toe), yaw about +Y from +Z.
    pub yaw: f32,
    /// 0 = left, 1 = right.
    pub foot: usize,
}

/// A mesh and how its joint slots follow a skeleton: a vertex's joint
/// index `k` is the bone `palette[k]`, whose skinning matrix is the
/// world transform of skeleton joint `palette[k].joint` times
/// `palette[k].joint_from_mesh`. The built-in body has one bone per joint
/// (the inverse of its bind pose); a character's skin has its inverse bind
/// matrices (and the scale of the nodes above its skeleton), and meshes
/// fixed to a joint get a bone of their own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinnedMesh {
    pub mesh: BodyMesh,
    pub palette: Vec<Bone>,
}

/// One skinning slot of a [`SkinnedMesh`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bone {
    pub joint: usize,
    pub joint_from_mesh: Mat4,
}

impl SkinnedMesh {
    /// The built-in body of a skeleton ([`body::build`]) in its bind pose
    /// (rest offsets, no rotation), one bone per joint.
    pub fn builtin(sk: &fingerwalk_core::Skeleton) -> Self {
        let (_, map) = BoneMap::guess(sk);
        Self::builtin_mapped(sk, &map)
    }

    /// [`SkinnedMesh::builtin`] with the humanoid bones given (a BVH
    /// character's map: [`body::build_mapped`]).
    pub fn builtin_mapped(sk: &fingerwalk_core::Skeleton, map: &BoneMap) -> Self {
        let bind = sk.rest_world();
        let positions: Vec<Vec3> = bind.iter().map(|w| w.translation).collect();
        Self {
            mesh: body::build_mapped(sk, &positions, map),
            palette: bind
                .iter()
                .enumerate()
                .map(|(joint, w)| Bone {
                    joint,
                    joint_from_mesh: w.to_mat4().inverse(),
                })
                .collect(),
        }
    }

    /// Whether every vertex's bones and every bone's joint exist on a
    /// skeleton of `joints` joints.
    pub fn fits(&self, joints: usize) -> bool {
        let m = &self.mesh;
        self.palette.iter().all(|b| b.joint < joints)
            && m.joints
                .iter()
                .zip(&m.weights)
                .all(|(j, w)| (0..4).all(|k| w[k] <= 0.0 || (j[k] as usize) < self.palette.len()))
    }
}

/// A character's look on the frames: its meshes ([`SkinnedMesh`], see
/// [`crate::character_mesh::read_meshes`]) and its humanoid bones (for the
/// path, the facing arrow and the footprints).
#[derive(Clone, Debug)]
pub struct CharacterLook {
    pub mesh: std::sync::Arc<SkinnedMesh>,
    pub rig: Rig,
    /// Its height relative to the built-in body's, for the cameras: the
    /// larger of its head joint's rest height over 1.5 m and its mesh's
    /// rest top over 1.75 m (a robot's head may reach far above its head
    /// joint).
    pub size: f32,
}

/// The highest point of `mesh` in the rest pose of `rest_world` (each
/// vertex placed by its bone weights), or None for an empty mesh.
fn rest_top(mesh: &SkinnedMesh, rest_world: &[Rigid]) -> Option<f32> {
    let m = &mesh.mesh;
    // Each bone's mesh-to-rest transform, once per bone (not per vertex).
    let places: Vec<Option<glam::Mat4>> = mesh
        .palette
        .iter()
        .map(|bone| Some(rest_world.get(bone.joint)?.to_mat4() * bone.joint_from_mesh))
        .collect();
    let place = |slot: u16| places.get(slot as usize).copied().flatten();
    // The vertices in runs, on every core (a converted FBX has a million).
    let n = m.positions.len().min(m.joints.len()).min(m.weights.len());
    let tops = crate::threads::on_runs(n, |run| {
        let mut top: Option<f32> = None;
        for i in run {
            let mut p = Vec3::ZERO;
            for (&slot, &w) in m.joints[i].iter().zip(&m.weights[i]) {
                if w > 0.0
                    && let Some(t) = place(slot)
                {
                    p += t.transform_point3(m.positions[i]) * w;
                }
            }
            if p.is_finite() {
                top = Some(top.map_or(p.y, |y| y.max(p.y)));
            }
        }
        top
    });
    tops.into_iter().flatten().reduce(f32::max)
}

impl CharacterLook {
    /// The look of `character` drawn with `mesh` (on its skeleton).
    pub fn new(character: &fingerwalk_core::retarget::Character, mesh: SkinnedMesh) -> Self {
        use fingerwalk_core::retarget::Humanoid as H;
        let map = character.map();
        // Required bones are always mapped (checked by `Character::new`).
        let j = |b: H| map.get(b).unwrap_or(0);
        let toes = |t: H, f: H| map.get(t).unwrap_or(j(f));
        let head = character.rest_world()[j(H::Head)].translation.y / 1.5;
        let top = rest_top(&mesh, character.rest_world()).map_or(0.0, |y| y / 1.75);
        Self {
            mesh: std::sync::Arc::new(mesh),
            size: head.max(top).clamp(0.01, 100.0),
            rig: Rig {
                hips: j(H::Hips),
                head: j(H::Head),
                upper_legs: [j(H::LeftUpperLeg), j(H::RightUpperLeg)],
                ankles: [j(H::LeftFoot), j(H::RightFoot)],
                toes: [
                    toes(H::LeftToes, H::LeftFoot),
                    toes(H::RightToes, H::RightFoot),
                ],
                shoulders: [j(H::LeftUpperArm), j(H::RightUpperArm)],
            },
        }
    }
}

/// What is drawn: the skinned mesh, the footprints and the root path of
/// the whole take.
#[derive(Clone, Debug)]
pub struct Scene {
    skinned: std::sync::Arc<SkinnedMesh>,
    /// The joint under which the shadow lies.
    hips: usize,
    /// The character's height relative to the built-in body's (1 for the
    /// built-in body): cameras frame it.
    pub size: f32,
    pub footprints: Vec<Footprint>,
    /// Character origin (hips on the floor) of every frame.
    pub path: Vec<Vec3>,
    /// Facing yaw of every frame (the arrow on the floor).
    pub facing: Vec<f32>,
}

impl Scene {
    /// The scene of a motion on the built-in body; footprints where
    /// `contacts` (per foot, per frame) say a foot is down, or where the
    /// contact detector finds them when `contacts` is None.
    pub fn new(motion: &Motion, contacts: Option<&[Vec<bool>; 2]>) -> Self {
        let sk = motion.skeleton();
        let skinned = std::sync::Arc::new(SkinnedMesh::builtin(sk));
        Self::with_mesh(motion, contacts, Rig::detect(sk).ok(), skinned)
    }

    /// The scene of a motion on a character's own meshes (`skinned`, on
    /// the motion's skeleton; see [`crate::character_mesh::read_meshes`]);
    /// `rig` names its hips, feet and shoulders for the path, the facing
    /// arrow and the footprints (none without it).
    pub fn with_mesh(
        motion: &Motion,
        contacts: Option<&[Vec<bool>; 2]>,
        rig: Option<Rig>,
        skinned: std::sync::Arc<SkinnedMesh>,
    ) -> Self {
        let sk = motion.skeleton();
        let nj = sk.len();
        let mut footprints = Vec::new();
        let mut path = Vec::new();
        let mut facing = Vec::new();
        let hips = rig.as_ref().map_or(nj.min(2) - 1, |r| r.hips);
        if let Some(rig) = rig.filter(|_| motion.frame_count() > 0) {
            let f = features::compute_from_positions(
                &motion.world_positions(),
                nj,
                motion.fps(),
                &rig,
                &features::ContactParams::default(),
            );
            path = f.origin.clone();
            facing = f.yaw.clone();
            let detected = f.contacts.clone();
            let contacts = contacts.unwrap_or(&detected);
            let mut world = Vec::new();
            for k in 0..2 {
                let flags = &contacts[k][..contacts[k].len().min(f.frame_count())];
                for (a, b) in runs(flags, true) {
                    let m = (a + b - 1) / 2;
                    motion.world_transforms(m, &mut world);
                    let heel_to_toe =
                        world[rig.toes[k]].translation - world[rig.ankles[k]].translation;
                    // A rig without toes: the foot points where it faces.
                    let yaw = if rig.toes[k] == rig.ankles[k] {
                        f.yaw[m]
                    } else {
                        heel_to_toe.x.atan2(heel_to_toe.z)
                    };
                    footprints.push(Footprint {
                        position: (a..b).map(|i| f.foot_world[k][i]).sum::<Vec3>() / (b - a) as f32,
                        yaw,
                        foot: k,
                    });
                }
            }
        } else {
            let mut world = Vec::new();
            for fr in 0..motion.frame_count() {
                motion.world_transforms(fr, &mut world);
                let r = world.get(hips).map_or(Vec3::ZERO, |w| w.translation);
                path.push(Vec3::new(r.x, 0.0, r.z));
            }
        }
        Self {
            skinned,
            hips,
            size: 1.0,
            footprints,
            path,
            facing,
        }
    }

    /// The scene of a motion on a character (the motion on its skeleton,
    /// as [`fingerwalk_core::retarget::retarget`] gives it).
    pub fn on_character(
        motion: &Motion,
        contacts: Option<&[Vec<bool>; 2]>,
        look: &CharacterLook,
    ) -> Self {
        let mut scene =
            Self::with_mesh(motion, contacts, Some(look.rig.clone()), look.mesh.clone());
        scene.size = look.size;
        scene
    }

    /// The drawn mesh.
    pub fn mesh(&self) -> &SkinnedMesh {
        &self.skinned
    }
}

fn srgb_to_linear(c: u8) -> f32 {
    let v = c as f32 / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

const LEFT: [f32; 4] = [0.06, 0.45, 0.12, 1.0];
const RIGHT: [f32; 4] = [0.62, 0.06, 0.05, 1.0];
const PATH: [f32; 4] = [0.10, 0.22, 0.60, 1.0];

/// Renders frame `frame` of `motion` as 8-bit RGBA (row-major, top row
/// first): `(width, height, pixels)`.
pub fn render_frame(
    scene: &Scene,
    motion: &Motion,
    frame: usize,
    opts: &RenderOptions,
) -> Result<(u32, u32, Vec<u8>), RenderError> {
    opts.check()?;
    let s = opts.supersample;
    let (w, h) = (opts.width * s, opts.height * s);
    // One buffer per thread, reused from frame to frame.
    thread_local! {
        static TARGET: std::cell::RefCell<Option<Target>> = const { std::cell::RefCell::new(None) };
    }
    TARGET.with(|cell| {
        let mut slot = cell.borrow_mut();
        let target = match slot.as_mut() {
            Some(t) if t.width == w && t.height == h && t.factor == s => {
                t.clear();
                t
            }
            _ => slot.insert(Target::new(w, h, s)),
        };
        Ok(draw(scene, motion, frame, opts, target))
    })
}

fn draw(
    scene: &Scene,
    motion: &Motion,
    frame: usize,
    opts: &RenderOptions,
    target: &mut Target,
) -> (u32, u32, Vec<u8>) {
    let (w, h) = (target.width, target.height);
    let cam = opts.camera_override.unwrap_or_else(|| {
        camera::place_scaled(opts.camera, &scene.path, frame, opts.focal_mm, scene.size)
    });
    let m = cam.clip_from_world(w, h);

    // Footprints and the path: flat shapes just above the floor.
    for fp in &scene.footprints {
        let c = if fp.foot == 0 { LEFT } else { RIGHT };
        footprint_triangles(target, &m, fp, c);
    }
    if opts.show_path && scene.path.len() > 1 {
        let step = (scene.path.len() / 400).max(1);
        let pts: Vec<Vec3> = scene.path.iter().step_by(step).copied().collect();
        for seg in pts.windows(2) {
            let d = seg[1] - seg[0];
            if d.length() < 1e-4 {
                continue;
            }
            let n = Vec3::new(-d.z, 0.0, d.x).normalize() * 0.012;
            let y = Vec3::Y * 0.002;
            let (a, b) = (seg[0] + y, seg[1] + y);
            target.world_triangle(&m, [a - n, a + n, b + n], [PATH; 3]);
            target.world_triangle(&m, [a - n, b + n, b - n], [PATH; 3]);
        }
    }

    // The facing arrow on the floor in front of the character.
    if let (Some(&o), Some(&yaw)) = (scene.path.get(frame), scene.facing.get(frame)) {
        facing_arrow(target, &m, o, yaw);
    }

    // The character: linear blend skinning of its mesh.
    let mut world: Vec<Rigid> = Vec::new();
    motion.world_transforms(
        frame.min(motion.frame_count().saturating_sub(1)),
        &mut world,
    );
    draw_skinned(target, &m, &scene.skinned, &world);

    let look = match opts.background {
        Background::Solid(rgb) => {
            let sky = [
                srgb_to_linear(rgb[0]),
                srgb_to_linear(rgb[1]),
                srgb_to_linear(rgb[2]),
                1.0,
            ];
            GroundLook {
                floor: [0.62, 0.62, 0.60, 1.0],
                line: [0.36, 0.36, 0.37, 1.0],
                sky,
                spacing: 1.0,
            }
        }
        Background::Transparent => GroundLook {
            floor: [0.0, 0.0, 0.0, 0.0],
            line: [0.2, 0.2, 0.2, 0.6],
            sky: [0.0, 0.0, 0.0, 0.0],
            spacing: 1.0,
        },
    };
    let hips = world.get(scene.hips).map(|w| w.translation);
    target.resolve(&cam, &look, hips)
}

/// Skins `skinned` to the joints' world transforms `world` and draws it
/// (lit by a key and a fill light, each vertex its own colour). Bones on
/// joints the skeleton lacks, and vertices whose weights are all zero,
/// draw nothing rather than panic.
fn draw_skinned(target: &mut Target, m: &Mat4, skinned: &SkinnedMesh, world: &[Rigid]) {
    /// The skinning matrices and the skinned, lit vertices of a frame.
    type Buffers = (Vec<Mat4>, Vec<(Vec3, [f32; 4])>);
    thread_local! {
        static BUF: std::cell::RefCell<Buffers> =
            const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
    }
    BUF.with(|cell| {
        let (skin, verts) = &mut *cell.borrow_mut();
        skin.clear();
        skin.extend(skinned.palette.iter().map(|b| {
            world
                .get(b.joint)
                .map_or(Mat4::ZERO, |w| w.to_mat4() * b.joint_from_mesh)
        }));
        let light = Vec3::new(0.4, 0.8, 0.45).normalize();
        let fill = Vec3::new(-0.5, 0.3, -0.6).normalize();
        let mesh = &skinned.mesh;
        verts.clear();
        verts.reserve(mesh.positions.len());
        for i in 0..mesh.positions.len() {
            let (mut p, mut n) = (Vec3::ZERO, Vec3::ZERO);
            let (js, ws) = (mesh.joints[i], mesh.weights[i]);
            for k in 0..4 {
                let wgt = ws[k];
                if wgt > 0.0
                    && let Some(mk) = skin.get(js[k] as usize)
                {
                    p += mk.transform_point3(mesh.positions[i]) * wgt;
                    n += mk.transform_vector3(mesh.normals[i]) * wgt;
                }
            }
            let n = n.normalize_or(Vec3::Y);
            let shade = 0.28 + 0.62 * n.dot(light).max(0.0) + 0.18 * n.dot(fill).max(0.0);
            let c = mesh.colors.get(i).copied().unwrap_or(body::BODY);
            verts.push((p, [c[0] * shade, c[1] * shade, c[2] * shade, 1.0]));
        }
        for t in mesh.indices.chunks_exact(3) {
            let (Some(a), Some(b), Some(c)) = (
                verts.get(t[0] as usize),
                verts.get(t[1] as usize),
                verts.get(t[2] as usize),
            ) else {
                continue;
            };
            target.world_triangle(m, [a.0, b.0, c.0], [a.1, b.1, c.1]);
        }
    });
}

const ARROW: [f32; 4] = [0.85, 0.45, 0.05, 1.0];

/// An arrow from 0.25 m to 0.65 m ahead of the character origin.
fn facing_arrow(target: &mut Target, m: &Mat4, origin: Vec3, yaw: f32) {
    let rot = Quat::from_rotation_y(yaw);
    let p = |x: f32, z: f32| origin + Vec3::Y * 0.003 + rot * Vec3::new(x, 0.0, z);
    let (w, start, neck, tip) = (0.02, 0.25, 0.5, 0.65);
    target.world_triangle(m, [p(-w, start), p(w, start), p(w, neck)], [ARROW; 3]);
    target.world_triangle(m, [p(-w, start), p(w, neck), p(-w, neck)], [ARROW; 3]);
    target.world_triangle(m, [p(-0.07, neck), p(0.07, neck), p(0.0, tip)], [ARROW; 3]);
}

fn footprint_triangles(target: &mut Target, m: &Mat4, fp: &Footprint, c: [f32; 4]) {
    // A rounded sole, 26 cm by 10 cm, as a fan of 16 triangles.
    let rot = Quat::from_rotation_y(fp.yaw);
    let centre = fp.position + Vec3::Y * 0.001;
    let n = 16;
    let pt = |i: usize| {
        let a = i as f32 / n as f32 * std::f32::consts::TAU;
        let (s, co) = a.sin_cos();
        // Wider at the toe end (+z).
        let half_w = if co > 0.0 { 0.05 } else { 0.04 };
        centre + rot * Vec3::new(s * half_w, 0.0, co * 0.13)
    };
    for i in 0..n {
        target.world_triangle(m, [centre, pt(i), pt(i + 1)], [c; 3]);
    }
}

/// Encodes RGBA pixels as PNG (fast compression, deterministic).
pub fn encode_png(width: u32, height: u32, rgba: &[u8]) -> Result<Vec<u8>, image::ImageError> {
    use image::ImageEncoder as _;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    )
    .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)?;
    Ok(out)
}

/// `DIR/NAME_0001.png` for frame index 0 (Blender's image-sequence naming:
/// a name, an underscore and a zero-padded number starting at 1).
pub fn frame_path(dir: &Path, name: &str, frame: usize) -> PathBuf {
    dir.join(format!("{name}_{:04}.png", frame + 1))
}
