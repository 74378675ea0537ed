//! A retargeted motion written into the user's own `.glb`: the file's
//! JSON and binary chunk are kept as they are (meshes, skins, materials,
//! textures, every node) and one animation is written in place of the
//! file's animations, with a channel per joint of the chosen skin's
//! skeleton (its joints and the nodes between them; rotation for every
//! joint, translation for the joints the motion moves), its data
//! appended to the binary chunk. Joint values are turned back into each
//! node's own space (the nodes above the root joint and their scale, see
//! [`crate::character`]).

use std::path::Path;

use fingerwalk_core::{Motion, Quat, Vec3, atomic};
use serde_json::{Value, json};

use crate::character::skin_of;
use crate::gltf_writer::LoopInfo;
use crate::{Error, Result, gltf_reader};

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Character {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// The JSON and BIN chunks of a GLB.
fn chunks(bytes: &[u8]) -> std::result::Result<(&[u8], Option<&[u8]>), String> {
    let word = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    if bytes.get(..4) != Some(b"glTF") {
        return Err("keeping the character's meshes needs a binary glTF (.glb)".into());
    }
    let json_len = word(12).ok_or("truncated GLB")?;
    let json = bytes
        .get(20..20 + json_len)
        .ok_or("truncated GLB JSON chunk")?;
    let bin_at = 20 + json_len;
    let bin = match word(bin_at) {
        Some(len) => Some(
            bytes
                .get(bin_at + 8..bin_at + 8 + len)
                .ok_or("truncated GLB BIN chunk")?,
        ),
        None => None,
    };
    Ok((json, bin))
}

/// Writes `motion` (on the skeleton of `character`'s skin `skin`, as
/// [`crate::character::read_character`] read it) into a copy of
/// `character` at `out`, atomically.
pub fn write(character: &Path, skin: Option<usize>, motion: &Motion, out: &Path) -> Result<()> {
    write_with(character, skin, motion, None, out)
}

/// [`write`], the animation marked as a loop when `loop_info` is given (a
/// walk cycle's N + 1 keys, its `extras` as
/// [`crate::gltf_writer::LoopInfo`] writes them).
pub fn write_with(
    character: &Path,
    skin: Option<usize>,
    motion: &Motion,
    loop_info: Option<&LoopInfo>,
    out: &Path,
) -> Result<()> {
    let bytes = std::fs::read(character).map_err(|source| Error::Io {
        path: character.to_path_buf(),
        source,
    })?;
    let (doc, _) = gltf_reader::parse_document(&bytes, character)?;
    let rig = skin_of(&doc, skin).map_err(|m| bad(character, m))?;
    if rig.skeleton.len() != motion.skeleton().len() {
        return Err(bad(
            character,
            "the motion is not on this character's skeleton",
        ));
    }
    let (json_bytes, bin) = chunks(&bytes).map_err(|m| bad(character, m))?;
    let mut root: Value =
        serde_json::from_slice(json_bytes).map_err(|e| bad(character, e.to_string()))?;
    let mut bin: Vec<u8> = bin.map(<[u8]>::to_vec).unwrap_or_default();
    let has_bin_buffer = root["buffers"]
        .as_array()
        .and_then(|b| b.first())
        .is_some_and(|b| b.get("uri").is_none());
    if !has_bin_buffer {
        if root["buffers"].as_array().is_some_and(|b| !b.is_empty()) {
            return Err(bad(
                character,
                "its first buffer is not the GLB's binary chunk; not supported",
            ));
        }
        root["buffers"] = json!([{"byteLength": 0}]);
    }

    let (scale, above_rot, _) = rig.above.to_scale_rotation_translation();
    let above_inv = rig.above.inverse();
    let frames = motion.frame_count();
    let nj = rig.skeleton.len();
    // A joint's local transform in its node's own space.
    let node_space = |j: usize, t: Vec3, r: Quat| -> ([f32; 3], [f32; 4]) {
        if j == 0 {
            let t = above_inv.transform_point3(t);
            let r = (above_rot.conjugate() * r).normalize();
            (t.to_array(), r.to_array())
        } else {
            ((t / scale.x).to_array(), r.normalize().to_array())
        }
    };

    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let base_view = root["bufferViews"].as_array().map_or(0, Vec::len);
    let base_accessor = root["accessors"].as_array().map_or(0, Vec::len);
    let mut push = |data: &[f32], kind: &str, minmax: Option<(f32, f32)>| -> usize {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let offset = bin.len();
        bin.extend(data.iter().flat_map(|v| v.to_le_bytes()));
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": data.len() * 4}));
        let width = match kind {
            "SCALAR" => 1,
            "VEC3" => 3,
            _ => 4,
        };
        let mut accessor = json!({
            "bufferView": base_view + views.len() - 1,
            "componentType": 5126,
            "count": data.len() / width,
            "type": kind,
        });
        if let Some((min, max)) = minmax {
            accessor["min"] = json!([min]);
            accessor["max"] = json!([max]);
        }
        accessors.push(accessor);
        base_accessor + accessors.len() - 1
    };
    let times: Vec<f32> = (0..frames).map(|f| motion.time_of(f)).collect();
    let input = push(
        &times,
        "SCALAR",
        Some((times[0], times[frames.saturating_sub(1)])),
    );
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for j in 0..nj {
        let node = rig.nodes[j];
        let moves = j == 0 || !motion.translation_is_constant(j);
        let mut prev = Quat::IDENTITY;
        let mut rotations = Vec::with_capacity(frames * 4);
        let mut translations = Vec::with_capacity(frames * 3);
        for f in 0..frames {
            let (t, r) = node_space(j, motion.translations(f)[j], motion.rotations(f)[j]);
            let mut q = Quat::from_array(r);
            if prev.dot(q) < 0.0 {
                q = -q;
            }
            prev = q;
            rotations.extend_from_slice(&q.to_array());
            translations.extend_from_slice(&t);
        }
        let output = push(&rotations, "VEC4", None);
        samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
        channels.push(
            json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": "rotation"}}),
        );
        if moves {
            let output = push(&translations, "VEC3", None);
            samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
            channels.push(
                json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": "translation"}}),
            );
        }
        // An animated node must hold TRS, not a matrix.
        if let Some(m) = root["nodes"][node].get("matrix").and_then(Value::as_array) {
            let cols: Vec<f32> = m
                .iter()
                .filter_map(Value::as_f64)
                .map(|v| v as f32)
                .collect();
            if cols.len() == 16 {
                let (s, r, t) = glam::Mat4::from_cols_slice(&cols).to_scale_rotation_translation();
                let n = &mut root["nodes"][node];
                if let Some(obj) = n.as_object_mut() {
                    obj.remove("matrix");
                }
                n["translation"] = json!(t.to_array());
                n["rotation"] = json!(r.to_array());
                n["scale"] = json!(s.to_array());
            }
        }
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    for (key, items) in [("bufferViews", views), ("accessors", accessors)] {
        match root[key].as_array_mut() {
            Some(list) => list.extend(items),
            None => root[key] = Value::Array(items),
        }
    }
    root["buffers"][0]["byteLength"] = json!(bin.len());
    let mut animation = json!({"name": motion.name(), "samplers": samplers, "channels": channels});
    if let Some(info) = loop_info {
        animation["extras"] = info.value();
    }
    root["animations"] = json!([animation]);
    let json = serde_json::to_vec(&root)?;
    let json_len = json.len().next_multiple_of(4);
    let total = 12 + 8 + json_len + 8 + bin.len();
    let mut glb = Vec::with_capacity(total);
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&(total as u32).to_le_bytes());
    glb.extend_from_slice(&(json_len as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(&json);
    glb.resize(20 + json_len, b' ');
    glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"BIN\0");
    glb.extend_from_slice(&bin);
    atomic::write(out, &glb)?;
    Ok(())
}
