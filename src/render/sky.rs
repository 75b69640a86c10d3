//! A uniform sky: the same radiance from every direction the scene does not hide, traced. A
//! Lambert surface of reflectance ρ under a sky of radiance L sends back ρ·L times the
//! cosine-weighted share of the sky it sees, so ambient occlusion falls out of it. That share is
//! estimated by cosine-distributed rays about the geometric normal (the hit's
//! light samples, `HitPoint::light_samples`), stratified by an Owen-scrambled Sobol sequence drawn for the
//! pixel and its sample ([`PathSamples`]).

use super::interaction::SurfaceInteraction;
use super::path_samples::{PathSamples, SampleStream};
use super::shading_material::{ShadingMaterial, SpecularLobe};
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

/// Sample `j` of the sky rays from `si` drawing `samples` ([`sky_samples`]): a
/// cosine-distributed direction about its geometric normal, to infinity.
pub(super) fn sky_ray(si: &SurfaceInteraction, samples: &SampleStream, j: u32) -> Ray {
    let [u1, u2, ..] = samples.sample(j);
    si.shadow_ray(cosine_direction(si.ng, u1, u2), None)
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
