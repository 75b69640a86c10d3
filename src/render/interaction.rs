//! The surface point a hit stands for: world-space position, normals, texture coordinates and
//! material, reconstructed from the hit's ids and barycentrics (backend-independent).

use crate::accel::{GeometryTable, Hit};
use crate::math::Ray;
use crate::scene::{Primitive, Scene};
use glam::{Vec2, Vec3};

/// Shading data at a ray-surface intersection.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceInteraction {
    /// World-space hit point (barycentric interpolation of the transformed corners).
    pub p: Vec3,
    /// Unit geometric normal, flipped to face the incoming ray.
    pub ng: Vec3,
    /// Unit shading normal (interpolated vertex normal, or `ng`), on `ng`'s side.
    pub ns: Vec3,
    /// Texture coordinates (zero when the mesh has none).
    pub uv: Vec2,
    /// True when the ray hit the side the triangle's winding faces.
    pub front_face: bool,
    /// Index into [`Scene::materials`].
    pub material: u32,
    /// Index into [`Scene::instances`].
    pub instance: u32,
}

/// Reconstructs the surface point of `hit` on `ray`.
pub fn surface_interaction(
    scene: &Scene,
    table: &GeometryTable,
    ray: &Ray,
    hit: &Hit,
) -> SurfaceInteraction {
    let geo = table.get(hit.geometry);
    let inst = &scene.instances[geo.instance as usize];
    let prim: &Primitive = &scene.meshes[inst.mesh as usize].primitives[geo.primitive as usize];
    let [a, b, c] = prim.triangles[hit.triangle as usize];
    let (w0, w1, w2) = (1.0 - hit.u - hit.v, hit.u, hit.v);
    let m = &inst.object_to_world;
    let [p0, p1, p2] = prim.corners(hit.triangle).map(|p| m.transform_point3(p));
    let p = w0 * p0 + w1 * p1 + w2 * p2;
    let n_raw = (p1 - p0).cross(p2 - p0);
    let mut ng = n_raw.normalize_or_zero();
    let front_face = ng.dot(ray.direction) < 0.0;
    if !front_face {
        ng = -ng;
    }
    let ns = if prim.normals.is_empty() {
        ng
    } else {
        let n = |i: u32| prim.normals[i as usize];
        let local = w0 * n(a) + w1 * n(b) + w2 * n(c);
        let world = (inst.normal_matrix() * local).normalize_or_zero();
        match world {
            w if w == Vec3::ZERO => ng,
            w if w.dot(ng) < 0.0 => -w,
            w => w,
        }
    };
    let uv = if prim.uvs.is_empty() {
        Vec2::ZERO
    } else {
        let t = |i: u32| prim.uvs[i as usize];
        w0 * t(a) + w1 * t(b) + w2 * t(c)
    };
    SurfaceInteraction {
        p,
        ng,
        ns,
        uv,
        front_face,
        material: prim.material,
        instance: geo.instance,
    }
}
