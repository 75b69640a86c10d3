//! Glossy reflection and transmission (Cook's distributed ray tracing): a surface whose lobe is
//! not a perfect mirror — a finite Phong shininess, or a glTF roughness above 0 — blurs its
//! mirror and refracted rays. Each of its samples draws a microfacet normal H from the
//! Blinn-Phong distribution D(H) ∝ (N·H)^s of the material's own exponent s (the exponent the
//! material mapping gives its highlight: OpenGL's shininess, or 2/α² − 2 for glTF roughness),
//! and reflects or refracts the ray about H; the mirror (or refraction) weight is shared equally
//! among the samples, so the blur moves light without adding or removing any, but for the
//! samples a grazing H sends below the surface, which are lost as masking would lose them.
//!
//! Which materials blur is `blurs`'s rule. Samples are split once, at the first glossy surface
//! a camera ray meets: there, a surface takes up to the settings' `glossy_samples` rays, in
//! proportion to the weight of what it reflects (a faint grazing reflection of a rough wall
//! gets one, a glossy metal all of them); deeper, every glossy surface takes one. The rays are
//! stratified by an Owen-scrambled Sobol sequence drawn for the pixel, its sample and the
//! branch ([`PathSamples`](super::path_samples::PathSamples)), and each ray's path goes on
//! drawing its own share of the pixel's sequences (`PathSamples::split`).

use super::interaction::HitPoint;
use super::path_samples::SampleStream;
use super::shading_material::{ShadingMaterial, SpecularLobe};
use crate::math::orthonormal_basis;
use crate::scene::{Material, MAX_PBR_SHININESS};
use glam::Vec3;

/// Glossy rays per glossy surface at the first split when the settings say nothing.
pub const DEFAULT_GLOSSY_SAMPLES: u32 = 8;

/// Most glossy rays per surface.
pub const MAX_GLOSSY_SAMPLES: u32 = 4096;

/// OpenGL's largest shininess: a Phong material there is a perfect mirror.
const OPENGL_MAX_SHININESS: f32 = 128.0;

/// Decorrelates the glossy rays' sequence from the lights'.
const GLOSSY_STREAM: u32 = 0x61a5_5e5d;

/// The microfacet distribution a hit's mirror and refracted rays are spread over.
#[derive(Clone, Copy, Debug)]
pub(super) struct GlossyLobe {
    /// The Blinn-Phong exponent.
    exponent: f32,
    normal: Vec3,
    tangent: Vec3,
    bitangent: Vec3,
    /// The hit's points of the lobe's sequence.
    half_vectors: SampleStream,
    /// Rays to take.
    pub(super) samples: u32,
}

impl GlossyLobe {
    /// The lobe of `hp` when its material blurs (and the settings ask for glossy rays at all:
    /// `glossy_samples` > 0), for a reflection of weight `weight` on a path at `depth`.
    pub(super) fn of(hp: &HitPoint, glossy_samples: u32, weight: f32, depth: u32) -> Option<GlossyLobe> {
        let exponent = blur_exponent(&hp.mat)?;
        if glossy_samples == 0 {
            return None;
        }
        let samples = if depth == 0 {
            ((glossy_samples as f32 * weight.clamp(0.0, 1.0)).round() as u32).clamp(1, glossy_samples)
        } else {
            1
        };
        let (tangent, bitangent) = orthonormal_basis(hp.n);
        Some(GlossyLobe {
            exponent,
            normal: hp.n,
            tangent,
            bitangent,
            half_vectors: hp.samples.stream(GLOSSY_STREAM, samples),
            samples,
        })
    }

    /// The microfacet normal of sample `k`: cos θ = u^(1/(s + 2)) about the shading normal,
    /// which draws H in proportion to D(H)·(N·H), the projected microfacet area.
    pub(super) fn half_vector(&self, k: u32) -> Vec3 {
        let [u1, u2, ..] = self.half_vectors.sample(k);
        let cos_theta = u1.powf(1.0 / (self.exponent + 2.0));
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * u2;
        (self.tangent * (sin_theta * phi.cos()) + self.bitangent * (sin_theta * phi.sin()) + self.normal * cos_theta)
            .normalize()
    }
}

/// Whether material `m`'s reflections take its lobe's blur: a glTF metallic-roughness
/// material's do, by its roughness (reflection and transmission), unless a clearcoat's sharp
/// mirror sits over it; a Phong material's mirror does when its reflectivity is estimated from
/// its shininess. An explicit reflectivity annotation (`reflectiveColor`, `rayme_reflective`)
/// means a mirror, and a transparent Phong material (MTL `d`) clear glass: OBJ files have no
/// roughness for them, and an `Ns 0` would otherwise frost every window.
pub(super) fn blurs(m: &Material) -> bool {
    match &m.pbr {
        Some(pbr) => pbr.clearcoat <= 0.0,
        None => m.reflective_color.is_none() && m.opacity >= 1.0,
    }
}

/// The Blinn-Phong exponent a hit's reflections are blurred with; `None` for a perfect mirror
/// (OpenGL's largest shininess, or glTF roughness 0, whose exponent is clamped to the largest).
fn blur_exponent(mat: &ShadingMaterial) -> Option<f32> {
    let sharpest = match mat.lobe {
        SpecularLobe::OpenGl => OPENGL_MAX_SHININESS,
        SpecularLobe::Normalized => MAX_PBR_SHININESS,
    };
    (mat.shininess < sharpest && mat.shininess.is_finite()).then_some(mat.shininess.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::super::path_samples::PathSamples;
    use super::*;
    use crate::math::SampleSeed;

    #[test]
    fn half_vectors_follow_the_blinn_phong_distribution() {
        // Drawn ∝ (N·H)^s (N·H): E[cos θ] = (s + 2)/(s + 3).
        let lobe = GlossyLobe {
            exponent: 20.0,
            normal: Vec3::Y,
            tangent: Vec3::X,
            bitangent: Vec3::Z,
            half_vectors: PathSamples::pixel(5, 0, 0, SampleSeed::default()).stream(GLOSSY_STREAM, 4096),
            samples: 1,
        };
        let n = 4096;
        let mean: f32 = (0..n).map(|k| lobe.half_vector(k).y).sum::<f32>() / n as f32;
        assert!((mean - 22.0 / 23.0).abs() < 1e-3, "{mean}");
        assert!((0..n).all(|k| lobe.half_vector(k).y > 0.0));
    }

    #[test]
    fn perfect_mirrors_are_not_blurred() {
        let mut mat = ShadingMaterial {
            ambient: Vec3::ZERO,
            occlusion: 1.0,
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
            shininess: OPENGL_MAX_SHININESS,
            lobe: SpecularLobe::OpenGl,
            emission: Vec3::ZERO,
            mirror: Vec3::ONE,
            coverage: 1.0,
        };
        assert!(blur_exponent(&mat).is_none());
        mat.shininess = 115.0;
        assert_eq!(blur_exponent(&mat), Some(115.0));
        mat.lobe = SpecularLobe::Normalized;
        mat.shininess = MAX_PBR_SHININESS;
        assert!(blur_exponent(&mat).is_none());
    }
}
