//! Drawing ray trees over a rendered image (`rayme trace-pixel --overlay`): each ray is
//! projected through the camera and drawn as a line, coloured by kind, so the paths of a
//! pixel's rays can be followed in the picture.

use crate::camera::PerspectiveCamera;
use crate::render::ray_tree::{LightVerdict, TreeRay, TreeRayKind};
use glam::Vec3;

/// Colours of the drawn rays.
pub mod colors {
    /// Camera rays.
    pub const PRIMARY: [u8; 3] = [255, 230, 0];
    /// Reflected rays.
    pub const REFLECTED: [u8; 3] = [0, 230, 255];
    /// Refracted rays.
    pub const REFRACTED: [u8; 3] = [255, 0, 230];
    /// Shadow rays that reached their light.
    pub const SHADOW_CLEAR: [u8; 3] = [40, 230, 40];
    /// Shadow rays dimmed by transparent occluders.
    pub const SHADOW_DIMMED: [u8; 3] = [255, 150, 0];
    /// Shadow rays that were blocked.
    pub const SHADOW_BLOCKED: [u8; 3] = [255, 40, 40];
}

/// An 8-bit RGB image being drawn on.
pub struct Canvas<'a> {
    /// Pixels, row-major RGB.
    pub pixels: &'a mut [u8],
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
}

impl Canvas<'_> {
    fn plot(&mut self, x: i64, y: i64, color: [u8; 3]) {
        if x >= 0 && y >= 0 && x < i64::from(self.width) && y < i64::from(self.height) {
            let i = 3 * (y as usize * self.width as usize + x as usize);
            self.pixels[i..i + 3].copy_from_slice(&color);
        }
    }

    /// A line from `a` to `b` (pixel coordinates), clipped to the image.
    pub fn line(&mut self, a: (f32, f32), b: (f32, f32), color: [u8; 3]) {
        let Some((a, b)) = clip(a, b, self.width as f32, self.height as f32) else {
            return;
        };
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as i64;
        for k in 0..=steps {
            let s = k as f32 / steps as f32;
            self.plot(
                (a.0 + (b.0 - a.0) * s).floor() as i64,
                (a.1 + (b.1 - a.1) * s).floor() as i64,
                color,
            );
        }
    }

    /// A small cross marking pixel (x, y).
    pub fn cross(&mut self, x: u32, y: u32, color: [u8; 3]) {
        for d in 2..6i64 {
            for (dx, dy) in [(d, 0), (-d, 0), (0, d), (0, -d)] {
                self.plot(i64::from(x) + dx, i64::from(y) + dy, color);
            }
        }
    }

    /// The 3-D segment `a`–`b` seen through `camera`, clipped to the part in front of it.
    pub fn segment(&mut self, camera: &PerspectiveCamera, a: Vec3, b: Vec3, color: [u8; 3]) {
        let near = 1e-4 * (a - camera.eye()).length().max((b - camera.eye()).length()).max(1e-3);
        let depth = |p: Vec3| (p - camera.eye()).dot(camera.forward());
        let (da, db) = (depth(a), depth(b));
        if da < near && db < near {
            return;
        }
        // Cut the segment where it crosses the near plane.
        let cut = |from: Vec3, to: Vec3, df: f32, dt: f32| from + (to - from) * ((near - df) / (dt - df));
        let (a, b) = if da < near {
            (cut(a, b, da, db), b)
        } else if db < near {
            (a, cut(a, b, da, db))
        } else {
            (a, b)
        };
        if let (Some(pa), Some(pb)) = (camera.project(a), camera.project(b)) {
            self.line(pa, pb, color);
        }
    }

    /// Every ray of `tree` and its shadow rays; rays that leave the scene and shadow rays to
    /// directional lights are drawn `far` long.
    pub fn ray_tree(&mut self, camera: &PerspectiveCamera, tree: &TreeRay, far: f32) {
        let origin = Vec3::from_array(tree.origin);
        let dir = Vec3::from_array(tree.direction);
        let end = tree
            .hit
            .as_ref()
            .map_or(origin + dir * far, |h| Vec3::from_array(h.point));
        let color = match tree.kind {
            TreeRayKind::Primary => colors::PRIMARY,
            TreeRayKind::Reflected => colors::REFLECTED,
            TreeRayKind::Refracted => colors::REFRACTED,
        };
        for light in &tree.lights {
            if let Some(s) = &light.shadow_ray {
                let color = match light.verdict {
                    LightVerdict::Occluded => colors::SHADOW_BLOCKED,
                    LightVerdict::Dimmed(_) => colors::SHADOW_DIMMED,
                    _ => colors::SHADOW_CLEAR,
                };
                let o = Vec3::from_array(s.origin);
                self.segment(camera, o, o + Vec3::from_array(s.direction) * s.t_max.min(far), color);
            }
        }
        for child in &tree.children {
            self.ray_tree(camera, child, far);
        }
        // The ray itself last, so it stays visible where its shadow rays cross it.
        self.segment(camera, origin, end, color);
    }
}

/// Liang–Barsky clipping of segment `a`–`b` to [0, w) × [0, h).
fn clip(a: (f32, f32), b: (f32, f32), w: f32, h: f32) -> Option<((f32, f32), (f32, f32))> {
    if ![a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) {
        return None;
    }
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [(-dx, a.0), (dx, w - 1e-3 - a.0), (-dy, a.1), (dy, h - 1e-3 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_clipped_and_drawn_end_to_end() {
        let mut pixels = vec![0u8; 3 * 10 * 10];
        let mut c = Canvas {
            pixels: &mut pixels,
            width: 10,
            height: 10,
        };
        c.line((-5.0, 5.5), (50.0, 5.5), [255, 0, 0]);
        let row: Vec<u8> = (0..10).map(|x| pixels[3 * (5 * 10 + x)]).collect();
        assert_eq!(row, vec![255; 10], "a clipped horizontal line crosses the image");
        assert_eq!(pixels.iter().filter(|&&v| v == 255).count(), 10, "and nothing else");
        assert!(clip((-5.0, -5.0), (-1.0, 20.0), 10.0, 10.0).is_none(), "outside");
        assert!(clip((f32::NAN, 0.0), (1.0, 1.0), 10.0, 10.0).is_none());
        let ((x0, y0), (x1, y1)) = clip((-10.0, -10.0), (20.0, 20.0), 10.0, 10.0).unwrap();
        assert!(x0.abs() < 1e-4 && y0.abs() < 1e-4 && (x1 - 10.0).abs() < 1e-2 && (y1 - 10.0).abs() < 1e-2);
    }
}
