//! Lights with a size: where their shadow rays go. A sphere light (a point or spot light with a
//! radius) or a directional light's disc is seen from a shading point within a cone of
//! directions; its shadow rays are spread uniformly over that cone's solid angle, stratified by
//! an Owen-scrambled Sobol sequence (`sobol_burley`) drawn for the pixel, its sample and the
//! light (see [`PathSamples`](super::path_samples::PathSamples)), so the
//! fraction that reaches the light is the share of it the point sees: soft shadows.
//!
//! Shading keeps the light's centre direction and intensity, so an unoccluded sphere light
//! lights a surface exactly as the point light of the same intensity does: its power is the
//! same. Samples below the surface's geometric horizon count as blocked.

use super::interaction::SurfaceInteraction;
use super::path_samples::SampleStream;
use super::sampling::AntiAliasing;
use super::shadow_batch::ShadowSample;
use crate::math::orthonormal_basis;
use crate::scene::{Light, LightKind};
use glam::Vec3;

/// The light samples a pixel takes per light with a size (and per sky, environment, emitters,
/// AO) when the settings say nothing, spread over its first camera samples
/// ([`default_light_samples`]); [`WhittedSettings`](super::WhittedSettings)' default, for
/// one camera sample.
pub const DEFAULT_LIGHT_SAMPLES: u32 = 16;

/// rayme's choice of light samples per hit under `aa`: [`DEFAULT_LIGHT_SAMPLES`] over the camera
/// samples every pixel takes at least, and at least one. A pixel's light samples are nets
/// across its camera samples ([`PathSamples`](super::path_samples::PathSamples)), so more camera
/// samples with fewer light samples each converge about as fast per shadow ray and also sample
/// the pixel's area, the lens and the glossy lobes.
///
/// Adaptive AA takes [`ADAPTIVE_LIGHT_SAMPLES`] instead: its noisy pixels take
/// [`NOISY_FIRST_ROUND`](super::sampling::NOISY_FIRST_ROUND) to
/// [`ADAPTIVE_MAX_SAMPLES`](super::sampling::ADAPTIVE_MAX_SAMPLES) camera samples, and one
/// light sample each would cap what its threshold can reach at the error of that many.
pub fn default_light_samples(aa: AntiAliasing) -> u32 {
    match aa {
        AntiAliasing::Adaptive => ADAPTIVE_LIGHT_SAMPLES,
        _ => (DEFAULT_LIGHT_SAMPLES / aa.first_samples()).max(1),
    }
}

/// The light samples per hit adaptive AA takes when the settings say nothing: its most samples
/// a pixel then hold 64 × 4 = 256 light samples.
pub const ADAPTIVE_LIGHT_SAMPLES: u32 = 4;

/// Most shadow samples per light and point (the Sobol sequence's length is 2^16).
pub const MAX_LIGHT_SAMPLES: u32 = 4096;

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
    use super::super::path_samples::PathSamples;
    use super::*;
    use crate::math::SampleSeed;

    fn stream() -> SampleStream {
        PathSamples::pixel(0, 0, 0, SampleSeed::default()).stream(0, 1024)
    }

    fn cone(light: &Light, p: Vec3) -> LightCone {
        let to_light = (light.position().unwrap() - p).normalize();
        LightCone::new(light, (p, stream()), to_light).unwrap()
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
