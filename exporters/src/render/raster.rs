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

    /// Fills every pixel no triangle covered with the ground (a grid on
    /// y = 0, fading with distance, with a soft shadow around `shadow_at`)
    /// or the sky above the horizon.
    pub fn ground(&mut self, cam: &Camera, look: &GroundLook, shadow_at: Option<Vec3>) {
        let f = (cam.target - cam.eye).normalize_or(Vec3::NEG_Z);
        let r = f.cross(Vec3::Y).normalize_or(Vec3::X);
        let u = r.cross(f);
        let aspect = self.width as f32 / self.height as f32;
        let tan_x = 18.0 / cam.focal_mm.max(1.0);
        let tan_y = tan_x / aspect;
        for y in 0..self.height {
            let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / self.height as f32;
            for x in 0..self.width {
                let i = (y * self.width + x) as usize;
                if self.depth[i].is_finite() {
                    continue;
                }
                let ndc_x = 2.0 * (x as f32 + 0.5) / self.width as f32 - 1.0;
                let d = f + r * (ndc_x * tan_x) + u * (ndc_y * tan_y);
                self.color[i] = if d.y < -1e-6 {
                    let t = -cam.eye.y / d.y;
                    let p = cam.eye + d * t;
                    look.shade(p, t * d.length(), shadow_at)
                } else {
                    look.sky
                };
            }
        }
    }

    /// Box-filters `factor` x `factor` blocks into 8-bit RGBA (colours
    /// averaged with their alpha, so transparent edges do not darken).
    pub fn downsample(&self, factor: u32) -> (u32, u32, Vec<u8>) {
        let (w, h) = (self.width / factor, self.height / factor);
        let mut out = Vec::with_capacity((w * h * 4) as usize);
        let n = (factor * factor) as f32;
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0.0f32; 4];
                for sy in 0..factor {
                    for sx in 0..factor {
                        let c =
                            self.color[((y * factor + sy) * self.width + x * factor + sx) as usize];
                        for k in 0..3 {
                            acc[k] += c[k] * c[3];
                        }
                        acc[3] += c[3];
                    }
                }
                let a = acc[3] / n;
                for k in acc.iter().take(3) {
                    let v = if acc[3] > 0.0 { k / acc[3] } else { 0.0 };
                    out.push(to_srgb8(v));
                }
                out.push((a * 255.0).round().clamp(0.0, 255.0) as u8);
            }
        }
        (w, h, out)
    }
}

fn to_srgb8(v: f32) -> u8 {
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
    fn shade(&self, p: Vec3, dist: f32, shadow_at: Option<Vec3>) -> [f32; 4] {
        // Lines widen with distance so that they do not alias away.
        let half = (0.008 + 0.0012 * dist).min(0.1 * self.spacing);
        let on = |v: f32| {
            let m = (v / self.spacing).rem_euclid(1.0) * self.spacing;
            m.min(self.spacing - m) < half
        };
        let mut c = if on(p.x) || on(p.z) {
            self.line
        } else {
            self.floor
        };
        if let Some(s) = shadow_at {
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
