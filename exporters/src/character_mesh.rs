//! What the renderer draws of the user's character: its own meshes, in the
//! form of the built-in body ([`SkinnedMesh`]) on the skeleton that
//! [`crate::character::read_character`] reads.
//!
//! - Meshes skinned by the chosen skin, or by another skin whose joints
//!   are all joints of it, with their inverse bind matrices: a vertex
//!   follows `world(joint) * scale * inverse_bind`, where `world` is the
//!   rig's (in metres, the nodes above the skeleton folded in) and `scale`
//!   the uniform scale of those nodes (a glTF joint's world transform is
//!   the rig's times that scale).
//! - Meshes that are not skinned but hang below a joint node (rigid parts,
//!   as RobotExpressive's limbs): fixed to that joint, with the transforms
//!   of the nodes between.
//! - The base colour factor of each primitive's material (textures are not
//!   sampled); normals from the file, or computed when it has none.
//!
//! A BVH character has no mesh: the built-in mannequin on its skeleton
//! ([`crate::body::build_mapped`], with its bone map). Bad accessors are
//! refused with a message, never a panic.

use std::borrow::Cow;
use std::path::Path;

use fingerwalk_core::Vec3;
use fingerwalk_core::retarget::Character;
use glam::Mat4;

use crate::body::BodyMesh;
use crate::character::{CharacterOptions, skin_of};
use crate::gltf_reader::{self, GltfFile};
use crate::render::{Bone, SkinnedMesh};
use crate::{Error, Result};

/// The most vertices read (all meshes together).
const MAX_VERTICES: usize = 4_000_000;

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Character {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// The drawable meshes of the character at `path`, read as `character`
/// (from the same file and options by
/// [`crate::character::read_character`]).
pub fn read_meshes(
    path: &Path,
    options: &CharacterOptions<'_>,
    character: &Character,
) -> Result<SkinnedMesh> {
    if crate::character::reads_as_gltf(path) {
        meshes_from(&crate::character::open_gltf(path)?, options, character)
    } else {
        Ok(SkinnedMesh::builtin_mapped(
            character.skeleton(),
            character.map(),
        ))
    }
}

/// [`read_meshes`] of a glTF file already loaded (read from a file or made
/// in memory).
pub fn meshes_from(
    file: &GltfFile,
    options: &CharacterOptions<'_>,
    character: &Character,
) -> Result<SkinnedMesh> {
    read_from(file, options, character, Attributes::Drawn)
}

/// The meshes' vertices that a foot carries ([`carrying_slot`]), with
/// their positions and bones only (no normals, colours or triangles):
/// all that [`sole_points`] reads, and so the same sole points, found
/// without the lists a rig does not keep (a converted FBX's are tens of
/// MB). The same checks and errors as [`meshes_from`].
pub fn foot_vertices(
    file: &GltfFile,
    options: &CharacterOptions<'_>,
    character: &Character,
) -> Result<SkinnedMesh> {
    let sk = character.skeleton();
    let feet: Vec<usize> = fingerwalk_core::retarget::Humanoid::FEET
        .iter()
        .filter_map(|&f| character.map().get(f))
        .collect();
    let on_feet: Vec<bool> = (0..sk.len())
        .map(|j| feet.iter().any(|&f| sk.is_in_subtree(j, f)))
        .collect();
    read_from(file, options, character, Attributes::OnFeet(&on_feet))
}

/// What is read of each vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Attributes<'a> {
    /// All the renderer draws.
    Drawn,
    /// The vertices carried by a joint marked here (per joint of the
    /// skeleton), their positions and bones ([`foot_vertices`]).
    OnFeet(&'a [bool]),
}

fn read_from(
    file: &GltfFile,
    options: &CharacterOptions<'_>,
    character: &Character,
    attributes: Attributes<'_>,
) -> Result<SkinnedMesh> {
    let path = file.path();
    let buffers = file.buffers()?;
    let rig = skin_of(&file.document, options.skin).map_err(|m| bad(path, m))?;
    if rig.skeleton.len() != character.skeleton().len() {
        return Err(bad(path, "the character is not this file's skeleton"));
    }
    let (out, corners) =
        from_document(&file.document, &buffers, &rig, attributes).map_err(|m| bad(path, m))?;
    if corners == 0 {
        return Err(bad(
            path,
            "the character has no mesh to draw on its skeleton",
        ));
    }
    Ok(out)
}

/// The meshes drawn on `rig` and the number of their triangles' corners.
fn from_document(
    doc: &gltf::Document,
    buffers: &[Cow<'_, [u8]>],
    rig: &crate::character::Skin,
    attributes: Attributes<'_>,
) -> std::result::Result<(SkinnedMesh, usize), String> {
    let on_feet = match attributes {
        Attributes::Drawn => None,
        Attributes::OnFeet(joints) => Some(joints),
    };
    let drawn = on_feet.is_none();
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let parent = gltf_reader::node_parents(&nodes)?;
    let mut joint_of: Vec<Option<usize>> = vec![None; nodes.len()];
    for (j, &n) in rig.nodes.iter().enumerate() {
        joint_of[n] = Some(j);
    }
    let scale = Mat4::from_scale(Vec3::splat(rig.above.to_scale_rotation_translation().0.x));
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(|v| &v[..]);
    let mut out = SkinnedMesh::default();
    if drawn {
        // Room for every mesh's vertices and corners at once (a hint: a
        // mesh drawn by two nodes counts once), so the lists are not copied
        // as they grow. (A rig's few foot vertices need none.)
        let bytes: usize = buffers.iter().map(|b| b.len()).sum();
        let count = |of: &dyn Fn(gltf::Primitive) -> Option<gltf::Accessor>| {
            doc.meshes()
                .flat_map(|m| m.primitives())
                .filter_map(of)
                .map(|a| a.count())
                .fold(0, usize::saturating_add)
        };
        let vertices = count(&|p| p.get(&gltf::Semantic::Positions))
            .min(MAX_VERTICES)
            .min(bytes / 12);
        let m = &mut out.mesh;
        m.positions.reserve(vertices);
        m.joints.reserve(vertices);
        m.weights.reserve(vertices);
        m.normals.reserve(vertices);
        m.colors.reserve(vertices);
        m.indices.reserve(count(&|p| p.indices()).min(bytes));
    }
    let mut corners = 0;
    let mut seen = 0;
    // The palette of each usable skin, by skin index: its first bone.
    let mut skin_base: Vec<Option<u32>> = vec![None; doc.skins().count()];
    for skin in doc.skins() {
        let joints: Vec<Option<usize>> = skin.joints().map(|n| joint_of[n.index()]).collect();
        if joints.iter().any(Option::is_none) {
            continue;
        }
        let ibm: Vec<Mat4> = match skin.inverse_bind_matrices() {
            Some(acc) => {
                gltf_reader::check_accessor(
                    &acc,
                    gltf::accessor::Dimensions::Mat4,
                    &[gltf::accessor::DataType::F32],
                    buffers,
                )?;
                skin.reader(get)
                    .read_inverse_bind_matrices()
                    .ok_or("unreadable inverse bind matrices")?
                    .map(|m| Mat4::from_cols_array_2d(&m))
                    .collect()
            }
            None => vec![Mat4::IDENTITY; joints.len()],
        };
        if ibm.len() < joints.len() {
            return Err(format!(
                "skin {} has {} inverse bind matrices for {} joints",
                skin.index(),
                ibm.len(),
                joints.len()
            ));
        }
        skin_base[skin.index()] = Some(out.palette.len() as u32);
        for (j, m) in joints.iter().zip(&ibm) {
            out.palette.push(Bone {
                joint: j.unwrap_or(0),
                joint_from_mesh: scale * *m,
            });
        }
    }
    for node in &nodes {
        let Some(mesh) = node.mesh() else { continue };
        // Skinned by a usable skin, or fixed below a joint.
        let (base, bones) = match node.skin() {
            Some(skin) => match skin_base[skin.index()] {
                Some(b) => (b, skin.joints().count()),
                None => continue,
            },
            None => {
                let mut local = Mat4::IDENTITY;
                let mut at = Some(node.index());
                let mut joint = None;
                let mut steps = 0;
                while let Some(n) = at {
                    if let Some(j) = joint_of[n] {
                        joint = Some(j);
                        break;
                    }
                    local = Mat4::from_cols_array_2d(&nodes[n].transform().matrix()) * local;
                    at = parent[n];
                    steps += 1;
                    if steps > nodes.len() {
                        return Err("the node hierarchy has a cycle".into());
                    }
                }
                let Some(joint) = joint else { continue };
                out.palette.push(Bone {
                    joint,
                    joint_from_mesh: scale * local,
                });
                (out.palette.len() as u32 - 1, 0)
            }
        };
        if out.palette.len() > u16::MAX as usize {
            return Err("more than 65535 bones".into());
        }
        for primitive in mesh.primitives() {
            let only = on_feet.map(|joints| (joints, &out.palette[..]));
            let bones = (base, bones);
            corners += add_primitive(&mut out.mesh, &primitive, buffers, bones, only, &mut seen)
                .map_err(|m| {
                    format!("mesh {} primitive {}: {m}", mesh.index(), primitive.index())
                })?;
        }
    }
    Ok((out, corners))
}

/// Appends one triangle primitive, its vertices on bones `base..` (a skin's
/// `bones` joints; 0: every vertex on bone `base`): all of them, drawn;
/// or, with `only` (joints marked per joint of the skeleton, and the
/// palette), those whose [`carrying_slot`] is a bone on a marked joint,
/// their positions and bones alone. The number of its triangles' corners;
/// `seen` counts the vertices of every primitive.
fn add_primitive(
    mesh: &mut BodyMesh,
    primitive: &gltf::Primitive,
    buffers: &[Cow<'_, [u8]>],
    (base, bones): (u32, usize),
    only: Option<(&[bool], &[Bone])>,
    seen: &mut usize,
) -> std::result::Result<usize, String> {
    use gltf::Semantic;
    use gltf::accessor::{DataType as D, Dimensions};
    if primitive.mode() != gltf::mesh::Mode::Triangles {
        return Ok(0);
    }
    let check = |sem: Semantic, dims, types: &[D]| -> std::result::Result<bool, String> {
        match primitive.get(&sem) {
            Some(acc) => gltf_reader::check_accessor(&acc, dims, types, buffers).map(|()| true),
            None => Ok(false),
        }
    };
    if !check(Semantic::Positions, Dimensions::Vec3, &[D::F32])? {
        return Ok(0);
    }
    let n = primitive.get(&Semantic::Positions).map_or(0, |a| a.count());
    *seen += n;
    if *seen > MAX_VERTICES {
        return Err(format!("more than {MAX_VERTICES} vertices"));
    }
    let count = |sem: Semantic| primitive.get(&sem).map_or(n, |a| a.count());
    let has_normals = check(Semantic::Normals, Dimensions::Vec3, &[D::F32])?;
    let skinned = bones > 0
        && check(Semantic::Joints(0), Dimensions::Vec4, &[D::U8, D::U16])?
        && check(
            Semantic::Weights(0),
            Dimensions::Vec4,
            &[D::F32, D::U8, D::U16],
        )?;
    if count(Semantic::Normals) != n
        || (skinned && (count(Semantic::Joints(0)) != n || count(Semantic::Weights(0)) != n))
    {
        return Err("attributes of different lengths".into());
    }
    // The triangles' corners: checked here, read with the positions.
    let index_accessor = match primitive.indices() {
        Some(acc) => {
            gltf_reader::check_accessor(
                &acc,
                Dimensions::Scalar,
                &[D::U8, D::U16, D::U32],
                buffers,
            )?;
            let mut last = 0;
            gltf_reader::for_each_uint(&acc, buffers, |i| last = last.max(i));
            if last as usize >= n {
                return Err(format!("index {last} past the {n} vertices"));
            }
            Some(acc)
        }
        None => None,
    };
    let tris = index_accessor.as_ref().map_or(n, |a| a.count()) / 3 * 3;
    let c = primitive
        .material()
        .pbr_metallic_roughness()
        .base_color_factor();
    let color = [c[0], c[1], c[2]].map(|v| {
        if v.is_finite() {
            v.clamp(0.0, 1.0)
        } else {
            1.0
        }
    });
    // Each attribute read straight into the mesh (a converted FBX's
    // meshes have a million vertices: no copy in between), the positions
    // and normals on a thread of their own.
    let first = mesh.positions.len() as u32;
    let end = first as usize + n;
    let max_bone = bones.max(1);
    let on_bones = |(mut js, mut ws): ([u16; 4], [f32; 4])| {
        for k in 0..4 {
            if !(ws[k].is_finite() && ws[k] > 0.0) || js[k] as usize >= max_bone {
                ws[k] = 0.0;
                js[k] = 0;
            }
            js[k] = (base + js[k] as u32) as u16;
        }
        let sum: f32 = ws.iter().sum();
        if sum > 0.0 {
            ws = ws.map(|w| w / sum);
        } else {
            ws = [1.0, 0.0, 0.0, 0.0];
        }
        (js, ws)
    };
    let BodyMesh {
        positions,
        normals,
        joints,
        weights,
        colors,
        indices,
    } = &mut *mesh;
    let first_index = indices.len();
    // Each attribute's elements, read where they lie (checked above).
    let elements = |sem: Semantic| {
        let acc = primitive
            .get(&sem)
            .ok_or_else(|| format!("no {sem:?} accessor"))?;
        Ok::<_, String>((gltf_reader::element_bytes(&acc, buffers), acc.data_type()))
    };
    let f32_at = gltf_reader::f32_at;
    let vec3 = |b: &[u8]| Vec3::new(f32_at(b, 0), f32_at(b, 1), f32_at(b, 2));
    let finite = |p: Vec3| if p.is_finite() { p } else { Vec3::ZERO };
    let joints_in = |b: &[u8], kind| {
        let j = |k| gltf_reader::uint_at(b, k, kind) as u16;
        [j(0), j(1), j(2), j(3)]
    };
    let weights_in = |b: &[u8], kind| {
        let w = |k| gltf_reader::unit_at(b, k, kind);
        [w(0), w(1), w(2), w(3)]
    };
    if let Some((marked, palette)) = only {
        // One pass, keeping the few vertices asked for.
        let keep = |slot: u16| {
            palette
                .get(slot as usize)
                .is_some_and(|b| marked.get(b.joint) == Some(&true))
        };
        let points = elements(Semantic::Positions)?.0.map(vec3).map(finite);
        let kept = |(j, w): &([u16; 4], [f32; 4])| carrying_slot(j, w).is_some_and(keep);
        if skinned {
            let (js, jk) = elements(Semantic::Joints(0))?;
            let (ws, wk) = elements(Semantic::Weights(0))?;
            let bones = js
                .zip(ws)
                .map(|(j, w)| on_bones((joints_in(j, jk), weights_in(w, wk))));
            for (p, (j, w)) in points.zip(bones).filter(|(_, b)| kept(b)) {
                positions.push(p);
                joints.push(j);
                weights.push(w);
            }
        } else {
            let bone = on_bones(([0; 4], [1.0, 0.0, 0.0, 0.0]));
            if kept(&bone) {
                for p in points {
                    positions.push(p);
                    joints.push(bone.0);
                    weights.push(bone.1);
                }
            }
        }
        return Ok(tris);
    }
    let mut geometry = || -> std::result::Result<(), String> {
        positions.extend(elements(Semantic::Positions)?.0.map(vec3).map(finite));
        if has_normals {
            normals.extend(
                elements(Semantic::Normals)?
                    .0
                    .map(|b| vec3(b).normalize_or(Vec3::Y)),
            );
        } else {
            normals.resize(end, Vec3::ZERO);
        }
        match &index_accessor {
            Some(acc) => {
                let start = indices.len();
                gltf_reader::for_each_uint(acc, buffers, |i| indices.push(first + i));
                indices.truncate(start + tris);
            }
            None => indices.extend(first..first + tris as u32),
        }
        Ok(())
    };
    let mut skin = || -> std::result::Result<(), String> {
        colors.resize(end, color);
        if skinned {
            let (js, jk) = elements(Semantic::Joints(0))?;
            let (ws, wk) = elements(Semantic::Weights(0))?;
            let js = js.map(|b| joints_in(b, jk));
            let ws = ws.map(|b| weights_in(b, wk));
            for (j, w) in js.zip(ws).map(on_bones) {
                joints.push(j);
                weights.push(w);
            }
        } else {
            let (j, w) = on_bones(([0; 4], [1.0, 0.0, 0.0, 0.0]));
            joints.resize(end, j);
            weights.resize(end, w);
        }
        Ok(())
    };
    // A primitive of a run's vertices or more is read on two threads.
    if n >= crate::threads::MIN_RUN {
        std::thread::scope(|s| {
            let geometry = s.spawn(geometry);
            let skin = skin();
            geometry.join().expect("the mesh reader panicked").and(skin)
        })?;
    } else {
        geometry()?;
        skin()?;
    }
    if mesh.normals.len() != mesh.positions.len()
        || mesh.joints.len() != mesh.positions.len()
        || mesh.weights.len() != mesh.positions.len()
    {
        return Err("attributes of different lengths".into());
    }
    if !has_normals {
        let f = first as usize;
        for t in mesh.indices[first_index..].chunks_exact(3) {
            let p = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            let face = (p[1] - p[0]).cross(p[2] - p[0]);
            for &i in t {
                mesh.normals[i as usize] += face;
            }
        }
        for nrm in &mut mesh.normals[f..] {
            *nrm = nrm.normalize_or(Vec3::Y);
        }
    }
    Ok(tris)
}

/// The bone slot that carries a vertex: its heaviest, weighing more than
/// half (None: no one bone carries it).
fn carrying_slot(joints: &[u16; 4], weights: &[f32; 4]) -> Option<u16> {
    joints
        .iter()
        .zip(weights)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .filter(|(_, w)| **w > 0.5)
        .map(|(s, _)| *s)
}

/// The most vertices of a foot kept as its sole points ([`sole_points`]).
const SOLE_POINTS: usize = 96;

/// Per foot (left, right): the vertices of `mesh` that carry the foot
/// (their heaviest bone, weighing more than half, a joint of the foot's
/// subtree, the toes' too) and lie below the ankle at rest (at most
/// [`SOLE_POINTS`], spread through the mesh, and the lowest), each as a
/// joint (the foot, or
/// the toes for a vertex on them) and a point in its frame. These stay
/// above the ground when the character walks
/// ([`fingerwalk_core::retarget::Character::with_sole_points`]).
pub fn sole_points(mesh: &SkinnedMesh, character: &Character) -> [Vec<(usize, Vec3)>; 2] {
    use fingerwalk_core::retarget::Humanoid;
    let sk = character.skeleton();
    let rest = character.rest_world();
    let below = |j: usize, top: usize| sk.is_in_subtree(j, top);
    let feet = Humanoid::FEET.map(|f| character.map().get(f));
    let toes = [Humanoid::LeftToes, Humanoid::RightToes].map(|t| character.map().get(t));
    // Per palette slot and foot: the joint carrying a vertex on it (the
    // foot, or the toes), the slot's mesh-to-rest transform, and the
    // carrier's rest inverse; None for a slot off that foot. Found once
    // per bone, not once per vertex (a million of them).
    let on_foot: Vec<[Option<(usize, Mat4, fingerwalk_core::Rigid)>; 2]> = mesh
        .palette
        .iter()
        .map(|bone| {
            let j = bone.joint;
            [0, 1].map(|k| {
                let foot = feet[k]?;
                if j >= rest.len() || !below(j, foot) {
                    return None;
                }
                let carrier = match toes[k] {
                    Some(t) if below(j, t) => t,
                    _ => foot,
                };
                let at_rest = rest[j].to_mat4() * bone.joint_from_mesh;
                Some((carrier, at_rest, rest[carrier].inverse()))
            })
        })
        .collect();
    // (carrying joint, point in its frame, point at rest), per foot: the
    // vertices in runs on every core, put back in order.
    type Found = [Vec<(usize, Vec3, Vec3)>; 2];
    let m = &mesh.mesh;
    let n = m.positions.len().min(m.joints.len()).min(m.weights.len());
    let runs: Vec<Found> = crate::threads::on_runs(n, |run| {
        let mut found: Found = Default::default();
        for i in run {
            let Some(slot) = carrying_slot(&m.joints[i], &m.weights[i]) else {
                continue;
            };
            let Some(feet) = on_foot.get(slot as usize) else {
                continue;
            };
            for (points, on) in found.iter_mut().zip(feet) {
                let Some((carrier, at_rest, from_rest)) = on else {
                    continue;
                };
                let p = at_rest.transform_point3(m.positions[i]);
                if p.is_finite() {
                    points.push((*carrier, from_rest.transform_point(p), p));
                }
            }
        }
        found
    });
    let mut found: Found = Default::default();
    for run in runs {
        for (all, part) in found.iter_mut().zip(run) {
            all.extend(part);
        }
    }
    [0, 1].map(|k| {
        let Some(foot) = feet[k] else {
            return Vec::new();
        };
        let points = &found[k];
        // The vertices below the ankle at rest, at most SOLE_POINTS of
        // them, evenly through the mesh's order: a foot pitched up or down
        // touches the ground with its tip or its heel, not only with what
        // is lowest at rest.
        let ankle = rest[foot].translation.y;
        let low: Vec<&(usize, Vec3, Vec3)> = points.iter().filter(|p| p.2.y < ankle).collect();
        let step = low.len().div_ceil(SOLE_POINTS).max(1);
        let mut out: Vec<(usize, Vec3)> = low.iter().step_by(step).map(|p| (p.0, p.1)).collect();
        // The lowest one too.
        if let Some(p) = low.iter().min_by(|a, b| a.2.y.total_cmp(&b.2.y)) {
            out.push((p.0, p.1));
        }
        out.dedup();
        out
    })
}
