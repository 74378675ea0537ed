//! Reads the animation of a glTF file back into a [`Motion`]: the joints of
//! the first skin (or every node without a mesh), their rest transforms, and
//! the first animation sampled at its key times. Used by `diff` and by the
//! round-trip tests, so it accepts any glTF, not only fingerwalk's. Its
//! [`GltfFile`] is the one loader of `.glb` and `.gltf` files, the user's
//! character's included.

use std::borrow::Cow;
use std::ops::Range;
use std::path::{Path, PathBuf};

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
    GltfFile::read(path)?.motion()
}

/// A `.glb` or `.gltf` in memory with its validated document: the one
/// loader of glTF files (a motion read back, the user's character: its
/// skeleton, its meshes and the copy an animation is written into). Its
/// buffers are read when asked for ([`GltfFile::buffers`]): the skeleton
/// needs none. A GLB's BIN chunk is read where it lies in the file's
/// bytes, never copied (a converted FBX's is tens of MB).
pub struct GltfFile {
    path: PathBuf,
    bytes: Vec<u8>,
    pub(crate) document: gltf::Document,
    /// Where the GLB's BIN chunk lies in `bytes`.
    blob: Option<Range<usize>>,
}

/// The buffers of a document, in its order: the GLB's BIN chunk borrowed
/// from the file's bytes, external buffers read.
pub(crate) type Buffers<'a> = Vec<Cow<'a, [u8]>>;

impl GltfFile {
    /// Reads the file at `path`; one named `.glb` must be a binary glTF.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        if fingerwalk_core::FileKind::Glb.matches(path) {
            check_glb_magic(&bytes).map_err(|m| bad(path, m))?;
        }
        Self::from_bytes(bytes, path)
    }

    /// The bytes of a `.glb` or `.gltf` already in memory (made from
    /// another format, or fuzzed): `path` names the file in messages and
    /// is where external buffer URIs are resolved from.
    pub fn from_bytes(bytes: Vec<u8>, path: &Path) -> Result<Self> {
        let (document, blob) = parse_document(&bytes, path)?;
        Ok(Self {
            path: path.to_path_buf(),
            bytes,
            document,
            blob,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Every buffer of the document (see [`load_buffers`]).
    pub(crate) fn buffers(&self) -> Result<Buffers<'_>> {
        let blob = self.blob.clone().map(|r| &self.bytes[r]);
        load_buffers(&self.document, blob, &self.path)
    }

    /// The file's animation as a motion, named after the file.
    pub fn motion(&self) -> Result<Motion> {
        let buffers = self.buffers()?;
        let name = self
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        from_document(&self.document, &buffers, &name).map_err(|m| bad(&self.path, m))
    }
}

/// A `.glb` that does not start with the `glTF` magic is not a binary glTF
/// at all (a PNG renamed, a truncated download): say so, rather than let
/// the parser fall back to JSON and report "expected value at line 1".
/// Only for files named `.glb`: [`GltfFile::from_bytes`] takes either kind.
fn check_glb_magic(bytes: &[u8]) -> std::result::Result<(), &'static str> {
    match bytes.get(..4) {
        None => Err("not a binary glTF file (shorter than its header)"),
        Some(magic) if magic != b"glTF" => {
            Err("not a binary glTF file (it does not start with \"glTF\")")
        }
        Some(_) => Ok(()),
    }
}

/// Reads the bytes of a `.glb` or `.gltf` as a motion. `path` names the file
/// in messages, gives the motion its name and is where external buffer URIs
/// are resolved from (a GLB with an embedded BIN chunk reads no file). Split
/// from [`read_file`] so the reader can be fuzzed and tested from memory.
pub fn read_slice(bytes: &[u8], path: &Path) -> Result<Motion> {
    GltfFile::from_bytes(bytes.to_vec(), path)?.motion()
}

/// Every buffer of a document: the GLB's BIN chunk (`blob`) or an external
/// file beside `path`, each at least its `byteLength` long.
fn load_buffers<'a>(
    document: &gltf::Document,
    blob: Option<&'a [u8]>,
    path: &Path,
) -> Result<Buffers<'a>> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => {
                Cow::Borrowed(blob.ok_or_else(|| bad(path, "the GLB has no BIN chunk"))?)
            }
            gltf::buffer::Source::Uri(uri) => {
                Cow::Owned(read_external(path, uri, buffer.length())?)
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
    Ok(buffers)
}

/// The validated document of a `.glb` or `.gltf`'s bytes, and the GLB's
/// BIN chunk if it has one; buffers are not read. `path` names the file in
/// messages.
fn parse_document(bytes: &[u8], path: &Path) -> Result<(gltf::Document, Option<Range<usize>>)> {
    check_glb_header(bytes).map_err(|m| bad(path, m))?;
    let e = |e: gltf::Error| bad(path, e.to_string());
    // The JSON, and where the BIN chunk lies in `bytes` (as
    // `gltf::Gltf::from_slice_without_validation` splits them, without
    // its copy of the chunk).
    let (json, blob) = if bytes.starts_with(b"glTF") {
        let glb = gltf::binary::Glb::from_slice(bytes).map_err(e)?;
        let json: gltf::json::Root = gltf::json::deserialize::from_slice(&glb.json)
            .map_err(|j| e(gltf::Error::Deserialize(j)))?;
        let blob = glb.bin.map(|bin| {
            let start = bin.as_ptr() as usize - bytes.as_ptr() as usize;
            start..start + bin.len()
        });
        (json, blob)
    } else {
        let json = gltf::json::deserialize::from_slice(bytes)
            .map_err(|j| e(gltf::Error::Deserialize(j)))?;
        (json, None)
    };
    // Checked before the validator runs: it indexes the accessors with
    // each mesh's POSITION attribute unchecked (a panic on a bad index,
    // found by fuzzing).
    check_position_accessors(&json).map_err(|m| bad(path, m))?;
    let document = gltf::Document::from_json(json).map_err(e)?;
    Ok((document, blob))
}

/// The GLB header's total length must cover the 12-byte header itself: the
/// `gltf` crate subtracts 12 from it unchecked (a panic in debug builds, found
/// by fuzzing). Anything else about the header is left to the crate.
fn check_glb_header(bytes: &[u8]) -> Result<(), String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let Some(&[a, b, c, d]) = bytes.get(8..12) else {
        return Ok(());
    };
    let length = u32::from_le_bytes([a, b, c, d]);
    if length < 12 {
        return Err(format!(
            "the GLB header gives a total length of {length} bytes, less than its own 12"
        ));
    }
    Ok(())
}

/// Every mesh primitive's POSITION accessor index is in range (what the
/// `gltf` validator assumes when it looks up that accessor's bounds).
fn check_position_accessors(root: &gltf::json::Root) -> Result<(), String> {
    use gltf::json::mesh::Semantic;
    use gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
                && index.value() >= root.accessors.len()
            {
                return Err(format!(
                    "mesh {m} primitive {p}: POSITION names accessor {}, which does not exist",
                    index.value()
                ));
            }
        }
    }
    Ok(())
}

/// Reads an external buffer: `uri` relative to the folder of `path`, at most
/// `length` bytes of it. Only regular files are read, so that a URI naming a
/// device or a pipe (`/dev/zero`) cannot make the reader run forever.
fn read_external(path: &Path, uri: &str, length: usize) -> Result<Vec<u8>> {
    use std::io::Read;
    if uri.starts_with("data:") {
        return Err(bad(path, "data: URIs are not supported"));
    }
    let p = path.parent().unwrap_or(Path::new(".")).join(uri);
    let io = |source| Error::Io {
        path: p.clone(),
        source,
    };
    let file = std::fs::File::open(&p).map_err(io)?;
    if !file.metadata().map_err(io)?.is_file() {
        return Err(bad(
            path,
            format!("buffer '{uri}' is not a regular file ({})", p.display()),
        ));
    }
    let mut data = Vec::new();
    file.take(length as u64)
        .read_to_end(&mut data)
        .map_err(io)?;
    Ok(data)
}

/// The parent of every node. The validator checks indices, not the shape
/// of the hierarchy: a node with two parents is refused, since it would
/// make a walk of the joints visit it twice.
pub(crate) fn node_parents(nodes: &[gltf::Node]) -> Result<Vec<Option<usize>>, String> {
    let mut parent = vec![None; nodes.len()];
    for n in nodes {
        for c in n.children() {
            if parent[c.index()].replace(n.index()).is_some() {
                return Err(format!("node {} is the child of two nodes", c.index()));
            }
        }
    }
    Ok(parent)
}

/// The nodes of the set `in_set` whose parent is outside it: the roots of
/// the skeleton (one, for a skeleton that is one tree).
pub(crate) fn set_roots(parent: &[Option<usize>], in_set: &[bool]) -> Vec<usize> {
    (0..in_set.len())
        .filter(|&j| in_set[j] && parent[j].is_none_or(|p| !in_set[p]))
        .collect()
}

/// Which nodes are joints of the skeleton of a skin whose joints are
/// `joints`: the joints, and the nodes that are not joints but lie between
/// a joint and a joint above it (a grouping or offset node inside the
/// rig), so that the skeleton is one connected tree; by node index.
pub(crate) fn skin_joint_set(parent: &[Option<usize>], joints: &[usize]) -> Vec<bool> {
    let mut in_set = vec![false; parent.len()];
    for &j in joints {
        if let Some(slot) = in_set.get_mut(j) {
            *slot = true;
        }
    }
    let is_joint = in_set.clone();
    let mut between = Vec::new();
    for &j in joints {
        between.clear();
        let mut p = parent.get(j).copied().flatten();
        // At most one step a node: a cycle (refused later) ends the walk.
        for _ in 0..parent.len() {
            let Some(n) = p else { break };
            if is_joint[n] {
                for &b in &between {
                    in_set[b] = true;
                }
                break;
            }
            between.push(n);
            p = parent[n];
        }
    }
    in_set
}

/// The joints (`in_set`, by node) below `root`, depth first, parents
/// before children: the order and the joint index of each node.
pub(crate) fn joints_depth_first(
    nodes: &[gltf::Node],
    root: usize,
    in_set: &[bool],
) -> Result<(Vec<usize>, Vec<Option<usize>>), String> {
    let mut order = Vec::new();
    let mut joint_of: Vec<Option<usize>> = vec![None; nodes.len()];
    let mut stack = vec![root];
    while let Some(j) = stack.pop() {
        // With one parent a node, only a cycle brings a node back.
        if joint_of[j].is_some() {
            return Err(format!("node {j} is its own ancestor (a cycle)"));
        }
        joint_of[j] = Some(order.len());
        order.push(j);
        let kids: Vec<usize> = nodes[j]
            .children()
            .map(|c| c.index())
            .filter(|&c| in_set[c])
            .collect();
        stack.extend(kids.into_iter().rev());
    }
    Ok((order, joint_of))
}

fn from_document(
    doc: &gltf::Document,
    buffers: &[Cow<'_, [u8]>],
    name: &str,
) -> Result<Motion, String> {
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let parent = node_parents(&nodes)?;
    // Joint set: the first skin's joints (and the nodes between them),
    // else every node without a mesh. Membership and, later, joint index
    // by node: tables, not list searches, so that a file with many nodes
    // is not quadratic.
    let in_set: Vec<bool> = match doc.skins().next() {
        Some(skin) => {
            let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
            skin_joint_set(&parent, &joints)
        }
        None => nodes.iter().map(|n| n.mesh().is_none()).collect(),
    };
    let joint_set: Vec<usize> = (0..nodes.len()).filter(|&n| in_set[n]).collect();
    if joint_set.is_empty() {
        return Err("no joints (no skin and no nodes)".into());
    }
    // Topological order: depth first from the root of the joint set.
    let roots = set_roots(&parent, &in_set);
    if roots.len() != 1 {
        return Err(format!(
            "the joints have {} roots; one is needed",
            roots.len()
        ));
    }
    let (order, joint_of) = joints_depth_first(&nodes, roots[0], &in_set)?;
    let index_of = |node: usize| joint_of.get(node).copied().flatten();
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
    check_channel_targets(doc, &anim)?;
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(|v| &v[..]);
    use gltf::accessor::{DataType, Dimensions};
    // Key times: those of the channel with the most keys.
    let mut times: Vec<f32> = Vec::new();
    for ch in anim.channels() {
        check_accessor(
            &ch.sampler().input(),
            Dimensions::Scalar,
            &[DataType::F32],
            buffers,
        )?;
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
    let samples = frames
        .checked_mul(nj)
        .filter(|&n| n <= MAX_SAMPLES)
        .ok_or_else(|| {
            format!("{frames} keys x {nj} joints is more than the {MAX_SAMPLES} samples read")
        })?;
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
    let mut translations: Vec<Vec3> = Vec::with_capacity(samples);
    let mut rotations: Vec<Quat> = Vec::with_capacity(samples);
    for _ in 0..frames {
        translations.extend_from_slice(&rest_t);
        rotations.extend_from_slice(&rest_r);
    }
    for ch in anim.channels() {
        let Some(j) = index_of(ch.target().node().index()) else {
            continue;
        };
        // Only translations and rotations are read; the reader is not even
        // asked for other outputs (it panics on some component types).
        let (dims, types): (_, &[DataType]) = match ch.target().property() {
            gltf::animation::Property::Translation => (Dimensions::Vec3, &[DataType::F32]),
            gltf::animation::Property::Rotation => (
                Dimensions::Vec4,
                &[
                    DataType::F32,
                    DataType::I8,
                    DataType::U8,
                    DataType::I16,
                    DataType::U16,
                ],
            ),
            _ => continue,
        };
        check_accessor(&ch.sampler().output(), dims, types, buffers)?;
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

/// Checks the target (node index and path) of every channel of `anim`: the
/// `gltf` validator skips channel targets and the crate unwraps them, so a
/// bad one would panic (found by fuzzing).
fn check_channel_targets(doc: &gltf::Document, anim: &gltf::Animation) -> Result<(), String> {
    use gltf::json::validation::Checked;
    let root = doc.as_json();
    let Some(json) = root.animations.get(anim.index()) else {
        return Ok(());
    };
    for (k, ch) in json.channels.iter().enumerate() {
        let node = ch.target.node.value();
        if node >= root.nodes.len() {
            return Err(format!(
                "animation channel {k} targets node {node}, which does not exist"
            ));
        }
        if matches!(ch.target.path, Checked::Invalid) {
            return Err(format!("animation channel {k} has an unknown target path"));
        }
    }
    Ok(())
}

/// The most frames x joints samples read: a few hours of a full body at
/// 30 fps, and about 450 MB, so that a small file naming many keys and many
/// joints is refused rather than exhausting memory.
const MAX_SAMPLES: usize = 16 << 20;

/// Checks, for an accessor about to be read, what the `gltf` reader assumes
/// but does not check (it would panic, or overflow, on the bytes of a broken
/// or hostile file): the element type the reader is asked for, at least one
/// element, no sparse storage, a byte stride no smaller than an element, and
/// every element inside its buffer view and the view inside its buffer.
pub(crate) fn check_accessor(
    accessor: &gltf::Accessor,
    dims: gltf::accessor::Dimensions,
    types: &[gltf::accessor::DataType],
    buffers: &[Cow<'_, [u8]>],
) -> Result<(), String> {
    let i = accessor.index();
    if accessor.dimensions() != dims || !types.contains(&accessor.data_type()) {
        return Err(format!(
            "accessor {i} holds {:?} {:?}; {dims:?} of {types:?} is needed",
            accessor.dimensions(),
            accessor.data_type()
        ));
    }
    if accessor.sparse().is_some() {
        return Err(format!("accessor {i} is sparse; not supported"));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(format!("accessor {i} has no elements"));
    }
    let view = accessor
        .view()
        .ok_or_else(|| format!("accessor {i} has no buffer view"))?;
    let size = accessor.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "buffer view {} has a byte stride of {stride}, less than the {size} bytes of an element of accessor {i}",
            view.index()
        ));
    }
    let buffer_len = buffers.get(view.buffer().index()).map_or(0, |b| b.len());
    let view_end = view.offset().checked_add(view.length());
    if view_end.is_none_or(|end| end > buffer_len) {
        return Err(format!(
            "buffer view {} reaches past the end of buffer {}",
            view.index(),
            view.buffer().index()
        ));
    }
    let accessor_end = stride
        .checked_mul(count - 1)
        .and_then(|n| n.checked_add(size))
        .and_then(|n| n.checked_add(accessor.offset()));
    if accessor_end.is_none_or(|end| end > view.length()) {
        return Err(format!(
            "accessor {i} ({count} elements) reaches past the end of buffer view {}",
            view.index()
        ));
    }
    Ok(())
}

/// The bytes of each element of an accessor that [`check_accessor`] has
/// passed (in its buffer view, not sparse), in order: read straight from
/// the buffer, a million vertices in milliseconds (the `gltf` crate's
/// reader goes through an iterator of iterators per element). Empty for
/// an accessor that does not pass.
pub(crate) fn element_bytes<'a, 'b>(
    accessor: &gltf::Accessor,
    buffers: &'a [Cow<'b, [u8]>],
) -> impl ExactSizeIterator<Item = &'a [u8]> + use<'a, 'b> {
    let size = accessor.size();
    let count = accessor.count();
    let bytes = accessor.view().and_then(|view| {
        let stride = view.stride().unwrap_or(size);
        let start = view.offset().checked_add(accessor.offset())?;
        let end = stride
            .checked_mul(count.checked_sub(1)?)?
            .checked_add(size)?
            .checked_add(start)?;
        if accessor.sparse().is_some() || stride < size || end > view.offset() + view.length() {
            return None;
        }
        let buffer = buffers.get(view.buffer().index())?;
        Some((buffer.get(start..end)?, stride))
    });
    let (bytes, stride, count) = match bytes {
        Some((b, stride)) => (b, stride, count),
        None => (&[][..], size.max(1), 0),
    };
    bytes
        .chunks(stride)
        .take(count)
        .map(move |element| &element[..size])
}

/// The unsigned integers (`U8`, `U16` or `U32`) of an accessor that
/// [`check_accessor`] has passed, each given to `f`, in order: the type
/// matched once, not per element (a million indices).
pub(crate) fn for_each_uint(
    accessor: &gltf::Accessor,
    buffers: &[Cow<'_, [u8]>],
    mut f: impl FnMut(u32),
) {
    use gltf::accessor::DataType as D;
    let elements = element_bytes(accessor, buffers);
    match accessor.data_type() {
        D::U8 => elements.for_each(|b| f(u32::from(b[0]))),
        D::U16 => elements.for_each(|b| f(u32::from(u16::from_le_bytes(le(b, 0))))),
        D::U32 => elements.for_each(|b| f(u32::from_le_bytes(le(b, 0)))),
        _ => {}
    }
}

/// The `i`th little-endian `f32` of `bytes`.
#[inline]
pub(crate) fn f32_at(bytes: &[u8], i: usize) -> f32 {
    f32::from_le_bytes(le(bytes, 4 * i))
}

/// The `N` bytes of `bytes` from `at` (one bounds check).
#[inline]
fn le<const N: usize>(bytes: &[u8], at: usize) -> [u8; N] {
    bytes[at..at + N].try_into().expect("N bytes")
}

/// The `i`th unsigned integer of `bytes`, of type `kind` (`U8`, `U16` or
/// `U32`, as [`check_accessor`] allowed; 0 for any other).
#[inline]
pub(crate) fn uint_at(bytes: &[u8], i: usize, kind: gltf::accessor::DataType) -> u32 {
    use gltf::accessor::DataType as D;
    match kind {
        D::U8 => u32::from(bytes[i]),
        D::U16 => u32::from(u16::from_le_bytes(le(bytes, 2 * i))),
        D::U32 => u32::from_le_bytes(le(bytes, 4 * i)),
        _ => 0,
    }
}

/// The `i`th number of `bytes` as a float in 0..1 when it is normalised
/// (glTF's weights and colours: `U8` over 255, `U16` over 65535), as it is
/// when it is an `F32`.
#[inline]
pub(crate) fn unit_at(bytes: &[u8], i: usize, kind: gltf::accessor::DataType) -> f32 {
    use gltf::accessor::DataType as D;
    match kind {
        D::F32 => f32_at(bytes, i),
        D::U8 => uint_at(bytes, i, kind) as f32 / 255.0,
        D::U16 => uint_at(bytes, i, kind) as f32 / 65535.0,
        _ => 0.0,
    }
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
