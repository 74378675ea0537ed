//! Reads the animation of a glTF file back into a [`Motion`]: the joints of
//! the first skin (or every node without a mesh), their rest transforms, and
//! the first animation sampled at its key times. Used by `diff` and by the
//! round-trip tests, so it accepts any glTF, not only fingerwalk's.

use std::path::Path;

use fingerwalk_core::{Joint, Motion, Quat, Skeleton, Vec3};

use crate::{Error, Result};

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Read {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Reads a `.glb` or `.gltf` (with its external buffers) as a motion.
pub fn read_file(path: &Path) -> Result<Motion> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| bad(path, e.to_string()))?;
    let mut buffers = Vec::new();
    for buffer in gltf.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| bad(path, "the GLB has no BIN chunk"))?,
            gltf::buffer::Source::Uri(uri) => {
                if uri.starts_with("data:") {
                    return Err(bad(path, "data: URIs are not supported"));
                }
                let p = path.parent().unwrap_or(Path::new(".")).join(uri);
                std::fs::read(&p).map_err(|source| Error::Io { path: p, source })?
            }
        };
        if data.len() < buffer.length() {
            return Err(bad(
                path,
                format!("buffer {} is shorter than its byteLength", buffer.index()),
            ));
        }
        buffers.push(data);
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    from_document(&gltf.document, &buffers, &name).map_err(|m| bad(path, m))
}

fn from_document(doc: &gltf::Document, buffers: &[Vec<u8>], name: &str) -> Result<Motion, String> {
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let mut parent = vec![None; nodes.len()];
    for n in &nodes {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    // Joint set: the first skin's joints, else every node without a mesh.
    let joint_set: Vec<usize> = match doc.skins().next() {
        Some(skin) => skin.joints().map(|j| j.index()).collect(),
        None => nodes
            .iter()
            .filter(|n| n.mesh().is_none())
            .map(|n| n.index())
            .collect(),
    };
    if joint_set.is_empty() {
        return Err("no joints (no skin and no nodes)".into());
    }
    let in_set = |i: usize| joint_set.contains(&i);
    // Topological order: depth first from the roots of the joint set.
    let mut order = Vec::new();
    let roots: Vec<usize> = joint_set
        .iter()
        .copied()
        .filter(|&j| parent[j].is_none_or(|p| !in_set(p)))
        .collect();
    if roots.len() != 1 {
        return Err(format!(
            "the joints have {} roots; one is needed",
            roots.len()
        ));
    }
    let mut stack = vec![roots[0]];
    while let Some(j) = stack.pop() {
        order.push(j);
        let kids: Vec<usize> = nodes[j]
            .children()
            .map(|c| c.index())
            .filter(|&c| in_set(c))
            .collect();
        stack.extend(kids.into_iter().rev());
    }
    let index_of = |node: usize| order.iter().position(|&o| o == node);
    let mut joints = Vec::with_capacity(order.len());
    let mut rest_t = Vec::new();
    let mut rest_r = Vec::new();
    for &n in &order {
        let (t, r, s) = nodes[n].transform().decomposed();
        if s.iter().any(|v| (v - 1.0).abs() > 1e-4) {
            return Err(format!("joint node {} has a scale; not supported", n));
        }
        joints.push(Joint {
            name: nodes[n].name().unwrap_or("").to_string(),
            parent: parent[n].and_then(index_of),
            offset: Vec3::from(t),
            end_site: None,
        });
        rest_t.push(Vec3::from(t));
        rest_r.push(Quat::from_array(r));
    }
    let skeleton = Skeleton::new(joints).map_err(|e| e.to_string())?;
    let nj = order.len();

    let anim = doc.animations().next().ok_or("no animation")?;
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(|v| v.as_slice());
    // Key times: those of the channel with the most keys.
    let mut times: Vec<f32> = Vec::new();
    for ch in anim.channels() {
        let t: Vec<f32> = ch
            .reader(get)
            .read_inputs()
            .ok_or("a channel has no input")?
            .collect();
        if t.len() > times.len() {
            times = t;
        }
    }
    if times.is_empty() {
        return Err("the animation has no keys".into());
    }
    let frames = times.len();
    let fps = if frames > 1 {
        let f = (frames - 1) as f32 / (times[frames - 1] - times[0]);
        if (f - f.round()).abs() < 1e-3 {
            f.round()
        } else {
            f
        }
    } else {
        30.0
    };
    let mut translations: Vec<Vec3> = (0..frames).flat_map(|_| rest_t.iter().copied()).collect();
    let mut rotations: Vec<Quat> = (0..frames).flat_map(|_| rest_r.iter().copied()).collect();
    for ch in anim.channels() {
        let Some(j) = index_of(ch.target().node().index()) else {
            continue;
        };
        let reader = ch.reader(get);
        let input: Vec<f32> = reader
            .read_inputs()
            .ok_or("a channel has no input")?
            .collect();
        match reader.read_outputs().ok_or("a channel has no output")? {
            gltf::animation::util::ReadOutputs::Translations(it) => {
                let v: Vec<Vec3> = it.map(Vec3::from).collect();
                for (f, &t) in times.iter().enumerate() {
                    translations[f * nj + j] = sample(&input, &v, t, |a, b, s| a.lerp(b, s))?;
                }
            }
            gltf::animation::util::ReadOutputs::Rotations(it) => {
                let v: Vec<Quat> = it
                    .into_f32()
                    .map(|q| Quat::from_array(q).normalize())
                    .collect();
                for (f, &t) in times.iter().enumerate() {
                    rotations[f * nj + j] = sample(&input, &v, t, |a, b, s| a.slerp(b, s))?;
                }
            }
            _ => {}
        }
    }
    let name = anim.name().unwrap_or(name).to_string();
    Motion::new(name, fps, skeleton, translations, rotations).map_err(|e| e.to_string())
}

/// Linear sampling of keyed values at time `t` (clamped at the ends).
fn sample<T: Copy>(
    input: &[f32],
    values: &[T],
    t: f32,
    lerp: impl Fn(T, T, f32) -> T,
) -> Result<T, String> {
    if input.is_empty() || values.len() < input.len() {
        return Err(
            "a sampler has fewer outputs than inputs (only LINEAR and STEP are supported)".into(),
        );
    }
    let i = input.partition_point(|&x| x <= t);
    if i == 0 {
        return Ok(values[0]);
    }
    if i >= input.len() {
        return Ok(values[input.len() - 1]);
    }
    let (t0, t1) = (input[i - 1], input[i]);
    let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    Ok(lerp(values[i - 1], values[i], s))
}
