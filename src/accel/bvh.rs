//! The pure-Rust backend: every instance flattened into world-space triangles in one obvhs
//! CWBVH (8-wide compressed BVH, PLOC build). Instancing is not kept here: memory grows with
//! the instance count, which is the documented price of this fallback.

use super::{Accelerator, BuildQuality, GeometryTable, Hit, HitFilter};
use crate::math::{Bounds3, Ray};
use crate::scene::Scene;
use glam::{Vec3, Vec3A};
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray as BvhRay, RayHit};
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use std::time::Duration;

/// The obvhs CWBVH over all of a scene's triangles in world space.
///
/// obvhs's node test ignores boxes whose exit distance is below a fixed 1e-4 (its `EPSILON`),
/// which would miss close hits in small scenes. The BVH is therefore built in a copy of world
/// space scaled by a power of two (exact in floating point) that brings the scene's diagonal
/// near 2^13; rays and distances are scaled on the way in and out.
pub struct BvhAccel {
    bvh: CwBvh,
    /// World-to-BVH scale (a power of two).
    scale: f32,
    /// Triangles in BVH leaf order (so a leaf's triangles are adjacent in memory).
    triangles: Vec<Triangle>,
    /// For each triangle in leaf order: (geometry id, triangle index within its primitive).
    ids: Vec<(u32, u32)>,
    /// Per geometry-table id: whether its material lets rays pass (filters are consulted).
    filtered: Vec<bool>,
    /// The scene's culling box.
    cull: Bounds3,
}

impl BvhAccel {
    /// Flattens `scene` and builds the BVH.
    pub fn build(scene: &Scene, quality: BuildQuality) -> BvhAccel {
        let table = GeometryTable::new(scene);
        let filtered = (0..table.len() as u32)
            .map(|id| {
                let geo = table.get(id);
                let mesh = scene.instances[geo.instance as usize].mesh;
                let material = scene.meshes[mesh as usize].primitives[geo.primitive as usize].material;
                scene
                    .materials
                    .get(material as usize)
                    .is_some_and(|m| m.lets_rays_pass())
            })
            .collect();
        let mut triangles = Vec::with_capacity(scene.instanced_triangle_count());
        let mut ids = Vec::with_capacity(triangles.capacity());
        for (i, inst) in scene.instances.iter().enumerate() {
            let base = table.instance_base(i as u32);
            let m = inst.object_to_world;
            for (p, prim) in scene.meshes[inst.mesh as usize].primitives.iter().enumerate() {
                let world: Vec<Vec3A> = prim.positions.iter().map(|&v| m.transform_point3(v).into()).collect();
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
                scale: 1.0,
                triangles,
                ids,
                filtered,
                cull: super::cull_bounds(scene),
            };
        }
        let diagonal = scene.bounds().diagonal();
        let scale = if diagonal > 0.0 && diagonal.is_finite() {
            2f32.powi((13.0 - diagonal.log2()).round().clamp(-100.0, 100.0) as i32)
        } else {
            1.0
        };
        for t in &mut triangles {
            t.v0 *= scale;
            t.v1 *= scale;
            t.v2 *= scale;
        }
        let params = match quality {
            BuildQuality::Low => BvhBuildParams::fast_build(),
            BuildQuality::Medium => BvhBuildParams::medium_build(),
            BuildQuality::High => BvhBuildParams::slow_build(),
        };
        let mut build_time = Duration::ZERO;
        let bvh = build_cwbvh_from_tris(&triangles, params, &mut build_time);
        let triangles: Vec<Triangle> = bvh.primitive_indices.iter().map(|&i| triangles[i as usize]).collect();
        let ids = bvh.primitive_indices.iter().map(|&i| ids[i as usize]).collect();
        BvhAccel {
            bvh,
            scale,
            triangles,
            ids,
            filtered,
            cull: super::cull_bounds(scene),
        }
    }

    /// The ray in the BVH's scaled space (directions keep their length, so t scales too).
    /// Negative zeros in the direction become positive: obvhs orders children by the sign test
    /// `d < 0` but inverts −0 to −∞, which disagree and lose hits.
    fn scaled(&self, ray: &Ray) -> Ray {
        Ray {
            origin: ray.origin * self.scale,
            direction: ray.direction + Vec3::ZERO,
            t_min: ray.t_min * self.scale,
            t_max: ray.t_max * self.scale,
        }
    }

    fn to_bvh_ray(ray: &Ray) -> BvhRay {
        BvhRay::new(ray.origin.into(), ray.direction.into(), ray.t_min, ray.t_max)
    }
}

/// A ray prepared for the watertight ray/triangle test of Woop, Benthin and Wald (JCGT 2013):
/// the ray is sheared so it points along +z, and edge functions are evaluated in 2D. No ray
/// passes between two triangles sharing an edge, which Möller–Trumbore does not guarantee.
struct WatertightRay {
    origin: Vec3,
    /// Axis permutation: the ray's dominant axis last.
    axes: [usize; 3],
    shear: Vec3,
    t_min: f32,
}

impl WatertightRay {
    fn new(ray: &Ray) -> WatertightRay {
        let d = ray.direction;
        let kz = d.abs().max_position();
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky); // keep the winding
        }
        let shear = Vec3::new(d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]);
        WatertightRay {
            origin: ray.origin,
            axes: [kx, ky, kz],
            shear,
            t_min: ray.t_min,
        }
    }

    /// (t, u, v) of the hit with `t` in `[t_min, t_max)`, Embree's barycentric convention
    /// (`p = (1-u-v)·v0 + u·v1 + v·v2`).
    #[inline(always)]
    fn intersect(&self, tri: &Triangle, t_max: f32) -> Option<(f32, f32, f32)> {
        let [kx, ky, kz] = self.axes;
        let a = Vec3::from(tri.v0) - self.origin;
        let b = Vec3::from(tri.v1) - self.origin;
        let c = Vec3::from(tri.v2) - self.origin;
        let s = self.shear;
        let (ax, ay) = (a[kx] - s.x * a[kz], a[ky] - s.y * a[kz]);
        let (bx, by) = (b[kx] - s.x * b[kz], b[ky] - s.y * b[kz]);
        let (cx, cy) = (c[kx] - s.x * c[kz], c[ky] - s.y * c[kz]);
        let mut e0 = cx * by - cy * bx;
        let mut e1 = ax * cy - ay * cx;
        let mut e2 = bx * ay - by * ax;
        if e0 == 0.0 || e1 == 0.0 || e2 == 0.0 {
            // On an edge in single precision: decide it exactly enough in double.
            let f = |p: f32, q: f32, r: f32, w: f32| (p as f64 * q as f64 - r as f64 * w as f64) as f32;
            e0 = f(cx, by, cy, bx);
            e1 = f(ax, cy, ay, cx);
            e2 = f(bx, ay, by, ax);
        }
        if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
            return None;
        }
        let det = e0 + e1 + e2;
        if det == 0.0 {
            return None;
        }
        let t_scaled = s.z * (e0 * a[kz] + e1 * b[kz] + e2 * c[kz]);
        let inv = 1.0 / det;
        let t = t_scaled * inv;
        if !(t >= self.t_min && t < t_max) {
            return None;
        }
        Some((t, e1 * inv, e2 * inv))
    }
}

impl BvhAccel {
    /// The hit of the candidate triangle at bvh position `index`, its distance in world units.
    #[inline]
    fn hit(&self, index: u32, t_scaled: f32, (u, v): (f32, f32)) -> Hit {
        let (geometry, triangle) = self.ids[index as usize];
        Hit {
            t: t_scaled / self.scale,
            u,
            v,
            geometry,
            triangle,
        }
    }

    /// Closest hit of `ray` among the candidates (bvh position, scaled distance, barycentrics)
    /// that `passes` does not reject.
    #[inline(always)]
    fn closest(&self, ray: &Ray, passes: impl Fn(u32, f32, (f32, f32)) -> bool) -> Option<Hit> {
        if self.triangles.is_empty() {
            return None;
        }
        let ray = &self.scaled(ray);
        let wt = WatertightRay::new(ray);
        let tris = &self.triangles;
        let mut hit = RayHit::none();
        let mut uv = (0.0, 0.0);
        let found = self.bvh.ray_traverse(Self::to_bvh_ray(ray), &mut hit, |r, id| {
            match wt.intersect(&tris[id], r.tmax) {
                Some((t, u, v)) if !passes(id as u32, t, (u, v)) => {
                    uv = (u, v);
                    t
                }
                _ => f32::INFINITY,
            }
        });
        found.then(|| self.hit(hit.primitive_id, hit.t, uv))
    }

    /// Whether a candidate `passes` does not reject lies on `ray`'s segment.
    #[inline(always)]
    fn blocked(&self, ray: &Ray, passes: impl Fn(u32, f32, (f32, f32)) -> bool) -> bool {
        if self.triangles.is_empty() {
            return false;
        }
        let ray = &self.scaled(ray);
        let wt = WatertightRay::new(ray);
        let tris = &self.triangles;
        let t_end = ray.t_max.next_up();
        !self
            .bvh
            .ray_traverse_miss(Self::to_bvh_ray(ray), |_, id| match wt.intersect(&tris[id], t_end) {
                Some((t, u, v)) if !passes(id as u32, t, (u, v)) => t,
                _ => f32::INFINITY,
            })
    }

    /// Whether `filter` lets `ray` through the candidate at bvh position `index` (only asked
    /// of primitives whose material lets rays pass, as on Embree).
    #[inline]
    fn filter_passes(&self, filter: &dyn HitFilter, ray: &Ray, index: u32, t_scaled: f32, uv: (f32, f32)) -> bool {
        let hit = self.hit(index, t_scaled, uv);
        self.filtered[hit.geometry as usize] && filter.passes(ray, &hit)
    }
}

impl Accelerator for BvhAccel {
    fn cull_bounds(&self) -> Bounds3 {
        self.cull
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.closest(ray, |_, _, _| false)
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.blocked(ray, |_, _, _| false)
    }

    fn intersect_filtered(&self, ray: &Ray, filter: &dyn HitFilter) -> Option<Hit> {
        self.closest(ray, |i, t, uv| self.filter_passes(filter, ray, i, t, uv))
    }

    fn occluded_filtered(&self, ray: &Ray, filter: &dyn HitFilter) -> bool {
        self.blocked(ray, |i, t, uv| self.filter_passes(filter, ray, i, t, uv))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> Triangle {
        Triangle {
            v0: Vec3A::from_array(a),
            v1: Vec3A::from_array(b),
            v2: Vec3A::from_array(c),
        }
    }

    #[test]
    fn watertight_hit_gives_distance_and_barycentrics() {
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let ray = Ray::new(Vec3::new(0.2, 0.3, 2.0), Vec3::new(0.0, 0.0, -1.0));
        let (d, u, v) = WatertightRay::new(&ray).intersect(&t, f32::INFINITY).unwrap();
        assert!((d - 2.0).abs() < 1e-6 && (u - 0.2).abs() < 1e-6 && (v - 0.3).abs() < 1e-6);
        // Back side, oblique direction: same point.
        let o = Vec3::new(0.2, 0.3, 0.0) - Vec3::new(0.3, -0.2, 1.0) * 1.5;
        let ray = Ray::new(o, Vec3::new(0.3, -0.2, 1.0).normalize());
        let (d, u, v) = WatertightRay::new(&ray).intersect(&t, f32::INFINITY).unwrap();
        assert!((ray.at(d) - Vec3::new(0.2, 0.3, 0.0)).length() < 1e-5, "{d} {u} {v}");
        assert!(
            WatertightRay::new(&ray).intersect(&t, 0.5 * d).is_none(),
            "t_max respected"
        );
    }

    #[test]
    fn negative_zero_directions_still_hit() {
        use crate::scene::{Instance, Mesh, Primitive, Scene};
        // A wall at x = 0 and rays travelling along -x with a -0.0 component.
        let prim = Primitive {
            positions: vec![
                Vec3::new(0.0, -1.0, -1.0),
                Vec3::new(0.0, 1.0, -1.0),
                Vec3::new(0.0, 1.0, 1.0),
                Vec3::new(0.0, -1.0, 1.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        };
        let scene = Scene {
            meshes: vec![Mesh {
                name: String::new(),
                primitives: vec![prim],
            }],
            instances: vec![Instance::new("", 0, glam::Mat4::IDENTITY)],
            ..Scene::default()
        };
        let accel = BvhAccel::build(&scene, BuildQuality::Medium);
        for d in [
            Vec3::new(-1.0, -0.0, -0.0),
            Vec3::new(-1.0, 0.0, -0.0),
            Vec3::new(-1.0, -0.0, 0.0),
        ] {
            let ray = Ray::new(Vec3::new(2.0, 0.1, 0.2), d);
            assert_eq!(accel.intersect(&ray).map(|h| h.t), Some(2.0), "{d:?}");
            assert!(accel.occluded(&ray));
        }
    }

    #[test]
    fn rays_through_a_shared_edge_hit_exactly_one_side_or_both() {
        // Two triangles sharing the diagonal of a quad; rays aimed at points on the diagonal.
        let a = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]);
        let b = tri([0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]);
        for i in 1..1000 {
            let s = i as f32 / 1000.0;
            let target = Vec3::new(s, s, 0.0);
            let origin = Vec3::new(0.37, -0.21, 3.0);
            let ray = Ray::new(origin, (target - origin).normalize());
            let wt = WatertightRay::new(&ray);
            let hits = [&a, &b]
                .iter()
                .filter(|t| wt.intersect(t, f32::INFINITY).is_some())
                .count();
            assert!(hits >= 1, "ray {i} leaked through the shared edge");
        }
    }
}
