//! Image tiles: the unit of parallel work. Camera rays in a tile are traced in 4×4 pixel
//! blocks so packet backends see coherent rays; each pixel's samples follow the
//! anti-aliasing pattern, and adaptive AA refines only the pixels whose samples disagree.

use super::sampling::{needs_refinement, AntiAliasing, PATTERN_16};
use super::stats::RenderStats;
use super::whitted::WhittedIntegrator;
use crate::accel::{Accelerator, Hit};
use crate::camera::PinholeCamera;
use crate::film::Film;
use crate::math::Ray;
use glam::Vec3;

/// Tile side in pixels.
pub const TILE_SIZE: u32 = 16;

/// A rectangle of pixels `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Left column.
    pub x0: u32,
    /// Top row.
    pub y0: u32,
    /// One past the right column.
    pub x1: u32,
    /// One past the bottom row.
    pub y1: u32,
}

impl Tile {
    /// Pixels in the tile in tracing order: 4×4 blocks, each row-major, blocks row-major.
    pub fn pixels(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::with_capacity(((self.x1 - self.x0) * (self.y1 - self.y0)) as usize);
        for by in (self.y0..self.y1).step_by(4) {
            for bx in (self.x0..self.x1).step_by(4) {
                for y in by..(by + 4).min(self.y1) {
                    for x in bx..(bx + 4).min(self.x1) {
                        out.push((x, y));
                    }
                }
            }
        }
        out
    }

    /// Copies values (in [`Tile::pixels`] order) into the film.
    pub fn write_into(&self, film: &mut Film, values: &[Vec3]) {
        for ((x, y), v) in self.pixels().into_iter().zip(values) {
            film.set(x, y, *v);
        }
    }
}

/// The tiles covering a `width` × `height` image, row-major.
pub fn tiles(width: u32, height: u32) -> Vec<Tile> {
    let mut out = Vec::new();
    for y0 in (0..height).step_by(TILE_SIZE as usize) {
        for x0 in (0..width).step_by(TILE_SIZE as usize) {
            out.push(Tile {
                x0,
                y0,
                x1: (x0 + TILE_SIZE).min(width),
                y1: (y0 + TILE_SIZE).min(height),
            });
        }
    }
    out
}

/// Traces and shades the samples at `offsets` of every pixel in `pixels`; returns the sample
/// values pixel-major.
fn shade_samples<A: Accelerator>(
    pixels: &[(u32, u32)],
    offsets: &[[f32; 2]],
    camera: &PinholeCamera,
    accel: &A,
    integrator: &WhittedIntegrator,
    stats: &mut RenderStats,
) -> Vec<Vec3> {
    let rays: Vec<Ray> = pixels
        .iter()
        .flat_map(|&(x, y)| {
            offsets
                .iter()
                .map(move |o| camera.ray(x as f32 + o[0], y as f32 + o[1]))
        })
        .collect();
    let mut hits: Vec<Option<Hit>> = vec![None; rays.len()];
    accel.intersect_many(&rays, &mut hits);
    stats.primary_rays += rays.len() as u64;
    rays.iter()
        .zip(hits)
        .map(|(ray, hit)| {
            let l = integrator.radiance(accel, ray, hit, stats);
            if l.is_finite() {
                l
            } else {
                stats.non_finite_samples += 1;
                Vec3::ZERO
            }
        })
        .collect()
}

/// Renders one tile; returns its pixel values in [`Tile::pixels`] order.
pub fn render_tile<A: Accelerator>(
    tile: &Tile,
    camera: &PinholeCamera,
    accel: &A,
    integrator: &WhittedIntegrator,
    aa: AntiAliasing,
    aa_threshold: f32,
    stats: &mut RenderStats,
) -> Vec<Vec3> {
    let pixels = tile.pixels();
    let first = aa.first_pass();
    let n = first.len();
    let samples = shade_samples(&pixels, first, camera, accel, integrator, stats);
    let mut values: Vec<Vec3> = samples.chunks(n).map(|s| s.iter().sum::<Vec3>() / n as f32).collect();
    if aa == AntiAliasing::Adaptive {
        let refine: Vec<usize> = (0..pixels.len())
            .filter(|&i| needs_refinement(&samples[i * n..(i + 1) * n], aa_threshold))
            .collect();
        if !refine.is_empty() {
            stats.pixels_refined += refine.len() as u64;
            let which: Vec<(u32, u32)> = refine.iter().map(|&i| pixels[i]).collect();
            let more = shade_samples(&which, &PATTERN_16, camera, accel, integrator, stats);
            let total = (n + PATTERN_16.len()) as f32;
            for (k, &i) in refine.iter().enumerate() {
                let first_sum: Vec3 = samples[i * n..(i + 1) * n].iter().sum();
                let extra_sum: Vec3 = more[k * PATTERN_16.len()..(k + 1) * PATTERN_16.len()].iter().sum();
                values[i] = (first_sum + extra_sum) / total;
            }
        }
    }
    values
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_every_pixel_once() {
        for &(w, h) in &[(1u32, 1u32), (17, 5), (64, 48), (33, 100)] {
            let mut seen = vec![0u8; (w * h) as usize];
            for t in tiles(w, h) {
                for (x, y) in t.pixels() {
                    seen[(y * w + x) as usize] += 1;
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "{w}x{h}");
        }
    }
}
