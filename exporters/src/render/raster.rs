//! A small software rasterizer: triangles with a depth buffer and
//! per-vertex colours, an analytic ground plane with a grid, and box-filter
//! downsampling of a supersampled buffer (the anti-aliasing). No GPU, no
//! display, deterministic on one platform.

use glam::{Mat4, Vec3};

use super::camera::{Camera, project_with};

/// A supersampled RGBA + depth target.
pub struct Target {
    pub width: u32,
    pub height: u32,
    pub color: Vec<[f32; 4]>,
    pub depth: Vec<f32>,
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
    pub fn new(width: u32, height: u32) -> Self {
        let n = (width * height) as usize;
        Self {
            width,
            height,
            color: vec![[0.0; 4]; n],
            depth: vec![f32::INFINITY; n],
        }
    }

    /// Draws one triangle (either winding) with depth test.
    pub fn triangle(&mut self, v: [ScreenVertex; 3]) {
        let (w, h) = (self.width as f32, self.height as f32);
        let min_x = v
            .iter()
            .map(|p| p.x)
            .fold(f32::INFINITY, f32::min)
            .floor()
            .max(0.0);
        let max_x = v
            .iter()
            .map(|p| p.x)
            .fold(f32::NEG_INFINITY, f32::max)
            .ceil()
            .min(w);
        let min_y = v
            .iter()
            .map(|p| p.y)
            .fold(f32::INFINITY, f32::min)
            .floor()
            .max(0.0);
        let max_y = v
            .iter()
            .map(|p| p.y)
            .fold(f32::NEG_INFINITY, f32::max)
            .ceil()
            .min(h);
        if min_x >= max_x || min_y >= max_y {
            return;
        }
        let area = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (v[1].y - v[0].y);
        if area.abs() < 1e-12 {
            return;
        }
        let inv = 1.0 / area;
        for y in min_y as u32..max_y as u32 {
            let py = y as f32 + 0.5;
            for x in min_x as u32..max_x as u32 {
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

    /// Clears for a new frame (keeps the allocation).
    pub fn clear(&mut self) {
        self.depth.fill(f32::INFINITY);
    }

    /// The final image: each output pixel averages its `factor` x `factor`
    /// samples; samples no triangle covered take the ground (a grid on
    /// y = 0 with analytic anti-aliasing, fading with distance, with a soft
    /// shadow around `shadow_at`) or the sky, computed once per output
    /// pixel. Colours are averaged with their alpha, in linear light, then
    /// written as 8-bit sRGB RGBA.
    pub fn resolve(
        &self,
        factor: u32,
        cam: &Camera,
        look: &GroundLook,
        shadow_at: Option<Vec3>,
    ) -> (u32, u32, Vec<u8>) {
        let (w, h) = (self.width / factor, self.height / factor);
        let mut out = Vec::with_capacity((w * h * 4) as usize);
        let n = (factor * factor) as f32;
        let f = (cam.target - cam.eye).normalize_or(Vec3::NEG_Z);
        let r = f.cross(Vec3::Y).normalize_or(Vec3::X);
        let u = r.cross(f);
        let aspect = w as f32 / h.max(1) as f32;
        let tan_x = 18.0 / cam.focal_mm.max(1.0);
        let tan_y = tan_x / aspect;
        // Angular size of one output pixel, for the grid's anti-aliasing.
        let pixel_angle = 2.0 * tan_x / w.max(1) as f32;
        let lut = srgb_lut();
        for y in 0..h {
            let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / h as f32;
            let row = f + u * (ndc_y * tan_y);
            for x in 0..w {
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
                    let ndc_x = 2.0 * (x as f32 + 0.5) / w as f32 - 1.0;
                    let d = row + r * (ndc_x * tan_x);
                    let g = if d.y < -1e-6 {
                        let t = -cam.eye.y / d.y;
                        let p = cam.eye + d * t;
                        let len = d.length();
                        let dist = t * len;
                        // The pixel's footprint on the floor, stretched at
                        // grazing angles (computed only near grid lines).
                        let footprint = || dist * pixel_angle * len / (-d.y).max(0.05 * len);
                        look.shade(p, dist, footprint, shadow_at)
                    } else {
                        look.sky
                    };
                    let m = (factor * factor - covered) as f32;
                    for k in 0..3 {
                        acc[k] += g[k] * g[3] * m;
                    }
                    acc[3] += g[3] * m;
                }
                let inv_a = if acc[3] > 0.0 { 1.0 / acc[3] } else { 0.0 };
                for k in acc.iter().take(3) {
                    out.push(lut[((k * inv_a).clamp(0.0, 1.0) * 4095.0 + 0.5) as usize]);
                }
                out.push((acc[3] / n * 255.0).round().clamp(0.0, 255.0) as u8);
            }
        }
        (w, h, out)
    }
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

impl GroundLook {
    #[inline]
    fn shade(
        &self,
        p: Vec3,
        dist: f32,
        footprint: impl Fn() -> f32,
        shadow_at: Option<Vec3>,
    ) -> [f32; 4] {
        // Coverage of the nearest grid line (2 cm wide) over the pixel's
        // footprint on the floor: analytic anti-aliasing, no shimmering.
        // Most pixels are far from any line and skip the coverage maths.
        let half = 0.01;
        let inv_spacing = 1.0 / self.spacing;
        let dist_to_line = |v: f32| {
            let q = v * inv_spacing;
            // floor() is a library call on the baseline x86-64 target; the
            // truncating conversion is one instruction (|q| is far below
            // i32::MAX for any floor point in view).
            let t = q as i32 as f32;
            let fl = if q < t { t - 1.0 } else { t };
            let m = (q - fl) * self.spacing;
            m.min(self.spacing - m)
        };
        let (dx, dz) = (dist_to_line(p.x), dist_to_line(p.z));
        let fp = footprint().max(1e-4);
        let mut c = self.floor;
        if dx.min(dz) < half + 0.5 * fp {
            let inv_fp = 1.0 / fp;
            // A line thinner than the pixel covers only part of it.
            let thin = (2.0 * half * inv_fp).clamp(0.25, 1.0);
            let cover = |d: f32| ((half - d) * inv_fp + 0.5).clamp(0.0, 1.0) * thin;
            let line = cover(dx).max(cover(dz));
            if line > 0.0 {
                for (k, ck) in c.iter_mut().enumerate() {
                    *ck = self.floor[k] * (1.0 - line) + self.line[k] * line;
                }
            }
        }
        if let Some(s) = shadow_at
            && (p.x - s.x).powi(2) + (p.z - s.z).powi(2) < 0.45 * 0.45
        {
            let d = Vec3::new(p.x - s.x, 0.0, p.z - s.z).length();
            let k = 1.0 - 0.45 * (1.0 - (d / 0.45).clamp(0.0, 1.0)).powi(2);
            for ch in c.iter_mut().take(3) {
                *ch *= k;
            }
            if self.floor[3] < 1.0 {
                c[3] = c[3].max(0.45 * (1.0 - (d / 0.45).clamp(0.0, 1.0)).powi(2));
            }
        }
        // Fade into the horizon.
        let fog = (dist / 40.0).clamp(0.0, 1.0);
        let mut out = [0.0; 4];
        for k in 0..4 {
            out[k] = c[k] * (1.0 - fog) + self.sky[k] * fog;
        }
        out
    }
}
