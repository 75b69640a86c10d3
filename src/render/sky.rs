//! A uniform sky: the same radiance from every direction the scene does not hide, traced. A
//! Lambert surface of reflectance ρ under a sky of radiance L sends back ρ·L times the
//! cosine-weighted share of the sky it sees, so ambient occlusion falls out of it. That share is
//! estimated by cosine-distributed rays about the geometric normal (the hit's
//! light samples, `HitPoint::light_samples`), stratified by an Owen-scrambled Sobol sequence drawn for the
//! pixel and its sample ([`PathSamples`]); where the view's sky guide knows where a region sees
//! the sky, half of them go there instead ([`sky_guide`](super::sky_guide)).

use super::interaction::SurfaceInteraction;
use super::path_samples::{PathSamples, SampleStream};
use super::shading_material::{ShadingMaterial, SpecularLobe};
use super::sky_guide::{sky_direction, DirectionHistogram};
use crate::math::{cosine_direction, Ray};
use glam::Vec3;

/// The `count` environment-map samples of a hit reached by a path drawing `samples`.
pub(super) fn environment_samples(samples: PathSamples, count: u32) -> SampleStream {
    samples.stream(ENVIRONMENT_STREAM, count)
}

/// Decorrelates the environment's sequence from the sky's and the lights'.
const ENVIRONMENT_STREAM: u32 = 0x0e4f_1a9d;

/// The `count` sky rays of a hit reached by a path drawing `samples` (for [`sky_ray`]).
pub(super) fn sky_samples(samples: PathSamples, count: u32) -> SampleStream {
    samples.stream(SKY_STREAM, count)
}

/// Sample `j` of the cosine-distributed rays about `si`'s geometric normal drawing `samples`
/// ([`sky_samples`]), to infinity: the ambient-occlusion rays, and the sky's where no guide
/// steers them.
pub(super) fn cosine_ray(si: &SurfaceInteraction, samples: &SampleStream, j: u32) -> Ray {
    let [u1, u2, ..] = samples.sample(j);
    si.shadow_ray(cosine_direction(si.ng, u1, u2), None)
}

/// Sample `j` of the sky rays from `si` drawing `samples` ([`sky_samples`]), steered by the
/// guide's `histogram` for its cell (see [`sky_guide`](super::sky_guide)), and the weight a
/// visible one adds to the estimate of the cosine-weighted share of the sky; `None` when it
/// points below the surface.
pub(super) fn sky_ray(
    si: &SurfaceInteraction,
    histogram: Option<&DirectionHistogram>,
    samples: &SampleStream,
    j: u32,
) -> Option<(Ray, f32)> {
    let sky = sky_direction(si.ng, histogram, samples.sample(j))?;
    Some((si.shadow_ray(sky.direction, None), sky.weight))
}

/// Decorrelates the sky's sequence from the lights' (which are seeded by their index).
const SKY_STREAM: u32 = 0x5ca1_ab1e;

/// How much of a sky's light the material at a hit sends back: its diffuse reflectance, and for
/// an energy-normalised lobe (whose directional albedo is about 1) its specular one, times the
/// occlusion texture's factor. OpenGL's unnormalised lobe reflects little of a uniform sky and
/// is left out.
pub(super) fn sky_reflectance(mat: &ShadingMaterial) -> Vec3 {
    let lobe = match mat.lobe {
        SpecularLobe::Normalized => mat.specular,
        SpecularLobe::OpenGl => Vec3::ZERO,
    };
    (mat.diffuse + lobe) * mat.occlusion
}
