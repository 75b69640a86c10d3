//! The rays a hit continues its path along (Whitted's secondary rays): a mirror ray weighted
//! by the material's reflectance; at a transparent material, a reflected and a refracted ray
//! weighted by Fresnel (R + T = 1; Snell's law, total internal reflection); a BLEND surface's
//! straight-through ray; a glossy surface's rays spread over its lobe (`glossy`). A ray whose
//! weight falls below the minimum contribution, or past the maximum depth, is not traced.

use super::glossy::GlossyLobe;
use super::interaction::HitPoint;
use super::lighting::LocalLight;
use super::media::Media;
use super::optics::{fresnel, reflect, refract};
use super::path_samples::PathSamples;
use super::paths::{Branch, ChildRay, PathState, SurfaceResponse};
use super::spawn::spawn_ray;
use super::stats::RenderStats;
use super::whitted::WhittedIntegrator;
use crate::math::Ray;
use glam::Vec3;

/// A dielectric interface's answer to a ray.
struct Interface {
    /// Fresnel reflectance.
    reflectance: f32,
    /// The refracted ray; `None` under total internal reflection.
    refraction: Option<Refraction>,
}

/// The refracted ray at a dielectric interface.
#[derive(Clone, Copy, Debug)]
struct Refraction {
    direction: Vec3,
    weight: Vec3,
    /// The media the ray enters.
    media: Media,
    /// The ratio of the indices of refraction, incident over transmitted.
    eta: f32,
}

impl WhittedIntegrator<'_> {
    /// The dielectric interface at `hp`: Fresnel reflectance, and the refracted direction,
    /// weight and media beyond unless the light is totally reflected (counted).
    fn dielectric(&self, ray: &Ray, hp: &HitPoint, path: &PathState, stats: &mut RenderStats) -> Interface {
        let si = &hp.si;
        let info = &self.materials[si.material as usize];
        // Entering through the front face: from the current medium into the material.
        // Leaving through the back face: from the material into what surrounds it.
        let (n_i, n_t, beyond) = if si.front_face {
            let mut inside = path.media;
            inside.push(si.material, info.ior);
            (path.media.current_ior(), info.ior, inside)
        } else {
            let outside = path.media.without(si.material);
            (info.ior, outside.current_ior(), outside)
        };
        let n = hp.n;
        let reflectance = fresnel(self.settings.fresnel, n.dot(hp.v), n_i, n_t);
        let mut refraction = None;
        if reflectance >= 1.0 {
            stats.total_internal_reflections += 1;
        } else {
            let dir = refract(ray.direction, n, n_i / n_t)
                .filter(|d| d.dot(si.ng) < 0.0)
                .or_else(|| refract(ray.direction, si.ng, n_i / n_t));
            if let Some(dir) = dir {
                let weight = Vec3::splat(info.transparency * (1.0 - reflectance) * self.settings.refraction_scale);
                refraction = Some(Refraction {
                    direction: dir,
                    weight,
                    media: beyond,
                    eta: n_i / n_t,
                });
            } else {
                stats.total_internal_reflections += 1;
            }
        }
        Interface {
            reflectance,
            refraction,
        }
    }

    /// A secondary ray from `hp` along `direction` carrying `weight`, unless its path's weight
    /// falls below `min_contribution` (counted).
    fn child_ray(
        &self,
        hp: &HitPoint,
        direction: Vec3,
        weight: Vec3,
        state: PathState,
        min_contribution: f32,
        stats: &mut RenderStats,
    ) -> Option<ChildRay> {
        if state.weight.max_element() < min_contribution {
            stats.contribution_cutoffs += 1;
            return None;
        }
        let si = &hp.si;
        Some(ChildRay {
            ray: spawn_ray(si.p, si.p_error, si.ng, direction),
            weight,
            state,
        })
    }

    /// The hit's own colour (local light, texture, opacity), the reflected and refracted rays
    /// it needs, each with the weight its radiance is added with, and the Fresnel reflectance
    /// when the surface transmits.
    #[inline]
    pub(super) fn surface(
        &self,
        ray: &Ray,
        hp: &HitPoint,
        local: LocalLight,
        path: &PathState,
        stats: &mut RenderStats,
    ) -> SurfaceResponse {
        let si = &hp.si;
        let n = hp.n;
        let info = &self.materials[si.material as usize];
        let skip = self.settings.skip;
        // Ray-cone width at the hit: texture footprint here, origin width of the secondary rays.
        let cone_width = path.cone_width_at(hp.t);
        let mut out = SurfaceResponse {
            color: self.textured(hp, local, cone_width, stats),
            reflected: None,
            transmitted: None,
            glossy: None,
            reflectance: None,
        };
        if info.blend && hp.mat.coverage < 1.0 {
            // BLEND: the surface covers `coverage` of the hit; the rest of the light comes
            // straight through (its mirror weight is already scaled; a refraction, if the
            // material also transmits, takes this ray's place).
            out.color *= hp.mat.coverage;
            let weight = Vec3::splat(1.0 - hp.mat.coverage);
            if path.depth < self.settings.max_depth
                && (path.weight * weight).max_element() >= self.settings.min_contribution
            {
                stats.pass_through_rays += 1;
                out.transmitted = Some(ChildRay {
                    ray: spawn_ray(si.p, si.p_error, si.ng, ray.direction),
                    weight,
                    state: PathState {
                        depth: path.depth + 1,
                        weight: path.weight * weight,
                        cone_width,
                        samples: path.branch_samples(Branch::Through),
                        ..*path
                    },
                });
            }
        }

        let wants_mirror = hp.mat.mirror.max_element() > 0.0;
        let wants_dielectric = info.transparency > 0.0 || !skip.secondary;
        if !wants_dielectric {
            stats.refraction_skipped += 1;
        }
        if !wants_mirror && !wants_dielectric {
            stats.secondary_skipped += 1;
            return out;
        }
        if path.depth >= self.settings.max_depth {
            stats.depth_cutoffs += 1;
            return out;
        }
        let min_contribution = if skip.secondary {
            self.settings.min_contribution
        } else {
            0.0
        };
        // A continuing ray's path: `weight` of the reflection or refraction as a whole, of which
        // the ray carries `share` (1/N of a lobe split into N rays, else 1).
        let child = |weight: Vec3, share: f32, media: Media, samples: PathSamples| PathState {
            depth: path.depth + 1,
            weight: path.weight * weight,
            share: path.share * share,
            media,
            cone_width,
            cone_spread: path.cone_spread,
            samples,
        };

        let mut reflect_weight = hp.mat.mirror;
        let mut refraction = None;
        if wants_dielectric {
            let interface = self.dielectric(ray, hp, path, stats);
            out.reflectance = Some(interface.reflectance);
            reflect_weight += Vec3::splat(info.transparency * interface.reflectance * self.settings.reflection_scale);
            refraction = interface.refraction;
        }

        let reflects = reflect_weight.max_element() > 0.0 || !skip.secondary;
        let heaviest = reflect_weight
            .max_element()
            .max(refraction.map_or(0.0, |r| r.weight.max_element()));
        let lobe = info
            .glossy
            .then(|| GlossyLobe::of(hp, self.settings.glossy_samples, heaviest, path.depth))
            .flatten();
        if let Some(lobe) = lobe {
            stats.glossy_rays += u64::from(lobe.samples);
            // The contribution cut depends on the weights alone, not on the directions drawn:
            // when it takes every ray, the lobe is not sampled.
            let mut kept = |weight: Vec3| {
                let kept = (path.weight * weight).max_element() >= min_contribution;
                if !kept {
                    stats.contribution_cutoffs += u64::from(lobe.samples);
                }
                kept
            };
            let reflects = reflects && kept(reflect_weight);
            let refraction = refraction.filter(|r| kept(r.weight));
            if !reflects && refraction.is_none() {
                return out;
            }
            let share = 1.0 / lobe.samples as f32;
            for k in 0..lobe.samples {
                let h = lobe.half_vector(k);
                if reflects {
                    let dir = reflect(ray.direction, h);
                    if dir.dot(si.ng) > 0.0 {
                        let samples = path.branch_samples(Branch::Reflected).split(k, lobe.samples);
                        let state = child(reflect_weight, share, path.media, samples);
                        let weight = reflect_weight * share;
                        if let Some(c) = self.child_ray(hp, dir, weight, state, min_contribution, stats) {
                            stats.reflection_rays += 1;
                            out.add_glossy(c, Branch::Reflected);
                        }
                    }
                }
                if let Some(r) = refraction {
                    let Some(dir) = refract(ray.direction, h, r.eta).filter(|d| d.dot(si.ng) < 0.0) else {
                        continue;
                    };
                    let samples = path.branch_samples(Branch::Transmitted).split(k, lobe.samples);
                    let state = child(r.weight, share, r.media, samples);
                    if let Some(c) = self.child_ray(hp, dir, r.weight * share, state, min_contribution, stats) {
                        stats.refraction_rays += 1;
                        out.add_glossy(c, Branch::Transmitted);
                    }
                }
            }
            return out;
        }
        if reflects {
            let mut dir = reflect(ray.direction, n);
            if dir.dot(si.ng) <= 0.0 {
                dir = reflect(ray.direction, si.ng);
            }
            let state = child(reflect_weight, 1.0, path.media, path.branch_samples(Branch::Reflected));
            out.reflected = self.child_ray(hp, dir, reflect_weight, state, min_contribution, stats);
            stats.reflection_rays += u64::from(out.reflected.is_some());
        }
        if let Some(r) = refraction {
            let state = child(r.weight, 1.0, r.media, path.branch_samples(Branch::Transmitted));
            if let Some(refracted) = self.child_ray(hp, r.direction, r.weight, state, min_contribution, stats) {
                stats.refraction_rays += 1;
                out.transmitted = Some(refracted);
            }
        }
        out
    }
}
