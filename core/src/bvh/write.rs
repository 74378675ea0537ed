use std::fmt::Write as _;
use std::path::Path;

use glam::EulerRot;

use crate::{Motion, Result};

/// Writes a motion as BVH text in centimetres. Every joint gets three
/// rotation channels in Z X Y order; the root and every joint whose local
/// translation is not its OFFSET also get position channels, so that reading
/// the file back reproduces the world positions.
pub fn to_string(motion: &Motion) -> String {
    let sk = motion.skeleton();
    let inv = 1.0 / super::CENTIMETRES_TO_METRES;
    let has_position: Vec<bool> = (0..sk.len())
        .map(|j| {
            j == 0
                || (0..motion.frame_count())
                    .any(|f| motion.translations(f)[j] != sk.joint(j).offset)
        })
        .collect();
    let mut out = String::with_capacity(64 * sk.len() + motion.frame_count() * sk.len() * 60);
    out.push_str("HIERARCHY\n");
    write_joint(&mut out, motion, 0, 0, &has_position, inv);
    out.push_str("MOTION\n");
    let _ = writeln!(out, "Frames: {}", motion.frame_count());
    let _ = writeln!(out, "Frame Time: {:.9}", 1.0 / motion.fps() as f64);
    for f in 0..motion.frame_count() {
        let t = motion.translations(f);
        let r = motion.rotations(f);
        let mut first = true;
        for j in 0..sk.len() {
            if has_position[j] {
                for v in t[j].to_array() {
                    push_value(&mut out, v * inv, &mut first);
                }
            }
            let (z, x, y) = r[j].to_euler(EulerRot::ZXY);
            for v in [z, x, y] {
                push_value(&mut out, v.to_degrees(), &mut first);
            }
        }
        out.push('\n');
    }
    out
}

fn push_value(out: &mut String, v: f32, first: &mut bool) {
    if !*first {
        out.push(' ');
    }
    *first = false;
    // Avoid "-0.000000" so that output does not depend on the sign of zero.
    let v = if v == 0.0 { 0.0 } else { v };
    let _ = write!(out, "{v:.6}");
}

fn write_joint(out: &mut String, m: &Motion, j: usize, depth: usize, pos: &[bool], inv: f32) {
    let sk = m.skeleton();
    let joint = sk.joint(j);
    let ind = "\t".repeat(depth);
    let kw = if j == 0 { "ROOT" } else { "JOINT" };
    let _ = writeln!(out, "{ind}{kw} {}", joint.name);
    let _ = writeln!(out, "{ind}{{");
    let o = joint.offset * inv;
    let _ = writeln!(out, "{ind}\tOFFSET {:.6} {:.6} {:.6}", o.x, o.y, o.z);
    if pos[j] {
        let _ = writeln!(
            out,
            "{ind}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        );
    } else {
        let _ = writeln!(out, "{ind}\tCHANNELS 3 Zrotation Xrotation Yrotation");
    }
    let children: Vec<usize> = sk.children(j).collect();
    for &c in &children {
        write_joint(out, m, c, depth + 1, pos, inv);
    }
    if joint.end_site.is_some() || children.is_empty() {
        let e = joint.end_site.unwrap_or_default() * inv;
        let _ = writeln!(out, "{ind}\tEnd Site");
        let _ = writeln!(out, "{ind}\t{{");
        let _ = writeln!(out, "{ind}\t\tOFFSET {:.6} {:.6} {:.6}", e.x, e.y, e.z);
        let _ = writeln!(out, "{ind}\t}}");
    }
    let _ = writeln!(out, "{ind}}}");
}

/// Writes a BVH file atomically (temporary file, then rename).
pub fn write_file(motion: &Motion, path: impl AsRef<Path>) -> Result<()> {
    crate::atomic::write(path.as_ref(), to_string(motion).as_bytes())
}
