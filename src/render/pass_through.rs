//! Surfaces a ray goes through as if they were not there: back faces of single-sided materials
//! (for camera and secondary rays; shadow rays are stopped from either side) and texels an alpha
//! mask cuts out (for every ray). The backends show [`PassThrough`] each candidate hit on such
//! a surface while they traverse (Embree's filter callbacks, the BVH's triangle test), so the
//! hit a query reports is already the one that counts, the same on every backend; primitives of
//! other materials never ask, and a scene without such materials traces unfiltered.

use super::interaction::{hits_front_face, surface_extras, surface_interaction, SurfaceExtras, SurfaceInteraction};
use super::stats::{RayKind, RenderStats};
use super::whitted::WhittedIntegrator;
use crate::accel::{Accelerator, Hit, HitFilter};
use crate::math::Ray;
use crate::scene::{AlphaMode, Material, TextureRef};
use std::cell::Cell;

/// The filter of one query: which candidate hits its rays go through, with counts for the
/// render statistics.
pub(super) struct PassThrough<'a, 's> {
    integrator: &'a WhittedIntegrator<'s>,
    /// Shadow rays: stopped by back faces, which only camera and secondary rays go through.
    shadow: bool,
    alpha_tests: Cell<u64>,
    back_faces_culled: Cell<u64>,
}

impl HitFilter for PassThrough<'_, '_> {
    fn passes(&self, ray: &Ray, hit: &Hit) -> bool {
        let integrator = self.integrator;
        let (scene, geometry) = (integrator.scene, &integrator.geometry);
        let m = &scene.materials[geometry.material_of(hit) as usize];
        if !self.shadow && m.culls_back_faces() && !hits_front_face(geometry, ray, hit) {
            self.back_faces_culled.set(self.back_faces_culled.get() + 1);
            return true;
        }
        match m.alpha_mode {
            AlphaMode::Mask { cutoff } => {
                self.alpha_tests.set(self.alpha_tests.get() + 1);
                let si = surface_interaction(geometry, ray, hit);
                integrator.alpha_at(m, &si, hit) < cutoff
            }
            _ => false,
        }
    }
}

impl PassThrough<'_, '_> {
    /// Adds the filter's counts to `stats`.
    fn record(&self, stats: &mut RenderStats) {
        stats.alpha_tests += self.alpha_tests.get();
        stats.back_faces_culled += self.back_faces_culled.get();
    }
}

impl<'s> WhittedIntegrator<'s> {
    /// The alpha of `m` at a hit (its alpha map's channel; else base colour alpha × its
    /// texture's alpha × the vertex alpha),
    /// looked up at the finest texture level, so that camera, secondary and shadow rays see the
    /// same cut-out edge.
    pub(super) fn alpha_at(&self, m: &Material, si: &SurfaceInteraction, hit: &Hit) -> f32 {
        if m.pbr.is_none() && m.alpha_map.is_none() {
            return 1.0;
        }
        let extras = if si.has_extras {
            surface_extras(&self.geometry, hit)
        } else {
            SurfaceExtras::NONE
        };
        let lookup = |r: &TextureRef| {
            let uv = if r.tex_coord == 1 { extras.uv1 } else { si.uv };
            let tex = &self.scene.textures[r.texture as usize];
            tex.sample(r.transform.apply(uv), 0.0, self.settings.texture_filter)
        };
        if let Some(map) = &m.alpha_map {
            return map.channel.of(lookup(&map.texture));
        }
        let Some(pbr) = &m.pbr else {
            return 1.0;
        };
        let mut alpha = pbr.base_color.w * extras.color.w;
        if let Some(r) = &pbr.base_color_texture {
            alpha *= lookup(r).w;
        }
        alpha
    }

    /// The filter for camera and secondary rays (`shadow` false) or shadow rays, when the
    /// scene has surfaces such rays go through.
    fn pass_through<'a>(&'a self, shadow: bool) -> Option<PassThrough<'a, 's>> {
        let needed = if shadow {
            self.any_cut_out
        } else {
            self.any_pass_through
        };
        needed.then(|| PassThrough {
            integrator: self,
            shadow,
            alpha_tests: Cell::new(0),
            back_faces_culled: Cell::new(0),
        })
    }

    /// The closest hit of a camera or secondary `ray` (timed as `kind`) that it does not go
    /// through.
    pub(super) fn closest_hit<A: Accelerator>(
        &self,
        accel: &A,
        ray: &Ray,
        kind: RayKind,
        stats: &mut RenderStats,
    ) -> Option<Hit> {
        let Some(filter) = self.pass_through(false) else {
            return stats.timed(kind, || accel.intersect(ray));
        };
        let hit = stats.timed(kind, || accel.intersect_filtered(ray, &filter));
        filter.record(stats);
        hit
    }

    /// [`WhittedIntegrator::closest_hit`] for a batch of coherent rays (camera rays of
    /// neighbouring pixels, their children).
    pub(super) fn closest_hits<A: Accelerator>(
        &self,
        accel: &A,
        rays: &[Ray],
        hits: &mut [Option<Hit>],
        kind: RayKind,
        stats: &mut RenderStats,
    ) {
        let Some(filter) = self.pass_through(false) else {
            return stats.timed(kind, || accel.intersect_coherent(rays, hits));
        };
        stats.timed(kind, || accel.intersect_many_filtered(rays, hits, true, &filter));
        filter.record(stats);
    }

    /// The next surface a shadow `ray` meets that it does not go through (for walking it).
    pub(super) fn shadow_hit<A: Accelerator>(&self, accel: &A, ray: &Ray, stats: &mut RenderStats) -> Option<Hit> {
        let Some(filter) = self.pass_through(true) else {
            return stats.timed(RayKind::Shadow, || accel.intersect(ray));
        };
        let hit = stats.timed(RayKind::Shadow, || accel.intersect_filtered(ray, &filter));
        filter.record(stats);
        hit
    }

    /// Whether a surface that stops light lies on the shadow segment `ray` (a plain any-hit
    /// query; the caller walks rays that may meet transparent or non-casting surfaces).
    pub(super) fn blocked<A: Accelerator>(&self, accel: &A, ray: &Ray, stats: &mut RenderStats) -> bool {
        let Some(filter) = self.pass_through(true) else {
            return stats.timed(RayKind::Shadow, || accel.occluded(ray));
        };
        let blocked = stats.timed(RayKind::Shadow, || accel.occluded_filtered(ray, &filter));
        filter.record(stats);
        blocked
    }

    /// [`WhittedIntegrator::blocked`] for a batch of shadow rays, `coherent` ones or not.
    pub(super) fn blocked_many<A: Accelerator>(
        &self,
        accel: &A,
        rays: &[Ray],
        blocked: &mut [bool],
        coherent: bool,
        stats: &mut RenderStats,
    ) {
        let Some(filter) = self.pass_through(true) else {
            return stats.timed(RayKind::Shadow, || {
                if coherent {
                    accel.occluded_coherent(rays, blocked)
                } else {
                    accel.occluded_many(rays, blocked)
                }
            });
        };
        stats.timed(RayKind::Shadow, || {
            accel.occluded_many_filtered(rays, blocked, coherent, &filter)
        });
        filter.record(stats);
    }
}
