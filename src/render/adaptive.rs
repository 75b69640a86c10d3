//! Adaptive anti-aliasing, in the spirit of Whitted's own: every pixel is first sampled at its
//! four corners (shared with its neighbours) and its centre, a quincunx of five samples for two
//! rays per pixel (the centre only where the corners agree: where they do not, the pixel is
//! refined whatever its centre shows); where those disagree, the pixel is resampled with its
//! own Owen-scrambled Sobol sequence, the count doubling until it matches the deviation of its
//! samples.

use super::light_samples::CameraSamples;
use super::sampling::{
    adaptive_sample_count, needs_refinement, AdaptiveSequence, DisplayMoments, ADAPTIVE_FIRST_REFINEMENT,
    ADAPTIVE_MAX_SAMPLES,
};
use super::stats::RenderStats;
use super::tiles::{Tile, TileContext, TileScratch};
use crate::accel::Accelerator;
use glam::Vec3;

/// The centre's weight in an unrefined pixel's value; each corner has a quarter of the rest.
/// Two thirds integrates x² across the pixel exactly: over [−½, ½] that is 1/12, and
/// ⅔·0 + ⅓·¼ = 1/12 (equal weights would blur smooth gradients such as textures more).
const CENTRE_WEIGHT: f32 = 2.0 / 3.0;

/// A pixel being refined: its index in the tile's tracing order, the sum of its refinement
/// samples and their display moments.
#[derive(Clone, Copy)]
struct RefiningPixel {
    index: usize,
    sum: Vec3,
    moments: DisplayMoments,
}

impl RefiningPixel {
    fn new(index: usize) -> RefiningPixel {
        RefiningPixel {
            index,
            sum: Vec3::ZERO,
            moments: DisplayMoments::default(),
        }
    }
}

/// A pixel whose centre decides whether it is refined, with its corners' per-channel extremes.
#[derive(Clone, Copy)]
struct CentredPixel {
    index: usize,
    lo: Vec3,
    hi: Vec3,
}

/// The radiance at a tile's (w+1)×(h+1) grid of pixel corners.
struct CornerGrid {
    values: Vec<Vec3>,
    stride: usize,
    origin: (u32, u32),
}

impl CornerGrid {
    /// The four corners of pixel (`x`, `y`): top-left, top-right, bottom-left, bottom-right.
    fn quad(&self, x: u32, y: u32) -> [Vec3; 4] {
        let (cx, cy) = ((x - self.origin.0) as usize, (y - self.origin.1) as usize);
        let at = |dx: usize, dy: usize| self.values[(cy + dy) * self.stride + cx + dx];
        [at(0, 0), at(1, 0), at(0, 1), at(1, 1)]
    }
}

impl<A: Accelerator> TileContext<'_, A> {
    /// Traces the corners of `tile`'s pixels, in blocks like pixels; returns them and the
    /// corner positions' buffer for reuse.
    fn corner_grid(
        &self,
        tile: &Tile,
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) -> (CornerGrid, Vec<(u32, u32)>) {
        let (tw, th) = ((tile.x1 - tile.x0) as usize, (tile.y1 - tile.y0) as usize);
        let corner_tile = Tile {
            x1: tile.x1 + 1,
            y1: tile.y1 + 1,
            ..*tile
        };
        let mut corner_pixels = Vec::with_capacity((tw + 1) * (th + 1));
        corner_tile.pixels_into(&mut corner_pixels);
        let samples = CameraSamples::Shared {
            pixels: &corner_pixels,
            offsets: &[[0.0, 0.0]],
        };
        self.shade_camera_samples(samples, scratch, stats);
        let mut values = vec![Vec3::ZERO; (tw + 1) * (th + 1)];
        for (&(x, y), &v) in corner_pixels.iter().zip(&scratch.values) {
            values[(y - tile.y0) as usize * (tw + 1) + (x - tile.x0) as usize] = v;
        }
        let grid = CornerGrid {
            values,
            stride: tw + 1,
            origin: (tile.x0, tile.y0),
        };
        (grid, corner_pixels)
    }

    /// Renders `tile` (whose pixels, in tracing order, are `pixels`) with adaptive AA.
    pub(super) fn render_tile_adaptive(
        &self,
        tile: &Tile,
        pixels: &[(u32, u32)],
        rows: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let t = self.aa_threshold;
        let skip_flat = self.integrator.settings().skip.aa;
        if skip_flat {
            // A tile that sees none of the scene is flat: corners and centres all miss, and no
            // pixel is refined.
            let (tw, th) = ((tile.x1 - tile.x0) as u64, (tile.y1 - tile.y0) as u64);
            let samples = (tw + 1) * (th + 1) + tw * th;
            if let Some(l) = self.empty_tile_radiance(tile, samples, stats) {
                let value = l * CENTRE_WEIGHT + std::iter::repeat_n(l, 4).sum::<Vec3>() * ((1.0 - CENTRE_WEIGHT) / 4.0);
                Self::fill_tile(rows, value, stats);
                stats.aa_samples_skipped += ADAPTIVE_MAX_SAMPLES as u64 * tw * th;
                return;
            }
        }
        let (corners, mut centre_pixels) = self.corner_grid(tile, scratch, stats);
        // A pixel whose corners alone differ by more than the threshold is refined whatever its
        // centre shows, and a refined pixel's value uses only its refinement samples, so its
        // centre is not traced.
        let mut active: Vec<RefiningPixel> = Vec::new();
        let mut centred: Vec<CentredPixel> = Vec::with_capacity(pixels.len());
        for (index, &(x, y)) in pixels.iter().enumerate() {
            let q = corners.quad(x, y);
            let (lo, hi) = q[1..].iter().fold((q[0], q[0]), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            if !skip_flat || needs_refinement(lo, hi, t) {
                active.push(RefiningPixel::new(index));
            } else {
                centred.push(CentredPixel { index, lo, hi });
            }
        }
        centre_pixels.clear();
        centre_pixels.extend(centred.iter().map(|c| pixels[c.index]));
        // A centre is its pixel's first sample; a refined pixel's sequence starts again at 0 as
        // its value leaves the centre out.
        let samples = CameraSamples::Pattern {
            pixels: &centre_pixels,
            offsets: &[[0.5, 0.5]],
        };
        self.shade_camera_samples(samples, scratch, stats);
        for (c, &centre) in centred.iter().zip(&scratch.values) {
            if needs_refinement(c.lo.min(centre), c.hi.max(centre), t) {
                active.push(RefiningPixel::new(c.index));
            } else {
                let (x, y) = pixels[c.index];
                rows[(y - tile.y0) as usize][(x - tile.x0) as usize] =
                    centre * CENTRE_WEIGHT + corners.quad(x, y).iter().sum::<Vec3>() * ((1.0 - CENTRE_WEIGHT) / 4.0);
                stats.aa_samples_skipped += ADAPTIVE_MAX_SAMPLES as u64;
            }
        }
        // In tracing order again, so refinement packets hold neighbouring pixels.
        active.sort_unstable_by_key(|a| a.index);
        stats.pixels_refined += active.len() as u64;
        self.refine(tile, pixels, active, rows, scratch, stats);
    }

    /// Refinement: each pixel's sequence in doublings, one batch each, until the deviation of
    /// its samples asks for no more; the pixel's value is the mean of its refinement samples.
    fn refine(
        &self,
        tile: &Tile,
        pixels: &[(u32, u32)],
        mut active: Vec<RefiningPixel>,
        rows: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let t = self.aa_threshold;
        let skip_flat = self.integrator.settings().skip.aa;
        let mut positions: Vec<[f32; 2]> = Vec::new();
        let mut refining: Vec<(u32, u32)> = Vec::new();
        let (mut have, mut next) = (0, ADAPTIVE_FIRST_REFINEMENT);
        while !active.is_empty() {
            positions.clear();
            refining.clear();
            for a in &active {
                let (x, y) = pixels[a.index];
                refining.push((x, y));
                let sequence = AdaptiveSequence::for_pixel(x, y);
                positions.extend((have..next).map(|i| {
                    let [u, v] = sequence.sample(i as u32);
                    [x as f32 + u, y as f32 + v]
                }));
            }
            let samples = CameraSamples::Sequence {
                pixels: &refining,
                range: have as u32..next as u32,
                positions: &positions,
            };
            self.shade_camera_samples(samples, scratch, stats);
            let added = next - have;
            let mut kept = 0;
            for k in 0..active.len() {
                let mut a = active[k];
                for &v in &scratch.values[k * added..(k + 1) * added] {
                    a.sum += v;
                    a.moments.add(v);
                }
                let wanted = if skip_flat {
                    adaptive_sample_count(a.moments.deviation(), t)
                } else {
                    ADAPTIVE_MAX_SAMPLES
                };
                if wanted > next {
                    active[kept] = a;
                    kept += 1;
                } else {
                    let (x, y) = pixels[a.index];
                    rows[(y - tile.y0) as usize][(x - tile.x0) as usize] = a.sum / next as f32;
                    stats.aa_samples_skipped += (ADAPTIVE_MAX_SAMPLES - next) as u64;
                }
            }
            active.truncate(kept);
            have = next;
            next *= 2;
        }
    }
}
