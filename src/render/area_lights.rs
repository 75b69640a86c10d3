//! Emissive surfaces as area lights. Every triangle whose material emits (glTF emissiveFactor ×
//! emissiveTexture × KHR_materials_emissive_strength, OBJ `Ke` × `map_Ke`) sends its radiance
//! from its front side (the side its corners turn counter-clockwise on), or from both sides
//! when its material is double-sided. All of them form one light distribution: a shading
//! point draws its light samples from it (`HitPoint::light_samples`), a triangle chosen by its power
//! (luminance × area × sides) and a point on it, stratified by an Owen-scrambled Sobol sequence
//! seeded by the shading point: uniform in the solid angle the triangle subtends within a few
//! of its radii, where area samples' weights would spread widely (`spherical_triangle`), else
//! uniform on its area. Each sample that no surface hides adds f·Le·cos θ / pdf_ω (pdf_ω its
//! density in solid angle: d² / (cos θ′·pdf_area) for an area sample), with the BRDF
//! f = (OpenGL's diffuse and highlight terms) / π, the units in which a Lambert surface under a uniform sky of radiance L sends back albedo × L
//! (see `sky`), and in which emissive radiance 1 is displayed as white; `emitted` adds it.

use super::spherical_triangle::SphericalTriangle;
use crate::accel::GeometryTable;
use crate::color::luminance;
use crate::scene::{Light, Material, Primitive, Scene, TextureRef};
use crate::texture::Filter;
use glam::{Vec2, Vec3};

/// Solid angles (steradians) within which a triangle's samples are drawn in its solid angle:
/// below, the spherical triangle's angle sum loses too much to rounding and the triangle is
/// small enough that its area's samples differ little; above, it nearly surrounds the point.
const SPHERICAL_SAMPLING: std::ops::RangeInclusive<f32> = 3e-4..=6.22;

/// A triangle farther than this many times its bounding radius is sampled on its area, without
/// working out its spherical triangle: from there on its area's samples differ little in
/// weight, and the spherical sampling's trigonometry costs more than the variance it saves.
const FAR_RADII: f32 = 3.0;

/// Share of a textured triangle's power taken from its emission factor alone, whatever its
/// texture looks like where the estimate probed it: every triangle that may emit keeps a
/// chance of being sampled, so the estimate stays unbiased.
const POWER_FLOOR: f32 = 0.1;

/// One emitting triangle, in world space.
#[derive(Clone, Copy, Debug)]
pub(super) struct Emitter {
    corner: Vec3,
    edge1: Vec3,
    edge2: Vec3,
    /// Unit normal of its front side.
    normal: Vec3,
    area: f32,
    /// Its centroid and the distance from there to its farthest corner.
    centroid: Vec3,
    radius: f32,
    two_sided: bool,
    /// The material's emission; the radiance itself when `varies` is false.
    pub(super) radiance: Vec3,
    /// True when the radiance varies over the surface (an emissive texture, a clearcoat over
    /// it) and is evaluated at each sample.
    pub(super) varies: bool,
    /// Where it is in the hit-id scheme, to evaluate the material at a sample.
    pub(super) geometry: u32,
    pub(super) triangle: u32,
}

/// The scene's emissive triangles, sampled by power.
#[derive(Clone, Debug)]
pub(super) struct AreaLights {
    emitters: Vec<Emitter>,
    /// Cumulative sampling probabilities (the last is 1).
    cdf: Vec<f32>,
    /// Each emitter's probability of being chosen.
    probability: Vec<f32>,
    /// A white light of unit intensity: OpenGL's terms per unit of incident light.
    pub(super) unit: Light,
    /// True when some emitter's radiance is uniform (a lamp, not a decal of an emissive
    /// texture): the scene is then lit and gets no headlight.
    lamps: bool,
}

/// One point drawn on the emitters, seen from a shading point.
#[derive(Clone, Copy, Debug)]
pub(super) struct EmitterSample {
    /// The point on the emitter.
    pub(super) point: Vec3,
    /// Unit direction from the shading point to it.
    pub(super) to_light: Vec3,
    /// 1 / pdf_ω (cos θ′ / (d²·pdf_area) for a point drawn on the area): turns radiance into
    /// its share of the estimate.
    pub(super) weight: f32,
    /// Which emitter, and the barycentric coordinates of the point on it.
    pub(super) emitter: u32,
    pub(super) u: f32,
    pub(super) v: f32,
}

impl AreaLights {
    /// The emissive triangles of `scene`, or `None` when nothing emits.
    pub(super) fn of(scene: &Scene, table: &GeometryTable) -> Option<AreaLights> {
        let mut emitters = Vec::new();
        let mut power = Vec::new();
        for id in 0..table.len() as u32 {
            let geo = table.get(id);
            let inst = &scene.instances[geo.instance as usize];
            let prim = &scene.meshes[inst.mesh as usize].primitives[geo.primitive as usize];
            let m = &scene.materials[prim.material as usize];
            if m.emission.max_element() <= 0.0 || !m.emission.is_finite() {
                continue;
            }
            let texture = emissive_texture(m);
            let varies = texture.is_some() || m.pbr.as_ref().is_some_and(|p| p.clearcoat > 0.0);
            for t in 0..prim.triangles.len() as u32 {
                let [p0, p1, p2] = prim.corners(t).map(|p| inst.object_to_world.transform_point3(p));
                let n_raw = (p1 - p0).cross(p2 - p0);
                let area = 0.5 * n_raw.length();
                if !(area > 0.0 && area.is_finite()) {
                    continue;
                }
                let sides = if m.double_sided { 2.0 } else { 1.0 };
                let centroid = (p0 + p1 + p2) / 3.0;
                let radius = [p0, p1, p2]
                    .map(|q| q.distance(centroid))
                    .into_iter()
                    .fold(0.0, f32::max);
                let texture_share = texture.map_or(1.0, |r| {
                    POWER_FLOOR + (1.0 - POWER_FLOOR) * texture_estimate(scene, prim, r, t)
                });
                power.push(luminance(m.emission).max(1e-6) * area * sides * texture_share);
                emitters.push(Emitter {
                    corner: p0,
                    edge1: p1 - p0,
                    edge2: p2 - p0,
                    normal: n_raw / (2.0 * area),
                    area,
                    centroid,
                    radius,
                    two_sided: m.double_sided,
                    radiance: m.emission,
                    varies,
                    geometry: id,
                    triangle: t,
                });
            }
        }
        let total: f64 = power.iter().map(|&p| f64::from(p)).sum();
        if emitters.is_empty() || !(total > 0.0 && total.is_finite()) {
            return None;
        }
        let probability: Vec<f32> = power.iter().map(|&p| (f64::from(p) / total) as f32).collect();
        let mut running = 0.0f64;
        let mut cdf: Vec<f32> = power
            .iter()
            .map(|&p| {
                running += f64::from(p);
                (running / total) as f32
            })
            .collect();
        *cdf.last_mut().expect("emitters") = 1.0;
        let lamps = emitters.iter().any(|e| !e.varies);
        Some(AreaLights {
            emitters,
            cdf,
            probability,
            unit: Light::point(Vec3::ZERO, Vec3::ONE),
            lamps,
        })
    }

    /// Number of emitting triangles.
    pub(crate) fn len(&self) -> usize {
        self.emitters.len()
    }

    /// The emitter a sample was drawn on.
    pub(super) fn emitter(&self, s: &EmitterSample) -> &Emitter {
        &self.emitters[s.emitter as usize]
    }

    /// True when some emitter is a lamp of uniform radiance (see the field).
    pub(super) fn lights_the_scene(&self) -> bool {
        self.lamps
    }

    /// The point drawn by `(u0, u1, u2)` (an emitter by power, then a point in its solid angle
    /// or on its area), seen from `p`; `None` when it shows `p` its back or lies in `p`'s plane.
    pub(super) fn sample(&self, p: Vec3, [u0, u1, u2]: [f32; 3]) -> Option<EmitterSample> {
        let index = self.cdf.partition_point(|&c| c <= u0).min(self.emitters.len() - 1);
        let e = &self.emitters[index];
        let sample = match e.spherical_triangle(p) {
            Some(spherical) => e.in_solid_angle(p, &spherical, [u1, u2]),
            None => e.on_area(p, [u1, u2]),
        }?;
        Some(EmitterSample {
            point: sample.point,
            to_light: sample.to_light,
            weight: sample.inverse_pdf / self.probability[index],
            emitter: index as u32,
            u: sample.u,
            v: sample.v,
        })
    }
}

/// A point drawn on a given emitter.
struct EmitterPoint {
    point: Vec3,
    /// Unit direction from the shading point to it.
    to_light: Vec3,
    /// Its barycentric coordinates along the emitter's edges.
    u: f32,
    v: f32,
    /// 1 / its density in solid angle, given the emitter.
    inverse_pdf: f32,
}

impl Emitter {
    /// Its corners.
    fn corners(&self) -> [Vec3; 3] {
        [self.corner, self.corner + self.edge1, self.corner + self.edge2]
    }

    /// Whether `p` sees its front, or it is double-sided, along `to_light`: the cosine at the
    /// emitter (positive when it emits towards `p`).
    fn cos_towards(&self, to_light: Vec3) -> f32 {
        let facing = -self.normal.dot(to_light);
        if self.two_sided {
            facing.abs()
        } else {
            facing
        }
    }

    /// Its spherical triangle from `p` when it is to be sampled in solid angle (near enough
    /// to look large, not so near that it surrounds `p`).
    fn spherical_triangle(&self, p: Vec3) -> Option<SphericalTriangle> {
        if p.distance_squared(self.centroid) > (FAR_RADII * self.radius).powi(2) {
            return None;
        }
        SphericalTriangle::new(p, self.corners()).filter(|s| SPHERICAL_SAMPLING.contains(&s.solid_angle))
    }

    /// The point `(u1, u2)` names uniformly in `spherical` (this emitter seen from `p`).
    fn in_solid_angle(&self, p: Vec3, spherical: &SphericalTriangle, u: [f32; 2]) -> Option<EmitterPoint> {
        let to_light = spherical.sample(u);
        if self.cos_towards(to_light) <= 0.0 {
            return None;
        }
        let distance = (self.corner - p).dot(self.normal) / to_light.dot(self.normal);
        if !(distance > 0.0 && distance.is_finite()) {
            return None;
        }
        let point = p + distance * to_light;
        let (u, v) = self.barycentric(point);
        Some(EmitterPoint {
            point,
            to_light,
            u,
            v,
            inverse_pdf: spherical.solid_angle,
        })
    }

    /// The point `(u1, u2)` names uniformly on the area, seen from `p` (its density in solid
    /// angle is d² / (cos θ′ · area)).
    fn on_area(&self, p: Vec3, [u1, u2]: [f32; 2]) -> Option<EmitterPoint> {
        let root = u1.sqrt();
        let (u, v) = (root * (1.0 - u2), root * u2);
        let point = self.corner + u * self.edge1 + v * self.edge2;
        let to = point - p;
        let d2 = to.length_squared();
        if !(d2 > 0.0 && d2.is_finite()) {
            return None;
        }
        let to_light = to / d2.sqrt();
        let cos_emitter = self.cos_towards(to_light);
        if cos_emitter <= 0.0 {
            return None;
        }
        Some(EmitterPoint {
            point,
            to_light,
            u,
            v,
            inverse_pdf: cos_emitter * self.area / d2,
        })
    }

    /// The barycentric coordinates (along `edge1`, `edge2`) of `point` in its plane, clamped
    /// into the triangle against rounding.
    fn barycentric(&self, point: Vec3) -> (f32, f32) {
        let w = point - self.corner;
        let (d00, d01, d11) = (
            self.edge1.dot(self.edge1),
            self.edge1.dot(self.edge2),
            self.edge2.dot(self.edge2),
        );
        let (d20, d21) = (w.dot(self.edge1), w.dot(self.edge2));
        let denominator = d00 * d11 - d01 * d01;
        let u = ((d11 * d20 - d01 * d21) / denominator).clamp(0.0, 1.0);
        let v = ((d00 * d21 - d01 * d20) / denominator).clamp(0.0, 1.0 - u);
        (u, v)
    }
}

/// The texture that multiplies a material's emission, if any.
fn emissive_texture(m: &Material) -> Option<&TextureRef> {
    match (&m.pbr, &m.phong_maps) {
        (Some(pbr), _) => pbr.emissive_texture.as_ref(),
        (None, Some(maps)) => maps.emission.as_ref(),
        (None, None) => None,
    }
}

/// The luminance of `r`'s texture averaged over four points of triangle `t` (its centroid and
/// the midpoints between it and each corner), clamped to [0, 1]; 1 when the primitive lacks the
/// texture's coordinate set.
fn texture_estimate(scene: &Scene, prim: &Primitive, r: &TextureRef, t: u32) -> f32 {
    let uvs = if r.tex_coord == 1 { &prim.uvs1 } else { &prim.uvs };
    let Some(tex) = scene.textures.get(r.texture as usize) else {
        return 1.0;
    };
    if uvs.is_empty() {
        return 1.0;
    }
    let corners: [Vec2; 3] = prim.triangles[t as usize].map(|i| uvs[i as usize]);
    let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
    let probes = [centroid, corners[0], corners[1], corners[2]].map(|c| 0.5 * (c + centroid));
    let sum: f32 = probes
        .iter()
        .map(|&uv| luminance(tex.sample(r.transform.apply(uv), 0.0, Filter::Bilinear).truncate()))
        .sum();
    (sum / 4.0).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Instance, Mesh};
    use glam::Mat4;

    /// A scene of one square emitter of side 2 at height 1 facing down, radiance `emission`.
    fn square(emission: Vec3, double_sided: bool) -> Scene {
        let mut scene = Scene::default();
        scene.materials.push(Material {
            emission,
            double_sided,
            ..Material::default()
        });
        let prim = Primitive {
            positions: vec![
                Vec3::new(-1.0, 1.0, -1.0),
                Vec3::new(1.0, 1.0, -1.0),
                Vec3::new(1.0, 1.0, 1.0),
                Vec3::new(-1.0, 1.0, 1.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            material: 0,
            ..Primitive::default()
        };
        scene.meshes.push(Mesh {
            name: "square".into(),
            primitives: vec![prim],
        });
        scene.instances.push(Instance::new("square", 0, Mat4::IDENTITY));
        scene
    }

    #[test]
    fn samples_estimate_the_solid_angle_and_respect_sides() {
        let scene = square(Vec3::ONE, false);
        let lights = AreaLights::of(&scene, &GeometryTable::new(&scene)).unwrap();
        assert_eq!(lights.len(), 2);
        assert!(lights.lights_the_scene());
        // E[weight] = ∫ cos θ′ / d² dA, the solid angle of the square seen from below its
        // centre: 4·atan(a² / (h·√(2a² + h²))) for half-side a at height h, here 2π/3.
        let n = 1 << 14;
        let mut sum = 0.0f64;
        for j in 0..n {
            let u = [0, 1, 2].map(|d| sobol_burley::sample(j, d, 7));
            sum += f64::from(lights.sample(Vec3::ZERO, u).map_or(0.0, |s| s.weight));
        }
        let solid_angle = 4.0 * (1.0f64 / 3f64.sqrt()).atan();
        assert!(
            (sum / f64::from(n) - solid_angle).abs() < 1e-3 * solid_angle,
            "{}",
            sum / f64::from(n)
        );
        // From above, a one-sided emitter shows its back; a double-sided one emits there too.
        let above = Vec3::new(0.0, 2.0, 0.0);
        assert!(lights.sample(above, [0.3, 0.4, 0.5]).is_none());
        let both = square(Vec3::ONE, true);
        let lights = AreaLights::of(&both, &GeometryTable::new(&both)).unwrap();
        assert!(lights.sample(above, [0.3, 0.4, 0.5]).is_some());
        // Nothing emits: no area lights.
        let dark = square(Vec3::ZERO, true);
        assert!(AreaLights::of(&dark, &GeometryTable::new(&dark)).is_none());
    }

    #[test]
    fn near_emitters_are_sampled_in_solid_angle_with_less_variance_and_the_same_mean() {
        // The square 0.8 above a point facing it: Lambert's polygon formula gives the
        // projected solid angle ½ Σ Θ_i (n_i · N) over its edges (Θ_i the angle an edge
        // subtends, n_i the unit normal of the plane through the point and the edge).
        let scene = square(Vec3::ONE, false);
        let lights = AreaLights::of(&scene, &GeometryTable::new(&scene)).unwrap();
        let p = Vec3::new(0.0, 0.2, 0.0);
        let quad = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, z)| Vec3::new(x, 1.0, z) - p);
        let exact: f64 = (0..4)
            .map(|i| {
                let (a, b) = (quad[i].as_dvec3(), quad[(i + 1) % 4].as_dvec3());
                0.5 * a.angle_between(b) * a.cross(b).normalize().y
            })
            .sum::<f64>()
            .abs();
        assert!(
            lights.emitters.iter().all(|e| e.spherical_triangle(p).is_some()),
            "near: solid angle"
        );
        let n = 1 << 12;
        let moments = |area: bool| {
            let (mut sum, mut sum_sq) = (0.0f64, 0.0f64);
            for j in 0..n {
                let u = [0, 1, 2].map(|d| sobol_burley::sample(j, d, 11));
                let estimate = if area {
                    let index = usize::from(u[0] >= 0.5);
                    let e = &lights.emitters[index];
                    e.on_area(p, [u[1], u[2]])
                        .map_or(0.0, |s| s.inverse_pdf / 0.5 * s.to_light.y)
                } else {
                    lights.sample(p, u).map_or(0.0, |s| s.weight * s.to_light.y)
                };
                sum += f64::from(estimate);
                sum_sq += f64::from(estimate).powi(2);
            }
            let mean = sum / f64::from(n);
            (mean, sum_sq / f64::from(n) - mean * mean)
        };
        let (solid, solid_var) = moments(false);
        let (area, area_var) = moments(true);
        for (name, mean) in [("solid angle", solid), ("area", area)] {
            assert!((mean / exact - 1.0).abs() < 5e-3, "{name}: {mean} against {exact}");
        }
        println!("0.8 under a 2x2 lamp: variance {solid_var:.4} in solid angle, {area_var:.4} on the area");
        assert!(
            solid_var < 0.5 * area_var,
            "variance {solid_var} against the area's {area_var}"
        );
        // Far away, the same emitter is sampled on its area.
        assert!(lights.emitters[0]
            .spherical_triangle(Vec3::new(0.0, -500.0, 0.0))
            .is_none());
    }

    #[test]
    fn brighter_triangles_are_chosen_more_often() {
        let mut scene = square(Vec3::ONE, false);
        // A second square, four times as bright, beside the first.
        scene.materials.push(Material {
            emission: Vec3::splat(4.0),
            double_sided: false,
            ..Material::default()
        });
        let mut prim = scene.meshes[0].primitives[0].clone();
        prim.material = 1;
        scene.meshes[0].primitives.push(prim);
        let lights = AreaLights::of(&scene, &GeometryTable::new(&scene)).unwrap();
        let n = 4096;
        let bright = (0..n)
            .filter(|&j| {
                let s = lights
                    .sample(Vec3::ZERO, [(j as f32 + 0.5) / n as f32, 0.5, 0.5])
                    .unwrap();
                lights.emitters[s.emitter as usize].radiance.x > 1.0
            })
            .count();
        assert!((bright as f32 / n as f32 - 0.8).abs() < 1e-3, "{bright}");
    }
}
