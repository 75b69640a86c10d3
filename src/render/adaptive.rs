//! Adaptive anti-aliasing, in the spirit of Whitted's own: every pixel is first sampled at its
//! four corners (shared with its neighbours) and its centre, a quincunx of five samples for two
//! rays per pixel (the centre only where the corners agree: where they do not, the pixel is
//! refined whatever its centre shows); where those disagree, the pixel is resampled with its
//! own Owen-scrambled Sobol sequence, the count doubling until it matches the deviation of its
//! samples.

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

impl<A: Accelerator> TileContext<'_, A> {
    /// Renders `tile` (whose pixels, in tracing order, are `pixels`) with adaptive AA.
    pub(super) fn render_tile_adaptive(
        &self,
        tile: &Tile,
        pixels: &[(u32, u32)],
        rows: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let (tw, th) = ((tile.x1 - tile.x0) as usize, (tile.y1 - tile.y0) as usize);
        // Corners: the tile's (w+1)×(h+1) grid of pixel corners, traced in blocks like pixels.
        let corner_tile = Tile {
            x1: tile.x1 + 1,
            y1: tile.y1 + 1,
            ..*tile
        };
        let mut corner_pixels = Vec::with_capacity((tw + 1) * (th + 1));
        corner_tile.pixels_into(&mut corner_pixels);
        self.shade_samples(&corner_pixels, &[[0.0, 0.0]], scratch, stats);
        let mut corners = vec![Vec3::ZERO; (tw + 1) * (th + 1)];
        for (&(x, y), &v) in corner_pixels.iter().zip(&scratch.values) {
            corners[(y - tile.y0) as usize * (tw + 1) + (x - tile.x0) as usize] = v;
        }
        let t = self.aa_threshold;
        let skip_flat = self.integrator.settings().skip.aa;
        let quad = |x: u32, y: u32| {
            let (cx, cy) = ((x - tile.x0) as usize, (y - tile.y0) as usize);
            let at = |dx: usize, dy: usize| corners[(cy + dy) * (tw + 1) + cx + dx];
            [at(0, 0), at(1, 0), at(0, 1), at(1, 1)]
        };
        // Pixels to refine: (pixel index, sum of the refinement samples, their display moments).
        // A pixel whose corners alone differ by more than the threshold is refined whatever its
        // centre shows, and a refined pixel's value uses only its refinement samples, so its
        // centre is not traced.
        let mut active: Vec<(usize, Vec3, DisplayMoments)> = Vec::new();
        // Pixels whose centre decides, with their corners' per-channel extremes.
        let mut centred: Vec<(usize, Vec3, Vec3)> = Vec::with_capacity(pixels.len());
        for (i, &(x, y)) in pixels.iter().enumerate() {
            let q = quad(x, y);
            let (lo, hi) = q[1..].iter().fold((q[0], q[0]), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            if !skip_flat || needs_refinement(lo, hi, t) {
                active.push((i, Vec3::ZERO, DisplayMoments::default()));
            } else {
                centred.push((i, lo, hi));
            }
        }
        let mut centre_pixels = corner_pixels;
        centre_pixels.clear();
        centre_pixels.extend(centred.iter().map(|&(i, ..)| pixels[i]));
        self.shade_samples(&centre_pixels, &[[0.5, 0.5]], scratch, stats);
        for (&(i, lo, hi), &centre) in centred.iter().zip(&scratch.values) {
            if needs_refinement(lo.min(centre), hi.max(centre), t) {
                active.push((i, Vec3::ZERO, DisplayMoments::default()));
            } else {
                let (x, y) = pixels[i];
                rows[(y - tile.y0) as usize][(x - tile.x0) as usize] =
                    centre * CENTRE_WEIGHT + quad(x, y).iter().sum::<Vec3>() * ((1.0 - CENTRE_WEIGHT) / 4.0);
                stats.aa_samples_skipped += ADAPTIVE_MAX_SAMPLES as u64;
            }
        }
        // In tracing order again, so refinement packets hold neighbouring pixels.
        active.sort_unstable_by_key(|a| a.0);
        stats.pixels_refined += active.len() as u64;
        // Refinement: the pixel's sequence in doublings, one batch each, until the deviation of
        // its samples asks for no more.
        let mut positions: Vec<[f32; 2]> = Vec::new();
        let (mut have, mut next) = (0, ADAPTIVE_FIRST_REFINEMENT);
        while !active.is_empty() {
            positions.clear();
            for a in &active {
                let (x, y) = pixels[a.0];
                let sequence = AdaptiveSequence::for_pixel(x, y);
                positions.extend((have..next).map(|i| {
                    let [u, v] = sequence.sample(i as u32);
                    [x as f32 + u, y as f32 + v]
                }));
            }
            self.shade_positions(&positions, scratch, stats);
            let added = next - have;
            let mut kept = 0;
            for k in 0..active.len() {
                let (i, mut sum, mut moments) = active[k];
                for &v in &scratch.values[k * added..(k + 1) * added] {
                    sum += v;
                    moments.add(v);
                }
                let wanted = if skip_flat {
                    adaptive_sample_count(moments.deviation(), t)
                } else {
                    ADAPTIVE_MAX_SAMPLES
                };
                if wanted > next {
                    active[kept] = (i, sum, moments);
                    kept += 1;
                } else {
                    let (x, y) = pixels[i];
                    rows[(y - tile.y0) as usize][(x - tile.x0) as usize] = sum / next as f32;
                    stats.aa_samples_skipped += (ADAPTIVE_MAX_SAMPLES - next) as u64;
                }
            }
            active.truncate(kept);
            have = next;
            next *= 2;
        }
    }
}
