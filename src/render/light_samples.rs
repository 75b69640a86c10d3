//! Lights with a size: where their shadow rays go. A sphere light (a point or spot light with a
//! radius) or a directional light's disc is seen from a shading point within a cone of
//! directions; its shadow rays are spread uniformly over that cone's solid angle, stratified by
//! an Owen-scrambled Sobol sequence (`sobol_burley`) drawn for the pixel, its sample and the
//! light (see [`PathSamples`]), so the
//! fraction that reaches the light is the share of it the point sees: soft shadows.
//!
//! Shading keeps the light's centre direction and intensity, so an unoccluded sphere light
//! lights a surface exactly as the point light of the same intensity does: its power is the
//! same. Samples below the surface's geometric horizon count as blocked.

use super::interaction::SurfaceInteraction;
use super::shadow_batch::ShadowSample;
use crate::math::{hash32, orthonormal_basis};
use crate::scene::{Light, LightKind};
use glam::Vec3;
use std::ops::Range;

/// The shadow samples per light with a size when the settings say nothing.
pub const DEFAULT_LIGHT_SAMPLES: u32 = 16;

/// Most shadow samples per light and point (the Sobol sequence's length is 2^16).
pub const MAX_LIGHT_SAMPLES: u32 = 4096;

/// Sample `j` of the Owen-scrambled Sobol sequence scrambled by `seed`, in its first four
/// dimensions (computed together; each equals `sobol_burley::sample(j, d, seed)`).
#[inline]
fn sobol4(j: u32, seed: u32) -> [f32; 4] {
    sobol_burley::sample_4d(j, 0, seed)
}

/// The length of `sobol_burley`'s sequences: indices past it go on in a sequence of another
/// seed.
const SEQUENCE_LENGTH: u64 = 1 << 16;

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
    /// The samples of camera sample `sample` of pixel (`x`, `y`).
    pub fn pixel(x: u32, y: u32, sample: u32) -> PathSamples {
        PathSamples::folded(hash32(x ^ hash32(y ^ CAMERA_SAMPLE_SEED)), u64::from(sample))
    }

    /// The samples of a camera sample at image `position` (pixels) that belongs to no one
    /// pixel's sequence (adaptive AA's corner samples, which four pixels share): a sequence of
    /// its own, seeded by the position.
    pub fn at_position([x, y]: [f32; 2]) -> PathSamples {
        PathSamples {
            seed: hash32(x.to_bits() ^ hash32(y.to_bits() ^ CAMERA_SAMPLE_SEED)),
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
    pub(super) fn branch(self, branch: u32) -> PathSamples {
        PathSamples {
            seed: stream_seed(self.seed, branch),
            index: self.index,
        }
    }

    /// The samples of the `k`-th of `count` rays that a hit spreads one branch over (glossy
    /// rays), after [`PathSamples::branch`].
    pub(super) fn split(self, k: u32, count: u32) -> PathSamples {
        PathSamples::folded(self.seed, u64::from(self.index) * u64::from(count) + u64::from(k))
    }

    /// The `count` points this path's hit takes of `stream`.
    pub(super) fn stream(self, stream: u32, count: u32) -> SampleStream {
        SampleStream {
            seed: stream_seed(self.seed, stream),
            first: u64::from(self.index) * u64::from(count),
        }
    }
}

/// The points one hit takes of one stream's sequence ([`PathSamples::stream`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct SampleStream {
    seed: u32,
    first: u64,
}

impl SampleStream {
    /// Point `j` of the hit's points, in four dimensions.
    #[inline]
    pub(super) fn sample(&self, j: u32) -> [f32; 4] {
        let at = PathSamples::folded(self.seed, self.first + u64::from(j));
        sobol4(at.index, at.seed)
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
    /// The samples of ray `i`'s path.
    #[inline]
    pub(crate) fn path_samples(&self, i: usize) -> PathSamples {
        match self {
            CameraSamples::Pattern { pixels, offsets } => {
                let (x, y) = pixels[i / offsets.len()];
                PathSamples::pixel(x, y, (i % offsets.len()) as u32)
            }
            CameraSamples::Shared { pixels, offsets } => {
                let ((x, y), o) = (pixels[i / offsets.len()], offsets[i % offsets.len()]);
                PathSamples::at_position([x as f32 + o[0], y as f32 + o[1]])
            }
            CameraSamples::Sequence { pixels, range, .. } => {
                let n = range.len();
                let (x, y) = pixels[i / n];
                PathSamples::pixel(x, y, range.start + (i % n) as u32)
            }
        }
    }
}

/// The seed of a hit's sample sequence in `stream` (a light's index, the sky...), from the
/// seed of the path that reached the hit.
fn stream_seed(path_seed: u32, stream: u32) -> u32 {
    hash32(path_seed ^ hash32(stream))
}

/// The cone of directions in which a light with a size is seen from a point.
#[derive(Clone, Copy, Debug)]
pub(super) struct LightCone {
    /// Unit direction to the light's centre.
    axis: Vec3,
    /// Its tangent frame.
    tangent: Vec3,
    bitangent: Vec3,
    /// Cosine of the cone's half-angle.
    cos_max: f32,
    /// A sphere's centre and radius (shadow rays end on its surface); `None` for a directional
    /// light, whose shadow rays go to infinity.
    sphere: Option<(Vec3, f32)>,
    /// The point's samples of the light's sequence.
    samples: SampleStream,
}

impl LightCone {
    /// The cone of `light` seen from `p`, whose centre lies in direction `to_light`, sampled by
    /// `samples` (the point's of the light's sequence); `None` when the light has
    /// no size, or `p` is inside its sphere (lit from every side, it is shadowed as by a point
    /// light at the centre).
    pub(super) fn new(light: &Light, (p, samples): (Vec3, SampleStream), to_light: Vec3) -> Option<LightCone> {
        if !light.has_size() {
            return None;
        }
        let (cos_max, sphere) = match light.kind {
            LightKind::Directional { .. } => ((0.5 * light.angular_diameter_deg).to_radians().cos(), None),
            LightKind::Point { position } | LightKind::Spot { position, .. } => {
                let distance = (position - p).length();
                if distance <= light.radius {
                    return None;
                }
                let sin_max = light.radius / distance;
                (
                    (1.0 - sin_max * sin_max).max(0.0).sqrt(),
                    Some((position, light.radius)),
                )
            }
        };
        let (tangent, bitangent) = orthonormal_basis(to_light);
        Some(LightCone {
            axis: to_light,
            tangent,
            bitangent,
            cos_max,
            sphere,
            samples,
        })
    }

    /// The direction of sample `j`, uniform in solid angle over the cone.
    pub(super) fn direction(&self, j: u32) -> Vec3 {
        let [u1, u2, ..] = self.samples.sample(j);
        let cos_theta = 1.0 - u1 * (1.0 - self.cos_max);
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * u2;
        (self.tangent * (sin_theta * phi.cos()) + self.bitangent * (sin_theta * phi.sin()) + self.axis * cos_theta)
            .normalize()
    }

    /// Sample `j`'s shadow ray from `si`, or `None` when it points below the surface.
    pub(super) fn sample(&self, si: &SurfaceInteraction, j: u32) -> Option<ShadowSample> {
        let to_light = self.direction(j);
        if to_light.dot(si.ng) <= 0.0 {
            return None;
        }
        let target = self.sphere.map(|(centre, radius)| {
            // The nearer intersection with the sphere (the ray is inside the cone, so it meets it;
            // rounding at the rim is clamped to the tangent point).
            let oc = centre - si.p;
            let b = to_light.dot(oc);
            let discriminant = (b * b - (oc.length_squared() - radius * radius)).max(0.0);
            si.p + to_light * (b - discriminant.sqrt())
        });
        Some(ShadowSample {
            ray: si.shadow_ray(to_light, target),
            to_light,
            target,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream() -> SampleStream {
        PathSamples::pixel(0, 0, 0).stream(0, 1024)
    }

    fn cone(light: &Light, p: Vec3) -> LightCone {
        let to_light = (light.position().unwrap() - p).normalize();
        LightCone::new(light, (p, stream()), to_light).unwrap()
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
                let hit = points(PathSamples::pixel(x, y, k).stream(2, 4), 4);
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
                let ray = PathSamples::pixel(x, y, 3).branch(1).split(g, 8);
                split.extend(points(ray.stream(0, 2), 2));
            }
            assert!(is_net(&split));
        }
        // Pixels, streams and branches draw different sequences.
        let first = |p: PathSamples, stream| p.stream(stream, 1).sample(0);
        let a = PathSamples::pixel(4, 4, 0);
        assert_ne!(first(a, 0), first(PathSamples::pixel(5, 4, 0), 0));
        assert_ne!(first(a, 0), first(PathSamples::pixel(4, 5, 0), 0));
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
        let mut p = PathSamples::pixel(1, 2, 4095);
        for _ in 0..6 {
            p = p.branch(1).split(4095, 4096);
            assert!(u64::from(p.index) < SEQUENCE_LENGTH);
        }
        let [u, v, w, z] = p.stream(0, 4096).sample(4095);
        assert!([u, v, w, z].iter().all(|c| (0.0..1.0).contains(c)));
    }

    #[test]
    fn samples_cover_the_sphere_uniformly_in_solid_angle() {
        let light = Light {
            radius: 1.0,
            ..Light::point(Vec3::new(0.0, 4.0, 0.0), Vec3::ONE)
        };
        let c = cone(&light, Vec3::ZERO);
        let sin_max = 0.25f32;
        // Every direction meets the sphere; the mean cosine to the axis is that of a uniform
        // cone, (1 + cos_max) / 2.
        let n = 1024;
        let mut mean_cos = 0.0;
        for j in 0..n {
            let d = c.direction(j);
            let closest = d * d.dot(Vec3::new(0.0, 4.0, 0.0));
            assert!(
                (closest - Vec3::new(0.0, 4.0, 0.0)).length() <= 1.0 + 1e-4,
                "sample {j} misses"
            );
            mean_cos += d.y / n as f32;
        }
        let cos_max = (1.0 - sin_max * sin_max).sqrt();
        assert!((mean_cos - 0.5 * (1.0 + cos_max)).abs() < 1e-4, "{mean_cos}");
        // Inside the sphere there is no cone; without a radius, no cone either.
        assert!(LightCone::new(&light, (Vec3::new(0.0, 3.5, 0.0), stream()), Vec3::Y).is_none());
        let point = Light::point(Vec3::Y, Vec3::ONE);
        assert!(LightCone::new(&point, (Vec3::ZERO, stream()), Vec3::Y).is_none());
    }

    #[test]
    fn a_suns_samples_stay_within_its_angular_radius() {
        let sun = Light {
            kind: LightKind::Directional { direction: -Vec3::Y },
            angular_diameter_deg: 10.0,
            ..Light::point(Vec3::ZERO, Vec3::ONE)
        };
        let c = LightCone::new(&sun, (Vec3::ZERO, stream()), Vec3::Y).unwrap();
        let cos_max = 5f32.to_radians().cos();
        let cosines: Vec<f32> = (0..256).map(|j| c.direction(j).y).collect();
        assert!(cosines.iter().all(|&y| y >= cos_max - 1e-6));
        // The cone is filled out to its rim.
        assert!(cosines.iter().any(|&y| y < cos_max + 0.01 * (1.0 - cos_max)));
    }
}
