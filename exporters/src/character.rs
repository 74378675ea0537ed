//! The user's character as a rig to retarget onto: the skeleton of a
//! glTF skin (its joints, the rest pose from the node transforms; an FBX
//! is read as the glTF [`crate::character_fbx`] converts it to, once, by
//! [`open_gltf`]) or of a BVH file, and its humanoid bones (found by name, from a VRM file's own
//! humanoid map, or from a map file, each over the one before).
//!
//! A glTF skin's joints may sit under nodes that are not joints (an
//! `Armature` node, often scaled by 100 for centimetre rigs): their
//! transform is folded into the root joint (a uniform scale into every
//! offset), so the rig is in metres and world space as the motion is.
//! Nodes that are not joints but lie between two joints (a grouping or
//! offset node inside the rig, possibly carrying a mesh) are joints of the
//! skeleton too ([`crate::gltf_reader::skin_joint_set`]): they hold their
//! rest pose, and what hangs below them moves with the joint above.

use std::path::Path;

use fingerwalk_core::retarget::{BoneMap, Character, Humanoid};
use fingerwalk_core::{FileKind, Joint, Quat, Skeleton, Vec3, bvh};
use glam::Mat4;

use crate::gltf_reader::GltfFile;
use crate::render::SkinnedMesh;
use crate::{Error, Result};

/// How to read a character.
#[derive(Clone, Copy, Debug, Default)]
pub struct CharacterOptions<'a> {
    /// A map file (JSON: humanoid bone -> node name) over the names found.
    pub map: Option<&'a Path>,
    /// Which skin of a glTF with several (its index).
    pub skin: Option<usize>,
}

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Character {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// What a file that is no character is told.
const NOT_A_CHARACTER: &str = "not a character file (expected .glb, .gltf, .fbx or .bvh)";

/// Whether the character file at `path` is read as a glTF (and so keeps
/// its meshes, materials and textures in a `.glb` written on it): a
/// `.glb`, a `.gltf`, or an `.fbx` converted to one.
pub fn reads_as_gltf(path: &Path) -> bool {
    FileKind::from_path(path).is_some_and(FileKind::has_meshes)
}

/// Loads a character file that [`reads_as_gltf`] as its glTF: a `.glb` or
/// `.gltf` as it is, an `.fbx` converted in memory
/// ([`crate::character_fbx::read`]). The rig ([`read_character_from`]),
/// the meshes ([`crate::character_mesh::meshes_from`]) and the copy an
/// animation is written into ([`crate::character_glb::clips_into`]) all
/// take what this returns, so an FBX has no path of its own.
pub fn open_gltf(path: &Path) -> Result<GltfFile> {
    match FileKind::from_path(path) {
        Some(FileKind::Fbx) => crate::character_fbx::read(path),
        Some(FileKind::Glb | FileKind::Gltf) => GltfFile::read(path),
        _ => Err(bad(path, NOT_A_CHARACTER)),
    }
}

/// Reads `.glb`, `.gltf`, `.fbx` or `.bvh` as a character. Errors name
/// the file.
pub fn read_character(path: &Path, options: &CharacterOptions<'_>) -> Result<Character> {
    match FileKind::from_path(path) {
        Some(FileKind::Bvh) => {
            let motion = bvh::read_file(path, bvh::ReadOptions::default())?;
            let sk = motion.skeleton().clone();
            let rest = vec![Quat::IDENTITY; sk.len()];
            let character = mapped(path, sk, rest, Vec::new(), options)?;
            let mesh = crate::character_mesh::read_meshes(path, options, &character);
            Ok(with_soles(character, mesh.as_ref().ok()))
        }
        _ if reads_as_gltf(path) => read_character_from(&open_gltf(path)?, options),
        _ => Err(bad(path, NOT_A_CHARACTER)),
    }
}

/// [`read_character`] of a glTF file already loaded (read from a file or
/// made in memory): its sole points found on the vertices its feet carry,
/// read without the rest of the meshes
/// ([`crate::character_mesh::foot_vertices`]).
pub fn read_character_from(file: &GltfFile, options: &CharacterOptions<'_>) -> Result<Character> {
    let character = rig_of(file, options)?;
    let on_feet = crate::character_mesh::foot_vertices(file, options, &character);
    Ok(with_soles(character, on_feet.as_ref().ok()))
}

/// [`read_character_from`], and the meshes its sole points were found on
/// ([`crate::character_mesh::meshes_from`]; an error where they cannot be
/// drawn), read once for both.
pub fn read_character_and_meshes(
    file: &GltfFile,
    options: &CharacterOptions<'_>,
) -> Result<(Character, Result<SkinnedMesh>)> {
    let character = rig_of(file, options)?;
    let mesh = crate::character_mesh::meshes_from(file, options, &character);
    Ok((with_soles(character, mesh.as_ref().ok()), mesh))
}

/// The character of a glTF's skin, its bones mapped (no sole points yet).
fn rig_of(file: &GltfFile, options: &CharacterOptions<'_>) -> Result<Character> {
    let path = file.path();
    let skin = skin_of(&file.document, options.skin).map_err(|m| bad(path, m))?;
    // VRM's own humanoid map, by node, as joints of this skin.
    let mut vrm = Vec::new();
    for (bone, node) in vrm_bones(file.bytes()) {
        if let Some(j) = skin.nodes.iter().position(|&n| n == node) {
            vrm.push((bone, j));
        }
    }
    mapped(path, skin.skeleton, skin.rest, vrm, options)
}

/// The character of a skeleton and its rest rotations, its humanoid bones
/// found by name, VRM's map (`vrm`) over them, a map file over both.
fn mapped(
    path: &Path,
    skeleton: Skeleton,
    rest: Vec<Quat>,
    vrm: Vec<(Humanoid, usize)>,
    options: &CharacterOptions<'_>,
) -> Result<Character> {
    let name = path.display().to_string();
    let (_, mut map) = BoneMap::guess(&skeleton);
    for (bone, joint) in vrm {
        map.set(bone, Some(joint));
    }
    let map = match options.map {
        Some(file) => {
            let text = BoneMap::read_map_file(file)?;
            map.apply_map_json(&skeleton, &text, file)?;
            map.require(&file.display().to_string())?
        }
        None => map.require(&name)?,
    };
    Ok(Character::new(&name, skeleton, rest, map)?)
}

/// The feet's lowest vertices stay above the ground too (a BVH's are those
/// of the mannequin drawn on it; a glTF whose meshes cannot be drawn has
/// its joints only).
fn with_soles(character: Character, mesh: Option<&SkinnedMesh>) -> Character {
    match mesh {
        Some(mesh) => {
            let soles = crate::character_mesh::sole_points(mesh, &character);
            character.with_sole_points(soles)
        }
        None => character,
    }
}

/// The humanoid map of a VRM file, as (bone, node) pairs: VRM 1.0's
/// `VRMC_vrm.humanoid.humanBones` (an object by bone name) or VRM 0.x's
/// `VRM.humanoid.humanBones` (a list of `{bone, node}`). Bones this
/// project does not use (fingers, eyes, upper chest) are left out.
fn vrm_bones(bytes: &[u8]) -> Vec<(Humanoid, usize)> {
    let json: Option<serde_json::Value> = if bytes.starts_with(b"glTF") {
        bytes
            .get(12..16)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .and_then(|len| bytes.get(20..20 + len))
            .and_then(|chunk| serde_json::from_slice(chunk).ok())
    } else {
        serde_json::from_slice(bytes).ok()
    };
    let Some(json) = json else {
        return Vec::new();
    };
    let ext = &json["extensions"];
    let node_of = |v: &serde_json::Value| v["node"].as_u64().map(|n| n as usize);
    let mut out = Vec::new();
    if let Some(bones) = ext["VRMC_vrm"]["humanoid"]["humanBones"].as_object() {
        for (name, v) in bones {
            if let (Some(bone), Some(node)) = (Humanoid::from_name(name), node_of(v)) {
                out.push((bone, node));
            }
        }
    } else if let Some(bones) = ext["VRM"]["humanoid"]["humanBones"].as_array() {
        for v in bones {
            if let (Some(bone), Some(node)) =
                (v["bone"].as_str().and_then(Humanoid::from_name), node_of(v))
            {
                out.push((bone, node));
            }
        }
    }
    out
}

/// The skeleton and rest rotations of one skin of a glTF file.
pub fn gltf_skeleton(path: &Path, skin: Option<usize>) -> Result<(Skeleton, Vec<Quat>)> {
    let file = GltfFile::read(path)?;
    skeleton_of(&file.document, skin).map_err(|m| bad(path, m))
}

/// One skin as a skeleton, and how it sits in its file.
pub(crate) struct Skin {
    pub skeleton: Skeleton,
    pub rest: Vec<Quat>,
    /// The node of each joint.
    pub nodes: Vec<usize>,
    /// The world transform of the nodes above the root joint.
    pub above: Mat4,
}

fn skeleton_of(
    doc: &gltf::Document,
    skin: Option<usize>,
) -> std::result::Result<(Skeleton, Vec<Quat>), String> {
    skin_of(doc, skin).map(|s| (s.skeleton, s.rest))
}

/// The skin of a glTF document (`skin`, or the only one).
pub(crate) fn skin_of(
    doc: &gltf::Document,
    skin: Option<usize>,
) -> std::result::Result<Skin, String> {
    let skins: Vec<gltf::Skin> = doc.skins().collect();
    let skin = match (skins.len(), skin) {
        (0, _) => {
            return Err(
                "no skin: a character needs a skinned mesh (its skeleton is retargeted onto)"
                    .into(),
            );
        }
        (_, Some(i)) => skins
            .get(i)
            .cloned()
            .ok_or_else(|| format!("--skin {i}: the file has skins 0 to {}", skins.len() - 1))?,
        (1, None) => skins[0].clone(),
        (_, None) => {
            let list: Vec<String> = skins
                .iter()
                .map(|s| {
                    format!(
                        "{} \"{}\" ({} joints)",
                        s.index(),
                        s.name().unwrap_or(""),
                        s.joints().count()
                    )
                })
                .collect();
            return Err(format!(
                "several skins: {}; choose one with --skin N",
                list.join(", ")
            ));
        }
    };
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let parent = crate::gltf_reader::node_parents(&nodes)?;
    // The skin's joints and the nodes between them (they hold their rest
    // pose, as unmapped joints do).
    let skin_joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
    let in_set = crate::gltf_reader::skin_joint_set(&parent, &skin_joints);
    let joint_set: Vec<usize> = (0..nodes.len()).filter(|&n| in_set[n]).collect();
    let roots = crate::gltf_reader::set_roots(&parent, &in_set);
    if roots.len() != 1 {
        return Err(format!(
            "the joints of skin {} have {} roots; one skeleton is needed",
            skin.index(),
            roots.len()
        ));
    }
    let root = roots[0];
    // The world transform of the nodes above the root joint.
    let mut above = Mat4::IDENTITY;
    let mut p = parent[root];
    let mut steps = 0;
    while let Some(n) = p {
        above = Mat4::from_cols_array_2d(&nodes[n].transform().matrix()) * above;
        p = parent[n];
        steps += 1;
        if steps > nodes.len() {
            return Err("the node hierarchy has a cycle".into());
        }
    }
    let (scale, above_rot, _) = above.to_scale_rotation_translation();
    let s = scale.x;
    if !(s.is_finite() && s > 0.0) || (scale - Vec3::splat(s)).abs().max_element() > 1e-3 * s {
        return Err(format!(
            "the nodes above the skeleton have a non-uniform scale {scale}; not supported"
        ));
    }
    let (order, joint_of) = crate::gltf_reader::joints_depth_first(&nodes, root, &in_set)?;
    if order.len() != joint_set.len() {
        return Err(format!(
            "{} of the skin's {} joints are not below its root joint",
            joint_set.len() - order.len(),
            joint_set.len()
        ));
    }
    let mut joints = Vec::with_capacity(order.len());
    let mut rest = Vec::with_capacity(order.len());
    for &n in &order {
        let (t, r, sc) = nodes[n].transform().decomposed();
        if sc.iter().any(|v| (v - 1.0).abs() > 1e-3) {
            return Err(format!(
                "joint node {n} (\"{}\") has a scale {sc:?}; not supported",
                nodes[n].name().unwrap_or("")
            ));
        }
        let (t, r) = (Vec3::from(t), Quat::from_array(r).normalize());
        let (offset, rotation) = if n == root {
            (above.transform_point3(t), (above_rot * r).normalize())
        } else {
            (t * s, r)
        };
        joints.push(Joint {
            name: nodes[n].name().unwrap_or("").to_string(),
            parent: parent[n].and_then(|p| joint_of[p]),
            offset,
            end_site: None,
        });
        rest.push(rotation);
    }
    let skeleton = Skeleton::new(joints).map_err(|e| e.to_string())?;
    Ok(Skin {
        skeleton,
        rest,
        nodes: order,
        above,
    })
}
