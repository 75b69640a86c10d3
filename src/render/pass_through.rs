//! Surfaces a ray goes through as if they were not there: back faces of single-sided materials
//! (for camera and secondary rays; shadow rays are stopped from either side) and texels an alpha
//! mask cuts out (for every ray). The closest hit a backend reports is replaced by the next one
//! beyond such a surface, the same way on every backend, and a scene without such materials
//! pays one flag test per batch.

use super::interaction::{surface_extras, surface_interaction, SurfaceExtras, SurfaceInteraction};
use super::spawn::offset_origin;
use super::stats::{RayKind, RenderStats};
use super::whitted::WhittedIntegrator;
use crate::accel::{Accelerator, Hit};
use crate::math::Ray;
use crate::scene::{AlphaMode, Material, TextureRef};

/// Most surfaces one ray passes before the rest counts as a miss (a stack of cut-out leaves).
const MAX_PASSES: u32 = 64;

impl WhittedIntegrator<'_> {
    /// The alpha of `m` at a hit (its alpha map's channel; else base colour alpha × its
    /// texture's alpha × the vertex alpha),
    /// looked up at the finest texture level, so that camera, secondary and shadow rays see the
    /// same cut-out edge.
    pub(super) fn alpha_at(&self, m: &Material, si: &SurfaceInteraction, hit: &Hit) -> f32 {
        if m.pbr.is_none() && m.alpha_map.is_none() {
            return 1.0;
        }
        let extras = if si.has_extras {
            surface_extras(self.scene, &self.geometry, hit)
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

    /// Whether an alpha mask cuts the hit out.
    pub(super) fn cut_out(&self, m: &Material, si: &SurfaceInteraction, hit: &Hit, stats: &mut RenderStats) -> bool {
        match m.alpha_mode {
            AlphaMode::Mask { cutoff } => {
                stats.alpha_tests += 1;
                self.alpha_at(m, si, hit) < cutoff
            }
            _ => false,
        }
    }

    /// The surface point of `hit` when a closest-hit ray goes through it, else `None`.
    fn passed(&self, ray: &Ray, hit: &Hit, stats: &mut RenderStats) -> Option<SurfaceInteraction> {
        let material = self.geometry.material_of(self.scene, hit);
        if !self.materials[material as usize].may_pass {
            return None;
        }
        let si = surface_interaction(self.scene, &self.geometry, ray, hit);
        let m = &self.scene.materials[material as usize];
        let culled = m.culls_back_faces() && !si.front_face;
        if culled {
            stats.back_faces_culled += 1;
        }
        (culled || self.cut_out(m, &si, hit, stats)).then_some(si)
    }

    /// `hit` of `ray`, or the next hit beyond it where it is a surface the ray goes through
    /// (with `t` still measured along `ray`).
    pub(super) fn resolve_hit<A: Accelerator>(
        &self,
        accel: &A,
        ray: &Ray,
        mut hit: Option<Hit>,
        stats: &mut RenderStats,
    ) -> Option<Hit> {
        if !self.any_pass_through {
            return hit;
        }
        for _ in 0..MAX_PASSES {
            let h = hit?;
            let Some(si) = self.passed(ray, &h, stats) else {
                return Some(h);
            };
            let origin = offset_origin(si.p, si.p_error, si.ng, ray.direction);
            let travelled = (origin - ray.origin).dot(ray.direction);
            let next = Ray::segment(origin, ray.direction, ray.t_max - travelled);
            stats.pass_through_rays += 1;
            hit = stats.timed(RayKind::Secondary, || accel.intersect(&next)).map(|n| Hit {
                t: n.t + travelled,
                ..n
            });
        }
        None
    }

    /// [`WhittedIntegrator::resolve_hit`] for each ray of a batch.
    pub(super) fn resolve_hits<A: Accelerator>(
        &self,
        accel: &A,
        rays: &[Ray],
        hits: &mut [Option<Hit>],
        stats: &mut RenderStats,
    ) {
        if !self.any_pass_through {
            return;
        }
        for (ray, hit) in rays.iter().zip(hits.iter_mut()) {
            *hit = self.resolve_hit(accel, ray, *hit, stats);
        }
    }
}
