//! Which points of the pixel's sample sequences each path draws: every random decision a
//! render makes (a light's shadow rays, sky and environment rays, points on emitters, glossy
//! lobes) is a point of an Owen-scrambled, shuffled Sobol sequence (`sobol_burley`), chosen by
//! the pixel, the camera sample, the branches taken and what is sampled, so images never
//! depend on threads, tiles or backends.

use crate::math::{hash32, SampleSeed};
use crate::sobol;
use std::ops::Range;

/// The length of the sequences: indices past it go on in a sequence of another seed.
const SEQUENCE_LENGTH: u64 = sobol::SEQUENCE_LENGTH as u64;

/// Which points of its pixel's sample sequences a path draws: the sequences' `seed` (the
/// pixel's, then one per branch taken), and the path's `index` among the pixel's paths (its
/// camera sample, then its glossy sample at each split).
///
/// A hit that takes `n` samples of a stream (a light, the sky, a glossy lobe...) takes points
/// `index·n .. index·n + n` of that stream's Owen-scrambled, shuffled Sobol sequence. With `n` a
/// power of two these points are a (0,m,2)-net of their own, and the points of a pixel's first
/// `k` camera samples together are one too: a pixel's light, sky and glossy samples are
/// stratified across its anti-aliasing samples, not only within each. Every point depends only
/// on the pixel, the sample and the branches, never on threads, tiles or backends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathSamples {
    seed: u32,
    /// Below [`SEQUENCE_LENGTH`].
    index: u32,
}

impl PathSamples {
    /// The samples of camera sample `sample` of pixel (`x`, `y`) in a render of `seed`.
    pub fn pixel(x: u32, y: u32, sample: u32, seed: SampleSeed) -> PathSamples {
        let pixel = seed.reseed(hash32(x ^ hash32(y ^ CAMERA_SAMPLE_SEED)));
        PathSamples::folded(pixel, u64::from(sample))
    }

    /// The samples of a camera sample at image `position` (pixels) that belongs to no one
    /// pixel's sequence (adaptive AA's corner samples, which four pixels share): a sequence of
    /// its own, seeded by the position (and `seed`).
    pub fn at_position([x, y]: [f32; 2], seed: SampleSeed) -> PathSamples {
        PathSamples {
            seed: seed.reseed(hash32(x.to_bits() ^ hash32(y.to_bits() ^ CAMERA_SAMPLE_SEED))),
            index: 0,
        }
    }

    /// Point `index` of the sequences of `seed`, an index past their length going on in the
    /// sequences of another seed.
    fn folded(seed: u32, index: u64) -> PathSamples {
        let (lap, index) = (index / SEQUENCE_LENGTH, (index % SEQUENCE_LENGTH) as u32);
        let seed = if lap == 0 {
            seed
        } else {
            hash32(seed ^ hash32(lap as u32))
        };
        PathSamples { seed, index }
    }

    /// The samples of the branch that leaves the hit along `branch` (one ray).
    pub(crate) fn branch(self, branch: u32) -> PathSamples {
        PathSamples {
            seed: stream_seed(self.seed, branch),
            index: self.index,
        }
    }

    /// The samples of the `k`-th of `count` rays that a hit spreads one branch over (glossy
    /// rays), after [`PathSamples::branch`].
    pub(crate) fn split(self, k: u32, count: u32) -> PathSamples {
        PathSamples::folded(self.seed, u64::from(self.index) * u64::from(count) + u64::from(k))
    }

    /// The `count` points this path's hit takes of `stream`.
    pub(crate) fn stream(self, stream: u32, count: u32) -> SampleStream {
        SampleStream {
            seed: stream_seed(self.seed, stream),
            first: u64::from(self.index) * u64::from(count),
        }
    }
}

/// The points one hit takes of one stream's sequence ([`PathSamples::stream`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SampleStream {
    seed: u32,
    first: u64,
}

impl SampleStream {
    /// Point `j` of the hit's points, in four dimensions.
    #[inline]
    pub(crate) fn sample(&self, j: u32) -> [f32; 4] {
        let at = PathSamples::folded(self.seed, self.first + u64::from(j));
        sobol::sample_4d(at.index, at.seed)
    }
}

/// Decorrelates the camera samples' seeds from other hashes of image positions (the lens's).
const CAMERA_SAMPLE_SEED: u32 = 0x51d3_0b7e;

/// Where a batch of camera rays goes through the image, for their [`PathSamples`].
#[derive(Clone, Debug)]
pub(crate) enum CameraSamples<'a> {
    /// The same `offsets` in every pixel of `pixels`, pixel-major: offset k is the pixel's
    /// sample k.
    Pattern {
        pixels: &'a [(u32, u32)],
        offsets: &'a [[f32; 2]],
    },
    /// The same `offsets` in every pixel, samples of no one pixel (see
    /// [`PathSamples::at_position`]).
    Shared {
        pixels: &'a [(u32, u32)],
        offsets: &'a [[f32; 2]],
    },
    /// Samples `range` of each pixel of `pixels`, pixel-major, through `positions`.
    Sequence {
        pixels: &'a [(u32, u32)],
        range: Range<u32>,
        positions: &'a [[f32; 2]],
    },
}

impl CameraSamples<'_> {
    /// The samples of ray `i`'s path in a render of `seed`.
    #[inline]
    pub(crate) fn path_samples(&self, i: usize, seed: SampleSeed) -> PathSamples {
        match self {
            CameraSamples::Pattern { pixels, offsets } => {
                let (x, y) = pixels[i / offsets.len()];
                PathSamples::pixel(x, y, (i % offsets.len()) as u32, seed)
            }
            CameraSamples::Shared { pixels, offsets } => {
                let ((x, y), o) = (pixels[i / offsets.len()], offsets[i % offsets.len()]);
                PathSamples::at_position([x as f32 + o[0], y as f32 + o[1]], seed)
            }
            CameraSamples::Sequence { pixels, range, .. } => {
                let n = range.len();
                let (x, y) = pixels[i / n];
                PathSamples::pixel(x, y, range.start + (i % n) as u32, seed)
            }
        }
    }
}

/// The seed of a hit's sample sequence in `stream` (a light's index, the sky...), from the
/// seed of the path that reached the hit.
fn stream_seed(path_seed: u32, stream: u32) -> u32 {
    hash32(path_seed ^ hash32(stream))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Camera sample `k` of pixel (`x`, `y`) in the default seed's render.
    fn camera_sample(x: u32, y: u32, k: u32) -> PathSamples {
        PathSamples::pixel(x, y, k, SampleSeed::default())
    }

    /// Whether `points` (2^m of them) are a (0,m,2)-net: one point in each elementary
    /// interval of every shape 2^-a × 2^-(m-a).
    fn is_net(points: &[[f32; 2]]) -> bool {
        let m = points.len().trailing_zeros();
        assert!(points.len().is_power_of_two());
        (0..=m).all(|a| {
            let (cols, rows) = (1usize << a, 1usize << (m - a));
            let mut seen = vec![false; points.len()];
            points.iter().all(|&[u, v]| {
                let cell = (u * cols as f32) as usize + cols * (v * rows as f32) as usize;
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    fn points(stream: SampleStream, n: u32) -> Vec<[f32; 2]> {
        (0..n).map(|j| stream.sample(j)).map(|[u, v, ..]| [u, v]).collect()
    }

    #[test]
    fn a_pixels_samples_are_stratified_per_camera_sample_and_across_them() {
        for (x, y) in [(0, 0), (7, 3), (1919, 1079)] {
            let mut pixel = Vec::new();
            for k in 0..16 {
                let hit = points(camera_sample(x, y, k).stream(2, 4), 4);
                assert!(is_net(&hit), "camera sample {k} of ({x}, {y})");
                pixel.extend(hit);
                if (k + 1).is_power_of_two() {
                    assert!(is_net(&pixel), "the first {} camera samples of ({x}, {y})", k + 1);
                }
            }
            // The glossy rays of a hit split the pixel's sequences again: each ray's own
            // points, and all of them together, are nets as well.
            let mut split = Vec::new();
            for g in 0..8 {
                let ray = camera_sample(x, y, 3).branch(1).split(g, 8);
                split.extend(points(ray.stream(0, 2), 2));
            }
            assert!(is_net(&split));
        }
        // Pixels, streams and branches draw different sequences.
        let first = |p: PathSamples, stream| p.stream(stream, 1).sample(0);
        let a = camera_sample(4, 4, 0);
        assert_ne!(first(a, 0), first(camera_sample(5, 4, 0), 0));
        assert_ne!(first(a, 0), first(camera_sample(4, 5, 0), 0));
        assert_ne!(first(a, 0), first(a, 1));
        assert_ne!(first(a, 0), first(a.branch(1), 0));
        assert_ne!(first(a.branch(1), 0), first(a.branch(2), 0));
    }

    #[test]
    fn indices_past_the_sequence_go_on_in_another() {
        // Sample 2^16 + 5 of a pixel is a valid point of another sequence, not sample 5 again.
        let wrapped = PathSamples::folded(9, SEQUENCE_LENGTH + 5);
        assert_eq!(wrapped.index, 5);
        assert_ne!(wrapped.seed, 9);
        assert_eq!(PathSamples::folded(9, 5), PathSamples { seed: 9, index: 5 });
        // Deep glossy splits multiply the index past 2^32 without overflowing.
        let mut p = camera_sample(1, 2, 4095);
        for _ in 0..6 {
            p = p.branch(1).split(4095, 4096);
            assert!(u64::from(p.index) < SEQUENCE_LENGTH);
        }
        let [u, v, w, z] = p.stream(0, 4096).sample(4095);
        assert!([u, v, w, z].iter().all(|c| (0.0..1.0).contains(c)));
    }
}
