//! The surface point a hit stands for: world-space position (with its floating-point error
//! bound), normals, texture coordinates and material, reconstructed from the hit's ids and
//! barycentrics (backend-independent).

use super::shading_material::ShadingMaterial;
use super::spawn::{gamma, spawn_ray, spawn_ray_to};
use crate::accel::{GeometryTable, Hit};
use crate::math::Ray;
use crate::scene::{Primitive, Scene};
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// Shading data at a ray-surface intersection.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceInteraction {
    /// World-space hit point (barycentric interpolation of the transformed corners).
    pub p: Vec3,
    /// Conservative bound on the absolute error of each coordinate of `p`.
    pub p_error: Vec3,
    /// Unit geometric normal, flipped to face the incoming ray.
    pub ng: Vec3,
    /// Unit shading normal (interpolated vertex normal, or `ng`), on `ng`'s side.
    pub ns: Vec3,
    /// Texture coordinates (zero when the mesh has none).
    pub uv: Vec2,
    /// World-space area of the triangle (for texture level of detail).
    pub world_area: f32,
    /// Texture-space area of the triangle (zero without texture coordinates).
    pub uv_area: f32,
    /// True when the mesh has attributes beyond normals and one UV set (vertex colours, a
    /// second UV set, tangents), which a second lookup interpolates.
    pub has_extras: bool,
    /// True when the ray hit the side the triangle's winding faces (entering a closed solid).
    pub front_face: bool,
    /// Index into [`Scene::materials`].
    pub material: u32,
    /// Index into [`Scene::instances`].
    pub instance: u32,
}

/// Transforms a point by `m` and bounds the rounding error of doing so in f32 (pbrt's rule);
/// `abs_m` is `m` with every entry made non-negative.
#[inline]
fn transform_with_error(m: &Mat4, abs_m: &Mat4, p: Vec3) -> (Vec3, Vec3) {
    (m.transform_point3(p), gamma(3) * abs_m.transform_point3(p.abs()))
}

impl SurfaceInteraction {
    /// The shadow ray from this point towards a light at `position` (stopping short of it), or
    /// along `to_light` for a directional light.
    pub(crate) fn shadow_ray(&self, to_light: Vec3, position: Option<Vec3>) -> Ray {
        match position {
            Some(p) => spawn_ray_to(self.p, self.p_error, self.ng, p).0,
            None => spawn_ray(self.p, self.p_error, self.ng, to_light),
        }
    }
}

/// What reconstructing surface points needs besides the scene, computed once per scene: the
/// hit-id table and, per geometry id, one record with its primitive and its instance's
/// placement (the normal matrix and the entrywise-absolute transform used for error bounds,
/// so no hit inverts or rebuilds a matrix), so that a hit reaches its mesh data in one lookup.
#[derive(Clone, Debug)]
pub struct ShadingGeometry<'s> {
    table: GeometryTable,
    records: Vec<GeometryRecord<'s>>,
    placements: Vec<Placement>,
}

/// A geometry id's primitive and instance.
#[derive(Clone, Copy, Debug)]
struct GeometryRecord<'s> {
    primitive: &'s Primitive,
    instance: u32,
    /// Placed by the identity (most OBJ scenes): corners need no transform.
    identity: bool,
}

/// An instance's transforms, as shading uses them.
#[derive(Clone, Copy, Debug)]
struct Placement {
    object_to_world: Mat4,
    abs_transform: Mat4,
    normal_matrix: Mat3,
}

impl<'s> ShadingGeometry<'s> {
    /// Prepares `scene`.
    pub fn new(scene: &'s Scene) -> ShadingGeometry<'s> {
        let table = GeometryTable::new(scene);
        let records = (0..table.len() as u32)
            .map(|id| {
                let geo = table.get(id);
                let inst = &scene.instances[geo.instance as usize];
                GeometryRecord {
                    primitive: &scene.meshes[inst.mesh as usize].primitives[geo.primitive as usize],
                    instance: geo.instance,
                    identity: inst.object_to_world == Mat4::IDENTITY,
                }
            })
            .collect();
        let placements = scene
            .instances
            .iter()
            .map(|i| {
                let m = &i.object_to_world;
                Placement {
                    object_to_world: *m,
                    abs_transform: Mat4::from_cols(m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs(), m.w_axis.abs()),
                    normal_matrix: i.normal_matrix(),
                }
            })
            .collect();
        ShadingGeometry {
            table,
            records,
            placements,
        }
    }

    /// The hit-id table.
    pub fn table(&self) -> &GeometryTable {
        &self.table
    }

    /// The material index of the surface `hit` is on.
    #[inline]
    pub fn material_of(&self, hit: &Hit) -> u32 {
        self.record(hit).primitive.material
    }

    #[inline]
    fn record(&self, hit: &Hit) -> &GeometryRecord<'s> {
        &self.records[hit.geometry as usize]
    }

    #[inline]
    fn placement(&self, record: &GeometryRecord<'_>) -> &Placement {
        &self.placements[record.instance as usize]
    }
}

/// The texture coordinates at barycentric weights `w` of the triangle with corners `corners`,
/// and the triangle's area in texture space; zero for a mesh without this coordinate set.
#[inline]
fn interpolate_uvs(uvs: &[Vec2], corners: [u32; 3], [w0, w1, w2]: [f32; 3]) -> (Vec2, f32) {
    if uvs.is_empty() {
        return (Vec2::ZERO, 0.0);
    }
    let [t0, t1, t2] = corners.map(|i| uvs[i as usize]);
    (w0 * t0 + w1 * t1 + w2 * t2, 0.5 * (t1 - t0).perp_dot(t2 - t0).abs())
}

/// Whether `ray` meets the side of a triangle whose (unnormalised, world-space) normal is
/// `n_raw`: the front, where the corners turn counter-clockwise.
#[inline]
fn is_front_face(n_raw: Vec3, ray: &Ray) -> bool {
    n_raw.normalize_or_zero().dot(ray.direction) < 0.0
}

/// Whether `ray` meets the front face of the triangle of `hit`, exactly as
/// [`surface_interaction`] decides it, without reconstructing the rest of the point.
pub(crate) fn hits_front_face(geometry: &ShadingGeometry, ray: &Ray, hit: &Hit) -> bool {
    let record = geometry.record(hit);
    let prim = record.primitive;
    let [p0, p1, p2] = if record.identity {
        prim.corners(hit.triangle)
    } else {
        let m = &geometry.placement(record).object_to_world;
        prim.corners(hit.triangle).map(|p| m.transform_point3(p))
    };
    is_front_face((p1 - p0).cross(p2 - p0), ray)
}

/// Reconstructs the surface point of `hit` on `ray` (`geometry` prepared from `scene`).
pub fn surface_interaction(geometry: &ShadingGeometry, ray: &Ray, hit: &Hit) -> SurfaceInteraction {
    let record = geometry.record(hit);
    let prim = record.primitive;
    let [a, b, c] = prim.triangles[hit.triangle as usize];
    let (w0, w1, w2) = (1.0 - hit.u - hit.v, hit.u, hit.v);
    let [(p0, e0), (p1, e1), (p2, e2)] = if record.identity {
        prim.corners(hit.triangle).map(|p| (p, Vec3::ZERO))
    } else {
        let placement = geometry.placement(record);
        let (m, abs_m) = (&placement.object_to_world, &placement.abs_transform);
        prim.corners(hit.triangle).map(|p| transform_with_error(m, abs_m, p))
    };
    let p = w0 * p0 + w1 * p1 + w2 * p2;
    // Interpolation error (pbrt: γ(7) of the summed magnitudes) plus the corners' own errors.
    let p_error = gamma(7) * ((w0 * p0).abs() + (w1 * p1).abs() + (w2 * p2).abs())
        + w0.abs() * e0
        + w1.abs() * e1
        + w2.abs() * e2;
    // The backend computed the hit with rounding of its own, proportional to the magnitude of
    // the triangle's coordinates; floor every component's bound by it, so a point whose
    // coordinates happen to be exact (a floor at y = 0, a vertex at the origin) still leaves
    // its surface.
    let magnitude = p0.abs().max(p1.abs()).max(p2.abs()).max_element();
    let p_error = p_error.max(Vec3::splat(gamma(7) * magnitude));
    let n_raw = (p1 - p0).cross(p2 - p0);
    let world_area = 0.5 * n_raw.length();
    let mut ng = n_raw.normalize_or_zero();
    let front_face = is_front_face(n_raw, ray);
    if !front_face {
        ng = -ng;
    }
    let ns = if prim.normals.is_empty() {
        ng
    } else {
        let n = |i: u32| prim.normals[i as usize];
        let local = w0 * n(a) + w1 * n(b) + w2 * n(c);
        let world = if record.identity {
            local
        } else {
            geometry.placement(record).normal_matrix * local
        }
        .normalize_or_zero();
        match world {
            w if w == Vec3::ZERO => ng,
            w if w.dot(ng) < 0.0 => -w,
            w => w,
        }
    };
    let (uv, uv_area) = interpolate_uvs(&prim.uvs, [a, b, c], [w0, w1, w2]);
    SurfaceInteraction {
        p,
        p_error,
        ng,
        ns,
        uv,
        world_area,
        uv_area,
        has_extras: !(prim.uvs1.is_empty() && prim.colors.is_empty() && prim.tangents.is_empty()),
        front_face,
        material: prim.material,
        instance: record.instance,
    }
}

/// The attributes of a hit that few meshes have, interpolated only for those that do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SurfaceExtras {
    /// Second-set texture coordinates (`TEXCOORD_1`; zero when the mesh has none).
    pub uv1: Vec2,
    /// Texture-space area of the triangle in the second set.
    pub uv1_area: f32,
    /// Interpolated vertex colour (white when the mesh has none).
    pub color: Vec4,
    /// World-space tangent (xyz, not normalised) and handedness (w); zero when the mesh has
    /// no tangents.
    pub tangent: Vec4,
}

impl SurfaceExtras {
    /// What a mesh without extra attributes has.
    pub const NONE: SurfaceExtras = SurfaceExtras {
        uv1: Vec2::ZERO,
        uv1_area: 0.0,
        color: Vec4::ONE,
        tangent: Vec4::ZERO,
    };
}

/// Interpolates the extra attributes of `hit` (vertex colour, second UV set, tangent).
pub(crate) fn surface_extras(geometry: &ShadingGeometry, hit: &Hit) -> SurfaceExtras {
    let record = geometry.record(hit);
    let prim = record.primitive;
    let [a, b, c] = prim.triangles[hit.triangle as usize];
    let (w0, w1, w2) = (1.0 - hit.u - hit.v, hit.u, hit.v);
    let (uv1, uv1_area) = interpolate_uvs(&prim.uvs1, [a, b, c], [w0, w1, w2]);
    let color = if prim.colors.is_empty() {
        Vec4::ONE
    } else {
        let k = |i: u32| prim.colors[i as usize];
        w0 * k(a) + w1 * k(b) + w2 * k(c)
    };
    let tangent = if prim.tangents.is_empty() {
        Vec4::ZERO
    } else {
        let t = |i: u32| prim.tangents[i as usize];
        let local = (w0 * t(a) + w1 * t(b) + w2 * t(c)).truncate();
        let world = if record.identity {
            local
        } else {
            geometry.placement(record).object_to_world.transform_vector3(local)
        };
        world.extend(prim.tangents[a as usize].w)
    };
    SurfaceExtras {
        uv1,
        uv1_area,
        color,
        tangent,
    }
}

/// The world-space derivatives ∂p/∂u and ∂p/∂v of the triangle of `hit` in its first UV set
/// (pbrt's triangle rule), or `None` when the mesh has no texture coordinates or the mapping
/// is degenerate.
pub(crate) fn uv_derivatives(geometry: &ShadingGeometry, hit: &Hit) -> Option<(Vec3, Vec3)> {
    let record = geometry.record(hit);
    let prim = record.primitive;
    if prim.uvs.is_empty() {
        return None;
    }
    let [a, b, c] = prim.triangles[hit.triangle as usize];
    let m = &geometry.placement(record).object_to_world;
    let [p0, p1, p2] = prim.corners(hit.triangle).map(|p| m.transform_point3(p));
    let [t0, t1, t2] = [a, b, c].map(|i| prim.uvs[i as usize]);
    let (duv02, duv12) = (t0 - t2, t1 - t2);
    let (dp02, dp12) = (p0 - p2, p1 - p2);
    let determinant = duv02.perp_dot(duv12);
    if determinant.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / determinant;
    let dpdu = (duv12.y * dp02 - duv02.y * dp12) * inv;
    let dpdv = (duv02.x * dp12 - duv12.x * dp02) * inv;
    Some((dpdu, dpdv))
}

/// A hit reconstructed for shading.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HitPoint {
    /// The surface point.
    pub si: SurfaceInteraction,
    /// Distance along the ray that found it.
    pub t: f32,
    /// Shading normal facing the viewer (after the normal map; the geometric normal where the
    /// shading one does not face the viewer).
    pub n: Vec3,
    /// Unit direction towards the viewer.
    pub v: Vec3,
    /// The material at the point.
    pub mat: ShadingMaterial,
    /// Which points of its pixel's sample sequences it draws (those of the path that reached it).
    pub samples: super::path_samples::PathSamples,
    /// Samples it takes of each light with a size, of the emitters, the sky and the
    /// environment (see `WhittedIntegrator::light_samples_at`).
    pub light_samples: u32,
}
