//! Image tiles: the unit of parallel work. Camera rays in a tile are traced in 4×4 pixel
//! blocks so packet backends see coherent rays; each pixel's samples follow the
//! anti-aliasing pattern (adaptive AA has its own pass, in `adaptive.rs`).

use super::path_samples::CameraSamples;
use super::sampling::{AdaptiveSequence, AntiAliasing};
use super::stats::{RayKind, RenderStats};
use super::whitted::BatchScratch;
use super::whitted::WhittedIntegrator;
use crate::accel::{Accelerator, Hit};
use crate::camera::PerspectiveCamera;
use crate::error::{Error, Result};
use crate::film::Film;
use crate::math::{Bounds3, Ray};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Tile side in pixels.
pub const TILE_SIZE: u32 = 32;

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
        self.pixels_into(&mut out);
        out
    }

    /// [`Tile::pixels`] into a reused buffer.
    pub fn pixels_into(&self, out: &mut Vec<(u32, u32)>) {
        out.clear();
        for by in (self.y0..self.y1).step_by(4) {
            for bx in (self.x0..self.x1).step_by(4) {
                for y in by..(by + 4).min(self.y1) {
                    for x in bx..(bx + 4).min(self.x1) {
                        out.push((x, y));
                    }
                }
            }
        }
    }
}

/// The tiles covering the film, each with its rows of the film's pixels (disjoint borrows, so
/// tiles can be rendered in parallel straight into the film).
pub fn tiles_of(film: &mut Film) -> Vec<(Tile, Vec<&mut [Vec3]>)> {
    let (width, height) = (film.width(), film.height());
    let mut out: Vec<(Tile, Vec<&mut [Vec3]>)> = tiles(width, height)
        .into_iter()
        .map(|t| (t, Vec::with_capacity(TILE_SIZE as usize)))
        .collect();
    let per_band = width.div_ceil(TILE_SIZE) as usize;
    for (y, row) in film.pixels_mut().chunks_mut(width as usize).enumerate() {
        let band = y / TILE_SIZE as usize;
        let mut rest = row;
        for (tile, rows) in &mut out[band * per_band..(band + 1) * per_band] {
            let (mine, others) = rest.split_at_mut((tile.x1 - tile.x0) as usize);
            rows.push(mine);
            rest = others;
        }
    }
    out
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

/// Per-worker buffers reused from tile to tile.
#[derive(Default)]
pub(crate) struct TileScratch {
    pub(super) pixels: Vec<(u32, u32)>,
    rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
    pub(super) values: Vec<Vec3>,
    batch: BatchScratch,
}

/// Camera samples a fixed-count tile shades at once (whole pixels; at least one pixel).
const FIXED_BATCH_SAMPLES: usize = 1024;

/// The samples of a pixel a sample range holds at least once past its first doublings: eight
/// samples of one pixel fill a packet of rays that start and end close together (ranges of one
/// sample, each packet spread over eight pixels, made `--spp 16` renders about 6% slower).
pub const PASS_SAMPLES: u32 = 8;

/// The ranges of sample indices a fixed count of `n` samples per pixel is taken in: [0, 1),
/// [1, 2), [2, 4), [4, 8)… doubling up to [`PASS_SAMPLES`] or about a sixteenth of `n`
/// (rounded up to a power of two), whichever is more, then ranges of that size up to `n`. Each
/// power-of-two prefix of a pixel's Sobol sequence is a net, so the samples taken are evenly
/// spread over the pixel after every range; a progressive render shows the image after each,
/// and the sixteenth keeps any one pass of a large count to about what a tile share costs.
pub fn sample_passes(n: u32) -> Vec<Range<u32>> {
    let cap = n.div_ceil(16).next_power_of_two().max(PASS_SAMPLES);
    let mut out = Vec::new();
    let mut start = 0;
    while start < n {
        let end = (start + start.clamp(1, cap)).min(n);
        out.push(start..end);
        start = end;
    }
    out
}

/// What every tile of one render shares.
pub(crate) struct TileContext<'r, A> {
    /// The camera.
    pub camera: &'r PerspectiveCamera,
    /// The backend.
    pub accel: &'r A,
    /// The integrator.
    pub integrator: &'r WhittedIntegrator<'r>,
    /// Anti-aliasing mode.
    pub aa: AntiAliasing,
    /// Adaptive AA threshold.
    pub aa_threshold: f32,
    /// Whether the light at a hit is estimated from samples
    /// ([`WhittedIntegrator::samples_light`]): adaptive AA then samples every pixel by the
    /// estimated error of its mean.
    pub noisy: bool,
    /// Tiles whose camera rays all miss the scene are filled without tracing, when the
    /// scene allows it.
    pub empty_view: Option<EmptyView>,
}

/// What fills a tile that sees none of the scene: every camera ray through it misses `bounds`
/// (the backends' culling box) and sees `radiance` (no environment map in view).
#[derive(Clone, Copy, Debug)]
pub(crate) struct EmptyView {
    /// The box every hit lies in.
    pub bounds: Bounds3,
    /// What a camera ray that hits nothing sees.
    pub radiance: Vec3,
}

impl EmptyView {
    /// The shortcut for a scene whose misses see `radiance` everywhere (`None`: they do not).
    pub fn new(bounds: Bounds3, radiance: Option<Vec3>) -> Option<EmptyView> {
        radiance.map(|radiance| EmptyView { bounds, radiance })
    }
}

impl<A: Accelerator> TileContext<'_, A> {
    /// Traces and shades the camera rays of `samples`; leaves their values in order (pixel-major)
    /// in `scratch.values`.
    pub(super) fn shade_camera_samples(
        &self,
        samples: CameraSamples,
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        scratch.rays.clear();
        let start = stats.clock();
        let seed = self.integrator.settings().seed;
        match &samples {
            CameraSamples::Pattern { pixels, offsets } | CameraSamples::Shared { pixels, offsets } => {
                self.camera.rays_into(pixels, offsets, seed, &mut scratch.rays)
            }
            CameraSamples::Sequence {
                pixels,
                range,
                positions,
            } => self
                .camera
                .rays_at_samples(pixels, range.clone(), positions, seed, &mut scratch.rays),
        }
        stats.add_time(start, |t| &mut t.camera_rays_ns);
        self.shade_rays(samples, scratch, stats);
    }

    /// Traces and shades the camera rays in `scratch.rays`, through the image at `samples`, into
    /// `scratch.values`.
    fn shade_rays(&self, samples: CameraSamples, scratch: &mut TileScratch, stats: &mut RenderStats) {
        scratch.hits.clear();
        scratch.hits.resize(scratch.rays.len(), None);
        let (rays, hits) = (&scratch.rays, &mut scratch.hits);
        self.integrator
            .closest_hits(self.accel, rays, hits, RayKind::Primary, stats);
        stats.primary_rays += rays.len() as u64;
        self.integrator.radiance_batch(
            self.accel,
            (rays, &samples),
            hits,
            &mut scratch.values,
            &mut scratch.batch,
            stats,
        );
        for l in &mut scratch.values {
            if !l.is_finite() {
                stats.non_finite_samples += 1;
                *l = Vec3::ZERO;
            }
        }
    }

    /// What each of `samples` camera rays through `tile` sees when none of them can meet the
    /// scene (`None` when some may): the miss radiance, or zero where a traced sample would be
    /// zeroed as non-finite. The samples count as camera rays.
    pub(super) fn empty_tile_radiance(&self, tile: &Tile, samples: u64, stats: &mut RenderStats) -> Option<Vec3> {
        let empty = self.empty_view?;
        let region = [tile.x0 as f32, tile.y0 as f32, tile.x1 as f32, tile.y1 as f32];
        if self.camera.region_may_see(region, &empty.bounds) {
            return None;
        }
        stats.primary_rays += samples;
        stats.empty_tiles += 1;
        if !empty.radiance.is_finite() {
            stats.non_finite_samples += samples;
            return Some(Vec3::ZERO);
        }
        Some(empty.radiance)
    }

    /// The value every pixel of `tile` takes, `n` samples each, when no camera ray through it
    /// can meet the scene: the mean of `n` misses, computed as a traced pixel's is (so the image
    /// is the same bit for bit).
    pub(super) fn empty_tile_value(&self, tile: &Tile, n: usize, stats: &mut RenderStats) -> Option<Vec3> {
        let samples = (tile.x1 - tile.x0) as u64 * (tile.y1 - tile.y0) as u64 * n as u64;
        let radiance = self.empty_tile_radiance(tile, samples, stats)?;
        Some(match n {
            1 => radiance,
            _ => std::iter::repeat_n(radiance, n).sum::<Vec3>() / n as f32,
        })
    }

    /// [`TileContext::render_tile`] with `n` samples per pixel from each pixel's Sobol sequence:
    /// the samples of each of [`sample_passes`]`(n)` added to `rows`, then divided by `n`. A
    /// progressive render adds the same passes one at a time, so it ends at this image bit for
    /// bit.
    fn render_tile_fixed(
        &self,
        tile: &Tile,
        pixels: &[(u32, u32)],
        n: u32,
        rows: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        rows.iter_mut().for_each(|row| row.fill(Vec3::ZERO));
        for range in sample_passes(n) {
            self.add_samples(tile, pixels, range, rows, scratch, stats);
        }
        let start = stats.clock();
        rows.iter_mut()
            .flat_map(|row| row.iter_mut())
            .for_each(|sum| *sum /= n as f32);
        stats.add_time(start, |t| &mut t.film_ns);
    }

    /// Adds samples `range` of each pixel's Sobol sequence to `sums` (the tile's rows of sums,
    /// `sums[y - y0][x - x0]`), in batches of about [`FIXED_BATCH_SAMPLES`] samples; a tile
    /// that sees none of the scene adds what a miss sees, as often.
    fn add_samples(
        &self,
        tile: &Tile,
        pixels: &[(u32, u32)],
        range: Range<u32>,
        sums: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let n = range.len();
        let samples = (tile.x1 - tile.x0) as u64 * (tile.y1 - tile.y0) as u64 * n as u64;
        if let Some(radiance) = self.empty_tile_radiance(tile, samples, stats) {
            let start = stats.clock();
            for sum in sums.iter_mut().flat_map(|row| row.iter_mut()) {
                for _ in 0..n {
                    *sum += radiance;
                }
            }
            stats.add_time(start, |t| &mut t.film_ns);
            return;
        }
        let per_batch = (FIXED_BATCH_SAMPLES / n).max(1);
        let mut positions = Vec::with_capacity(per_batch * n);
        let seed = self.integrator.settings().seed;
        for chunk in pixels.chunks(per_batch) {
            positions.clear();
            for &(x, y) in chunk {
                let sequence = AdaptiveSequence::for_pixel(x, y, seed);
                positions.extend(range.clone().map(|i| {
                    let [sx, sy] = sequence.sample(i);
                    [x as f32 + sx, y as f32 + sy]
                }));
            }
            let samples = CameraSamples::Sequence {
                pixels: chunk,
                range: range.clone(),
                positions: &positions,
            };
            self.shade_camera_samples(samples, scratch, stats);
            let start = stats.clock();
            for (&(x, y), s) in chunk.iter().zip(scratch.values.chunks(n)) {
                let sum = &mut sums[(y - tile.y0) as usize][(x - tile.x0) as usize];
                for &v in s {
                    *sum += v;
                }
            }
            stats.add_time(start, |t| &mut t.film_ns);
        }
    }

    /// Adds samples `range` of every pixel of `tile` to `sums` (see [`TileContext::add_samples`]):
    /// one pass of a progressive render with a fixed sample count.
    pub fn add_samples_to_tile(
        &self,
        tile: &Tile,
        range: Range<u32>,
        sums: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let start = stats.clock();
        let mut pixels = std::mem::take(&mut scratch.pixels);
        tile.pixels_into(&mut pixels);
        self.add_samples(tile, &pixels, range, sums, scratch, stats);
        scratch.pixels = pixels;
        stats.add_time(start, |t| &mut t.tiles_ns);
    }

    /// Renders one tile into `rows`: the tile's rows of the film, `rows[y - y0][x - x0]`.
    pub fn render_tile(
        &self,
        tile: &Tile,
        rows: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let start = stats.clock();
        let mut pixels = std::mem::take(&mut scratch.pixels);
        tile.pixels_into(&mut pixels);
        match self.aa {
            AntiAliasing::Adaptive => self.render_tile_adaptive(tile, &pixels, rows, scratch, stats),
            aa => {
                let pattern = aa.uniform_pattern();
                let n = match aa {
                    AntiAliasing::Samples(n) => n as usize,
                    _ => pattern.expect("adaptive AA and fixed counts have no pattern").len(),
                };
                match (self.empty_tile_value(tile, n, stats), pattern) {
                    (Some(value), _) => Self::fill_tile(rows, value, stats),
                    (None, Some(pattern)) => self.render_tile_uniform(tile, &pixels, pattern, rows, scratch, stats),
                    (None, None) => self.render_tile_fixed(tile, &pixels, n as u32, rows, scratch, stats),
                }
            }
        }
        scratch.pixels = pixels;
        stats.add_time(start, |t| &mut t.tiles_ns);
    }

    /// Every pixel of the tile's `rows` set to `value`.
    pub(super) fn fill_tile(rows: &mut [&mut [Vec3]], value: Vec3, stats: &mut RenderStats) {
        let start = stats.clock();
        rows.iter_mut().for_each(|row| row.fill(value));
        stats.add_time(start, |t| &mut t.film_ns);
    }

    /// [`TileContext::render_tile`] with the same sample positions `pattern` in every pixel.
    fn render_tile_uniform(
        &self,
        tile: &Tile,
        pixels: &[(u32, u32)],
        pattern: &[[f32; 2]],
        rows: &mut [&mut [Vec3]],
        scratch: &mut TileScratch,
        stats: &mut RenderStats,
    ) {
        let n = pattern.len();
        self.shade_camera_samples(
            CameraSamples::Pattern {
                pixels,
                offsets: pattern,
            },
            scratch,
            stats,
        );
        let samples = std::mem::take(&mut scratch.values);
        let film_start = stats.clock();
        if n == 1 {
            for (&(x, y), &s) in pixels.iter().zip(&samples) {
                rows[(y - tile.y0) as usize][(x - tile.x0) as usize] = s;
            }
        } else {
            for (&(x, y), s) in pixels.iter().zip(samples.chunks(n)) {
                rows[(y - tile.y0) as usize][(x - tile.x0) as usize] = s.iter().sum::<Vec3>() / n as f32;
            }
        }
        stats.add_time(film_start, |t| &mut t.film_ns);
        scratch.values = samples;
    }
}

/// A share of the image's tiles: share `index` of `count` holds the tiles whose row-major
/// index is `index` modulo `count` (interleaved, so shares cost about the same).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TileShare {
    /// Which share, from 0.
    pub index: u32,
    /// How many shares the image is split into.
    pub count: u32,
}

impl TileShare {
    /// Whether tile number `tile` (row-major) belongs to this share: the one rule.
    pub fn holds(&self, tile: usize) -> bool {
        tile % self.count as usize == self.index as usize
    }

    /// The items (tiles in row-major order) this share holds, in order.
    pub fn select<T>(self, items: impl IntoIterator<Item = T>) -> impl Iterator<Item = T> {
        items
            .into_iter()
            .enumerate()
            .filter(move |(i, _)| self.holds(*i))
            .map(|(_, t)| t)
    }
}

impl std::str::FromStr for TileShare {
    type Err = Error;
    /// Parses `K/N` (0 ≤ K < N), e.g. `0/4` … `3/4`, as a Slurm array index or a Kubernetes
    /// completion index gives it.
    fn from_str(s: &str) -> Result<TileShare> {
        let bad = || Error::Invalid(format!("tile share {s:?}: expected K/N with 0 <= K < N, e.g. 0/4"));
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(TileShare { index, count })
    }
}

impl std::fmt::Display for TileShare {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_passes_double_up_to_a_sixteenth_and_cover_the_count_once() {
        let ends = |n: u32| sample_passes(n).iter().map(|r| r.end).collect::<Vec<_>>();
        assert_eq!(ends(2), [1, 2]);
        assert_eq!(ends(12), [1, 2, 4, 8, 12]);
        assert_eq!(ends(64), [1, 2, 4, 8, 16, 24, 32, 40, 48, 56, 64]);
        assert_eq!(ends(256)[..7], [1, 2, 4, 8, 16, 32, 48]);
        for n in 1..=crate::render::sampling::MAX_SAMPLES_PER_PIXEL {
            let passes = sample_passes(n);
            assert!(passes.windows(2).all(|w| w[0].end == w[1].start), "{n}: contiguous");
            assert_eq!((passes[0].start, passes.last().unwrap().end), (0, n), "{n}");
            assert!(passes.len() <= 24, "{n}: {} passes", passes.len());
            let cap = n.div_ceil(16).next_power_of_two().max(PASS_SAMPLES);
            assert!(passes.iter().all(|r| r.len() as u32 <= cap), "{n}");
        }
    }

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
