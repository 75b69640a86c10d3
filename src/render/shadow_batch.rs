//! The buffers of a batch of shadow rays, reused from batch to batch (see
//! `WhittedIntegrator::local_light_batch`).

use super::lighting::Illumination;
use crate::math::Ray;
use glam::Vec3;

/// A light that can reach a hit, waiting for its shadow rays' answers.
#[derive(Clone, Copy, Debug)]
pub(super) struct LightRequest {
    /// Which hit of the batch.
    pub(super) point: u32,
    /// How the light arrives.
    pub(super) arrival: Illumination,
    /// Its shadow rays in the batch (consecutive, after the previous request's).
    pub(super) rays: u32,
    /// Its shadow samples in all: 1 for a point or parallel light; a light with a size's
    /// samples, of which some may have walked and some pointed below the surface.
    pub(super) samples: u32,
    /// The light the walked samples let through.
    pub(super) walked: Vec3,
}

/// Buffers for one batch of shadow rays.
#[derive(Default)]
pub(super) struct ShadowScratch {
    pub(super) requests: Vec<LightRequest>,
    pub(super) shadow_rays: Vec<Ray>,
    pub(super) blocked: Vec<bool>,
}
