use std::fmt::Write as _;
use std::path::Path;

use glam::{DMat3, DQuat, DVec3, Quat};

use crate::{Motion, Result};

/// Writes a motion as BVH text in centimetres. Every joint gets three
/// rotation channels in Z X Y order; the root and every joint whose local
/// translation is not its OFFSET also get position channels, so that reading
/// the file back reproduces the world positions.
pub fn to_string(motion: &Motion) -> String {
    let sk = motion.skeleton();
    // 100 exactly (the f32 division rounds away 0.01's representation error).
    let inv = f64::from(1.0 / super::CENTIMETRES_TO_METRES);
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
                    push_value(&mut out, f64::from(v) * inv, &mut first);
                }
            }
            for v in euler_zxy_degrees(r[j]) {
                push_value(&mut out, v, &mut first);
            }
        }
        out.push('\n');
    }
    out
}

/// The Z X Y Euler angles of a rotation in degrees: `q = Rz(z) * Rx(x) *
/// Ry(y)` (intrinsic, the channel order "Zrotation Xrotation Yrotation").
///
/// Computed in f64, and robust near gimbal lock (x near ±90°): x and z come
/// from well-conditioned matrix entries, and y from what is left of the
/// rotation once Rz(z) * Rx(x) is taken off, so that an inaccurate z (which
/// near the lock is only determined together with y) is made up for by y.
/// (glam's `to_euler(EulerRot::ZXY)` takes z and y each from entries that
/// vanish at the lock, and in f32 loses centimetres of FK accuracy there.)
fn euler_zxy_degrees(q: Quat) -> [f64; 3] {
    let q = DQuat::from_xyzw(q.x.into(), q.y.into(), q.z.into(), q.w.into());
    let q = if q.length_squared() > 0.0 {
        q.normalize()
    } else {
        DQuat::IDENTITY
    };
    let m = DMat3::from_quat(q);
    // Row r, column c.
    let e = |r: usize, c: usize| m.col(c)[r];
    // Rz(z) Rx(x) Ry(y) = [ cz cy - sz sx sy, -sz cx, cz sy + sz sx cy ]
    //                     [ sz cy + cz sx sy,  cz cx, sz sy - cz sx cy ]
    //                     [ -cx sy,            sx,    cx cy            ]
    let cx = e(0, 1).hypot(e(1, 1));
    let x = e(2, 1).atan2(cx);
    // On the lock z and y are one degree of freedom: give it all to y.
    let z = if cx > 1e-9 {
        (-e(0, 1)).atan2(e(1, 1))
    } else {
        0.0
    };
    let rest = (DMat3::from_rotation_z(z) * DMat3::from_rotation_x(x)).transpose() * m;
    // `rest` is Ry(y) = [cy 0 sy; 0 1 0; -sy 0 cy] up to rounding.
    let r = |r: usize, c: usize| rest.col(c)[r];
    let y = (r(0, 2) - r(2, 0)).atan2(r(0, 0) + r(2, 2));
    [z.to_degrees(), x.to_degrees(), y.to_degrees()]
}

fn push_value(out: &mut String, v: f64, first: &mut bool) {
    if !*first {
        out.push(' ');
    }
    *first = false;
    let start = out.len();
    let _ = write!(out, "{v:.6}");
    // Avoid "-0.000000" so that output does not depend on the sign of values
    // that round to zero.
    if out[start..] == *"-0.000000" {
        out.remove(start);
    }
}

fn push_vec3(out: &mut String, v: DVec3) {
    let mut first = true;
    for c in v.to_array() {
        push_value(out, c, &mut first);
    }
}

/// A joint name as one BVH token: whitespace (which would split it) becomes
/// `_`, and an empty name becomes `joint`.
fn token(name: &str) -> String {
    if name.is_empty() {
        return "joint".into();
    }
    name.chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect()
}

fn write_joint(out: &mut String, m: &Motion, j: usize, depth: usize, pos: &[bool], inv: f64) {
    let sk = m.skeleton();
    let joint = sk.joint(j);
    let ind = "\t".repeat(depth);
    let kw = if j == 0 { "ROOT" } else { "JOINT" };
    let _ = writeln!(out, "{ind}{kw} {}", token(&joint.name));
    let _ = writeln!(out, "{ind}{{");
    let _ = write!(out, "{ind}\tOFFSET ");
    push_vec3(out, joint.offset.as_dvec3() * inv);
    out.push('\n');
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
        let e = joint.end_site.unwrap_or_default().as_dvec3() * inv;
        let _ = writeln!(out, "{ind}\tEnd Site");
        let _ = writeln!(out, "{ind}\t{{");
        let _ = write!(out, "{ind}\t\tOFFSET ");
        push_vec3(out, e);
        out.push('\n');
        let _ = writeln!(out, "{ind}\t}}");
    }
    let _ = writeln!(out, "{ind}}}");
}

/// Writes a BVH file atomically (temporary file, then rename).
pub fn write_file(motion: &Motion, path: impl AsRef<Path>) -> Result<()> {
    crate::atomic::write(path.as_ref(), to_string(motion).as_bytes())
}
