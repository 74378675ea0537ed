//! A small software rasterizer: triangles with a depth buffer and
//! per-vertex colours, an analytic ground plane with a grid, and box-filter
//! downsampling of a supersampled buffer (the anti-aliasing). No GPU, no
//! display, deterministic on one platform.

use glam::{Mat4, Vec3};

use super::camera::{Camera, project_with};

/// Output pixels per side of a coverage block (see [`Target::dirty`]).
const BLOCK: u32 = 16;

/// A supersampled RGBA + depth target.
pub struct Target {
    pub width: u32,
    pub height: u32,
    /// Samples per output pixel along each axis.
    pub factor: u32,
    pub color: Vec<[f32; 4]>,
    pub depth: Vec<f32>,
    /// Blocks of `BLOCK` x `BLOCK` output pixels that a triangle's bounding
    /// box touched this frame. Most of a frame is floor and sky that no
    /// triangle covers: those blocks skip the per-sample work in
    /// [`Target::resolve`] and [`Target::clear`] (the memory traffic of a
    /// 2560x1440 sample buffer per frame was most of the render time).
    dirty: Vec<bool>,
    blocks_x: u32,
}

/// A screen-space vertex: pixel position, depth, colour (linear 0..1).
#[derive(Clone, Copy, Debug)]
pub struct ScreenVertex {
    pub x: f32,
    pub y: f32,
    pub z: f32,
    pub color: [f32; 4],
}

impl Target {
    /// A target of `width` x `height` samples resolved to output pixels of
    /// `factor` x `factor` samples each.
    pub fn new(width: u32, height: u32, factor: u32) -> Self {
        let n = (width * height) as usize;
        let factor = factor.max(1);
        let side = BLOCK * factor;
        let blocks_x = width.div_ceil(side);
        let blocks_y = height.div_ceil(side);
        Self {
            width,
            height,
            factor,
            color: vec![[0.0; 4]; n],
            depth: vec![f32::INFINITY; n],
            dirty: vec![false; (blocks_x * blocks_y) as usize],
            blocks_x,
        }
    }

    /// Marks the blocks under a sample-space box (`max` exclusive).
    fn mark(&mut self, min_x: u32, max_x: u32, min_y: u32, max_y: u32) {
        let side = BLOCK * self.factor;
        for by in min_y / side..=(max_y - 1) / side {
            let row = (by * self.blocks_x) as usize;
            for bx in min_x / side..=(max_x - 1) / side {
                self.dirty[row + bx as usize] = true;
            }
        }
    }

    /// Draws one triangle (either winding) with depth test.
    pub fn triangle(&mut self, v: [ScreenVertex; 3]) {
        let (min_x, max_x) = pixel_span(v.map(|p| p.x), self.width);
        let (min_y, max_y) = pixel_span(v.map(|p| p.y), self.height);
        if min_x >= max_x || min_y >= max_y {
            return;
        }
        let area = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (v[1].y - v[0].y);
        if area.abs() < 1e-12 {
            return;
        }
        let (x0, x1, y0, y1) = (min_x as u32, max_x as u32, min_y as u32, max_y as u32);
        self.mark(x0, x1, y0, y1);
        let inv = 1.0 / area;
        for y in y0..y1 {
            let py = y as f32 + 0.5;
            for x in x0..x1 {
                let px = x as f32 + 0.5;
                let w0 = ((v[1].x - px) * (v[2].y - py) - (v[2].x - px) * (v[1].y - py)) * inv;
                let w1 = ((v[2].x - px) * (v[0].y - py) - (v[0].x - px) * (v[2].y - py)) * inv;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * v[0].z + w1 * v[1].z + w2 * v[2].z;
                let i = (y * self.width + x) as usize;
                if z >= self.depth[i] || z < -1.0 {
                    continue;
                }
                self.depth[i] = z;
                let mut c = [0.0; 4];
                for (k, ck) in c.iter_mut().enumerate() {
                    *ck = w0 * v[0].color[k] + w1 * v[1].color[k] + w2 * v[2].color[k];
                }
                self.color[i] = c;
            }
        }
    }

    /// Projects and draws a world-space triangle.
    pub fn world_triangle(&mut self, m: &Mat4, p: [Vec3; 3], color: [[f32; 4]; 3]) {
        let mut sv = [ScreenVertex {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            color: [0.0; 4],
        }; 3];
        for k in 0..3 {
            let Some((x, y, z)) = project_with(m, p[k], self.width, self.height) else {
                return;
            };
            sv[k] = ScreenVertex {
                x,
                y,
                z,
                color: color[k],
            };
        }
        self.triangle(sv);
    }

    /// Clears for a new frame (keeps the allocation): only the blocks the
    /// last frame drew into hold anything but the cleared depth.
    pub fn clear(&mut self) {
        let side = BLOCK * self.factor;
        for b in 0..self.dirty.len() {
            if !std::mem::take(&mut self.dirty[b]) {
                continue;
            }
            let (bx, by) = (b as u32 % self.blocks_x, b as u32 / self.blocks_x);
            let (x0, x1) = (bx * side, ((bx + 1) * side).min(self.width));
            for y in by * side..((by + 1) * side).min(self.height) {
                let row = (y * self.width) as usize;
                self.depth[row + x0 as usize..row + x1 as usize].fill(f32::INFINITY);
            }
        }
    }

    /// The final image: each output pixel averages its `factor` x `factor`
    /// samples; samples no triangle covered take the ground (a grid on
    /// y = 0 with analytic anti-aliasing, fading with distance, with a soft
    /// shadow around `shadow_at`) or the sky, computed once per output
    /// pixel. Colours are averaged with their alpha, in linear light, then
    /// written as 8-bit sRGB RGBA. Blocks no triangle touched are ground
    /// or sky only and skip the samples.
    pub fn resolve(
        &self,
        cam: &Camera,
        look: &GroundLook,
        shadow_at: Option<Vec3>,
    ) -> (u32, u32, Vec<u8>) {
        let factor = self.factor;
        let (w, h) = (self.width / factor, self.height / factor);
        let mut out = vec![0u8; (w * h * 4) as usize];
        let n = (factor * factor) as f32;
        let f = (cam.target - cam.eye).normalize_or(Vec3::NEG_Z);
        // Horizontal (r.y == 0) and orthogonal to f and u: along an image
        // row the view ray's height is constant, so the floor distance along
        // the ray is one division per row.
        let r = f.cross(Vec3::Y).normalize_or(Vec3::X);
        let u = r.cross(f);
        let aspect = w as f32 / h.max(1) as f32;
        let tan_x = 18.0 / cam.focal_mm.max(1.0);
        let tan_y = tan_x / aspect;
        // Angular size of one output pixel, for the grid's anti-aliasing.
        let pixel_angle = 2.0 * tan_x / w.max(1) as f32;
        let lut = srgb_lut();
        let sky_px = [
            to8(lut, look.sky[0]),
            to8(lut, look.sky[1]),
            to8(lut, look.sky[2]),
            alpha8(look.sky[3]),
        ];
        let ds = 2.0 / w as f32 * tan_x;
        let mut g = [[0.0f32; BLOCK as usize]; 4];
        for y in 0..h {
            let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / h as f32;
            let row = f + u * (ndc_y * tan_y);
            let ground = (row.y < -1e-6).then(|| GroundRow::new(cam.eye, row, r, pixel_angle));
            let by = y / BLOCK;
            let out_row = &mut out[(y * w * 4) as usize..((y + 1) * w * 4) as usize];
            for bx in 0..self.blocks_x {
                let (x0, x1) = (bx * BLOCK, ((bx + 1) * BLOCK).min(w));
                let dirty = self.dirty[(by * self.blocks_x + bx) as usize];
                let block_px = &mut out_row[(x0 * 4) as usize..(x1 * 4) as usize];
                let Some(ground) = &ground else {
                    if !dirty {
                        for px in block_px.chunks_exact_mut(4) {
                            px.copy_from_slice(&sky_px);
                        }
                        continue;
                    }
                    for (ch, gc) in g.iter_mut().enumerate() {
                        gc.fill(look.sky[ch]);
                    }
                    self.resolve_samples(x0, y, &g, block_px, n);
                    continue;
                };
                let s0 = (x0 as f32 + 0.5) * ds - tan_x;
                ground.shade_block(look, s0, ds, shadow_at, &mut g);
                if dirty {
                    self.resolve_samples(x0, y, &g, block_px, n);
                    continue;
                }
                for (i, px) in block_px.chunks_exact_mut(4).enumerate() {
                    // A transparent floor has no colour (premultiplied).
                    let on = if g[3][i] > 0.0 { 1.0 } else { 0.0 };
                    for k in 0..3 {
                        px[k] = to8(lut, g[k][i] * on);
                    }
                    px[3] = alpha8(g[3][i]);
                }
            }
        }
        (w, h, out)
    }

    /// Resolves the output pixels of one block row from the samples, with
    /// the ground colours `g` (channel, pixel) behind uncovered samples.
    #[inline]
    fn resolve_samples(
        &self,
        x0: u32,
        y: u32,
        g: &[[f32; BLOCK as usize]; 4],
        block_px: &mut [u8],
        n: f32,
    ) {
        let lut = srgb_lut();
        let factor = self.factor;
        for (i, px) in block_px.chunks_exact_mut(4).enumerate() {
            let x = x0 + i as u32;
            let mut acc = [0.0f32; 4];
            let mut covered = 0u32;
            for sy in 0..factor {
                let base = ((y * factor + sy) * self.width + x * factor) as usize;
                for sx in 0..factor as usize {
                    if self.depth[base + sx].is_finite() {
                        let c = self.color[base + sx];
                        for k in 0..3 {
                            acc[k] += c[k] * c[3];
                        }
                        acc[3] += c[3];
                        covered += 1;
                    }
                }
            }
            if covered < factor * factor {
                let m = (factor * factor - covered) as f32;
                for k in 0..3 {
                    acc[k] += g[k][i] * g[3][i] * m;
                }
                acc[3] += g[3][i] * m;
            }
            let inv_a = if acc[3] > 0.0 { 1.0 / acc[3] } else { 0.0 };
            for k in 0..3 {
                px[k] = to8(lut, acc[k] * inv_a);
            }
            px[3] = alpha8(acc[3] / n);
        }
    }
}

/// The view rays of one image row that reach the floor: everything of the
/// floor point that is constant along the row.
struct GroundRow {
    eye: Vec3,
    row: Vec3,
    r: Vec3,
    /// Ray parameter where the ray meets y = 0 (the same for the whole row).
    t: f32,
    row_len2: f32,
    neg_dy: f32,
    pixel_angle: f32,
}

impl GroundRow {
    fn new(eye: Vec3, row: Vec3, r: Vec3, pixel_angle: f32) -> Self {
        Self {
            eye,
            row,
            r,
            t: -eye.y / row.y,
            row_len2: row.length_squared(),
            neg_dy: -row.y,
            pixel_angle,
        }
    }

    /// The floor's colours (channel, pixel) for the rays `row + r * s` of
    /// one block, `s = s0 + i * ds`. Branch-free, so that the compiler
    /// vectorizes it: the grid line's coverage and the shadow fall to zero
    /// by their clamps where they do not apply. (Indexed loops: each pixel
    /// writes one lane of every channel array.)
    #[allow(clippy::needless_range_loop)]
    #[inline]
    fn shade_block(
        &self,
        look: &GroundLook,
        s0: f32,
        ds: f32,
        shadow_at: Option<Vec3>,
        g: &mut [[f32; BLOCK as usize]; 4],
    ) {
        // Half a grid line's width (lines are 2 cm wide).
        let half = 0.01;
        let spacing = look.spacing;
        let inv_spacing = 1.0 / spacing;
        let dist_to_line = |v: f32| {
            let q = v * inv_spacing;
            // floor() is a library call on the baseline x86-64 target; the
            // truncating conversion is one instruction (|q| is far below
            // i32::MAX for any floor point in view).
            let t = q as i32 as f32;
            let fl = if q < t { t - 1.0 } else { t };
            let m = (q - fl) * spacing;
            m.min(spacing - m)
        };
        // No shadow: a centre so far away that its term is zero.
        let (sx, sz) = shadow_at.map_or((1e9, 1e9), |s| (s.x, s.z));
        let transparent = look.floor[3] < 1.0;
        for i in 0..BLOCK as usize {
            let s = s0 + i as f32 * ds;
            let px = self.eye.x + self.t * (self.row.x + self.r.x * s);
            let pz = self.eye.z + self.t * (self.row.z + self.r.z * s);
            // |row + r s| with r a unit vector orthogonal to row.
            let len = (self.row_len2 + s * s).sqrt();
            let dist = self.t * len;
            // The pixel's footprint on the floor, stretched at grazing
            // angles, and the nearest line's coverage of it: analytic
            // anti-aliasing, no shimmering.
            let fp = (dist * self.pixel_angle * len / self.neg_dy.max(0.05 * len)).max(1e-4);
            let inv_fp = 1.0 / fp;
            // A line thinner than the pixel covers only part of it.
            let thin = (2.0 * half * inv_fp).clamp(0.25, 1.0);
            let cover = |d: f32| ((half - d) * inv_fp + 0.5).clamp(0.0, 1.0) * thin;
            let line = cover(dist_to_line(px)).max(cover(dist_to_line(pz)));
            // A soft round shadow under the hips, 45 cm in radius.
            let d = ((px - sx).powi(2) + (pz - sz).powi(2)).sqrt();
            let q = (1.0 - (d / 0.45).clamp(0.0, 1.0)).powi(2);
            let shade = 1.0 - 0.45 * q;
            // Fade into the horizon.
            let fog = (dist / 40.0).clamp(0.0, 1.0);
            for k in 0..3 {
                let c = (look.floor[k] * (1.0 - line) + look.line[k] * line) * shade;
                g[k][i] = c * (1.0 - fog) + look.sky[k] * fog;
            }
            let mut a = look.floor[3] * (1.0 - line) + look.line[3] * line;
            if transparent {
                a = a.max(0.45 * q);
            }
            g[3][i] = a * (1.0 - fog) + look.sky[3] * fog;
        }
    }
}

/// The pixel range `[min, max)` (as whole numbers, clipped to `0..limit`)
/// that covers the coordinates `v`.
fn pixel_span(v: [f32; 3], limit: u32) -> (f32, f32) {
    let lo = v.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    (lo.floor().max(0.0), hi.ceil().min(limit as f32))
}

/// A linear colour channel as 8-bit sRGB, through [`srgb_lut`] (fetched
/// once per frame by the caller: the lazy table's check per pixel costs
/// 8 % of a frame).
#[inline]
fn to8(lut: &[u8; 4096], v: f32) -> u8 {
    // The mask keeps the index provably in range (it already is).
    lut[((v.clamp(0.0, 1.0) * 4095.0 + 0.5) as usize) & 4095]
}

/// Alpha (linear, not sRGB) as 8 bits.
#[inline]
fn alpha8(a: f32) -> u8 {
    (a * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

/// Linear to 8-bit sRGB through a table (the power function per channel
/// per pixel would dominate the frame).
fn srgb_lut() -> &'static [u8; 4096] {
    static LUT: std::sync::OnceLock<[u8; 4096]> = std::sync::OnceLock::new();
    LUT.get_or_init(|| std::array::from_fn(|i| srgb8_exact(i as f32 / 4095.0)))
}

fn srgb8_exact(v: f32) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let s = if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// Colours of the ground and sky (linear RGB with alpha).
#[derive(Clone, Copy, Debug)]
pub struct GroundLook {
    pub floor: [f32; 4],
    pub line: [f32; 4],
    pub sky: [f32; 4],
    /// Grid spacing in metres.
    pub spacing: f32,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn look() -> GroundLook {
        GroundLook {
            floor: [0.6, 0.6, 0.6, 1.0],
            line: [0.3, 0.3, 0.3, 1.0],
            sky: [0.8, 0.85, 0.9, 1.0],
            spacing: 1.0,
        }
    }

    fn cam() -> Camera {
        Camera {
            eye: Vec3::new(0.0, 1.5, 4.0),
            target: Vec3::new(0.0, 0.8, 0.0),
            focal_mm: 35.0,
        }
    }

    fn vertex(x: f32, y: f32) -> ScreenVertex {
        ScreenVertex {
            x,
            y,
            z: 0.5,
            color: [1.0, 0.0, 0.0, 1.0],
        }
    }

    #[test]
    fn a_cleared_target_resolves_like_a_fresh_one() {
        let (w, h, factor) = (100, 60, 2);
        let fresh = Target::new(w * factor, h * factor, factor).resolve(&cam(), &look(), None);
        let mut t = Target::new(w * factor, h * factor, factor);
        // A triangle across several coverage blocks, one past the edge.
        t.triangle([vertex(10.0, 10.0), vertex(190.0, 30.0), vertex(60.0, 130.0)]);
        let drawn = t.resolve(&cam(), &look(), None);
        assert_ne!(drawn.2, fresh.2, "the triangle drew nothing");
        let red = |px: &[u8]| px[0] > 200 && px[1] < 40;
        assert!(drawn.2.chunks_exact(4).filter(|p| red(p)).count() > 500);
        t.clear();
        assert_eq!(t.resolve(&cam(), &look(), None).2, fresh.2);
    }

    #[test]
    fn blocks_outside_triangles_match_the_sampled_path() {
        // Blocks marked by a triangle whose samples were then emptied go
        // through the per-sample path; they must equal the ground-only
        // path of a fresh target.
        let (w, h, factor) = (64, 40, 2);
        let fresh = Target::new(w * factor, h * factor, factor).resolve(&cam(), &look(), None);
        let mut t = Target::new(w * factor, h * factor, factor);
        t.triangle([vertex(3.1, 3.1), vertex(120.0, 3.2), vertex(3.1, 70.0)]);
        t.color.fill([0.0; 4]);
        t.depth.fill(f32::INFINITY);
        let sampled = t.resolve(&cam(), &look(), None);
        let worst = sampled
            .2
            .iter()
            .zip(&fresh.2)
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap_or(0);
        assert!(
            worst <= 1,
            "sampled and ground-only paths differ by {worst}"
        );
    }
}
