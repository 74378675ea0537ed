//! An FBX character (Mixamo, the Unity and Unreal stores, Character
//! Creator, Blender), read with `ufbx` and converted to a glTF binary in
//! memory, so that everything a `.glb` character goes through
//! ([`crate::character`], [`crate::character_mesh`],
//! [`crate::character_glb`]) takes it unchanged.
//!
//! - Space: ufbx converts the scene to glTF's axes (right-handed, Y up)
//!   and to metres, whatever the file's axes (Y-up or Z-up) and unit
//!   (centimetre files, often with a 0.01 scale above the armature).
//!   Every joint is then written at its rest world transform with the
//!   scale taken out (a translation and a rotation, under no scaled node),
//!   so that the rig is in metres and the skin's inverse bind matrices
//!   undo exactly those transforms.
//! - Skeleton: a skin's bones (the nodes its clusters name), the bone
//!   nodes below them (end bones that weigh nothing) and the nodes between
//!   them, below one root; names are kept (`mixamorig:Hips`). Skins whose
//!   bones share a root are one glTF skin; skins on different skeletons
//!   are different glTF skins (chosen with `--skin N`).
//! - Bind pose: each bone's cluster (its `TransformLink`), else the file's
//!   bind pose, else its parent's bind transform with its own local one.
//!   The rest is the bind pose placed where the file puts the skeleton's
//!   root; a bind pose that is no pose of the skeleton (bone lengths that
//!   differ from the file's own) gives way to the file's node transforms.
//! - Meshes: one glTF mesh per skinned mesh node, a primitive per
//!   material; positions and normals moved from each cluster's bind onto
//!   the rest (skinned), in world space; UVs (V flipped); the four
//!   heaviest weights of each vertex normalised. Corners become vertices
//!   by sorting (no hash a hostile file could make slow), numbered in the
//!   order the triangles first use them.
//! - Speed (a 10 MB FBX can hold a million vertices): the meshes are
//!   converted on the machine's cores (ufbx scenes are immutable, shared
//!   by the workers), straight into the glTF buffer, which is taken at its
//!   size up front as zero pages and never copied; the `.glb` is that
//!   buffer with its header moved in front
//!   ([`crate::character_pack::Pack::into_glb`]). Fresh memory is most of
//!   the cost: `benches/fbx_load.rs` measures it.
//!   A mesh that is not skinned but hangs below a joint is weighed fully
//!   to that joint; one below no joint is left out.
//! - Materials: the base colour (factor, and its texture when the FBX
//!   embeds it or a file of its name lies beside the FBX, PNG or JPEG).
//!
//! A file ufbx cannot read, or one with no skin, is refused with one
//! message; nothing is written.

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DQuat, DVec3, Vec3};
use serde_json::{Value, json};

use crate::character_pack::{Pack, append};
use crate::fbx_threads;
use crate::gltf_reader::GltfFile;
use crate::threads::{on_threads, on_threads_mut, run_len, workers};
use crate::{Error, Result};

/// The most vertices converted (all meshes together), as
/// [`crate::character_mesh`] reads at most.
const MAX_VERTICES: usize = 4_000_000;

/// The most memory ufbx may take for one file (a hostile file is refused
/// rather than exhaust the machine).
const MEMORY_LIMIT: usize = 2 << 30;

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Character {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Reads an FBX file as the glTF it converts to: the one glTF that the
/// rig, the meshes and the copy an animation is written into are read
/// from, as a `.glb` character's file ([`GltfFile::from_bytes`], named by
/// the FBX's path in messages).
pub fn read(path: &Path) -> Result<GltfFile> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    from_bytes(&bytes, path)
}

/// [`read`] of an FBX file's bytes in memory (split out to be fuzzed and
/// tested): `path` names it in messages, and textures it does not embed
/// are looked for in `path`'s folder.
pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<GltfFile> {
    let glb = to_glb(bytes, path.parent()).map_err(|m| bad(path, m))?;
    GltfFile::from_bytes(glb, path)
}

/// Converts an FBX file's bytes to a `.glb`'s. Textures the file does not
/// embed are looked for by their file name in `beside` (the FBX's
/// folder), when given.
pub fn to_glb(bytes: &[u8], beside: Option<&Path>) -> std::result::Result<Vec<u8>, String> {
    let scene = load(bytes)?;
    let converted = {
        let mut out = Converter::new(&scene, beside);
        out.convert().map(|()| (out.root, out.bin))
    };
    // The scene's memory (a million-vertex mesh's arrays, in doubles)
    // handed back on a thread of its own: unmapping it takes milliseconds
    // that the caller need not wait for.
    let _ = std::thread::Builder::new()
        .name("fbx-free".into())
        .spawn(move || drop(scene));
    let (root, bin) = converted?;
    Pack {
        root,
        bin: bin.into_vec(),
    }
    .into_glb()
    .map_err(|e| e.to_string())
}

fn load(bytes: &[u8]) -> std::result::Result<ufbx::SceneRoot, String> {
    let mut opts = ufbx::LoadOpts {
        target_axes: ufbx::CoordinateAxes {
            right: ufbx::CoordinateAxis::PositiveX,
            up: ufbx::CoordinateAxis::PositiveY,
            front: ufbx::CoordinateAxis::PositiveZ,
        },
        target_unit_meters: 1.0,
        space_conversion: ufbx::SpaceConversion::TransformRoot,
        generate_missing_normals: true,
        ignore_animation: true,
        load_external_files: false,
        ..Default::default()
    };
    opts.temp_allocator.memory_limit = MEMORY_LIMIT;
    opts.result_allocator.memory_limit = MEMORY_LIMIT;
    // The compressed arrays inflated on every core (most of the load).
    fbx_threads::load_memory(bytes, opts, workers()).map_err(|e| {
        let info = e.info();
        let what = e.description.to_string();
        let what = if what.is_empty() {
            format!("{:?}", e.type_)
        } else {
            what
        };
        if info.is_empty() {
            format!("not a readable FBX file: {what}")
        } else {
            format!("not a readable FBX file: {what} ({info})")
        }
    })
}

fn mat(m: &ufbx::Matrix) -> DMat4 {
    DMat4::from_cols_array(&[
        m.m00, m.m10, m.m20, 0.0, m.m01, m.m11, m.m21, 0.0, m.m02, m.m12, m.m22, 0.0, m.m03, m.m13,
        m.m23, 1.0,
    ])
}

fn finite(m: &DMat4) -> bool {
    m.to_cols_array().iter().all(|v| v.is_finite())
}

/// `m` without its scale: its rotation and translation.
fn rigid(m: &DMat4) -> (DQuat, DVec3) {
    let (_, r, t) = m.to_scale_rotation_translation();
    (r.normalize(), t)
}

/// One glTF skin in the making: the joints of one skeleton.
struct Skeleton {
    /// FBX node index of each joint, parents before children.
    nodes: Vec<usize>,
    /// Each joint's rest world transform, scale taken out.
    world: Vec<(DQuat, DVec3)>,
    /// Each joint's rest world transform, scale kept.
    rest: Vec<DMat4>,
    /// The FBX mesh nodes drawn on it.
    meshes: Vec<usize>,
}

struct Converter<'a> {
    /// The scene, shareable between threads (ufbx scenes are immutable
    /// once loaded: the mesh workers each read it).
    shared: &'a ufbx::SceneRoot,
    beside: Option<&'a Path>,
    root: Value,
    bin: Buffer,
    vertices: usize,
    /// glTF material of each FBX material index.
    materials: HashMap<usize, usize>,
}

impl<'a> Converter<'a> {
    fn new(shared: &'a ufbx::SceneRoot, beside: Option<&'a Path>) -> Self {
        Converter {
            shared,
            beside,
            root: json!({
                "asset": {"version": "2.0", "generator": "fingerwalk (from FBX)"},
                "scene": 0,
                "scenes": [{"nodes": []}],
                "nodes": [],
                "meshes": [],
                "skins": [],
                "accessors": [],
                "bufferViews": [],
            }),
            bin: Buffer::default(),
            vertices: 0,
            materials: HashMap::new(),
        }
    }

    fn node(&self, i: usize) -> &'a ufbx::Node {
        &self.shared.nodes[i]
    }

    fn parent(&self, i: usize) -> Option<usize> {
        self.node(i)
            .parent
            .as_ref()
            .map(|p| p.element.typed_id as usize)
    }

    fn convert(&mut self) -> std::result::Result<(), String> {
        // The buffer at about its final size (a vertex per corner at most:
        // position, normal, UV, joints, weights; an index), so that it is
        // not copied as it grows.
        let corners: usize = self.shared.meshes.iter().map(|m| m.num_indices).sum();
        self.bin = Buffer::with_room(corners.min(MAX_VERTICES) * (12 + 12 + 8 + 8 + 16 + 4));
        let n = self.shared.nodes.count;
        // Bones: nodes named by a cluster, and nodes the file calls bones.
        let mut cluster_of: Vec<Option<&'a ufbx::SkinCluster>> = vec![None; n];
        for cluster in &self.shared.skin_clusters {
            if let Some(b) = cluster.bone_node.as_ref() {
                let b = b.element.typed_id as usize;
                if b < n && cluster_of[b].is_none() {
                    cluster_of[b] = Some(cluster);
                }
            }
        }
        let is_bone: Vec<bool> = (0..n)
            .map(|i| cluster_of[i].is_some() || self.node(i).bone.is_some())
            .collect();
        // The root of each skinned mesh's skeleton: the common ancestor of
        // the top bones of its clusters.
        let mut skinned: Vec<(usize, usize)> = Vec::new(); // (mesh node, root)
        let mut rigid_meshes: Vec<usize> = Vec::new();
        for i in 0..n {
            let node = self.node(i);
            let Some(mesh) = node.mesh.as_ref() else {
                continue;
            };
            let bones: Vec<usize> = mesh
                .skin_deformers
                .iter()
                .flat_map(|d| d.clusters.iter())
                .filter_map(|c| c.bone_node.as_ref())
                .map(|b| b.element.typed_id as usize)
                .filter(|&b| b < n)
                .collect();
            if bones.is_empty() {
                rigid_meshes.push(i);
                continue;
            }
            let mut root: Option<usize> = None;
            for b in bones {
                let top = self.top_bone(b, &is_bone);
                root = Some(match root {
                    None => top,
                    Some(r) => self
                        .common_ancestor(r, top)
                        .ok_or("the bones of a skin are in no one hierarchy")?,
                });
            }
            if let Some(r) = root {
                if self.node(r).is_root {
                    return Err(format!(
                        "the bones of mesh \"{}\" have several roots; one skeleton is needed",
                        node.element.name
                    ));
                }
                skinned.push((i, r));
            }
        }
        if skinned.is_empty() {
            return Err(
                "no skin: a character needs a skinned mesh (its skeleton is retargeted onto)"
                    .into(),
            );
        }
        // Skeletons: roots with no other root above them.
        let roots: Vec<usize> = skinned.iter().map(|&(_, r)| r).collect();
        let mut tops: Vec<usize> = Vec::new();
        for &r in &roots {
            let top = roots
                .iter()
                .copied()
                .filter(|&o| self.is_ancestor(o, r))
                .min_by_key(|&o| self.node(o).node_depth)
                .unwrap_or(r);
            if !tops.contains(&top) {
                tops.push(top);
            }
        }
        let mut skeletons: Vec<Skeleton> = Vec::new();
        for &top in &tops {
            let nodes = self.joints_below(top, &is_bone);
            let bind = self.bind_world(&nodes, &cluster_of)?;
            let rest = self.rest_world(&nodes, &bind);
            skeletons.push(Skeleton {
                nodes,
                world: rest.iter().map(rigid).collect(),
                rest,
                meshes: Vec::new(),
            });
        }
        for &(mesh, r) in &skinned {
            if let Some(s) = skeletons.iter_mut().find(|s| s.nodes.contains(&r)) {
                s.meshes.push(mesh);
            }
        }
        for &mesh in &rigid_meshes {
            let mut p = self.parent(mesh);
            while let Some(q) = p {
                if let Some(s) = skeletons.iter_mut().find(|s| s.nodes.contains(&q)) {
                    s.meshes.push(mesh);
                    break;
                }
                p = self.parent(q);
            }
        }
        for skeleton in &skeletons {
            self.write_skeleton(skeleton)?;
        }
        self.tidy();
        Ok(())
    }

    /// The highest bone above `b` through bones only.
    fn top_bone(&self, b: usize, is_bone: &[bool]) -> usize {
        let mut top = b;
        while let Some(p) = self.parent(top) {
            if !is_bone[p] {
                break;
            }
            top = p;
        }
        top
    }

    fn is_ancestor(&self, a: usize, mut b: usize) -> bool {
        loop {
            if a == b {
                return true;
            }
            match self.parent(b) {
                Some(p) => b = p,
                None => return false,
            }
        }
    }

    fn common_ancestor(&self, a: usize, b: usize) -> Option<usize> {
        let mut p = Some(a);
        while let Some(x) = p {
            if self.is_ancestor(x, b) {
                return Some(x);
            }
            p = self.parent(x);
        }
        None
    }

    /// `top` and, depth first, the nodes below it that are bones or lie
    /// above a bone.
    fn joints_below(&self, top: usize, is_bone: &[bool]) -> Vec<usize> {
        fn has_bone(c: &Converter<'_>, i: usize, is_bone: &[bool], depth: usize) -> bool {
            is_bone[i]
                || (depth < 4096
                    && c.node(i)
                        .children
                        .iter()
                        .any(|ch| has_bone(c, ch.element.typed_id as usize, is_bone, depth + 1)))
        }
        let mut out = Vec::new();
        let mut stack = vec![top];
        while let Some(i) = stack.pop() {
            out.push(i);
            let children: Vec<usize> = self
                .node(i)
                .children
                .iter()
                .map(|c| c.element.typed_id as usize)
                .filter(|&c| self.node(c).mesh.is_none() || is_bone[c])
                .filter(|&c| has_bone(self, c, is_bone, 0))
                .collect();
            stack.extend(children.into_iter().rev());
        }
        out
    }

    /// Each joint's world transform at bind time.
    fn bind_world(
        &self,
        nodes: &[usize],
        cluster_of: &[Option<&ufbx::SkinCluster>],
    ) -> std::result::Result<Vec<DMat4>, String> {
        let mut full: Vec<DMat4> = Vec::with_capacity(nodes.len());
        for (j, &i) in nodes.iter().enumerate() {
            let node = self.node(i);
            let pose = node.bind_pose.as_ref().and_then(|pose| {
                pose.bone_poses
                    .iter()
                    .find(|bp| bp.bone_node.element.typed_id as usize == i)
            });
            let parent_joint = self
                .parent(i)
                .and_then(|p| nodes[..j].iter().position(|&q| q == p));
            let m = if let Some(c) = cluster_of[i] {
                mat(&c.bind_to_world)
            } else if let Some(bp) = pose {
                mat(&bp.bone_to_world)
            } else if let Some(pj) = parent_joint {
                full[pj] * mat(&node.node_to_parent)
            } else {
                mat(&node.node_to_world)
            };
            if !finite(&m) || m.determinant().abs() < 1e-12 {
                return Err(format!(
                    "bone \"{}\" has a degenerate bind transform",
                    node.element.name
                ));
            }
            full.push(m);
        }
        Ok(full)
    }

    /// Each joint's rest world transform: the bind pose, placed where the
    /// file puts the skeleton's root now (a file may bind its meshes with
    /// the whole rig elsewhere, as Blender writes RobotExpressive: the
    /// hips 2.3 m lower). A bind pose that is no pose of the file's
    /// skeleton (a bone's length in it differs from the bone's length now,
    /// as in the binds Blender writes for an armature scaled by 100 with
    /// its scale applied) is not used: the file's own node transforms are
    /// the rest, and the meshes are moved from their binds onto them.
    fn rest_world(&self, nodes: &[usize], bind: &[DMat4]) -> Vec<DMat4> {
        let parent_joint: Vec<Option<usize>> = nodes
            .iter()
            .enumerate()
            .map(|(j, &i)| {
                self.parent(i)
                    .and_then(|p| nodes[..j].iter().position(|&q| q == p))
            })
            .collect();
        let now: Vec<DMat4> = nodes
            .iter()
            .map(|&i| mat(&self.node(i).node_to_world))
            .collect();
        let length = |m: &[DMat4], j: usize, p: usize| {
            m[j].w_axis.truncate().distance(m[p].w_axis.truncate())
        };
        let bind_is_a_pose = parent_joint.iter().enumerate().all(|(j, p)| match p {
            Some(p) => {
                let (a, b) = (length(bind, j, *p), length(&now, j, *p));
                (a - b).abs() <= 1e-4 + 0.01 * a.max(b)
            }
            None => true,
        });
        if !bind_is_a_pose && now.iter().all(finite) {
            return now;
        }
        let mut rest: Vec<DMat4> = Vec::with_capacity(nodes.len());
        for (j, p) in parent_joint.iter().enumerate() {
            rest.push(match p {
                Some(p) => rest[*p] * bind[*p].inverse() * bind[j],
                None => now[j],
            });
        }
        rest
    }

    fn push_data(&mut self, data: &[u8], target: Option<u32>) -> usize {
        let at = self.bin.take(data.len());
        self.bin.bytes[at.clone()].copy_from_slice(data);
        self.view(at.start, at.len(), target)
    }

    /// A buffer view of `values`, each written as `put` writes it (little
    /// endian, `N` bytes), for `target` when given; its index.
    fn push_values<T: Copy, const N: usize>(
        &mut self,
        values: &[T],
        target: Option<u32>,
        put: impl Fn(T) -> [u8; N],
    ) -> usize {
        let at = self.bin.take(N * values.len());
        for (out, &v) in self.bin.bytes[at.clone()].chunks_exact_mut(N).zip(values) {
            out.copy_from_slice(&put(v));
        }
        self.view(at.start, at.len(), target)
    }

    /// A buffer view of `length` bytes of the buffer from `offset`, for
    /// `target` when given; its index.
    fn view(&mut self, offset: usize, length: usize, target: Option<u32>) -> usize {
        let mut view = json!({"buffer": 0, "byteOffset": offset, "byteLength": length});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        append(&mut self.root, "bufferViews", view)
    }

    fn push_accessor(&mut self, accessor: Value) -> usize {
        append(&mut self.root, "accessors", accessor)
    }

    fn push_f32(&mut self, data: &[f32], kind: &str, target: Option<u32>) -> usize {
        let width = match kind {
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            "MAT4" => 16,
            _ => 1,
        };
        let view = self.push_values(data, target, f32::to_le_bytes);
        self.push_accessor(json!({
            "bufferView": view,
            "componentType": 5126,
            "count": data.len() / width,
            "type": kind,
        }))
    }

    fn push_indices(&mut self, data: &[u32]) -> usize {
        let view = self.push_values(data, Some(34963), u32::to_le_bytes);
        self.push_accessor(json!({
            "bufferView": view,
            "componentType": 5125,
            "count": data.len(),
            "type": "SCALAR",
        }))
    }

    fn push_node(&mut self, node: Value) -> usize {
        append(&mut self.root, "nodes", node)
    }

    fn write_skeleton(&mut self, sk: &Skeleton) -> std::result::Result<(), String> {
        if sk.nodes.len() > usize::from(u16::MAX) {
            return Err(format!(
                "a skeleton of {} joints; at most {} are supported",
                sk.nodes.len(),
                u16::MAX
            ));
        }
        let base = self.root["nodes"].as_array().map_or(0, Vec::len);
        let joint_of: HashMap<usize, usize> =
            sk.nodes.iter().enumerate().map(|(j, &i)| (i, j)).collect();
        for (j, &i) in sk.nodes.iter().enumerate() {
            let (r, t) = sk.world[j];
            let parent = self.parent(i).and_then(|p| joint_of.get(&p).copied());
            let (lr, lt) = match parent {
                Some(p) => {
                    let (pr, pt) = sk.world[p];
                    let inv = pr.conjugate();
                    ((inv * r).normalize(), inv * (t - pt))
                }
                None => (r, t),
            };
            let children: Vec<usize> = self
                .node(i)
                .children
                .iter()
                .filter_map(|c| joint_of.get(&(c.element.typed_id as usize)))
                .map(|&c| base + c)
                .collect();
            let mut node = json!({
                "name": self.node(i).element.name.to_string(),
                "translation": lt.as_vec3().to_array(),
                "rotation": lr.as_quat().normalize().to_array(),
            });
            if !children.is_empty() {
                node["children"] = json!(children);
            }
            self.push_node(node);
        }
        // Inverse bind matrices: each joint's bind transform undone.
        let ibm: Vec<f32> = sk
            .world
            .iter()
            .flat_map(|&(r, t)| {
                DMat4::from_rotation_translation(r, t)
                    .inverse()
                    .as_mat4()
                    .to_cols_array()
            })
            .collect();
        let ibm = self.push_f32(&ibm, "MAT4", None);
        let name = self.node(sk.nodes[0]).element.name.to_string();
        let skin_index = append(
            &mut self.root,
            "skins",
            json!({
                "name": name,
                "joints": (0..sk.nodes.len()).map(|j| base + j).collect::<Vec<_>>(),
                "inverseBindMatrices": ibm,
                "skeleton": base,
            }),
        );
        // Every mesh's triangles as vertices first, on the workers (the
        // largest first), then each mesh written.
        let mut jobs: Vec<(usize, usize)> = Vec::new(); // (mesh node, part)
        for &m in &sk.meshes {
            if let Some(mesh) = self.node(m).mesh.as_ref()
                && mesh.vertex_position.exists
            {
                jobs.extend(
                    (0..mesh.material_parts.count)
                        .filter(|&p| mesh.material_parts[p].num_triangles > 0)
                        .map(|p| (m, p)),
                );
            }
        }
        let shared = self.shared;
        jobs.sort_by_key(|&(m, p)| {
            std::cmp::Reverse(mesh_of(shared, m).material_parts[p].num_triangles)
        });
        let mut vertices: Vec<Option<PartVertices>> = on_threads(&jobs, workers(), |&(m, p)| {
            let mesh = mesh_of(shared, m);
            part_vertices(mesh, &mesh.material_parts[p])
        })?
        .into_iter()
        .map(Some)
        .collect();
        let mut scene_nodes = vec![base];
        for &m in &sk.meshes {
            let mut parts: Vec<(usize, PartVertices)> = jobs
                .iter()
                .zip(&mut vertices)
                .filter(|((mesh, _), _)| *mesh == m)
                .filter_map(|(&(_, p), v)| v.take().map(|v| (p, v)))
                .collect();
            parts.sort_by_key(|&(p, _)| p);
            if let Some(node) = self.write_mesh(m, parts, &joint_of, &sk.rest, skin_index)? {
                scene_nodes.push(node);
            }
        }
        if let Some(list) = self.root["scenes"][0]["nodes"].as_array_mut() {
            list.extend(scene_nodes.into_iter().map(|n| json!(n)));
        }
        Ok(())
    }

    /// One mesh node as a glTF node with a skinned mesh; None when it has
    /// no triangle.
    fn write_mesh(
        &mut self,
        m: usize,
        parts: Vec<(usize, PartVertices)>,
        joint_of: &HashMap<usize, usize>,
        rest: &[DMat4],
        skin: usize,
    ) -> std::result::Result<Option<usize>, String> {
        let node = self.node(m);
        let Some(mesh) = node.mesh.as_ref() else {
            return Ok(None);
        };
        let deformer = skin_deformer(mesh);
        // The joint of every cluster, and its geometry to world at rest.
        let (cluster_joint, cluster_world): (Vec<Option<usize>>, Vec<DMat4>) = match deformer {
            Some(d) => d
                .clusters
                .iter()
                .map(|c| {
                    let j = c
                        .bone_node
                        .as_ref()
                        .and_then(|b| joint_of.get(&(b.element.typed_id as usize)).copied());
                    let m = match j {
                        Some(j) => rest[j] * mat(&c.geometry_to_bone),
                        None => mat(&c.bind_to_world) * mat(&c.geometry_to_bone),
                    };
                    (j, m)
                })
                .unzip(),
            None => (Vec::new(), Vec::new()),
        };
        let geometry_to_world = cluster_world
            .first()
            .copied()
            .unwrap_or_else(|| mat(&node.geometry_to_world));
        if !finite(&geometry_to_world) || cluster_world.iter().any(|m| !finite(m)) {
            return Err(format!(
                "mesh \"{}\" has a degenerate transform",
                node.element.name
            ));
        }
        // The joint a rigid mesh hangs from.
        let rigid_joint = {
            let mut p = self.parent(m);
            let mut found = 0;
            while let Some(q) = p {
                if let Some(&j) = joint_of.get(&q) {
                    found = j;
                    break;
                }
                p = self.parent(q);
            }
            found
        };
        let place = Placement {
            // Normals go through each transform's inverse transpose,
            // blended by the same weights.
            cluster_normal: cluster_world
                .iter()
                .map(|m| m.inverse().transpose())
                .collect(),
            cluster_world,
            cluster_joint,
            geometry_normal: geometry_to_world.inverse().transpose(),
            geometry_to_world,
            rigid_joint,
        };
        if !mesh.vertex_position.exists {
            return Ok(None);
        }
        let has_uv = mesh.vertex_uv.exists;
        let shared = self.shared;
        let mut primitives = Vec::new();
        for (p, (corners, indices)) in parts {
            if corners.is_empty() {
                continue;
            }
            let nv = corners.len();
            self.vertices += nv;
            if self.vertices > MAX_VERTICES {
                return Err(format!(
                    "the meshes have more than {MAX_VERTICES} vertices; not supported"
                ));
            }
            // The attributes written straight into the buffer, each its
            // own view (a million vertices: no list in between), by the
            // workers, each a run of the vertices.
            let sizes = [12, 12, if has_uv { 8 } else { 0 }, 8, 16];
            let mut offsets = [0usize; 5];
            let at = self.bin.take(sizes.iter().sum::<usize>() * nv);
            let mut end = at.start;
            for (o, size) in offsets.iter_mut().zip(sizes) {
                *o = end;
                end += size * nv;
            }
            let region = &mut self.bin.bytes[at];
            let (pos, region) = region.split_at_mut(12 * nv);
            let (nor, region) = region.split_at_mut(12 * nv);
            let (uv, region) = region.split_at_mut(sizes[2] * nv);
            let (joints, weights) = region.split_at_mut(8 * nv);
            let run = run_len(nv);
            let mut uv_runs = uv.chunks_mut(8 * run);
            let runs: Vec<VertexRun<'_>> = corners
                .chunks(run)
                .zip(pos.chunks_mut(12 * run))
                .zip(nor.chunks_mut(12 * run))
                .zip(joints.chunks_mut(8 * run))
                .zip(weights.chunks_mut(16 * run))
                .map(|((((corners, pos), nor), joints), weights)| VertexRun {
                    corners,
                    pos,
                    nor,
                    uv: uv_runs.next().unwrap_or_default(),
                    joints,
                    weights,
                })
                .collect();
            let bounds =
                on_threads_mut(runs, |run| fill_vertices(mesh_of(shared, m), &place, run))?;
            let (mut min, mut max) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
            for (lo, hi) in bounds {
                min = min.min(lo);
                max = max.max(hi);
            }
            let material = mesh
                .materials
                .get(mesh.material_parts[p].index as usize)
                .map(|mat| self.material(mat));
            let mut accessor = |k: usize, kind: &str, component: u32| {
                let view = self.view(offsets[k], sizes[k] * nv, Some(34962));
                self.push_accessor(json!({
                    "bufferView": view,
                    "componentType": component,
                    "count": nv,
                    "type": kind,
                }))
            };
            let position = accessor(0, "VEC3", 5126);
            let normal = accessor(1, "VEC3", 5126);
            let uv = has_uv.then(|| accessor(2, "VEC2", 5126));
            let joints = accessor(3, "VEC4", 5123);
            let weights = accessor(4, "VEC4", 5126);
            self.root["accessors"][position]["min"] = json!(min.to_array());
            self.root["accessors"][position]["max"] = json!(max.to_array());
            let mut attributes = json!({
                "POSITION": position,
                "NORMAL": normal,
                "JOINTS_0": joints,
                "WEIGHTS_0": weights,
            });
            if let Some(uv) = uv {
                attributes["TEXCOORD_0"] = json!(uv);
            }
            let indices = self.push_indices(&indices);
            let mut primitive = json!({"attributes": attributes, "indices": indices, "mode": 4});
            if let Some(mat) = material {
                primitive["material"] = json!(mat);
            }
            primitives.push(primitive);
        }
        if primitives.is_empty() {
            return Ok(None);
        }
        let mesh_index = append(
            &mut self.root,
            "meshes",
            json!({"name": mesh.element.name.to_string(), "primitives": primitives}),
        );
        Ok(Some(self.push_node(json!({
            "name": node.element.name.to_string(),
            "mesh": mesh_index,
            "skin": skin,
        }))))
    }

    /// The glTF material of an FBX material (written once).
    fn material(&mut self, m: &ufbx::Material) -> usize {
        let key = m.element.typed_id as usize;
        if let Some(&i) = self.materials.get(&key) {
            return i;
        }
        let base = &m.pbr.base_color;
        let mut color = [1.0f32; 4];
        if base.has_value {
            let v = base.value_vec4;
            color = [v.x as f32, v.y as f32, v.z as f32, 1.0];
            if base.value_components >= 4 {
                color[3] = v.w as f32;
            }
        }
        if m.pbr.base_factor.has_value {
            let f = m.pbr.base_factor.value_vec4.x as f32;
            for c in &mut color[..3] {
                *c *= f;
            }
        }
        let texture = base
            .texture
            .as_ref()
            .and_then(|t| self.texture_bytes(t))
            .map(|(data, mime)| self.image(&data, mime));
        if texture.is_some() {
            color = [1.0, 1.0, 1.0, color[3]];
        }
        let color = color.map(|c| {
            if c.is_finite() {
                c.clamp(0.0, 1.0)
            } else {
                1.0
            }
        });
        let roughness = if m.pbr.roughness.has_value {
            m.pbr.roughness.value_vec4.x as f32
        } else {
            1.0
        };
        let roughness = if roughness.is_finite() {
            roughness.clamp(0.0, 1.0)
        } else {
            1.0
        };
        let mut pbr = json!({
            "baseColorFactor": color,
            "metallicFactor": 0.0,
            "roughnessFactor": roughness,
        });
        if let Some(t) = texture {
            pbr["baseColorTexture"] = json!({"index": t});
        }
        let mut material = json!({"name": m.element.name.to_string(), "pbrMetallicRoughness": pbr});
        if color[3] < 1.0 {
            material["alphaMode"] = json!("BLEND");
        }
        let i = append(&mut self.root, "materials", material);
        self.materials.insert(key, i);
        i
    }

    /// A texture's image bytes and MIME type: embedded in the FBX, or a
    /// file of its name beside it; PNG and JPEG only.
    fn texture_bytes(&self, t: &ufbx::Texture) -> Option<(Vec<u8>, &'static str)> {
        let mut data: Vec<u8> = t.content.to_vec();
        if data.is_empty()
            && let Some(v) = t.video.as_ref()
        {
            data = v.content.to_vec();
        }
        if data.is_empty()
            && let Some(dir) = self.beside
        {
            for name in [&t.relative_filename, &t.filename, &t.absolute_filename] {
                let name = name.replace('\\', "/");
                let Some(file) = name.rsplit('/').next().filter(|f| !f.is_empty()) else {
                    continue;
                };
                if let Ok(d) = std::fs::read(dir.join(file)) {
                    data = d;
                    break;
                }
            }
        }
        let mime = if data.starts_with(b"\x89PNG") {
            "image/png"
        } else if data.starts_with(&[0xFF, 0xD8, 0xFF]) {
            "image/jpeg"
        } else {
            return None;
        };
        Some((data, mime))
    }

    /// An image in the buffer and a texture on it; the texture's index.
    fn image(&mut self, data: &[u8], mime: &str) -> usize {
        let view = self.push_data(data, None);
        let image = append(
            &mut self.root,
            "images",
            json!({"bufferView": view, "mimeType": mime}),
        );
        append(&mut self.root, "textures", json!({"source": image}))
    }

    /// Empty lists out (the validator warns of them).
    fn tidy(&mut self) {
        if let Some(obj) = self.root.as_object_mut() {
            obj.retain(|_, v| !v.as_array().is_some_and(Vec::is_empty));
        }
    }
}

/// A control point `p` (and its normal `n`) at rest in world space, as it
/// is skinned: moved by each of its clusters' transforms (`world`; the
/// normal by `normal`, their inverse transposes), blended by its weights.
/// None when it weighs nothing.
fn skinned(
    d: &ufbx::SkinDeformer,
    point: usize,
    p: DVec3,
    n: DVec3,
    world: &[DMat4],
    normal: &[DMat4],
) -> Option<(DVec3, DVec3)> {
    let v = d.vertices.get(point)?;
    let begin = v.weight_begin as usize;
    let end = begin.saturating_add(v.num_weights as usize);
    let (mut sum_p, mut sum_n) = (DVec3::ZERO, DVec3::ZERO);
    let mut total = 0.0;
    for w in d.weights.get(begin..end)? {
        let i = w.cluster_index as usize;
        let (Some(m), Some(nm)) = (world.get(i), normal.get(i)) else {
            continue;
        };
        if w.weight.is_finite() && w.weight > 0.0 {
            sum_p += m.transform_point3(p) * w.weight;
            sum_n += nm.transform_vector3(n) * w.weight;
            total += w.weight;
        }
    }
    (total > 0.0).then(|| (sum_p / total, sum_n / total))
}

/// The four heaviest weights of a control point, normalised; a point
/// that weighs nothing is given wholly to `fallback`.
fn vertex_weights(
    d: &ufbx::SkinDeformer,
    point: usize,
    cluster_joint: &[Option<usize>],
    fallback: usize,
) -> ([u16; 4], [f32; 4]) {
    // Most points have a few weights: those are summed per joint on the
    // stack, more than `SMALL` go to the heap.
    const SMALL: usize = 16;
    let mut small = [(0usize, 0f64); SMALL];
    let mut count = 0;
    let mut more: Vec<(usize, f64)> = Vec::new();
    if let Some(v) = d.vertices.get(point) {
        let begin = v.weight_begin as usize;
        let end = begin.saturating_add(v.num_weights as usize);
        for w in d.weights.get(begin..end).unwrap_or(&[]) {
            let Some(Some(j)) = cluster_joint.get(w.cluster_index as usize) else {
                continue;
            };
            if !(w.weight.is_finite() && w.weight > 0.0) {
                continue;
            }
            let found = small[..count]
                .iter_mut()
                .chain(more.iter_mut())
                .find(|(k, _)| k == j);
            match found {
                Some(b) => b.1 += w.weight,
                None if count < SMALL => {
                    small[count] = (*j, w.weight);
                    count += 1;
                }
                None => more.push((*j, w.weight)),
            }
        }
    }
    let by_weight = |a: &(usize, f64), b: &(usize, f64)| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0));
    let best: &[(usize, f64)] = if more.is_empty() {
        let best = &mut small[..count];
        best.sort_unstable_by(by_weight);
        &best[..count.min(4)]
    } else {
        more.extend_from_slice(&small[..count]);
        more.sort_unstable_by(by_weight);
        &more[..4]
    };
    let sum: f64 = best.iter().map(|b| b.1).sum();
    if best.is_empty() || sum <= 0.0 {
        return ([fallback as u16, 0, 0, 0], [1.0, 0.0, 0.0, 0.0]);
    }
    let mut joints = [0u16; 4];
    let mut weights = [0f32; 4];
    for (k, &(j, w)) in best.iter().enumerate() {
        joints[k] = j as u16;
        weights[k] = (w / sum) as f32;
    }
    // The float sum exactly 1 (the validator checks it).
    let rest: f32 = weights[1..].iter().sum();
    weights[0] = 1.0 - rest;
    (joints, weights)
}

/// Writes `values` little-endian at the start of `out` (a fixed count:
/// plain stores, no copy call per vertex).
#[inline]
fn put_f32<const N: usize>(out: &mut [u8], values: [f32; N]) {
    for (k, v) in values.into_iter().enumerate() {
        out[4 * k..4 * k + 4].copy_from_slice(&v.to_le_bytes());
    }
}

/// A part's vertices (the corner each is read from) and the vertex of
/// each of its triangles' corners.
type PartVertices = (Vec<u32>, Vec<u32>);

/// The most vertices of one point that a corner's key is compared with
/// before the corner is given a vertex of its own. A point's corners
/// share a few keys (a UV seam, a hard edge); a hostile file whose point
/// has thousands cannot make the search quadratic (its corners are then
/// merged less, the mesh the same).
const MAX_KEYS_PER_POINT: usize = 16;

/// The vertices of one material part of `mesh`: one per distinct
/// (point, normal, UV) of its triangles' corners, numbered as the
/// triangles first use them (the corners are then read nearly in the
/// file's order), as the corner each is read from, and the vertex of each
/// triangle corner. Found in one pass, each point's vertices in a short
/// list (a million corners in milliseconds); a part using few of many
/// points is sorted instead (no list per point of the whole mesh). No
/// hashing: no hash a hostile file could make slow.
fn part_vertices(
    mesh: &ufbx::Mesh,
    part: &ufbx::MeshPart,
) -> std::result::Result<PartVertices, String> {
    let normals = &mesh.vertex_normal;
    let uvs = &mesh.vertex_uv;
    // A corner's normal and UV, as one number.
    let rest = |c: u32| {
        let c = c as usize;
        let n = if normals.exists {
            normals.indices[c]
        } else {
            0
        };
        let u = if uvs.exists { uvs.indices[c] } else { 0 };
        (u64::from(n) << 32) | u64::from(u)
    };
    let points = mesh.vertex_position.values.count;
    let n = part.num_triangles.saturating_mul(3);
    if points > 2 * n + 1024 {
        return Ok(sorted_vertices(mesh, &triangle_corners(mesh, part)?, rest));
    }
    const NONE: u32 = u32::MAX;
    let points_in = &mesh.vertex_position.indices;
    // Per point its last vertex; per vertex the point's one before it.
    let mut head = vec![NONE; points];
    let mut before: Vec<u32> = Vec::with_capacity(n);
    let mut corners: Vec<u32> = Vec::with_capacity(n);
    let mut vertex_of: Vec<u32> = Vec::with_capacity(n);
    let mut corner = |c: u32| -> std::result::Result<(), String> {
        let p = points_in[c as usize] as usize;
        let Some(last) = head.get_mut(p) else {
            return Err("a corner names a point outside the mesh".into());
        };
        let key = rest(c);
        let mut v = *last;
        let mut found = None;
        for _ in 0..MAX_KEYS_PER_POINT {
            if v == NONE {
                break;
            }
            if rest(corners[v as usize]) == key {
                found = Some(v);
                break;
            }
            v = before[v as usize];
        }
        let v = found.unwrap_or_else(|| {
            let new = corners.len() as u32;
            corners.push(c);
            before.push(*last);
            *last = new;
            new
        });
        vertex_of.push(v);
        Ok(())
    };
    for_each_triangle_corner(mesh, part, &mut corner)?;
    Ok((corners, vertex_of))
}

/// The corners of a part's triangles (its faces triangulated), three per
/// triangle, each given to `f` in order.
fn for_each_triangle_corner(
    mesh: &ufbx::Mesh,
    part: &ufbx::MeshPart,
    mut f: impl FnMut(u32) -> std::result::Result<(), String>,
) -> std::result::Result<(), String> {
    let mut tri = Vec::new();
    let mut count = 0usize;
    for &face_index in part.face_indices.iter() {
        let Some(&face) = mesh.faces.get(face_index as usize) else {
            continue;
        };
        if face.num_indices == 3 {
            tri.clear();
            tri.extend(face.index_begin..face.index_begin + 3);
        } else {
            ufbx::triangulate_face_vec(&mut tri, mesh, face);
        }
        for &c in tri.iter() {
            if c as usize >= mesh.num_indices {
                return Err("a face names a corner outside the mesh".into());
            }
            count += 1;
            if count >= u32::MAX as usize {
                return Err("a mesh with more corners than supported".into());
            }
            f(c)?;
        }
    }
    Ok(())
}

/// The corners of a part's triangles, three per triangle
/// ([`for_each_triangle_corner`]).
fn triangle_corners(
    mesh: &ufbx::Mesh,
    part: &ufbx::MeshPart,
) -> std::result::Result<Vec<u32>, String> {
    let mut corners: Vec<u32> = Vec::with_capacity(part.num_triangles * 3);
    for_each_triangle_corner(mesh, part, |c| {
        corners.push(c);
        Ok(())
    })?;
    Ok(corners)
}

/// [`part_vertices`] by sorting the corners by (point, `rest`, order),
/// for a part that uses few of its mesh's points.
fn sorted_vertices(
    mesh: &ufbx::Mesh,
    tri_corners: &[u32],
    rest: impl Fn(u32) -> u64,
) -> PartVertices {
    let points_in = &mesh.vertex_position.indices;
    let n = tri_corners.len();
    let point: Vec<u32> = tri_corners.iter().map(|&c| points_in[c as usize]).collect();
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by_key(|&s| (point[s as usize], rest(tri_corners[s as usize]), s));
    let mut group = vec![0u32; n];
    let mut first: Vec<u32> = Vec::new();
    let mut last = None;
    for &s in &order {
        let c = tri_corners[s as usize];
        let k = (point[s as usize], rest(c));
        if last != Some(k) {
            first.push(c);
            last = Some(k);
        }
        group[s as usize] = (first.len() - 1) as u32;
    }
    // Renumbered as the triangles first use them.
    let mut vertex = vec![u32::MAX; first.len()];
    let mut corners: Vec<u32> = Vec::with_capacity(first.len());
    for g in &mut group {
        let v = &mut vertex[*g as usize];
        if *v == u32::MAX {
            *v = corners.len() as u32;
            corners.push(first[*g as usize]);
        }
        *g = *v;
    }
    (corners, group)
}

/// The skin deformer a mesh is drawn by: its first with clusters.
fn skin_deformer(mesh: &ufbx::Mesh) -> Option<&ufbx::SkinDeformer> {
    mesh.skin_deformers
        .iter()
        .find(|d| d.clusters.count > 0)
        .map(|d| &**d)
}

/// The mesh of node `m` (which [`Converter::write_mesh`] has checked has
/// one), as a worker thread reads it from the shared scene.
fn mesh_of(scene: &ufbx::SceneRoot, m: usize) -> &ufbx::Mesh {
    scene.nodes[m].mesh.as_ref().expect("a mesh node")
}

/// What moves a mesh's vertices from their bind onto the rest, in plain
/// data that the worker threads share.
struct Placement {
    /// The joint of each skin cluster (None: a cluster on no joint).
    cluster_joint: Vec<Option<usize>>,
    /// Each cluster's geometry to world at rest, and its inverse
    /// transpose for normals.
    cluster_world: Vec<DMat4>,
    cluster_normal: Vec<DMat4>,
    /// For vertices no cluster weighs (and meshes without a skin).
    geometry_to_world: DMat4,
    geometry_normal: DMat4,
    rigid_joint: usize,
}

/// A run of a primitive's vertices (the corner each is read from) and
/// where its attributes go in the buffer (`uv` empty without UVs).
struct VertexRun<'a> {
    corners: &'a [u32],
    pos: &'a mut [u8],
    nor: &'a mut [u8],
    uv: &'a mut [u8],
    joints: &'a mut [u8],
    weights: &'a mut [u8],
}

/// Writes a run of vertices: each moved from its bind onto the rest (by
/// its clusters' transforms, blended by its weights), its normal, UV
/// (V flipped), four heaviest joints and weights. The run's bounds.
fn fill_vertices(
    mesh: &ufbx::Mesh,
    place: &Placement,
    run: VertexRun<'_>,
) -> std::result::Result<(Vec3, Vec3), String> {
    let deformer = skin_deformer(mesh);
    let positions_in = &mesh.vertex_position;
    let normals_in = &mesh.vertex_normal;
    let uvs_in = &mesh.vertex_uv;
    let mut min = Vec3::INFINITY;
    let mut max = Vec3::NEG_INFINITY;
    for (i, &c) in run.corners.iter().enumerate() {
        let c = c as usize;
        let point = mesh.vertex_indices[c] as usize;
        let p = positions_in[c];
        let p = DVec3::new(p.x, p.y, p.z);
        let n = if normals_in.exists {
            let n = normals_in[c];
            DVec3::new(n.x, n.y, n.z)
        } else {
            DVec3::ZERO
        };
        let (p, n) = match deformer {
            Some(d) => skinned(d, point, p, n, &place.cluster_world, &place.cluster_normal),
            None => None,
        }
        .unwrap_or_else(|| {
            (
                place.geometry_to_world.transform_point3(p),
                place.geometry_normal.transform_vector3(n),
            )
        });
        let p = p.as_vec3();
        if !p.is_finite() {
            return Err(format!(
                "mesh \"{}\" has a vertex that is not a number",
                mesh.element.name
            ));
        }
        min = min.min(p);
        max = max.max(p);
        put_f32(&mut run.pos[12 * i..], p.to_array());
        let nn = n.as_vec3().normalize_or_zero();
        let nn = if nn == Vec3::ZERO || !nn.is_finite() {
            Vec3::Y
        } else {
            nn
        };
        put_f32(&mut run.nor[12 * i..], nn.to_array());
        if uvs_in.exists && !run.uv.is_empty() {
            let t = uvs_in[c];
            put_f32(&mut run.uv[8 * i..], [t.x as f32, 1.0 - t.y as f32]);
        }
        let (j4, w4) = match deformer {
            Some(d) => vertex_weights(d, point, &place.cluster_joint, place.rigid_joint),
            None => ([place.rigid_joint as u16, 0, 0, 0], [1.0, 0.0, 0.0, 0.0]),
        };
        for (k, j) in j4.iter().enumerate() {
            run.joints[8 * i + 2 * k..8 * i + 2 * k + 2].copy_from_slice(&j.to_le_bytes());
        }
        put_f32(&mut run.weights[16 * i..], w4);
    }
    Ok((min, max))
}

/// The glTF buffer being written: zeroed memory taken at about its final
/// size up front (`vec![0; n]`, the system's zero pages, mapped in by
/// whoever first writes them: the mesh workers, at once), and how much of
/// it is used. Filling memory fresh from the system costs more here than
/// converting what goes in it.
#[derive(Default)]
struct Buffer {
    bytes: Vec<u8>,
    used: usize,
}

impl Buffer {
    fn with_room(bytes: usize) -> Self {
        Buffer {
            bytes: vec![0; bytes],
            used: 0,
        }
    }

    /// `len` more bytes, 4-byte aligned: where they lie in `bytes`.
    fn take(&mut self, len: usize) -> std::ops::Range<usize> {
        let start = self.used.next_multiple_of(4);
        let end = start + len;
        if end > self.bytes.len() {
            self.bytes.resize(end.max(2 * self.bytes.len()), 0);
        }
        self.used = end;
        start..end
    }

    fn into_vec(mut self) -> Vec<u8> {
        self.bytes.truncate(self.used);
        self.bytes
    }
}
