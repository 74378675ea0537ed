//! A user's character as tests make it, with what real rigs have and
//! fingerwalk's own exports do not: a `Body` joint between the root and the
//! hips that carries the legs and a mesh (RobotExpressive's layout), a node
//! that is no joint between two joints (`SpineOffset`, turned and moved,
//! carrying a mesh), and meshes parented to nodes below joints
//! (`HeadGroup/HeadBox`), besides the skinned body of fingerwalk's writer.
//! And the world position of every node of a `.glb` at its animation's
//! keys ([`node_world_positions`]), fingerwalk's own reading of a file
//! that clients are compared with.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fingerwalk_core::{Joint, Motion, Quat, Skeleton, Vec3, bvh};
use fingerwalk_exporters::gltf_writer;
use glam::Mat4;
use serde_json::{Value, json};

use crate::walking_bvh;

/// The names of the mesh nodes [`odd_rig`] adds (each a node of its own,
/// none a joint of the skin).
pub const ODD_RIG_MESHES: [&str; 3] = ["PelvisBox", "SpineOffset", "HeadBox"];

/// The JSON and BIN chunks of a `.glb`.
pub fn glb_chunks(bytes: &[u8]) -> (Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    assert_eq!(&bytes[..4], b"glTF", "not a .glb");
    let json_len = word(12) as usize;
    let json = serde_json::from_slice(&bytes[20..20 + json_len]).expect("GLB JSON");
    let bin_at = 20 + json_len;
    let bin = if bytes.len() > bin_at + 8 {
        let len = word(bin_at) as usize;
        bytes[bin_at + 8..bin_at + 8 + len].to_vec()
    } else {
        Vec::new()
    };
    (json, bin)
}

/// A `.glb` of `json` and `bin` (the first buffer's length set).
pub fn glb_bytes(json: &mut Value, mut bin: Vec<u8>) -> Vec<u8> {
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    json["buffers"][0]["byteLength"] = json!(bin.len());
    let mut text = serde_json::to_vec(json).expect("JSON");
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// A node's local transform.
fn node_matrix(node: &Value) -> Mat4 {
    let f = |key: &str, default: &[f32]| -> Vec<f32> {
        node.get(key)
            .and_then(Value::as_array)
            .map(|a| a.iter().map(|v| v.as_f64().unwrap_or(0.0) as f32).collect())
            .unwrap_or_else(|| default.to_vec())
    };
    if node.get("matrix").is_some() {
        return Mat4::from_cols_slice(&f("matrix", &[]));
    }
    let t = f("translation", &[0.0; 3]);
    let r = f("rotation", &[0.0, 0.0, 0.0, 1.0]);
    let s = f("scale", &[1.0; 3]);
    Mat4::from_scale_rotation_translation(
        Vec3::from_slice(&s),
        Quat::from_slice(&r).normalize(),
        Vec3::from_slice(&t),
    )
}

fn set_trs(node: &mut Value, m: Mat4) {
    let (_, r, t) = m.to_scale_rotation_translation();
    node["translation"] = json!(t.to_array());
    node["rotation"] = json!(r.normalize().to_array());
}

/// The fixture's skeleton (`walking_bvh`) with a `Body` joint between
/// `joint_Root` and `Hips` that the legs hang on, at rest (one frame).
fn body_skeleton_rest() -> Motion {
    let m = bvh::parse(&walking_bvh(2), "rig", bvh::ReadOptions::default()).expect("fixture");
    let src = m.skeleton().joints();
    let hips = m.skeleton().find("Hips").expect("Hips");
    let body_offset = src[hips].offset + Vec3::new(0.0, 0.04, 0.02);
    let mut joints: Vec<Joint> = Vec::with_capacity(src.len() + 1);
    // Old index -> new index: Body goes in right after the root.
    let new_index = |j: usize| if j == 0 { 0 } else { j + 1 };
    for (j, joint) in src.iter().enumerate() {
        if j == 1 {
            joints.push(Joint {
                name: "Body".into(),
                parent: Some(0),
                offset: body_offset,
                end_site: None,
            });
        }
        let mut joint = joint.clone();
        joint.parent = joint.parent.map(new_index);
        if j == hips {
            joint.parent = Some(1);
            joint.offset = src[hips].offset - body_offset;
        } else if joint.name.starts_with("UpperLeg") {
            // Beside the hips, on the Body (as RobotExpressive's legs).
            joint.parent = Some(1);
            joint.offset += src[hips].offset - body_offset;
        }
        joints.push(joint);
    }
    let sk = Skeleton::new(joints).expect("skeleton");
    let t: Vec<Vec3> = sk.joints().iter().map(|j| j.offset).collect();
    let r = vec![Quat::IDENTITY; sk.len()];
    Motion::new("rest", 30.0, sk, t, r).expect("rest motion")
}

/// An axis-aligned box mesh of half size `h` appended to `json` and `bin`;
/// its index.
fn push_box(json: &mut Value, bin: &mut Vec<u8>, h: f32) -> usize {
    let mut positions = Vec::new();
    for i in 0..8u32 {
        let c = |bit: u32| if i & bit == 0 { -h } else { h };
        positions.extend_from_slice(&[c(1), c(2), c(4)]);
    }
    let faces: [[u16; 4]; 6] = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let indices: Vec<u16> = faces
        .iter()
        .flat_map(|[a, b, c, d]| [*a, *b, *c, *a, *c, *d])
        .collect();
    let mut view = |bytes: Vec<u8>, target: u32| -> usize {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let views = json["bufferViews"].as_array_mut().expect("bufferViews");
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len(), "target": target}));
        bin.extend_from_slice(&bytes);
        views.len() - 1
    };
    let pos_view = view(
        positions.iter().flat_map(|v| v.to_le_bytes()).collect(),
        34962,
    );
    let idx_view = view(
        indices.iter().flat_map(|v| v.to_le_bytes()).collect(),
        34963,
    );
    let accessors = json["accessors"].as_array_mut().expect("accessors");
    accessors.push(
        json!({"bufferView": pos_view, "componentType": 5126, "count": 8, "type": "VEC3",
        "min": [-h, -h, -h], "max": [h, h, h]}),
    );
    accessors.push(
        json!({"bufferView": idx_view, "componentType": 5123, "count": indices.len(), "type": "SCALAR"}),
    );
    let (pos, idx) = (accessors.len() - 2, accessors.len() - 1);
    let meshes = json["meshes"].as_array_mut().expect("meshes");
    meshes.push(json!({"name": format!("box{}", meshes.len()),
        "primitives": [{"attributes": {"POSITION": pos}, "indices": idx, "material": 0}]}));
    meshes.len() - 1
}

/// Adds `node` to `json` as a child of node `parent`; its index.
fn add_child(json: &mut Value, parent: usize, node: Value) -> usize {
    let nodes = json["nodes"].as_array_mut().expect("nodes");
    nodes.push(node);
    let i = nodes.len() - 1;
    match nodes[parent]["children"].as_array_mut() {
        Some(c) => c.push(json!(i)),
        None => nodes[parent]["children"] = json!([i]),
    }
    i
}

fn node_index(json: &Value, name: &str) -> usize {
    json["nodes"]
        .as_array()
        .and_then(|n| n.iter().position(|n| n["name"] == name))
        .unwrap_or_else(|| panic!("no node {name}"))
}

/// Writes the odd rig (see the module) as `dir/odd_rig.glb`: fingerwalk's
/// own export of the fixture's skeleton with a `Body` joint (a skin, a
/// skinned body mesh), then `SpineOffset` put between `Spine` and `Chest`
/// (not a joint; turned 30 degrees and moved 3 cm, `Chest` moved back so
/// that the rest pose, and the inverse bind matrices, stay as they were)
/// with a box mesh, a box on `Body` (`PelvisBox`) and one on a group node
/// under `Head` (`HeadGroup/HeadBox`). Its animations are dropped.
pub fn odd_rig(dir: &Path) -> PathBuf {
    let rest = body_skeleton_rest();
    let bytes = gltf_writer::to_glb(&rest).expect("write the rig");
    let (mut json, mut bin) = glb_chunks(&bytes);
    if let Some(obj) = json.as_object_mut() {
        obj.remove("animations");
    }
    // The skinned body's node is named `Body` too: the joint keeps the name.
    for node in json["nodes"].as_array_mut().expect("nodes") {
        if node.get("skin").is_some() {
            node["name"] = json!("SkinnedBody");
        }
    }
    let (spine, chest) = (node_index(&json, "Spine"), node_index(&json, "Chest"));
    let offset = Mat4::from_rotation_translation(
        Quat::from_rotation_z(30f32.to_radians()),
        Vec3::new(0.0, 0.03, 0.01),
    );
    let chest_local = node_matrix(&json["nodes"][chest]);
    let spine_box = push_box(&mut json, &mut bin, 0.06);
    let so = add_child(
        &mut json,
        spine,
        json!({"name": "SpineOffset", "mesh": spine_box}),
    );
    set_trs(&mut json["nodes"][so], offset);
    // Chest hangs on SpineOffset now, at the same place.
    let kids = json["nodes"][spine]["children"]
        .as_array_mut()
        .expect("children");
    kids.retain(|c| c.as_u64() != Some(chest as u64));
    json["nodes"][so]["children"] = json!([chest]);
    set_trs(&mut json["nodes"][chest], offset.inverse() * chest_local);

    let body = node_index(&json, "Body");
    let pelvis_box = push_box(&mut json, &mut bin, 0.1);
    add_child(
        &mut json,
        body,
        json!({"name": "PelvisBox", "mesh": pelvis_box, "translation": [0.0, -0.02, 0.05]}),
    );
    let head = node_index(&json, "Head");
    let group = add_child(
        &mut json,
        head,
        json!({"name": "HeadGroup", "translation": [0.0, 0.08, 0.0],
               "rotation": Quat::from_rotation_x(0.4).to_array()}),
    );
    let head_box = push_box(&mut json, &mut bin, 0.08);
    add_child(
        &mut json,
        group,
        json!({"name": "HeadBox", "mesh": head_box, "translation": [0.0, 0.02, 0.03]}),
    );
    let path = dir.join("odd_rig.glb");
    std::fs::write(&path, glb_bytes(&mut json, bin)).expect("write odd_rig.glb");
    path
}

/// The world position of every named node of the `.glb` at `path` at key
/// `k` of its first animation, for each `k` in `keys` (glTF space; the
/// file's own scene graph, every node evaluated: joints, groups, meshes).
pub fn node_world_positions(path: &Path, keys: &[usize]) -> Vec<BTreeMap<String, Vec3>> {
    let bytes = std::fs::read(path).expect("read the .glb");
    let gltf = gltf::Gltf::from_slice(&bytes).expect("gltf reads the file");
    let blob = gltf.blob.clone();
    let doc = gltf.document;
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let mut parent = vec![None; nodes.len()];
    for n in &nodes {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    let anim = doc.animations().next().expect("an animation");
    let mut out = Vec::new();
    for &k in keys {
        let mut local: Vec<(Vec3, Quat, Vec3)> = nodes
            .iter()
            .map(|n| {
                let (t, r, s) = n.transform().decomposed();
                (Vec3::from(t), Quat::from_array(r), Vec3::from(s))
            })
            .collect();
        for ch in anim.channels() {
            let reader = ch.reader(|b| (b.index() == 0).then_some(blob.as_deref()).flatten());
            let n = ch.target().node().index();
            match reader.read_outputs().expect("outputs") {
                gltf::animation::util::ReadOutputs::Translations(mut t) => {
                    local[n].0 = Vec3::from(t.nth(k).expect("key"));
                }
                gltf::animation::util::ReadOutputs::Rotations(r) => {
                    local[n].1 = Quat::from_array(r.into_f32().nth(k).expect("key"));
                }
                gltf::animation::util::ReadOutputs::Scales(mut s) => {
                    local[n].2 = Vec3::from(s.nth(k).expect("key"));
                }
                gltf::animation::util::ReadOutputs::MorphTargetWeights(_) => {}
            }
        }
        let mut world: Vec<Option<Mat4>> = vec![None; nodes.len()];
        fn eval(
            n: usize,
            parent: &[Option<usize>],
            local: &[(Vec3, Quat, Vec3)],
            world: &mut Vec<Option<Mat4>>,
        ) -> Mat4 {
            if let Some(m) = world[n] {
                return m;
            }
            let (t, r, s) = local[n];
            let m = Mat4::from_scale_rotation_translation(s, r, t);
            let m = match parent[n] {
                Some(p) => eval(p, parent, local, world) * m,
                None => m,
            };
            world[n] = Some(m);
            m
        }
        let mut frame = BTreeMap::new();
        for n in &nodes {
            let m = eval(n.index(), &parent, &local, &mut world);
            if let Some(name) = n.name() {
                frame.insert(name.to_string(), m.transform_point3(Vec3::ZERO));
            }
        }
        out.push(frame);
    }
    out
}
