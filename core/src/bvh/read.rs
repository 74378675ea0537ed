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
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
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
    /// How the end of the tokens is described in errors.
    ends: &'static str,
}

impl<'a> Tokens<'a> {
    fn next(&mut self, what: &str) -> Result<(&'a str, usize), LineError> {
        match self.tokens.get(self.pos) {
            Some(&t) => {
                self.pos += 1;
                Ok(t)
            }
            None => err(
                self.last_line,
                format!("{} where {what} was expected", self.ends),
            ),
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
    if let Some(v) = parse_simple_decimal(token.as_bytes()) {
        return Ok(v);
    }
    match token.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => err(line, format!("value '{token}' is not finite")),
        Err(_) => err(line, format!("'{token}' is not a number")),
    }
}

/// A fast path for the plain decimals of mocap files, `-?D+(.D+)?([eE][+-]?D+)?`,
/// that gives exactly what `str::parse::<f32>` gives, or `None` (then the
/// caller uses `str::parse`) for anything else or anything it cannot do
/// exactly.
///
/// Exactness: with the significant digits as an integer `m < 2^53` and the
/// value `m * 10^e` with `|e| <= 22`, both `m` and `10^|e|` are exact in f64,
/// so one f64 multiplication or division gives `r`, the f64 nearest the true
/// value `x` (Clinger's fast path). Rounding `r` to f32 then rounds `x` to
/// the same f32 unless `r` is exactly halfway between two f32s (if `r` is
/// below a halfway point `h`, so is `x`, as `h` is an f64 and `r` is the f64
/// nearest `x`); that one case goes the slow way. The results lie between
/// 1e-22 and 1e38 (or are 0), where f32 is neither subnormal nor infinite.
#[inline]
fn parse_simple_decimal(s: &[u8]) -> Option<f32> {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    /// Mantissas stay below this (2^53 / 10), so `m * 10 + 9 < 2^53`.
    const LIMIT: u64 = (1 << 53) / 10;
    let (negative, mut i) = match s.first()? {
        b'-' => (true, 1),
        _ => (false, 0),
    };
    let mut m: u64 = 0;
    // Appends the digits at `i` to `m`; None when they would overflow it or
    // there are none.
    let digits = |i: &mut usize, m: &mut u64| -> Option<()> {
        let start = *i;
        while let Some(&b) = s.get(*i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            if *m >= LIMIT {
                return None;
            }
            *m = *m * 10 + u64::from(d);
            *i += 1;
        }
        (*i > start).then_some(())
    };
    digits(&mut i, &mut m)?;
    let mut exp: i64 = 0;
    if s.get(i) == Some(&b'.') {
        i += 1;
        let frac = i;
        digits(&mut i, &mut m)?;
        // At most 16 digits fit under LIMIT, so this is small.
        exp = frac as i64 - i as i64;
    }
    if let Some(b'e' | b'E') = s.get(i) {
        i += 1;
        let exp_negative = match s.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let exp_start = i;
        let mut e: i64 = 0;
        while let Some(&b) = s.get(i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 || i - exp_start >= 4 {
                return None;
            }
            e = e * 10 + i64::from(d);
            i += 1;
        }
        if i == exp_start {
            return None;
        }
        exp += if exp_negative { -e } else { e };
    }
    if i != s.len() || !(-22..=22).contains(&exp) {
        return None;
    }
    let m = m as f64;
    let r = if exp >= 0 {
        m * POW10[exp as usize]
    } else {
        m / POW10[(-exp) as usize]
    };
    // Exactly halfway between two f32s: the 29 bits that f32 drops are 100...0.
    const DROPPED: u64 = (1 << 29) - 1;
    if r.to_bits() & DROPPED == 1 << 28 {
        return None;
    }
    let v = r as f32;
    Some(if negative { -v } else { v })
}

struct JointChannels {
    channels: Vec<Channel>,
}

/// A line quoted in an error message, shortened if it is long (a frame line
/// can hold thousands of characters).
fn quote(line: &str) -> String {
    const MAX: usize = 40;
    match line.char_indices().nth(MAX) {
        Some((cut, _)) => format!("{}...", &line[..cut]),
        None => line.to_string(),
    }
}

fn parse_named(text: &str, name: &str, options: ReadOptions) -> Result<Motion, LineError> {
    // A UTF-8 byte order mark is not part of the first keyword.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // Split off the hierarchy: everything before the line starting with MOTION.
    let mut tokens = Vec::new();
    let mut motion_line = None;
    let mut lines = text.split('\n').enumerate();
    // The last line holding a token (1 for a blank file), so that "file
    // ends" errors name a line that has something on it.
    let mut last_line = 1;
    for (i, line) in lines.by_ref() {
        let mut words = line.split_ascii_whitespace().peekable();
        if words.peek() == Some(&"MOTION") {
            motion_line = Some(i + 1);
            last_line = i + 1;
            break;
        }
        if words.peek().is_some() {
            last_line = i + 1;
        }
        tokens.extend(words.map(|w| (w, i + 1)));
    }
    let mut toks = Tokens {
        tokens,
        pos: 0,
        last_line,
        ends: if motion_line.is_some() {
            "the hierarchy ends at MOTION"
        } else {
            "file ends"
        },
    };
    let mut joints = Vec::new();
    let mut channels = Vec::new();
    let line = toks.expect("HIERARCHY")?;
    let (root_kw, root_line) = toks.next("ROOT")?;
    if root_kw != "ROOT" {
        return err(root_line, format!("expected 'ROOT', found '{root_kw}'"));
    }
    parse_joint(
        &mut toks,
        None,
        0,
        options.scale,
        &mut joints,
        &mut channels,
    )?;
    if let Some((t, l)) = toks.peek() {
        if motion_line.is_none() {
            return err(l, format!("expected 'MOTION', found '{t}'"));
        }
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
    let mut last_header_line = motion_line;
    let mut header = |key: &str| -> Result<(&str, usize), LineError> {
        for (i, line) in lines.by_ref() {
            let l = line.trim();
            if l.is_empty() {
                continue;
            }
            last_header_line = i + 1;
            let Some(rest) = strip_words(l, key) else {
                return err(i + 1, format!("expected '{key}', found '{}'", quote(l)));
            };
            return Ok((rest.trim(), i + 1));
        }
        err(last_header_line, format!("file ends before '{key}'"))
    };
    let (frames, frames_line) = header("Frames:")?;
    let frames: usize = match frames.parse() {
        Ok(n) => n,
        Err(_) => {
            return err(
                frames_line,
                format!("frame count '{frames}' is not a whole number"),
            );
        }
    };
    let (frame_time, ft_line) = header("Frame Time:")?;
    let frame_time = parse_number(frame_time, ft_line)?;
    if frame_time <= 0.0 {
        return err(ft_line, format!("frame time {frame_time} must be positive"));
    }
    let mut fps = 1.0 / frame_time;
    if !fps.is_finite() {
        return err(ft_line, format!("frame time {frame_time} is too small"));
    }
    if (fps - fps.round()).abs() < 1e-3 {
        fps = fps.round();
    }

    let nj = skeleton.len();
    let total: usize = channels
        .iter()
        .map(|c: &JointChannels| c.channels.len())
        .sum();
    // Reserve for the declared frames, but no more than the rest of the text
    // can hold (a frame takes at least two bytes a value), so that a bogus
    // "Frames:" cannot ask for an impossible allocation. With no channels no
    // frame line can be read (it would hold values), so nothing is reserved.
    let rest = text.len().saturating_sub(line_start(text, ft_line));
    let frames_that_fit = if total == 0 {
        0
    } else {
        rest / (2 * total) + 1
    };
    let capacity = frames.min(frames_that_fit) * nj;
    let mut translations = Vec::with_capacity(capacity);
    let mut rotations = Vec::with_capacity(capacity);
    let mut values = vec![0f32; total];
    let mut read = 0usize;
    let mut end_line = ft_line;
    for (i, line) in lines {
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
        end_line = i + 1;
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

/// How deep JOINT blocks may nest. A body is a dozen levels deep; the limit
/// keeps the recursion of [`parse_joint`] from overflowing the stack on a
/// file of nested blocks.
const MAX_JOINT_DEPTH: usize = 1000;

fn parse_joint(
    toks: &mut Tokens<'_>,
    parent: Option<usize>,
    depth: usize,
    scale: f32,
    joints: &mut Vec<Joint>,
    channels: &mut Vec<JointChannels>,
) -> Result<(), LineError> {
    let (name, name_line) = toks.next("a joint name")?;
    if depth >= MAX_JOINT_DEPTH {
        return err(
            name_line,
            format!("joints are nested more than {MAX_JOINT_DEPTH} levels deep"),
        );
    }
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
                let count: usize =
                    count
                        .parse()
                        .ok()
                        .filter(|&n| n <= 6)
                        .ok_or_else(|| LineError {
                            line: cl,
                            message: format!(
                                "channel count '{count}' must be a number from 0 to 6"
                            ),
                        })?;
                let mut list = Vec::with_capacity(count);
                for k in 0..count {
                    let (c, l) = toks.next("a channel name")?;
                    let Some(ch) = Channel::parse(c) else {
                        return err(
                            cl,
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
            "JOINT" => parse_joint(toks, Some(index), depth + 1, scale, joints, channels)?,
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

/// `line` without the leading `key`, whose words may be separated by any
/// run of blanks ("Frame\tTime:"); `None` if it does not start with it.
fn strip_words<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    let mut rest = line;
    for (i, word) in key.split(' ').enumerate() {
        if i > 0 {
            let trimmed = rest.trim_start_matches(|c: char| c.is_ascii_whitespace());
            if trimmed.len() == rest.len() {
                return None;
            }
            rest = trimmed;
        }
        rest = rest.strip_prefix(word)?;
    }
    Some(rest)
}

/// Byte offset of the start of 1-based line `line` (the text length if the
/// text has fewer lines).
fn line_start(text: &str, line: usize) -> usize {
    if line <= 1 {
        return 0;
    }
    text.match_indices('\n')
        .nth(line - 2)
        .map_or(text.len(), |(i, _)| i + 1)
}

fn read_vec3(toks: &mut Tokens<'_>) -> Result<Vec3, LineError> {
    Ok(Vec3::new(
        toks.number("an OFFSET value")?,
        toks.number("an OFFSET value")?,
        toks.number("an OFFSET value")?,
    ))
}
