//! Adaptive anti-aliasing, in the spirit of Whitted's own: every pixel is first sampled at its
//! four corners (shared with its neighbours) and its centre, a quincunx of five samples for two
//! rays per pixel (the centre only where the corners agree: where they do not, the pixel is
//! refined whatever its centre shows); where those disagree, the pixel is resampled with its
//! own Owen-scrambled Sobol sequence, the count doubling until it matches the deviation of its
//! samples.
//!
//! Where the light at a hit is estimated from samples (lights with a size, emitters, a sky or
//! an environment, ambient occlusion), five samples cannot tell a converged pixel from a noisy
//! one: a window of sky that a few rays per sample miss in all five looks flat. There no
//! corners are traced: every pixel takes [`NOISY_FIRST_ROUND`] samples of its own sequence and
//! doubles them, up to [`ADAPTIVE_MAX_SAMPLES`], while the estimated error of its mean exceeds
//! [`NOISE_TARGET`] × threshold (display units). The estimate is half the difference of the
//! means of the first and the second half of its samples (two nets of the same sequence), the
//! largest in the pixel's 3×3 neighbourhood in the tile: one pixel's estimate is itself noisy,
//! and noise covers regions. The first round is also large enough to measure an edge.

use super::path_samples::CameraSamples;
use super::sampling::{
    adaptive_sample_count, display_spread, needs_refinement, AdaptiveSequence, DisplayMoments,
    ADAPTIVE_FIRST_REFINEMENT, ADAPTIVE_MAX_SAMPLES, NOISY_FIRST_ROUND,
};
use super::stats::RenderStats;
use super::tiles::{Tile, TileContext, TileScratch};
use crate::accel::Accelerator;
use glam::Vec3;

/// The centre's weight in an unrefined pixel's value; each corner has a quarter of the rest.
/// Two thirds integrates x² across the pixel exactly: over [−½, ½] that is 1/12, and
/// ⅔·0 + ⅓·¼ = 1/12 (equal weights would blur smooth gradients such as textures more).
const CENTRE_WEIGHT: f32 = 2.0 / 3.0;

/// The estimated error of a noisy pixel's mean (display units) that stops its refinement, as a
/// fraction of the threshold.
const NOISE_TARGET: f32 = 0.25;

// A noisy pixel's first round must also measure the edges that cross it: elsewhere an edge
// takes at least `ADAPTIVE_FIRST_REFINEMENT` samples, and a noisy pixel's corners are not traced.
const _: () = assert!(NOISY_FIRST_ROUND as usize >= ADAPTIVE_FIRST_REFINEMENT);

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

    /// The per-channel extremes of the four corners of pixel (`x`, `y`).
    fn extremes(&self, x: u32, y: u32) -> (Vec3, Vec3) {
        let q = self.quad(x, y);
        q[1..].iter().fold((q[0], q[0]), |(lo, hi), &v| (lo.min(v), hi.max(v)))
    }
}

/// A noisy tile's estimated error of each pixel's mean (display units), the latest its
/// refinement measured.
struct ErrorMap {
    errors: Vec<f32>,
    width: usize,
    height: usize,
    origin: (u32, u32),
}

impl ErrorMap {
    fn new(tile: &Tile) -> ErrorMap {
        let (width, height) = ((tile.x1 - tile.x0) as usize, (tile.y1 - tile.y0) as usize);
        ErrorMap {
            errors: vec![0.0; width * height],
            width,
            height,
            origin: (tile.x0, tile.y0),
        }
    }

    fn cell(&self, x: u32, y: u32) -> (usize, usize) {
        ((x - self.origin.0) as usize, (y - self.origin.1) as usize)
    }

    /// Records pixel (`x`, `y`)'s estimate from the means of the two halves of its samples:
    /// half their difference.
    fn set(&mut self, x: u32, y: u32, (first_half, second_half): (Vec3, Vec3)) {
        let (cx, cy) = self.cell(x, y);
        self.errors[cy * self.width + cx] =
            0.5 * display_spread(first_half.min(second_half), first_half.max(second_half));
    }

    /// The largest estimate in pixel (`x`, `y`)'s 3×3 neighbourhood within the tile: one
    /// pixel's estimate is itself noisy, and noise spreads over regions.
    fn largest_around(&self, x: u32, y: u32) -> f32 {
        let (cx, cy) = self.cell(x, y);
        (cy.saturating_sub(1)..(cy + 2).min(self.height))
            .flat_map(|j| (cx.saturating_sub(1)..(cx + 2).min(self.width)).map(move |i| j * self.width + i))
            .map(|i| self.errors[i])
            .fold(0.0, f32::max)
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
        if self.noisy && skip_flat {
            return self.render_tile_noisy(tile, pixels, rows, scratch, stats);
        }
        if skip_flat {
            // A tile that sees none of the scene is flat: corners and centres all miss, and no
            // pixel is refined.
            let (tw, th) = ((tile.x1 - tile.x0) as u64, (tile.y1 - tile.y0) as u64);
            let samples = (tw + 1) * (th + 1) + tw * th;
            if let Some(l) = self.empty_tile_radiance(tile, samples, stats) {
                let corners = std::iter::repeat_n(l, 4).sum::<Vec3>();
                let value = l * CENTRE_WEIGHT + corners * ((1.0 - CENTRE_WEIGHT) / 4.0);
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
            let (lo, hi) = corners.extremes(x, y);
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
        self.refine(tile, pixels, (active, ADAPTIVE_FIRST_REFINEMENT), rows, scratch, stats);
    }

    /// [`Self::render_tile_adaptive`] where light is sampled: five samples cannot see noise, so
    /// every pixel takes its own sequence from the start, by its estimated error.
    fn render_tile_noisy(
        &self,
        tile: &Tile,
        pixels: &[(u32, u32)],
        rows: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let first = NOISY_FIRST_ROUND as usize;
        stats.pixels_refined += pixels.len() as u64;
        if let Some(value) = self.empty_tile_value(tile, first, stats) {
            // A tile that sees none of the scene stops after its first round, which agrees
            // with itself.
            Self::fill_tile(rows, value, stats);
            stats.aa_samples_skipped += ((ADAPTIVE_MAX_SAMPLES - first) * pixels.len()) as u64;
            return;
        }
        let active = (0..pixels.len()).map(RefiningPixel::new).collect();
        self.refine(tile, pixels, (active, first), rows, scratch, stats);
    }

    /// Refinement: each pixel's sequence in doublings, one batch each, until the deviation of
    /// its samples (where light is sampled, the estimated error of their mean) asks for no
    /// more; the pixel's value is the mean of its refinement samples.
    fn refine(
        &self,
        tile: &Tile,
        pixels: &[(u32, u32)],
        (mut active, first): (Vec<RefiningPixel>, usize),
        rows: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let t = self.aa_threshold;
        let (skip_flat, seed) = (self.integrator.settings().skip.aa, self.integrator.settings().seed);
        let mut positions: Vec<[f32; 2]> = Vec::new();
        let mut refining: Vec<(u32, u32)> = Vec::new();
        let (mut have, mut next) = (0, first);
        let mut errors = self.noisy.then(|| ErrorMap::new(tile));
        while !active.is_empty() {
            positions.clear();
            refining.clear();
            for a in &active {
                let (x, y) = pixels[a.index];
                refining.push((x, y));
                let sequence = AdaptiveSequence::for_pixel(x, y, seed);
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
            for (k, a) in active.iter_mut().enumerate() {
                let values = &scratch.values[k * added..(k + 1) * added];
                if let Some(errors) = &mut errors {
                    // The means of the first and second half of the pixel's samples (each a
                    // net): half their difference estimates the error of the mean of both.
                    let mean = |v: &[Vec3]| v.iter().sum::<Vec3>() / v.len() as f32;
                    let halves = if have == 0 {
                        let (first, second) = values.split_at(added / 2);
                        (mean(first), mean(second))
                    } else {
                        (a.sum / have as f32, mean(values))
                    };
                    let (x, y) = pixels[a.index];
                    errors.set(x, y, halves);
                }
                for &v in values {
                    a.sum += v;
                    a.moments.add(v);
                }
            }
            let mut kept = 0;
            for k in 0..active.len() {
                let a = active[k];
                let (x, y) = pixels[a.index];
                let wanted = if !skip_flat {
                    ADAPTIVE_MAX_SAMPLES
                } else if let Some(errors) = &errors {
                    if errors.largest_around(x, y) > NOISE_TARGET * t {
                        (2 * next).min(ADAPTIVE_MAX_SAMPLES)
                    } else {
                        next
                    }
                } else {
                    adaptive_sample_count(a.moments.deviation(), t)
                };
                if wanted > next {
                    active[kept] = a;
                    kept += 1;
                } else {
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
