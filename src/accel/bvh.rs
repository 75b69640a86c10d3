//! The pure-Rust backend: every instance flattened into world-space triangles in one obvhs
//! CWBVH (8-wide compressed BVH, PLOC build). Instancing is not kept here: memory grows with
//! the instance count, which is the documented price of this fallback.

use super::{Accelerator, BuildQuality, GeometryTable, Hit};
use crate::math::Ray;
use crate::scene::Scene;
use glam::{Vec3, Vec3A};
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray as BvhRay, RayHit};
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use std::time::Duration;

/// The obvhs CWBVH over all of a scene's triangles in world space.
pub struct BvhAccel {
    bvh: CwBvh,
    /// Triangles in BVH leaf order (so a leaf's triangles are adjacent in memory).
    triangles: Vec<Triangle>,
    /// For each triangle in leaf order: (geometry id, triangle index within its primitive).
    ids: Vec<(u32, u32)>,
}

impl BvhAccel {
    /// Flattens `scene` and builds the BVH.
    pub fn build(scene: &Scene, quality: BuildQuality) -> BvhAccel {
        let table = GeometryTable::new(scene);
        let mut triangles = Vec::with_capacity(scene.instanced_triangle_count());
        let mut ids = Vec::with_capacity(triangles.capacity());
        for (i, inst) in scene.instances.iter().enumerate() {
            let base = table.instance_base(i as u32);
            let m = inst.object_to_world;
            for (p, prim) in scene.meshes[inst.mesh as usize]
                .primitives
                .iter()
                .enumerate()
            {
                let world: Vec<Vec3A> = prim
                    .positions
                    .iter()
                    .map(|&v| m.transform_point3(v).into())
                    .collect();
                for (t, &[a, b, c]) in prim.triangles.iter().enumerate() {
                    triangles.push(Triangle {
                        v0: world[a as usize],
                        v1: world[b as usize],
                        v2: world[c as usize],
                    });
                    ids.push((base + p as u32, t as u32));
                }
            }
        }
        if triangles.is_empty() {
            return BvhAccel {
                bvh: CwBvh::default(),
                triangles,
                ids,
            };
        }
        let params = match quality {
            BuildQuality::Low => BvhBuildParams::fast_build(),
            BuildQuality::Medium => BvhBuildParams::medium_build(),
            BuildQuality::High => BvhBuildParams::slow_build(),
        };
        let mut build_time = Duration::ZERO;
        let bvh = build_cwbvh_from_tris(&triangles, params, &mut build_time);
        let triangles: Vec<Triangle> = bvh
            .primitive_indices
            .iter()
            .map(|&i| triangles[i as usize])
            .collect();
        let ids = bvh
            .primitive_indices
            .iter()
            .map(|&i| ids[i as usize])
            .collect();
        BvhAccel {
            bvh,
            triangles,
            ids,
        }
    }

    fn to_bvh_ray(ray: &Ray) -> BvhRay {
        BvhRay::new(
            ray.origin.into(),
            ray.direction.into(),
            ray.t_min,
            ray.t_max,
        )
    }
}

/// Barycentric coordinates (u, v) of the ray's hit on a triangle, Embree's convention
/// (`p = (1-u-v)·v0 + u·v1 + v·v2`), from Möller–Trumbore's formulation.
fn barycentrics(ray: &Ray, tri: &Triangle) -> (f32, f32) {
    let (v0, v1, v2) = (Vec3::from(tri.v0), Vec3::from(tri.v1), Vec3::from(tri.v2));
    let e1 = v1 - v0;
    let e2 = v2 - v0;
    let pvec = ray.direction.cross(e2);
    let det = e1.dot(pvec);
    if det == 0.0 {
        return (0.0, 0.0);
    }
    let inv = 1.0 / det;
    let tvec = ray.origin - v0;
    let u = tvec.dot(pvec) * inv;
    let v = ray.direction.dot(tvec.cross(e1)) * inv;
    (u.clamp(0.0, 1.0), v.clamp(0.0, 1.0 - u.clamp(0.0, 1.0)))
}

impl Accelerator for BvhAccel {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        if self.triangles.is_empty() {
            return None;
        }
        let mut hit = RayHit::none();
        let tris = &self.triangles;
        if !self
            .bvh
            .ray_traverse(Self::to_bvh_ray(ray), &mut hit, |r, id| {
                tris[id].intersect(r)
            })
        {
            return None;
        }
        let leaf = hit.primitive_id as usize;
        let (u, v) = barycentrics(ray, &tris[leaf]);
        let (geometry, triangle) = self.ids[leaf];
        Some(Hit {
            t: hit.t,
            u,
            v,
            geometry,
            triangle,
        })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        if self.triangles.is_empty() {
            return false;
        }
        let tris = &self.triangles;
        !self
            .bvh
            .ray_traverse_miss(Self::to_bvh_ray(ray), |r, id| tris[id].intersect(r))
    }
}
