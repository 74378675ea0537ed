use std::path::{Path, PathBuf};

use glam::{Quat, Vec3};

use crate::{Error, Joint, Motion, Result, Skeleton};

/// How to read a BVH file.
#[derive(Clone, Copy, Debug)]
pub struct ReadOptions {
    /// Multiplies every length of the file (OFFSETs and position channels).
    pub scale: f32,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            scale: super::CENTIMETRES_TO_METRES,
        }
    }
}

/// Reads a BVH file; the clip is named after the file stem.
pub fn read_file(path: impl AsRef<Path>, options: ReadOptions) -> Result<Motion> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "clip".into());
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        Error::Parse {
            path: path.to_path_buf(),
            line,
            message: "the file is not UTF-8 text".into(),
        }
    })?;
    parse_named(text, &name, options).map_err(|e| e.at(path))
}

/// Parses BVH text. Errors name the line; the path in them is `<text>`.
pub fn parse(text: &str, name: &str, options: ReadOptions) -> Result<Motion> {
    parse_named(text, name, options).map_err(|e| e.at(Path::new("<text>")))
}

/// A parse error before it knows its file.
struct LineError {
    line: usize,
    message: String,
}

impl LineError {
    fn at(self, path: &Path) -> Error {
        Error::Parse {
            path: PathBuf::from(path),
            line: self.line,
            message: self.message,
        }
    }
}

fn err<T>(line: usize, message: impl Into<String>) -> Result<T, LineError> {
    Err(LineError {
        line,
        message: message.into(),
    })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Channel {
    Position(usize),
    Rotation(usize),
}

impl Channel {
    fn parse(token: &str) -> Option<Self> {
        let axis = match token.as_bytes().first()? {
            b'X' | b'x' => 0,
            b'Y' | b'y' => 1,
            b'Z' | b'z' => 2,
            _ => return None,
        };
        match token[1..].to_ascii_lowercase().as_str() {
            "position" => Some(Self::Position(axis)),
            "rotation" => Some(Self::Rotation(axis)),
            _ => None,
        }
    }
}

/// The hierarchy tokens, each with its 1-based line number.
struct Tokens<'a> {
    tokens: Vec<(&'a str, usize)>,
    pos: usize,
    last_line: usize,
}

impl<'a> Tokens<'a> {
    fn next(&mut self, what: &str) -> Result<(&'a str, usize), LineError> {
        match self.tokens.get(self.pos) {
            Some(&t) => {
                self.pos += 1;
                Ok(t)
            }
            None => err(self.last_line, format!("file ends where {what} was expected")),
        }
    }

    fn peek(&self) -> Option<(&'a str, usize)> {
        self.tokens.get(self.pos).copied()
    }

    fn expect(&mut self, word: &str) -> Result<usize, LineError> {
        let (t, line) = self.next(&format!("'{word}'"))?;
        if t != word {
            return err(line, format!("expected '{word}', found '{t}'"));
        }
        Ok(line)
    }

    fn number(&mut self, what: &str) -> Result<f32, LineError> {
        let (t, line) = self.next(what)?;
        parse_number(t, line)
    }
}

fn parse_number(token: &str, line: usize) -> Result<f32, LineError> {
    match token.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => err(line, format!("value '{token}' is not finite")),
        Err(_) => err(line, format!("'{token}' is not a number")),
    }
}

struct JointChannels {
    channels: Vec<Channel>,
}

fn parse_named(text: &str, name: &str, options: ReadOptions) -> Result<Motion, LineError> {
    // Split off the hierarchy: everything before the line starting with MOTION.
    let mut tokens = Vec::new();
    let mut motion_line = None;
    let mut lines = text.split('\n').enumerate();
    let mut last_line = 0;
    for (i, line) in lines.by_ref() {
        last_line = i + 1;
        let mut words = line.split_ascii_whitespace().peekable();
        if words.peek() == Some(&"MOTION") {
            motion_line = Some(i + 1);
            break;
        }
        tokens.extend(words.map(|w| (w, i + 1)));
    }
    let mut toks = Tokens {
        tokens,
        pos: 0,
        last_line,
    };
    let mut joints = Vec::new();
    let mut channels = Vec::new();
    let line = toks.expect("HIERARCHY")?;
    let (root_kw, root_line) = toks.next("ROOT")?;
    if root_kw != "ROOT" {
        return err(root_line, format!("expected 'ROOT', found '{root_kw}'"));
    }
    parse_joint(&mut toks, None, options.scale, &mut joints, &mut channels)?;
    if let Some((t, l)) = toks.peek() {
        return err(
            l,
            format!("unexpected '{t}' after the root joint (only one ROOT is supported)"),
        );
    }
    let Some(motion_line) = motion_line else {
        return err(last_line.max(line), "no MOTION section");
    };
    let skeleton = Skeleton::new(joints).map_err(|e| LineError {
        line: root_line,
        message: e.to_string(),
    })?;

    // MOTION header.
    let mut header = |key: &str| -> Result<(f32, usize), LineError> {
        for (i, line) in lines.by_ref() {
            let l = line.trim();
            if l.is_empty() {
                continue;
            }
            let Some(rest) = l.strip_prefix(key) else {
                return err(i + 1, format!("expected '{key}', found '{l}'"));
            };
            return Ok((parse_number(rest.trim(), i + 1)?, i + 1));
        }
        err(motion_line, format!("file ends before '{key}'"))
    };
    let (frames, frames_line) = header("Frames:")?;
    if frames < 0.0 || frames.fract() != 0.0 {
        return err(frames_line, format!("frame count {frames} is not a whole number"));
    }
    let frames = frames as usize;
    let (frame_time, ft_line) = header("Frame Time:")?;
    if frame_time <= 0.0 {
        return err(ft_line, format!("frame time {frame_time} must be positive"));
    }
    let mut fps = 1.0 / frame_time;
    if (fps - fps.round()).abs() < 1e-3 {
        fps = fps.round();
    }

    let nj = skeleton.len();
    let total: usize = channels.iter().map(|c: &JointChannels| c.channels.len()).sum();
    let mut translations = Vec::with_capacity(frames * nj);
    let mut rotations = Vec::with_capacity(frames * nj);
    let mut values = vec![0f32; total];
    let mut read = 0usize;
    let mut end_line = ft_line;
    for (i, line) in lines {
        end_line = i + 1;
        let mut n = 0;
        for word in line.split_ascii_whitespace() {
            if n < total {
                values[n] = parse_number(word, i + 1)?;
            }
            n += 1;
        }
        if n == 0 {
            continue;
        }
        if read == frames {
            return err(
                i + 1,
                format!("more frame lines than the {frames} declared by 'Frames:'"),
            );
        }
        if n != total {
            return err(
                i + 1,
                format!("frame has {n} values but the hierarchy declares {total} channels"),
            );
        }
        let mut k = 0;
        for (j, joint) in skeleton.joints().iter().enumerate() {
            let mut t = joint.offset;
            let mut q = Quat::IDENTITY;
            for c in &channels[j].channels {
                let v = values[k];
                k += 1;
                match *c {
                    Channel::Position(axis) => t[axis] = v * options.scale,
                    Channel::Rotation(axis) => {
                        let half = v.to_radians() * 0.5;
                        let (s, c) = half.sin_cos();
                        let mut r = Quat::from_xyzw(0.0, 0.0, 0.0, c);
                        match axis {
                            0 => r.x = s,
                            1 => r.y = s,
                            _ => r.z = s,
                        }
                        q *= r;
                    }
                }
            }
            translations.push(t);
            rotations.push(q.normalize());
        }
        read += 1;
    }
    if read < frames {
        return err(
            end_line,
            format!("MOTION block ends after {read} of {frames} frames"),
        );
    }
    Motion::new(name, fps, skeleton, translations, rotations).map_err(|e| LineError {
        line: motion_line,
        message: e.to_string(),
    })
}

fn parse_joint(
    toks: &mut Tokens<'_>,
    parent: Option<usize>,
    scale: f32,
    joints: &mut Vec<Joint>,
    channels: &mut Vec<JointChannels>,
) -> Result<(), LineError> {
    let (name, name_line) = toks.next("a joint name")?;
    if name == "{" {
        return err(name_line, "joint has no name");
    }
    toks.expect("{")?;
    let index = joints.len();
    joints.push(Joint {
        name: name.to_string(),
        parent,
        offset: Vec3::ZERO,
        end_site: None,
    });
    channels.push(JointChannels {
        channels: Vec::new(),
    });
    let mut seen_offset = false;
    let mut seen_channels = false;
    loop {
        let (t, line) = toks.next("'}'")?;
        match t {
            "OFFSET" => {
                if seen_offset {
                    return err(line, format!("joint '{name}' has two OFFSETs"));
                }
                seen_offset = true;
                joints[index].offset = read_vec3(toks)? * scale;
            }
            "CHANNELS" => {
                if seen_channels {
                    return err(line, format!("joint '{name}' has two CHANNELS lines"));
                }
                seen_channels = true;
                let (count, cl) = toks.next("a channel count")?;
                let count: usize = count
                    .parse()
                    .ok()
                    .filter(|&n| n <= 6)
                    .ok_or_else(|| LineError {
                        line: cl,
                        message: format!("channel count '{count}' must be a number from 0 to 6"),
                    })?;
                let mut list = Vec::with_capacity(count);
                for k in 0..count {
                    let (c, l) = toks.next("a channel name")?;
                    let Some(ch) = Channel::parse(c) else {
                        return err(
                            l,
                            format!(
                                "CHANNELS declares {count} channels but lists {k} ('{c}' is not a channel)"
                            ),
                        );
                    };
                    if list.contains(&ch) {
                        return err(l, format!("channel '{c}' is listed twice"));
                    }
                    list.push(ch);
                }
                channels[index].channels = list;
            }
            "JOINT" => parse_joint(toks, Some(index), scale, joints, channels)?,
            "End" => {
                toks.expect("Site")?;
                toks.expect("{")?;
                toks.expect("OFFSET")?;
                let v = read_vec3(toks)? * scale;
                toks.expect("}")?;
                joints[index].end_site = Some(v);
            }
            "}" => break,
            other => return err(line, format!("unknown keyword '{other}' in joint '{name}'")),
        }
    }
    if !seen_offset {
        return err(name_line, format!("joint '{name}' has no OFFSET"));
    }
    Ok(())
}

fn read_vec3(toks: &mut Tokens<'_>) -> Result<Vec3, LineError> {
    Ok(Vec3::new(
        toks.number("an OFFSET value")?,
        toks.number("an OFFSET value")?,
        toks.number("an OFFSET value")?,
    ))
}
