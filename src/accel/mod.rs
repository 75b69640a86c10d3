//! Acceleration structures: the scene's triangles in a BVH, answering closest-hit and any-hit
//! queries. Two backends share one interface and one id scheme: Intel Embree 4 (through
//! `embree.rs`) and the pure-Rust obvhs CWBVH, which is also the reference Embree is
//! tested against.

mod bvh;
#[cfg(rayme_embree)]
mod embree_backend;

pub use bvh::BvhAccel;
#[cfg(rayme_embree)]
pub use embree_backend::EmbreeAccel;

use crate::error::{Error, Result};
use crate::math::{Bounds3, Ray};
use crate::scene::Scene;
use std::fmt;
use std::str::FromStr;

/// Padding of [`cull_bounds`], relative to the scene's size and distance from the origin.
const CULL_PADDING: f32 = 1e-4;

/// A box that no ray missing it can hit anything of `scene` in: the scene's bounds, padded so
/// that a single-precision slab test errs only towards "may hit" (the rays the backends and the
/// renderer skip without tracing).
pub fn cull_bounds(scene: &Scene) -> Bounds3 {
    scene.bounds().padded(CULL_PADDING)
}

/// A ray's closest intersection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit point.
    pub t: f32,
    /// Barycentric coordinate of the triangle's second corner (Embree's convention:
    /// `p = (1-u-v)·p0 + u·p1 + v·p2`).
    pub u: f32,
    /// Barycentric coordinate of the third corner.
    pub v: f32,
    /// Index into the [`GeometryTable`]: which instance and which primitive.
    pub geometry: u32,
    /// Triangle index within the primitive.
    pub triangle: u32,
}

/// One (instance, primitive) pair: what a hit's `geometry` id stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GeometryRef {
    /// Index into [`Scene::instances`].
    pub instance: u32,
    /// Index into the instance's mesh's primitives.
    pub primitive: u32,
}

/// The id scheme both backends report hits in: every instance's primitives, instance by
/// instance, in scene order.
#[derive(Clone, Debug, Default)]
pub struct GeometryTable {
    entries: Vec<GeometryRef>,
    instance_base: Vec<u32>,
}

impl GeometryTable {
    /// Builds the table for `scene`.
    pub fn new(scene: &Scene) -> GeometryTable {
        let mut entries = Vec::new();
        let mut instance_base = Vec::with_capacity(scene.instances.len());
        for (i, inst) in scene.instances.iter().enumerate() {
            instance_base.push(entries.len() as u32);
            let n = scene.meshes[inst.mesh as usize].primitives.len();
            entries.extend((0..n as u32).map(|p| GeometryRef {
                instance: i as u32,
                primitive: p,
            }));
        }
        GeometryTable { entries, instance_base }
    }

    /// What geometry id `id` stands for.
    #[inline]
    pub fn get(&self, id: u32) -> GeometryRef {
        self.entries[id as usize]
    }

    /// The id of primitive 0 of `instance`; its other primitives follow consecutively.
    pub fn instance_base(&self, instance: u32) -> u32 {
        self.instance_base[instance as usize]
    }

    /// Number of (instance, primitive) pairs.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True for a scene with no geometry.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// Decides which surfaces a query's rays go through as if they were not there (cut out by an
/// alpha mask, or the back face of a single-sided material): the backends show it each
/// candidate hit on a primitive whose material [lets rays pass](crate::scene::Material::lets_rays_pass),
/// in no particular order, and look beyond the candidates it passes. Primitives of other
/// materials never consult it, so opaque geometry pays nothing.
pub trait HitFilter {
    /// Whether `ray` goes through the surface at the candidate `hit`.
    fn passes(&self, ray: &Ray, hit: &Hit) -> bool;
}

/// Ray queries against a built acceleration structure.
///
/// Renderers are generic over this trait so the per-ray calls are static, not virtual.
pub trait Accelerator: Sync + Send {
    /// The box every hit lies in, padded so that a ray a slab test finds outside it hits
    /// nothing ([`cull_bounds`] of the scene it was built over).
    fn cull_bounds(&self) -> Bounds3;

    /// Closest hit within `[ray.t_min, ray.t_max]`.
    fn intersect(&self, ray: &Ray) -> Option<Hit>;

    /// True when anything lies within `[ray.t_min, ray.t_max]`.
    fn occluded(&self, ray: &Ray) -> bool;

    /// Closest hits of many rays (`hits.len() == rays.len()`); backends may trace packets.
    fn intersect_many(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        for (ray, hit) in rays.iter().zip(hits.iter_mut()) {
            *hit = self.intersect(ray);
        }
    }

    /// Occlusion of many rays (`blocked.len() == rays.len()`); backends may trace packets.
    fn occluded_many(&self, rays: &[Ray], blocked: &mut [bool]) {
        for (ray, b) in rays.iter().zip(blocked.iter_mut()) {
            *b = self.occluded(ray);
        }
    }

    /// [`Accelerator::intersect_many`] for rays the caller knows are coherent (camera rays of
    /// neighbouring pixels): a backend may traverse them as packets throughout. The hits are the
    /// same up to the last bits of rays that graze an edge (Embree's coherent traversal rounds
    /// its packet tests differently from its single-ray ones).
    fn intersect_coherent(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        self.intersect_many(rays, hits);
    }

    /// [`Accelerator::occluded_many`] for coherent rays (shadow rays of neighbouring camera
    /// hits towards one light); see [`Accelerator::intersect_coherent`].
    fn occluded_coherent(&self, rays: &[Ray], blocked: &mut [bool]) {
        self.occluded_many(rays, blocked);
    }

    /// Closest hit within `[ray.t_min, ray.t_max]` that `filter` does not pass through.
    fn intersect_filtered(&self, ray: &Ray, filter: &dyn HitFilter) -> Option<Hit>;

    /// True when a surface `filter` does not pass through lies within `[ray.t_min, ray.t_max]`.
    fn occluded_filtered(&self, ray: &Ray, filter: &dyn HitFilter) -> bool;

    /// [`Accelerator::intersect_filtered`] for many rays, coherent ones (see
    /// [`Accelerator::intersect_coherent`]) or not.
    fn intersect_many_filtered(&self, rays: &[Ray], hits: &mut [Option<Hit>], coherent: bool, filter: &dyn HitFilter) {
        let _ = coherent;
        for (ray, hit) in rays.iter().zip(hits.iter_mut()) {
            *hit = self.intersect_filtered(ray, filter);
        }
    }

    /// [`Accelerator::occluded_filtered`] for many rays, coherent ones or not.
    fn occluded_many_filtered(&self, rays: &[Ray], blocked: &mut [bool], coherent: bool, filter: &dyn HitFilter) {
        let _ = coherent;
        for (ray, b) in rays.iter().zip(blocked.iter_mut()) {
            *b = self.occluded_filtered(ray, filter);
        }
    }
}

/// Which backend to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Intel Embree 4.
    Embree,
    /// The pure-Rust obvhs CWBVH.
    Bvh,
}

impl Backend {
    /// Embree when this build has it, else the BVH.
    pub fn default_available() -> Backend {
        if Backend::Embree.is_available() {
            Backend::Embree
        } else {
            Backend::Bvh
        }
    }

    /// Whether this build can use the backend.
    pub fn is_available(self) -> bool {
        match self {
            Backend::Embree => cfg!(rayme_embree),
            Backend::Bvh => true,
        }
    }

    /// All backends this build has.
    pub fn available() -> Vec<Backend> {
        [Backend::Embree, Backend::Bvh]
            .into_iter()
            .filter(|b| b.is_available())
            .collect()
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Backend::Embree => "embree",
            Backend::Bvh => "bvh",
        })
    }
}

impl FromStr for Backend {
    type Err = Error;
    fn from_str(s: &str) -> Result<Backend> {
        match s.to_ascii_lowercase().as_str() {
            "embree" => Ok(Backend::Embree),
            "bvh" | "obvhs" => Ok(Backend::Bvh),
            other => Err(Error::Invalid(format!(
                "unknown backend {other:?}; expected embree or bvh"
            ))),
        }
    }
}

/// BVH build quality: faster builds or faster traversal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BuildQuality {
    /// Fastest build (Embree LOW, obvhs fast_build).
    Low,
    /// Balanced (Embree's default MEDIUM, obvhs medium_build).
    #[default]
    Medium,
    /// Best traversal speed (Embree HIGH with spatial splits, obvhs slow_build).
    High,
}

impl FromStr for BuildQuality {
    type Err = Error;
    fn from_str(s: &str) -> Result<BuildQuality> {
        match s.to_ascii_lowercase().as_str() {
            "low" => Ok(BuildQuality::Low),
            "medium" | "default" => Ok(BuildQuality::Medium),
            "high" => Ok(BuildQuality::High),
            other => Err(Error::Invalid(format!(
                "unknown build quality {other:?}; expected low, medium or high"
            ))),
        }
    }
}

impl fmt::Display for BuildQuality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BuildQuality::Low => "low",
            BuildQuality::Medium => "medium",
            BuildQuality::High => "high",
        })
    }
}

/// How to build an acceleration structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildOptions {
    /// BVH quality.
    pub quality: BuildQuality,
    /// Embree's robust mode (`RTC_SCENE_FLAG_ROBUST`): watertight triangle tests, no ray passes
    /// between triangles sharing an edge, at roughly 20–30% of tracing speed. The BVH backend is
    /// always watertight.
    pub robust: bool,
    /// Embree's compact mode (`RTC_SCENE_FLAG_COMPACT`): BVH leaves index the shared vertex
    /// buffers instead of copying triangles, for scenes too large for memory otherwise. The BVH
    /// backend ignores it.
    pub compact: bool,
    /// Unique triangles from which Embree gives a mesh placed once with a transform its own
    /// instanced scene (built in parallel, reading the mesh's own vertices) instead of a
    /// transformed copy in the top level.
    pub flatten_limit_triangles: usize,
}

/// The default [`BuildOptions::flatten_limit_triangles`]: at this size building many small
/// BVHs in parallel and sharing the file's vertices saves more time and memory than the rays'
/// extra instance transform costs.
pub const FLATTEN_LIMIT_TRIANGLES: usize = 4_000_000;

/// Camera samples per unique triangle under which a render builds a low-quality, compact BVH
/// ([`BuildOptions::for_render`]): below it the build costs more time than a medium-quality
/// BVH's faster rays save, and a scene this large for its image is one where memory counts.
/// The two break even near 16 (measured on the monastery and on 100 distinct copies of it;
/// README, Embree build options); 4 keeps a margin on the medium side.
pub const LOW_QUALITY_SAMPLES_PER_TRIANGLE: u64 = 4;

impl BuildOptions {
    /// rayme's choice for a render of a scene of `unique_triangles` that takes about
    /// `camera_samples` camera samples (`None`: no bound, as a viewer's or a progressive
    /// render's): medium quality, or low quality with a compact BVH when the render takes fewer
    /// than [`LOW_QUALITY_SAMPLES_PER_TRIANGLE`] samples per triangle (a huge scene seen once).
    pub fn for_render(unique_triangles: usize, camera_samples: Option<u64>) -> BuildOptions {
        let few = camera_samples
            .is_some_and(|n| n < LOW_QUALITY_SAMPLES_PER_TRIANGLE.saturating_mul(unique_triangles as u64));
        BuildOptions {
            quality: if few { BuildQuality::Low } else { BuildQuality::Medium },
            compact: few,
            ..BuildOptions::default()
        }
    }

    /// What `backend` builds of these options: the bvh backend has no compact layout.
    pub fn on(self, backend: Backend) -> BuildOptions {
        BuildOptions {
            compact: self.compact && backend == Backend::Embree,
            ..self
        }
    }
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            quality: BuildQuality::default(),
            robust: false,
            compact: false,
            flatten_limit_triangles: FLATTEN_LIMIT_TRIANGLES,
        }
    }
}

/// Describes how the Embree library was found at build time (for `rayme info`).
pub fn embree_origin() -> Option<&'static str> {
    option_env!("RAYME_EMBREE_ORIGIN")
}

/// Bytes an acceleration structure holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct AccelMemory {
    /// Held now.
    pub current: u64,
    /// Most held at once, during the build included.
    pub peak: u64,
}

/// A built acceleration structure of either backend. Embree reads the scene's vertex and index
/// buffers where they lie, so the structure borrows the scene (`'s`).
// Without Embree the small variant is `Unbuilt`, which cannot exist: no space is wasted.
#[cfg_attr(not(rayme_embree), allow(clippy::large_enum_variant))]
pub enum Accel<'s> {
    /// Embree 4.
    #[cfg(rayme_embree)]
    Embree(EmbreeAccel<'s>),
    /// obvhs CWBVH.
    Bvh(BvhAccel),
    /// Never built: holds the borrow when Embree is not compiled in.
    #[cfg(not(rayme_embree))]
    #[doc(hidden)]
    Unbuilt(std::convert::Infallible, std::marker::PhantomData<&'s Scene>),
}

impl<'s> Accel<'s> {
    /// Builds `backend`'s structure over `scene` with default options.
    pub fn build(scene: &'s Scene, backend: Backend) -> Result<Accel<'s>> {
        Accel::build_with(scene, backend, BuildOptions::default())
    }

    /// Builds `backend`'s structure over `scene` with `options`.
    pub fn build_with(scene: &'s Scene, backend: Backend, options: BuildOptions) -> Result<Accel<'s>> {
        match backend {
            #[cfg(rayme_embree)]
            Backend::Embree => Ok(Accel::Embree(EmbreeAccel::build(scene, options)?)),
            #[cfg(not(rayme_embree))]
            Backend::Embree => Err(Error::Invalid(
                "this rayme was built without Embree; run scripts/install-embree and rebuild, or use the bvh backend"
                    .into(),
            )),
            Backend::Bvh => Ok(Accel::Bvh(BvhAccel::build(scene, options.quality))),
        }
    }

    /// What the backend itself allocated (Embree's BVHs and copied buffers, as its memory
    /// monitor counts them); `None` for a backend that does not count.
    pub fn memory(&self) -> Option<AccelMemory> {
        match self {
            #[cfg(rayme_embree)]
            Accel::Embree(a) => {
                let m = a.memory();
                Some(AccelMemory {
                    current: m.current,
                    peak: m.peak,
                })
            }
            _ => None,
        }
    }

    /// Which backend this is.
    pub fn backend(&self) -> Backend {
        match self {
            #[cfg(rayme_embree)]
            Accel::Embree(_) => Backend::Embree,
            Accel::Bvh(_) => Backend::Bvh,
            #[cfg(not(rayme_embree))]
            Accel::Unbuilt(never, _) => match *never {},
        }
    }
}

/// Runs `$body` with `$a` bound to the concrete backend inside `$accel`, so generic code is
/// monomorphised per backend instead of dispatching per ray.
macro_rules! with_accel {
    ($accel:expr, $a:ident => $body:expr) => {
        match $accel {
            #[cfg(rayme_embree)]
            $crate::accel::Accel::Embree($a) => $body,
            $crate::accel::Accel::Bvh($a) => $body,
            #[cfg(not(rayme_embree))]
            $crate::accel::Accel::Unbuilt(never, _) => match *never {},
        }
    };
}
#[allow(unused_imports)]
pub(crate) use with_accel;

/// Generic code to run on whichever backend an [`Accel`] holds (see [`Accel::visit`]).
pub trait AccelVisitor {
    /// What the visit returns.
    type Output;
    /// Called once with the concrete backend.
    fn visit<A: Accelerator>(self, accel: &A) -> Self::Output;
}

impl Accel<'_> {
    /// Runs `visitor` on the concrete backend (static dispatch for everything it does).
    pub fn visit<V: AccelVisitor>(&self, visitor: V) -> V::Output {
        with_accel!(self, a => visitor.visit(a))
    }
}

/// Enum dispatch per call: convenient for a few queries; renderers use [`Accel::visit`].
impl Accelerator for Accel<'_> {
    fn cull_bounds(&self) -> Bounds3 {
        with_accel!(self, a => a.cull_bounds())
    }
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        with_accel!(self, a => a.intersect(ray))
    }
    fn occluded(&self, ray: &Ray) -> bool {
        with_accel!(self, a => a.occluded(ray))
    }
    fn intersect_many(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        with_accel!(self, a => a.intersect_many(rays, hits))
    }
    fn occluded_many(&self, rays: &[Ray], blocked: &mut [bool]) {
        with_accel!(self, a => a.occluded_many(rays, blocked))
    }
    fn intersect_coherent(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        with_accel!(self, a => a.intersect_coherent(rays, hits))
    }
    fn occluded_coherent(&self, rays: &[Ray], blocked: &mut [bool]) {
        with_accel!(self, a => a.occluded_coherent(rays, blocked))
    }
    fn intersect_filtered(&self, ray: &Ray, filter: &dyn HitFilter) -> Option<Hit> {
        with_accel!(self, a => a.intersect_filtered(ray, filter))
    }
    fn occluded_filtered(&self, ray: &Ray, filter: &dyn HitFilter) -> bool {
        with_accel!(self, a => a.occluded_filtered(ray, filter))
    }
    fn intersect_many_filtered(&self, rays: &[Ray], hits: &mut [Option<Hit>], coherent: bool, filter: &dyn HitFilter) {
        with_accel!(self, a => a.intersect_many_filtered(rays, hits, coherent, filter))
    }
    fn occluded_many_filtered(&self, rays: &[Ray], blocked: &mut [bool], coherent: bool, filter: &dyn HitFilter) {
        with_accel!(self, a => a.occluded_many_filtered(rays, blocked, coherent, filter))
    }
}

/// Prepares a worker thread for tracing: with Embree, flush-to-zero and denormals-are-zero
/// (Embree's recommendation for speed). Call it in every thread that traces rays.
pub fn prepare_thread() {
    #[cfg(rayme_embree)]
    crate::embree::set_flush_denormals();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_with_few_samples_per_triangle_build_low_and_compact_others_medium() {
        let triangles = 1000;
        let bound = LOW_QUALITY_SAMPLES_PER_TRIANGLE * triangles as u64;
        let low = BuildOptions::for_render(triangles, Some(bound - 1));
        assert_eq!((low.quality, low.compact), (BuildQuality::Low, true));
        for medium in [
            BuildOptions::for_render(triangles, Some(bound)),
            BuildOptions::for_render(triangles, None),
            BuildOptions::for_render(0, Some(0)),
        ] {
            assert_eq!(medium, BuildOptions::default());
        }
        // Scenes too large to count in 64 bits of samples still build low for one frame.
        let huge = BuildOptions::for_render(usize::MAX, Some(u64::MAX - 1));
        assert_eq!(huge.quality, BuildQuality::Low);
    }
}
