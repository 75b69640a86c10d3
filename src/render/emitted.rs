//! The light of the emissive surfaces at a hit ([`AreaLights`] samples them): each sample's
//! shadow ray, one at a time or for a whole batch of hits, and what the samples that arrive
//! add through OpenGL's diffuse and highlight terms / π.

use super::area_lights::{AreaLights, Emitter, EmitterSample};
use super::interaction::{surface_interaction, HitPoint};
use super::lighting::{phong_terms, LocalLight};
use super::path_samples::SampleStream;
use super::shadow_batch::{EmitterRequest, ShadowSample, ShadowScratch};
use super::stats::RenderStats;
use super::whitted::WhittedIntegrator;
use crate::accel::{Accelerator, Hit};
use crate::math::Ray;
use glam::Vec3;

/// Decorrelates the emitters' sequence from the lights', the sky's and the environment's.
const EMITTER_STREAM: u32 = 0x3e1d_7c55;

/// The emitters' light at one hit, and what became of its samples.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct EmittedLight {
    /// The light (diffuse and highlight parts).
    pub(super) local: LocalLight,
    /// Samples drawn.
    pub(super) samples: u32,
    /// Those that could light the hit (facing it, above its surface): one shadow ray each.
    pub(super) shadow_rays: u32,
    /// The light those shadow rays let through, summed (1 each when unoccluded).
    pub(super) reached: f32,
}

impl EmittedLight {
    /// Counts a sample whose shadow ray let `visible` of its light `added` through.
    fn arrive(&mut self, added: LocalLight, visible: Vec3) {
        self.local.primary += added.primary * visible;
        self.local.specular += added.specular * visible;
        self.shadow_rays += 1;
        self.reached += visible.element_sum() / 3.0;
    }
}

/// What one emissive primitive's samples did at a hit (the ray tree's per-light record).
#[derive(Clone, Copy, Debug)]
pub(super) struct SurfaceTally {
    /// Its geometry id.
    pub(super) geometry: u32,
    /// Its samples and their light.
    pub(super) light: EmittedLight,
}

impl WhittedIntegrator<'_> {
    /// [`WhittedIntegrator::emitted_light`] with each emissive primitive's share tallied apart,
    /// in order of first sample (for the ray tree; the samples and the light are the same).
    pub(super) fn emitted_light_by_surface<A: Accelerator>(
        &self,
        accel: &A,
        hp: &HitPoint,
        stats: &mut RenderStats,
    ) -> (EmittedLight, Vec<SurfaceTally>) {
        let mut out = EmittedLight::default();
        let mut tallies: Vec<SurfaceTally> = Vec::new();
        let Some(emitters) = &self.area_lights else {
            return (out, tallies);
        };
        let n = hp.light_samples;
        stats.light_samples += u64::from(n);
        out.samples = n;
        let samples = hp.samples.stream(EMITTER_STREAM, n);
        for j in 0..n {
            let Some(drawn) = self.draw_emitter(emitters, hp, (j, &samples)) else {
                continue;
            };
            let geometry = emitters.emitter(&drawn).geometry;
            let at = tallies.iter().position(|t| t.geometry == geometry).unwrap_or_else(|| {
                tallies.push(SurfaceTally {
                    geometry,
                    light: EmittedLight::default(),
                });
                tallies.len() - 1
            });
            let tally = &mut tallies[at].light;
            tally.samples += 1;
            if let Some((sample, added)) = self.emitter_light(emitters, hp, &drawn, stats) {
                let visible = self.shadow_along(accel, sample, stats);
                out.arrive(added, visible);
                tally.arrive(added, visible);
            }
        }
        (out, tallies)
    }

    /// Point `j` of `samples` (the hit's of the emitters' sequence) drawn on the emitters for
    /// `hp`.
    fn draw_emitter(
        &self,
        emitters: &AreaLights,
        hp: &HitPoint,
        (j, samples): (u32, &SampleStream),
    ) -> Option<EmitterSample> {
        let [u0, u1, u2, _] = samples.sample(j);
        emitters.sample(hp.si.p, [u0, u1, u2])
    }

    /// Sample `j` of the emitters at `hp`, point `j` of `samples`: its shadow
    /// sample, and the light it adds (diffuse and highlight parts) when nothing hides it; `None`
    /// when it cannot add any.
    fn emitter_sample(
        &self,
        emitters: &AreaLights,
        hp: &HitPoint,
        (j, samples): (u32, &SampleStream),
        stats: &mut RenderStats,
    ) -> Option<(ShadowSample, LocalLight)> {
        let s = self.draw_emitter(emitters, hp, (j, samples))?;
        self.emitter_light(emitters, hp, &s, stats)
    }

    /// Point `s` drawn on the emitters: its shadow sample and the light it adds when nothing
    /// hides it; `None` when it cannot add any.
    fn emitter_light(
        &self,
        emitters: &AreaLights,
        hp: &HitPoint,
        s: &EmitterSample,
        stats: &mut RenderStats,
    ) -> Option<(ShadowSample, LocalLight)> {
        if s.to_light.dot(hp.si.ng) <= 0.0 {
            return None;
        }
        let terms = phong_terms(
            hp.n,
            hp.v,
            s.to_light,
            &emitters.unit,
            &hp.mat,
            self.settings.skip.black_specular,
        );
        if terms.total() == Vec3::ZERO {
            return None;
        }
        // A textured emitter's material is evaluated only for a sample that can add light.
        let e = emitters.emitter(s);
        let radiance = if e.varies {
            self.emission_at(hp, e, s, stats)
        } else {
            e.radiance
        };
        let scale = radiance * (s.weight / (std::f32::consts::PI * hp.light_samples as f32));
        if (terms.total() * scale).max_element() <= 0.0 {
            return None;
        }
        let sample = ShadowSample {
            ray: hp.si.shadow_ray(s.to_light, Some(s.point)),
            to_light: s.to_light,
            target: Some(s.point),
        };
        let added = LocalLight {
            primary: terms.primary * scale,
            specular: terms.specular * scale,
        };
        Some((sample, added))
    }

    /// The radiance emitter `e` sends from sample `s` towards `hp`: its material evaluated
    /// there as a ray from `hp` would see it.
    fn emission_at(&self, hp: &HitPoint, e: &Emitter, s: &EmitterSample, stats: &mut RenderStats) -> Vec3 {
        let distance = (s.point - hp.si.p).length();
        let ray = Ray::segment(hp.si.p, s.to_light, distance * 2.0);
        let hit = Hit {
            t: distance,
            u: s.u,
            v: s.v,
            geometry: e.geometry,
            triangle: e.triangle,
        };
        let mut si = surface_interaction(&self.geometry, &ray, &hit);
        self.textured_material(&hit, &mut si, -s.to_light, &self.camera_path(hp.samples), stats)
            .emission
    }

    /// The light of the scene's emissive surfaces at `hp` (their shadow rays one at a time).
    pub(super) fn emitted_light<A: Accelerator>(
        &self,
        accel: &A,
        hp: &HitPoint,
        stats: &mut RenderStats,
    ) -> EmittedLight {
        let mut out = EmittedLight::default();
        let Some(emitters) = &self.area_lights else {
            return out;
        };
        let n = hp.light_samples;
        stats.light_samples += u64::from(n);
        out.samples = n;
        let samples = hp.samples.stream(EMITTER_STREAM, n);
        for j in 0..n {
            if let Some((sample, added)) = self.emitter_sample(emitters, hp, (j, &samples), stats) {
                let visible = self.shadow_along(accel, sample, stats);
                out.arrive(added, visible);
            }
        }
        out
    }

    /// [`WhittedIntegrator::emitted_light`] for every hit of a batch, added to `local`: the
    /// shadow rays traced together, but for those that walk; each hit's samples are summed in
    /// the same order as one at a time, so the two agree to the bit.
    pub(super) fn emitted_light_batch<A: Accelerator>(
        &self,
        accel: &A,
        points: &[HitPoint],
        local: &mut [LocalLight],
        scratch: &mut ShadowScratch,
        stats: &mut RenderStats,
    ) {
        let Some(emitters) = &self.area_lights else {
            return;
        };
        scratch.shadow_rays.clear();
        scratch.emitted.clear();
        for (k, hp) in points.iter().enumerate() {
            let n = hp.light_samples;
            stats.light_samples += u64::from(n);
            let samples = hp.samples.stream(EMITTER_STREAM, n);
            for j in 0..n {
                let Some((sample, added)) = self.emitter_sample(emitters, hp, (j, &samples), stats) else {
                    continue;
                };
                let walked = if self.walk.needs_walk(&sample.ray) {
                    Some(self.walk_shadow(accel, sample.ray, sample.to_light, sample.target, stats))
                } else {
                    scratch.shadow_rays.push(sample.ray);
                    None
                };
                scratch.emitted.push(EmitterRequest {
                    point: k as u32,
                    added,
                    walked,
                });
            }
        }
        self.trace_queued(accel, scratch, false, stats);
        let mut answers = scratch.blocked.iter();
        let mut sums = LocalLight::default();
        for (i, request) in scratch.emitted.iter().enumerate() {
            let visible = request.walked.unwrap_or_else(|| match answers.next() {
                Some(true) => Vec3::ZERO,
                _ => Vec3::ONE,
            });
            sums.primary += request.added.primary * visible;
            sums.specular += request.added.specular * visible;
            let last = scratch
                .emitted
                .get(i + 1)
                .is_none_or(|next| next.point != request.point);
            if last {
                let out = &mut local[request.point as usize];
                out.primary += sums.primary;
                out.specular += sums.specular;
                sums = LocalLight::default();
            }
        }
    }
}
