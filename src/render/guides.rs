//! The guide images a denoiser reads beside the noisy colour (Open Image Denoise's auxiliary
//! albedo and normal): per pixel, what the camera sees first, without lighting and without
//! noise, averaged over the same rotated-grid samples in every pixel so that edges are
//! anti-aliased as in the colour.

use super::path_samples::PathSamples;
use super::sampling::AntiAliasing;
use super::stats::{RayKind, RenderStats};
use super::whitted::{apply_texture, WhittedIntegrator};
use crate::accel::Accelerator;
use crate::camera::PerspectiveCamera;
use crate::math::Ray;
use glam::Vec3;
use rayon::prelude::*;

/// Albedo and normal guides of a `width` × `height` image, row-major like the film.
#[derive(Clone, Debug, PartialEq)]
pub struct Guides {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The first surface's diffuse reflectance (with its texture; 0–1, linear); where a
    /// sample misses, what it sees (clamped to 0–1).
    pub albedo: Vec<Vec3>,
    /// The first surface's world-space shading normal, facing the camera; zero where a sample
    /// misses (OIDN's "no surface here").
    pub normal: Vec<Vec3>,
}

/// What one camera sample contributes to the guides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GuideSample {
    pub albedo: Vec3,
    pub normal: Vec3,
}

impl WhittedIntegrator<'_> {
    /// The guide values of camera ray `ray`, drawing `samples` of its pixel's sequences.
    pub(crate) fn guide_sample<A: Accelerator>(&self, accel: &A, ray: &Ray, samples: PathSamples) -> GuideSample {
        let mut stats = RenderStats::default();
        let Some(hit) = self.closest_hit(accel, ray, RayKind::Primary, &mut stats) else {
            return GuideSample {
                albedo: self.miss(ray).clamp(Vec3::ZERO, Vec3::ONE),
                normal: Vec3::ZERO,
            };
        };
        let path = self.camera_path(samples);
        let hp = self.hit_point(accel, ray, &hit, &path, &mut stats);
        let material = &self.scene.materials[hp.si.material as usize];
        // A PBR material's textures were applied per texel when the hit was reconstructed.
        let albedo = match self.mode_texel(&hp, 0.0) {
            Some(texel) => apply_texture(material.texture_mode, hp.mat.diffuse, texel, material.blend_color),
            None => hp.mat.diffuse,
        };
        GuideSample {
            albedo: albedo.clamp(Vec3::ZERO, Vec3::ONE),
            normal: hp.n,
        }
    }

    /// The guides of the whole image seen by `camera`, rows in parallel.
    pub(crate) fn guides<A: Accelerator>(
        &self,
        accel: &A,
        camera: &PerspectiveCamera,
        width: u32,
        height: u32,
    ) -> Guides {
        let pattern = AntiAliasing::X4.uniform_pattern().expect("4x is a uniform pattern");
        let rows: Vec<Vec<GuideSample>> = (0..height)
            .into_par_iter()
            .map(|y| {
                let pixels: Vec<(u32, u32)> = (0..width).map(|x| (x, y)).collect();
                let mut rays = Vec::with_capacity(pixels.len() * pattern.len());
                camera.rays_into(&pixels, pattern, self.settings.seed, &mut rays);
                rays.chunks(pattern.len())
                    .zip(&pixels)
                    .map(|(samples, &(x, y))| {
                        let mut sum = GuideSample {
                            albedo: Vec3::ZERO,
                            normal: Vec3::ZERO,
                        };
                        for (k, ray) in samples.iter().enumerate() {
                            let g =
                                self.guide_sample(accel, ray, PathSamples::pixel(x, y, k as u32, self.settings.seed));
                            sum.albedo += g.albedo;
                            sum.normal += g.normal;
                        }
                        let n = pattern.len() as f32;
                        GuideSample {
                            albedo: sum.albedo / n,
                            normal: sum.normal / n,
                        }
                    })
                    .collect()
            })
            .collect();
        let samples = rows.into_iter().flatten();
        let (albedo, normal) = samples.map(|g| (g.albedo, g.normal)).unzip();
        Guides {
            width,
            height,
            albedo,
            normal,
        }
    }
}
