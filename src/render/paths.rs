//! A branch of the ray tree: the state a path carries down from the camera (depth, weight,
//! media, ray cone, sample sequences), and what a hit gives back — its own colour and the
//! rays that continue the path from it, each with the weight its radiance adds with.

use super::media::Media;
use super::path_samples::PathSamples;
use crate::math::Ray;
use glam::Vec3;

/// State carried down one branch of the ray tree.
#[derive(Clone, Copy, Debug)]
pub(super) struct PathState {
    /// Hits between the camera and this ray's origin (0 for a camera ray).
    pub(super) depth: u32,
    /// Product of the weights from the camera to this ray, as a whole: the reflection of a
    /// glossy surface has the weight of its mirror, whatever the rays it is split into (the
    /// contribution cut).
    pub(super) weight: Vec3,
    /// The part of that reflection this one ray carries: the product of 1/N over the glossy
    /// lobes split into N rays on the way (1 on a path without one). The light samples a hit
    /// takes follow the light its own ray carries, `weight × share`.
    pub(super) share: f32,
    /// The media the ray travels in.
    pub(super) media: Media,
    /// Ray-cone width at the ray's origin and spread angle (texture level of detail).
    pub(super) cone_width: f32,
    pub(super) cone_spread: f32,
    /// Which points of the pixel's sample sequences (lights with a size, emitters, sky,
    /// environment, ambient occlusion, glossy lobes) this branch's hit draws: the camera
    /// sample's, then the branch's taken at each hit, so they never depend on threads, tiles or
    /// backends.
    pub(super) samples: PathSamples,
}

/// Which way a branch leaves a hit, for its sample sequences.
#[derive(Clone, Copy, Debug)]
pub(super) enum Branch {
    Reflected = 1,
    Transmitted = 2,
    Through = 3,
}

impl PathState {
    /// This branch's samples once it leaves its hit along `branch`.
    pub(super) fn branch_samples(&self, branch: Branch) -> PathSamples {
        self.samples.branch(branch as u32)
    }

    /// The ray cone's width after travelling `t` (the texture footprint at a hit there).
    #[inline]
    pub(super) fn cone_width_at(&self, t: f32) -> f32 {
        self.cone_width + self.cone_spread * t
    }
}

/// A reflected or refracted ray waiting to be traced, with the weight its radiance adds with.
#[derive(Clone, Copy, Debug)]
pub(super) struct ChildRay {
    pub(super) ray: Ray,
    pub(super) weight: Vec3,
    pub(super) state: PathState,
}

/// What a hit gives back: its own colour and the rays that continue from it.
pub(super) struct SurfaceResponse {
    /// Local light, textured and weighed by opacity (and by coverage).
    pub(super) color: Vec3,
    /// The mirror ray, if one is traced.
    pub(super) reflected: Option<ChildRay>,
    /// The refracted ray, or a BLEND surface's straight-through ray, if one is traced.
    pub(super) transmitted: Option<ChildRay>,
    /// A glossy surface's rays after the first on each side, which take the slots above
    /// (boxed: the response of every other hit stays small enough to move without a copy
    /// call).
    pub(super) glossy: Option<Box<GlossyRays>>,
    /// Fresnel reflectance at a transmitting surface.
    pub(super) reflectance: Option<f32>,
}

/// A glossy surface's reflected and refracted rays (see `glossy`).
#[derive(Default)]
pub(super) struct GlossyRays {
    pub(super) reflected: Vec<ChildRay>,
    pub(super) transmitted: Vec<ChildRay>,
}

impl SurfaceResponse {
    /// The continuing rays, reflected first: (reflected, refracted).
    pub(super) fn split(self) -> (impl Iterator<Item = ChildRay>, impl Iterator<Item = ChildRay>) {
        let GlossyRays { reflected, transmitted } = self.glossy.map(|g| *g).unwrap_or_default();
        (
            self.reflected.into_iter().chain(reflected),
            self.transmitted.into_iter().chain(transmitted),
        )
    }

    /// Adds a glossy ray after those already taken on its side (`branch`: reflected, or
    /// transmitted as a refraction or a BLEND surface's straight-through ray): into the
    /// response's own slot while it is free, so that a surface with one glossy ray allocates
    /// nothing, else into the boxed list that follows the slot.
    pub(super) fn add_glossy(&mut self, ray: ChildRay, branch: Branch) {
        let slot = match branch {
            Branch::Reflected => &mut self.reflected,
            Branch::Transmitted | Branch::Through => &mut self.transmitted,
        };
        if slot.is_none() {
            *slot = Some(ray);
            return;
        }
        let rays = self.glossy.get_or_insert_with(Box::default);
        match branch {
            Branch::Reflected => rays.reflected.push(ray),
            Branch::Transmitted | Branch::Through => rays.transmitted.push(ray),
        }
    }

    /// True when some ray continues from the hit.
    #[inline]
    pub(super) fn has_children(&self) -> bool {
        self.reflected.is_some() || self.transmitted.is_some() || self.glossy.is_some()
    }

    /// The continuing rays, reflected first.
    pub(super) fn children(self) -> impl Iterator<Item = ChildRay> {
        let (reflected, refracted) = self.split();
        reflected.chain(refracted)
    }
}
