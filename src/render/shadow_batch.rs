//! The buffers of a batch of shadow rays, reused from batch to batch (see
//! `WhittedIntegrator::local_light_batch`).

use super::lighting::{Illumination, LocalLight};
use crate::math::Ray;
use glam::Vec3;

/// One shadow ray and where it goes (the walk of a transparent shadow re-aims at the same
/// light).
#[derive(Clone, Copy, Debug)]
pub(super) struct ShadowSample {
    /// The shadow ray.
    pub(super) ray: Ray,
    /// Its direction.
    pub(super) to_light: Vec3,
    /// Where it ends (`None`: at infinity).
    pub(super) target: Option<Vec3>,
}

impl ShadowSample {
    /// The sample along `ray` to infinity (the sky, an environment map).
    pub(super) fn to_infinity(ray: Ray) -> ShadowSample {
        ShadowSample {
            ray,
            to_light: ray.direction,
            target: None,
        }
    }
}

/// The shadow samples of one light (or the sky) at one hit, waiting for the batch's answers.
#[derive(Clone, Copy, Debug)]
pub(super) struct ShadowSamples {
    /// Its rays in the batch (consecutive, after the previous tally's).
    rays: u32,
    /// Its samples in all: 1 for a point or parallel light; of a light with a size or the sky,
    /// some may have walked and some pointed below the surface.
    samples: u32,
    /// The light the walked samples let through.
    walked: Vec3,
}

impl ShadowSamples {
    /// A tally of `samples` samples, none taken yet.
    pub(super) fn new(samples: u32) -> ShadowSamples {
        ShadowSamples {
            rays: 0,
            samples,
            walked: Vec3::ZERO,
        }
    }

    /// Counts a sample that went into the batch.
    pub(super) fn queued(&mut self) {
        self.rays += 1;
    }

    /// Counts a sample walked at once, which let `transmittance` through.
    pub(super) fn walked(&mut self, transmittance: Vec3) {
        self.walked += transmittance;
    }

    /// The share of the light that arrives, reading this tally's answers (blocked or not) from
    /// the batch's, in order.
    pub(super) fn visibility<'b>(&self, answers: &mut impl Iterator<Item = &'b bool>) -> Vec3 {
        self.weighted_visibility(&mut answers.zip(std::iter::repeat(&1.0)))
    }

    /// [`ShadowSamples::visibility`] of samples that each weigh what their answer carries
    /// (the sky's guided rays; the walked ones' weights are in their transmittance already).
    pub(super) fn weighted_visibility<'b>(&self, answers: &mut impl Iterator<Item = (&'b bool, &'b f32)>) -> Vec3 {
        let reached: f32 = answers
            .take(self.rays as usize)
            .filter(|(&blocked, _)| !blocked)
            .map(|(_, &weight)| weight)
            .sum();
        (self.walked + Vec3::splat(reached)) / self.samples as f32
    }
}

/// A light that can reach a hit, waiting for its shadow rays' answers.
#[derive(Clone, Copy, Debug)]
pub(super) struct LightRequest {
    /// Which hit of the batch.
    pub(super) point: u32,
    /// How the light arrives.
    pub(super) arrival: Illumination,
    /// Its shadow samples.
    pub(super) samples: ShadowSamples,
}

/// One emitter sample of a batch, waiting for its shadow ray's answer.
#[derive(Clone, Copy, Debug)]
pub(super) struct EmitterRequest {
    /// Which hit of the batch it lights.
    pub(super) point: u32,
    /// What it adds when nothing hides it.
    pub(super) added: LocalLight,
    /// The light a walked shadow ray let through; `None` for a ray in the batch.
    pub(super) walked: Option<Vec3>,
}

/// Buffers for one batch of shadow rays.
#[derive(Default)]
pub(super) struct ShadowScratch {
    pub(super) requests: Vec<LightRequest>,
    /// The sky's samples, hit by hit.
    pub(super) sky: Vec<ShadowSamples>,
    /// The weight of each of the sky's rays in the batch, in order.
    pub(super) sky_weights: Vec<f32>,
    /// The emitter samples of the batch, hit by hit.
    pub(super) emitted: Vec<EmitterRequest>,
    pub(super) shadow_rays: Vec<Ray>,
    pub(super) blocked: Vec<bool>,
}
