//! The buffers of a batch of shadow rays, reused from batch to batch (see
//! `WhittedIntegrator::local_light_batch`).

use super::lighting::Illumination;
use crate::math::Ray;

/// A light that can reach a hit, waiting for its shadow ray's answer.
#[derive(Clone, Copy, Debug)]
pub(super) struct LightRequest {
    /// Which hit of the batch.
    pub(super) point: u32,
    /// How the light arrives.
    pub(super) arrival: Illumination,
}

/// Buffers for one batch of shadow rays.
#[derive(Default)]
pub(super) struct ShadowScratch {
    pub(super) requests: Vec<LightRequest>,
    pub(super) shadow_rays: Vec<Ray>,
    pub(super) blocked: Vec<bool>,
}
