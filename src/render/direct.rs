//! Direct lighting at a hit: which lights can reach it (culled before any shadow ray), their
//! shadow rays — one at a time, or for a whole batch of camera hits light by light so packet
//! backends trace coherent rays — and OpenGL/Phong shading from the visible ones.

use super::interaction::HitPoint;
use super::interaction::{surface_extras, surface_interaction, uv_derivatives, SurfaceExtras, SurfaceInteraction};
use super::light_samples::LightCone;
use super::lighting::{arrive_with, direction_to, phong_terms, Illumination, LocalLight, Unreachable, FAINT_LIGHT};
use super::media::Media;
use super::path_samples::PathSamples;
use super::paths::PathState;
use super::shading_material::ShadingMaterial;
use super::shadow_batch::{LightRequest, ShadowSample, ShadowSamples, ShadowScratch};
use super::sky::{cosine_ray, environment_samples, sky_ray, sky_reflectance, sky_samples};
use super::sky_guide::{DirectionHistogram, UNSEEN_TRACE_SHARE};
use super::spawn::{offset_origin, SHADOW_EPSILON};
use super::stats::RenderStats;
use super::surface_material::{
    bumped_normal, mapped_normal, mapped_phong_material, pbr_material, phong_material, MaterialContext, PbrHit,
};
use super::whitted::{WhittedIntegrator, SHADOW_REFERENCE_THICKNESS};
use crate::accel::{Accelerator, Hit};
use crate::math::Ray;
use crate::scene::AlphaMode;
use glam::Vec3;

/// Most surfaces a transparent-shadow walk passes before giving up (counted as blocked).
const MAX_SHADOW_HITS: u32 = 64;

/// Decorrelates the roulette of unseen parallel lights from the lights' own samples (which
/// are seeded by their index).
const UNSEEN_LIGHT_STREAM: u32 = 0x0b5c_05ed;

impl WhittedIntegrator<'_> {
    /// Reconstructs `hit` of a ray on `path` for shading: the surface point, then its material
    /// (textures filtered by the ray cone's width at the hit) and shading normal.
    pub(super) fn hit_point<A: Accelerator>(
        &self,
        accel: &A,
        ray: &Ray,
        hit: &Hit,
        path: &PathState,
        stats: &mut RenderStats,
    ) -> HitPoint {
        let mut si = surface_interaction(&self.geometry, ray, hit);
        let v = -ray.direction;
        let info = &self.materials[si.material as usize];
        let mut mat = if !info.per_texel && !si.has_extras {
            info.phong
        } else if let Some(uniform) = info.uniform_pbr.as_ref().filter(|_| !si.has_extras) {
            stats.texture_lookups_skipped += 1;
            uniform.at(si.ns.dot(v))
        } else {
            self.textured_material(hit, &mut si, v, path, stats)
        };
        let light_samples = self.light_samples_at(path);
        if let Some(distance) = self.settings.ambient_occlusion {
            mat.ambient *= self.ambient_visible(accel, (&si, path.samples, light_samples), distance, stats);
        }
        // The shading normal must face the viewer; fall back to the geometric one if not.
        let n = if si.ns.dot(v) > 0.0 { si.ns } else { si.ng };
        HitPoint {
            si,
            t: hit.t,
            n,
            v,
            mat,
            samples: path.samples,
            light_samples,
        }
    }

    /// The light samples a hit on `path` takes: the settings' `light_samples` at a camera ray's
    /// hit; deeper, a share in proportion to the light the path's ray still carries (the
    /// settings' count × its weight × its share of a split glossy reflection, rounded, at least
    /// 1), as glossy rays are shared out. A hit seen in a faint reflection adds little of its
    /// noise to the pixel (its weight squared over its samples), yet costs as much as one seen
    /// directly: samples in proportion to the weight spend them where they lower the pixel's
    /// variance most.
    pub(super) fn light_samples_at(&self, path: &PathState) -> u32 {
        let n = self.settings.light_samples;
        if path.depth == 0 {
            return n;
        }
        ((n as f32 * path.weight.max_element() * path.share).round() as u32).clamp(1, n)
    }

    /// The material at a hit whose material or mesh varies over the surface (textures, vertex
    /// colours, a normal map, which replaces `si.ns`).
    #[inline(never)]
    pub(super) fn textured_material(
        &self,
        hit: &Hit,
        si: &mut SurfaceInteraction,
        v: Vec3,
        path: &PathState,
        stats: &mut RenderStats,
    ) -> ShadingMaterial {
        let m = &self.scene.materials[si.material as usize];
        let extras = if si.has_extras {
            surface_extras(&self.geometry, hit)
        } else {
            SurfaceExtras::NONE
        };
        let info = &self.materials[si.material as usize];
        if !info.per_texel {
            return phong_material(m, extras.color, info.mirror);
        }
        let cone_width = path.cone_width_at(hit.t);
        let ctx = self.material_context();
        let at = PbrHit {
            si,
            extras: &extras,
            cos_theta: si.ns.dot(v),
        };
        let shading_normal = match (&m.normal_map, &m.bump_map) {
            (Some(map), _) => mapped_normal(&ctx, map, &at, cone_width),
            (None, Some(map)) => {
                uv_derivatives(&self.geometry, hit).and_then(|(dpdu, dpdv)| bumped_normal(&ctx, map, &at, dpdu, dpdv))
            }
            (None, None) => None,
        };
        if let Some(n) = shading_normal {
            stats.normal_map_lookups += 1;
            si.ns = n;
        }
        let at = PbrHit {
            si,
            extras: &extras,
            cos_theta: si.ns.dot(v),
        };
        match (&m.pbr, &m.phong_maps) {
            (Some(pbr), _) => {
                match info.texture_lookups {
                    0 if self.settings.skip.untextured => stats.texture_lookups_skipped += 1,
                    0 => {
                        // The work an untextured material would cost without the skip.
                        let white = self.white.sample(si.uv, 0.0, self.settings.texture_filter);
                        std::hint::black_box(white);
                        stats.texture_lookups += 1;
                    }
                    n => stats.texture_lookups += n,
                }
                pbr_material(&ctx, m, pbr, &at, cone_width)
            }
            (None, Some(maps)) => {
                stats.texture_lookups += info.texture_lookups;
                mapped_phong_material(&ctx, m, maps, &at, cone_width, info.mirror)
            }
            (None, None) => phong_material(m, extras.color, info.mirror),
        }
    }

    fn material_context(&self) -> MaterialContext<'_> {
        MaterialContext {
            scene: self.scene,
            filter: self.settings.texture_filter,
            reflection_scale: self.settings.reflection_scale,
        }
    }

    /// Emission and global ambient light of the hit's material.
    pub(super) fn unlit(&self, hp: &HitPoint) -> Vec3 {
        hp.mat.emission + self.scene.ambient * hp.mat.ambient
    }

    /// How light `index` reaches `hp`: adds its ambient term to `primary` and returns the
    /// falloff (times the roulette's weight, see [`WhittedIntegrator::unseen_light_weight`])
    /// and direction when a shadow ray is needed, or `None` when the light is culled.
    pub(super) fn request(
        &self,
        index: usize,
        hp: &HitPoint,
        primary: &mut Vec3,
        stats: &mut RenderStats,
    ) -> Option<Illumination> {
        let light = &self.lights[index];
        let cull = self.settings.skip.lights;
        let (falloff, l) = match arrive_with(light, &self.light_constants[index], hp.si.p) {
            Ok(a) => (a.falloff, a.to_light),
            Err(reason) => {
                if !cull {
                    // Without culling the shadow ray is traced anyway; the light adds nothing.
                    return direction_to(light, hp.si.p).map(|to_light| Illumination { falloff: 0.0, to_light });
                }
                match reason {
                    Unreachable::OutOfRange => stats.lights_skipped_range += 1,
                    Unreachable::OutsideCone => stats.lights_skipped_cone += 1,
                    Unreachable::Faint => stats.lights_skipped_faint += 1,
                }
                return None;
            }
        };
        *primary += falloff * light.ambient * hp.mat.ambient;
        if hp.n.dot(l) <= 0.0 || hp.si.ng.dot(l) <= 0.0 {
            if !cull {
                return Some(Illumination {
                    falloff: 0.0,
                    to_light: l,
                });
            }
            stats.lights_skipped_behind += 1;
            return None;
        }
        let weight = self.unseen_light_weight(index, hp, stats)?;
        Some(Illumination {
            falloff: falloff * weight,
            to_light: l,
        })
    }

    /// The weight of light `index`'s shadow samples at `hp`: 1; or, for a parallel light
    /// that the view's guide saw from none of the learning points of `hp`'s cell, the inverse
    /// of [`UNSEEN_TRACE_SHARE`] for that share of hits and `None` (taken as blocked, counted)
    /// for the others, so a sun that does not reach a room costs few shadow rays there.
    fn unseen_light_weight(&self, index: usize, hp: &HitPoint, stats: &mut RenderStats) -> Option<f32> {
        let unseen = self.settings.skip.unseen_suns
            && self
                .sky_guide
                .as_ref()
                .is_some_and(|guide| guide.light_unseen(index, hp.si.p, hp.si.ng));
        if !unseen {
            return Some(1.0);
        }
        let [u, ..] = hp.samples.stream(UNSEEN_LIGHT_STREAM ^ index as u32, 1).sample(0);
        if u < UNSEEN_TRACE_SHARE {
            Some(1.0 / UNSEEN_TRACE_SHARE)
        } else {
            stats.lights_skipped_unseen += 1;
            None
        }
    }

    /// Adds light `index`'s diffuse and specular terms, scaled by `visibility`.
    pub(super) fn add_light(
        &self,
        (index, arrival): (usize, Illumination),
        hp: &HitPoint,
        visibility: Vec3,
        local: &mut LocalLight,
        stats: &mut RenderStats,
    ) {
        if visibility.max_element() <= 0.0 {
            return;
        }
        let skip_specular = self.settings.skip.black_specular;
        if skip_specular && hp.mat.specular == Vec3::ZERO {
            stats.specular_skipped += 1;
        }
        let terms = phong_terms(
            hp.n,
            hp.v,
            arrival.to_light,
            &self.lights[index],
            &hp.mat,
            skip_specular,
        );
        local.primary += (arrival.falloff * visibility) * terms.primary;
        local.specular += (arrival.falloff * visibility) * terms.specular;
    }

    /// OpenGL lighting at one hit: (emission + ambient + diffuse, specular), shadowed.
    pub(super) fn local_light<A: Accelerator>(&self, accel: &A, hp: &HitPoint, stats: &mut RenderStats) -> LocalLight {
        let mut local = LocalLight {
            primary: self.unlit(hp),
            specular: Vec3::ZERO,
        };
        for index in 0..self.lights.len() {
            let Some(arrival) = self.request(index, hp, &mut local.primary, stats) else {
                continue;
            };
            let visibility = self.visibility(accel, index, hp, &arrival, stats);
            self.add_light((index, arrival), hp, visibility, &mut local, stats);
        }
        if self.scene.sky != Vec3::ZERO {
            local.primary += self.sky_light(hp, self.sky_visible(accel, hp, stats));
        }
        if self.environment.is_some() {
            local.primary += self.environment_light(accel, hp, stats);
        }
        if self.area_lights.is_some() {
            let emitted = self.emitted_light(accel, hp, stats).local;
            local.primary += emitted.primary;
            local.specular += emitted.specular;
        }
        local
    }

    /// The light of the scene's environment map at `hp`: its reflectance (as for the sky) ×
    /// (1/N) Σ L(ω)·V(ω)·cos θ / (π·pdf(ω)) over the hit's `light_samples` directions drawn by the map's
    /// importance; zero without a map.
    pub(super) fn environment_light<A: Accelerator>(&self, accel: &A, hp: &HitPoint, stats: &mut RenderStats) -> Vec3 {
        let (Some(map), Some(sampler)) = (&self.scene.environment, &self.environment) else {
            return Vec3::ZERO;
        };
        let n = hp.light_samples;
        stats.environment_rays += u64::from(n);
        let samples = environment_samples(hp.samples, n);
        let mut sum = Vec3::ZERO;
        for j in 0..n {
            let [u1, u2, ..] = samples.sample(j);
            let sample = sampler.sample(map, u1, u2);
            let cos = sample.direction.dot(hp.si.ng);
            if cos <= 0.0 || sample.pdf <= 0.0 || sample.radiance == Vec3::ZERO {
                continue;
            }
            let ray = hp.si.shadow_ray(sample.direction, None);
            let visible = self.shadow_along(accel, ShadowSample::to_infinity(ray), stats);
            sum += sample.radiance * visible * (cos / (std::f32::consts::PI * sample.pdf));
        }
        sky_reflectance(&hp.mat) * sum / n as f32
    }

    /// The cosine-weighted share of the sky that reaches `hp` (its rays one at a time).
    pub(super) fn sky_visible<A: Accelerator>(&self, accel: &A, hp: &HitPoint, stats: &mut RenderStats) -> Vec3 {
        let n = hp.light_samples;
        stats.sky_rays += u64::from(n);
        let samples = sky_samples(hp.samples, n);
        let histogram = self.sky_histogram(&hp.si);
        let visible: Vec3 = (0..n)
            .filter_map(|j| sky_ray(&hp.si, histogram, &samples, j))
            .map(|(ray, weight)| self.shadow_along(accel, ShadowSample::to_infinity(ray), stats) * weight)
            .sum();
        visible / n as f32
    }

    /// The share of `si`'s hemisphere (cosine-weighted) that no surface hides within
    /// `distance`: what ambient occlusion scales the ambient reflectance by.
    fn ambient_visible<A: Accelerator>(
        &self,
        accel: &A,
        (si, samples, n): (&SurfaceInteraction, PathSamples, u32),
        distance: f32,
        stats: &mut RenderStats,
    ) -> f32 {
        let samples = sky_samples(samples, n);
        stats.ambient_occlusion_rays += u64::from(n);
        stats.shadow_rays += u64::from(n);
        stats.shadow_rays_any_hit += u64::from(n);
        let reached = (0..n)
            .filter(|&j| {
                let ray = Ray {
                    t_max: distance,
                    ..cosine_ray(si, &samples, j)
                };
                !self.blocked(accel, &ray, stats)
            })
            .count();
        reached as f32 / n as f32
    }

    /// The guide's histogram for sky rays from `si`, if its cell learnt one.
    fn sky_histogram(&self, si: &SurfaceInteraction) -> Option<&DirectionHistogram> {
        self.sky_guide.as_ref()?.at(si.p, si.ng)
    }

    /// The sky's light at `hp` when the share `visible` of it (cosine-weighted) reaches it.
    pub(super) fn sky_light(&self, hp: &HitPoint, visible: Vec3) -> Vec3 {
        self.scene.sky * sky_reflectance(&hp.mat) * visible
    }

    /// The sky's light for every hit of a batch, added to `local`: its rays traced together,
    /// but for those that walk.
    fn sky_light_batch<A: Accelerator>(
        &self,
        accel: &A,
        points: &[HitPoint],
        local: &mut [LocalLight],
        scratch: &mut ShadowScratch,
        stats: &mut RenderStats,
    ) {
        scratch.shadow_rays.clear();
        scratch.sky.clear();
        scratch.sky_weights.clear();
        for hp in points {
            let n = hp.light_samples;
            stats.sky_rays += u64::from(n);
            let mut samples = ShadowSamples::new(n);
            let sky = sky_samples(hp.samples, n);
            let histogram = self.sky_histogram(&hp.si);
            for (ray, weight) in (0..n).filter_map(|j| sky_ray(&hp.si, histogram, &sky, j)) {
                let sample = (ShadowSample::to_infinity(ray), weight);
                if self.queue_sample(accel, sample, &mut samples, &mut scratch.shadow_rays, stats) {
                    scratch.sky_weights.push(weight);
                }
            }
            scratch.sky.push(samples);
        }
        self.trace_queued(accel, scratch, false, stats);
        let mut answers = scratch.blocked.iter().zip(&scratch.sky_weights);
        for ((hp, out), samples) in points.iter().zip(local.iter_mut()).zip(&scratch.sky) {
            out.primary += self.sky_light(hp, samples.weighted_visibility(&mut answers));
        }
    }

    /// Traces the batch's queued shadow rays (`scratch.shadow_rays`, as a coherent batch when
    /// `coherent`): whether each is blocked, in order, into `scratch.blocked`.
    pub(super) fn trace_queued<A: Accelerator>(
        &self,
        accel: &A,
        scratch: &mut ShadowScratch,
        coherent: bool,
        stats: &mut RenderStats,
    ) {
        let rays = scratch.shadow_rays.len();
        scratch.blocked.clear();
        scratch.blocked.resize(rays, false);
        stats.shadow_rays += rays as u64;
        stats.shadow_rays_any_hit += rays as u64;
        self.blocked_many(accel, &scratch.shadow_rays, &mut scratch.blocked, coherent, stats);
    }

    /// Adds one shadow sample of `weight` to a batch: walked at once when it may meet a surface
    /// that dims light (its transmittance × `weight` counted in `samples`), else queued in
    /// `rays` (counted in `samples`; its weight is the caller's to keep); whether it was queued.
    fn queue_sample<A: Accelerator>(
        &self,
        accel: &A,
        (sample, weight): (ShadowSample, f32),
        samples: &mut ShadowSamples,
        rays: &mut Vec<Ray>,
        stats: &mut RenderStats,
    ) -> bool {
        if self.walk.needs_walk(&sample.ray) {
            samples.walked(self.walk_shadow(accel, sample.ray, sample.to_light, sample.target, stats) * weight);
            false
        } else {
            rays.push(sample.ray);
            samples.queued();
            true
        }
    }

    /// [`WhittedIntegrator::local_light`] for every hit in `points`, into `local`. Each light's
    /// shadow rays for all the hits go to the backend together (as a coherent batch when the
    /// hits are camera hits of neighbouring pixels), but for those that may meet a transparent
    /// or non-casting surface, which walk one by one.
    pub(super) fn local_light_batch<A: Accelerator>(
        &self,
        accel: &A,
        points: &[HitPoint],
        coherent: bool,
        local: &mut Vec<LocalLight>,
        scratch: &mut ShadowScratch,
        stats: &mut RenderStats,
    ) {
        local.clear();
        local.extend(points.iter().map(|hp| LocalLight {
            primary: self.unlit(hp),
            specular: Vec3::ZERO,
        }));
        for index in 0..self.lights.len() {
            let light = &self.lights[index];
            let position = light.position();
            scratch.requests.clear();
            scratch.shadow_rays.clear();
            for (k, (hp, out)) in points.iter().zip(local.iter_mut()).enumerate() {
                let Some(arrival) = self.request(index, hp, &mut out.primary, stats) else {
                    continue;
                };
                let cone_samples = hp.samples.stream(index as u32, hp.light_samples);
                let request = match LightCone::new(light, (hp.si.p, cone_samples), arrival.to_light) {
                    None => {
                        let mut samples = ShadowSamples::new(1);
                        let sample = ShadowSample {
                            ray: hp.si.shadow_ray(arrival.to_light, position),
                            to_light: arrival.to_light,
                            target: position,
                        };
                        self.queue_sample(accel, (sample, 1.0), &mut samples, &mut scratch.shadow_rays, stats);
                        samples
                    }
                    Some(cone) => {
                        let n = hp.light_samples;
                        stats.light_samples += u64::from(n);
                        let mut samples = ShadowSamples::new(n);
                        for sample in (0..n).filter_map(|j| cone.sample(&hp.si, j)) {
                            self.queue_sample(accel, (sample, 1.0), &mut samples, &mut scratch.shadow_rays, stats);
                        }
                        samples
                    }
                };
                scratch.requests.push(LightRequest {
                    point: k as u32,
                    arrival,
                    samples: request,
                });
            }
            self.trace_queued(accel, scratch, coherent, stats);
            let mut answers = scratch.blocked.iter();
            for req in &scratch.requests {
                let visibility = req.samples.visibility(&mut answers);
                let k = req.point as usize;
                self.add_light((index, req.arrival), &points[k], visibility, &mut local[k], stats);
            }
        }
        if self.scene.sky != Vec3::ZERO {
            self.sky_light_batch(accel, points, local, scratch, stats);
        }
        if self.environment.is_some() {
            for (hp, out) in points.iter().zip(local.iter_mut()) {
                out.primary += self.environment_light(accel, hp, stats);
            }
        }
        if self.area_lights.is_some() {
            self.emitted_light_batch(accel, points, local, scratch, stats);
        }
    }

    fn casts_shadow(&self, si: &SurfaceInteraction) -> bool {
        let material = &self.scene.materials[si.material as usize];
        self.scene.instances[si.instance as usize]
            .cast_shadow
            .unwrap_or(material.cast_shadow)
    }

    /// Fraction of light that reaches `si` from direction `l` (light at `position`, or a
    /// directional light): 0 behind an opaque occluder; through transparent occluders the light
    /// keeps (1 − opacity)^(distance inside / reference thickness) of each one.
    pub(super) fn shadow<A: Accelerator>(
        &self,
        accel: &A,
        si: &SurfaceInteraction,
        l: Vec3,
        position: Option<Vec3>,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let sample = ShadowSample {
            ray: si.shadow_ray(l, position),
            to_light: l,
            target: position,
        };
        self.shadow_along(accel, sample, stats)
    }

    /// [`WhittedIntegrator::shadow`] along one shadow sample.
    pub(super) fn shadow_along<A: Accelerator>(
        &self,
        accel: &A,
        sample: ShadowSample,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let ShadowSample {
            ray,
            to_light: l,
            target: position,
        } = sample;
        if !self.walk.needs_walk(&ray) {
            stats.shadow_rays += 1;
            stats.shadow_rays_any_hit += 1;
            return if self.blocked(accel, &ray, stats) {
                Vec3::ZERO
            } else {
                Vec3::ONE
            };
        }
        self.walk_shadow(accel, ray, l, position, stats)
    }

    /// Fraction of light `index`, arriving as `arrival`, that reaches `hp`: the shadow ray's
    /// answer for a point or parallel light; for a light with a size, the mean over the
    /// hit's `light_samples` shadow rays spread over the cone it is seen in.
    pub(super) fn visibility<A: Accelerator>(
        &self,
        accel: &A,
        index: usize,
        hp: &HitPoint,
        arrival: &Illumination,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let light = &self.lights[index];
        let n = hp.light_samples;
        let samples = hp.samples.stream(index as u32, n);
        let Some(cone) = LightCone::new(light, (hp.si.p, samples), arrival.to_light) else {
            return self.shadow(accel, &hp.si, arrival.to_light, light.position(), stats);
        };
        stats.light_samples += u64::from(n);
        let mut sum = Vec3::ZERO;
        for j in 0..n {
            if let Some(sample) = cone.sample(&hp.si, j) {
                sum += self.shadow_along(accel, sample, stats);
            }
        }
        sum / n as f32
    }

    /// [`WhittedIntegrator::shadow`] along `ray` by walking it: hit by hit, through the
    /// surfaces that let light pass.
    pub(super) fn walk_shadow<A: Accelerator>(
        &self,
        accel: &A,
        mut ray: Ray,
        l: Vec3,
        position: Option<Vec3>,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let mut transmittance = Vec3::ONE;
        let mut media = Media::default();
        let mut segment_start = ray.origin;
        for _ in 0..MAX_SHADOW_HITS {
            stats.shadow_rays += 1;
            let Some(hit) = self.shadow_hit(accel, &ray, stats) else {
                return transmittance;
            };
            let hsi = surface_interaction(&self.geometry, &ray, &hit);
            let m = &self.scene.materials[hsi.material as usize];
            if self.casts_shadow(&hsi) {
                let info = &self.materials[hsi.material as usize];
                if info.transparency <= 0.0 {
                    if m.alpha_mode != AlphaMode::Blend {
                        return Vec3::ZERO;
                    }
                    // A BLEND surface stops the share of the light its alpha covers.
                    transmittance *= 1.0 - self.alpha_at(m, &hsi, &hit);
                } else {
                    // Attenuate the segment just travelled by the medium it was in.
                    let inside = if hsi.front_face {
                        media.current()
                    } else {
                        Some(hsi.material)
                    };
                    if let Some(mat) = inside {
                        let d = (hsi.p - segment_start).length();
                        let volume = &self.materials[mat as usize];
                        // A volume absorbs by Beer's law; a plain transparent material by the
                        // scalar rule of SHADOW_REFERENCE_THICKNESS.
                        transmittance *= if volume.absorption != Vec3::ZERO {
                            (-volume.absorption * d).exp()
                        } else {
                            Vec3::splat(volume.transparency.powf(d / SHADOW_REFERENCE_THICKNESS))
                        };
                    }
                    media = if hsi.front_face {
                        let mut m = media;
                        m.push(hsi.material, info.ior);
                        m
                    } else {
                        media.without(hsi.material)
                    };
                }
                if transmittance.max_element() < FAINT_LIGHT {
                    return Vec3::ZERO;
                }
            }
            segment_start = hsi.p;
            let origin = offset_origin(hsi.p, hsi.p_error, hsi.ng, l);
            let t_max = match position {
                // Past the light already (the offset overshot it): nothing left to cross.
                Some(p) => ((p - origin).dot(l).max(0.0)) * (1.0 - SHADOW_EPSILON),
                None => f32::INFINITY,
            };
            ray = Ray::segment(origin, l, t_max);
        }
        Vec3::ZERO
    }
}
