//! The ray tree of one camera sample (`rayme trace-pixel`): every ray the integrator traces for
//! it, what each hit, how each light fared (culled and why, occluded, dimmed, used), the
//! Fresnel weights and what every ray adds to the sample. The tree is built by the
//! integrator's own steps (hit reconstruction, light requests, shadow tests, surface and
//! secondary rays), in the same order, so its radiance is the renderer's, bit for bit.

use super::interaction::HitPoint;
use super::lighting::LocalLight;
use super::path_samples::PathSamples;
use super::paths::PathState;
use super::stats::{RayKind, RenderStats};
use super::whitted::WhittedIntegrator;
use crate::accel::Accelerator;
use crate::math::Ray;
use crate::scene::LightKind;
use glam::Vec3;
use serde::Serialize;

/// What a ray in the tree is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TreeRayKind {
    /// From the camera.
    Primary,
    /// Mirror or Fresnel reflection.
    Reflected,
    /// Refraction through a transparent surface.
    Refracted,
}

/// Where a ray hit.
#[derive(Clone, Debug, Serialize)]
pub struct TreeHit {
    /// Ray parameter (distance: directions are unit).
    pub t: f32,
    /// World-space point.
    pub point: [f32; 3],
    /// Shading normal, facing the ray's origin.
    pub normal: [f32; 3],
    /// Whether the ray hit the side the triangle's winding faces.
    pub front_face: bool,
    /// Instance index and name.
    pub instance: u32,
    /// The instance's name (may be empty).
    pub instance_name: String,
    /// The mesh's name (may be empty).
    pub mesh_name: String,
    /// Triangle index within its primitive.
    pub triangle: u32,
    /// Material index.
    pub material: u32,
    /// Material name.
    pub material_name: String,
}

/// What became of one light at a hit.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "verdict", content = "why")]
pub enum LightVerdict {
    /// Skipped before any shadow ray: out of range, outside the cone, too faint, or the surface
    /// faces away.
    Culled(String),
    /// Its shadow ray was blocked.
    Occluded,
    /// Its light passed transparent occluders and arrived dimmed to this fraction (the mean
    /// over red, green and blue).
    Dimmed(f32),
    /// Unobstructed.
    Used,
}

/// The shadow ray cast towards a light.
#[derive(Clone, Debug, Serialize)]
pub struct TreeShadowRay {
    /// Origin (offset off the surface).
    pub origin: [f32; 3],
    /// Unit direction towards the light.
    pub direction: [f32; 3],
    /// Where it stops (short of a point light; infinite for a directional one).
    pub t_max: f32,
    /// Fraction of the light that arrives (0 occluded, 1 clear); for a light with a size, the
    /// mean over its samples (the occluded fraction is 1 − this).
    pub visibility: f32,
    /// Shadow samples taken: 1, or a light with a size's samples (this ray is the one to its
    /// centre).
    pub samples: u32,
}

/// One emissive primitive's share of the samples at a hit.
#[derive(Clone, Debug, Serialize)]
pub struct TreeEmitterSurface {
    /// Its mesh and material, as `mesh/material` (either may be unnamed).
    pub name: String,
    /// Points drawn on it.
    pub samples: u32,
    /// Those with a shadow ray.
    pub shadow_rays: u32,
    /// The share of those shadow rays' light that surfaces stopped.
    pub occluded: f32,
    /// What they added to the hit's colour (before texture).
    pub added: [f32; 3],
}

/// The emissive surfaces' samples at a hit (they are one light, sampled by power).
#[derive(Clone, Debug, Serialize)]
pub struct TreeEmitters {
    /// Emitting triangles in the scene.
    pub triangles: usize,
    /// Points drawn on them.
    pub samples: u32,
    /// Those that face the hit from above its surface, each with a shadow ray.
    pub shadow_rays: u32,
    /// The share of those shadow rays' light that surfaces stopped.
    pub occluded: f32,
    /// What they added to the hit's colour (before texture).
    pub added: [f32; 3],
    /// Each emissive primitive that drew samples, in order of its first sample.
    pub surfaces: Vec<TreeEmitterSurface>,
}

/// One light's record at a hit.
#[derive(Clone, Debug, Serialize)]
pub struct TreeLight {
    /// Index among the lights in use.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// directional, point or spot.
    pub kind: &'static str,
    /// What became of it.
    #[serde(flatten)]
    pub verdict: LightVerdict,
    /// The shadow ray, when one was cast.
    pub shadow_ray: Option<TreeShadowRay>,
    /// What it added to the hit's colour (ambient, diffuse and specular, before texture).
    pub added: [f32; 3],
}

/// Fresnel weights at a transmitting surface.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct TreeFresnel {
    /// Reflectance R.
    pub reflectance: f32,
    /// Transmittance T = 1 − R.
    pub transmittance: f32,
}

/// One ray of the tree.
#[derive(Clone, Debug, Serialize)]
pub struct TreeRay {
    /// What the ray is.
    pub kind: TreeRayKind,
    /// Recursion depth (camera rays are 0).
    pub depth: u32,
    /// Origin.
    pub origin: [f32; 3],
    /// Unit direction.
    pub direction: [f32; 3],
    /// The weight its radiance is added to its parent's with (ones for the camera ray).
    pub weight: [f32; 3],
    /// What it hit (none: it left the scene and brought back the background).
    pub hit: Option<TreeHit>,
    /// Every light's fate at the hit.
    pub lights: Vec<TreeLight>,
    /// The hit's own colour: local light, texture and opacity, before secondary rays.
    pub surface: [f32; 3],
    /// Fresnel weights when the surface transmits.
    pub fresnel: Option<TreeFresnel>,
    /// Under a sky: the cosine-weighted share of it the hit sees.
    pub sky_visible: Option<f32>,
    /// In a scene with emissive surfaces: their samples at the hit.
    pub emitters: Option<TreeEmitters>,
    /// Radiance along the ray (its own colour plus its children's).
    pub radiance: [f32; 3],
    /// What it adds to the camera sample: radiance times every weight (and distance falloff)
    /// on the way from the camera.
    pub contribution: [f32; 3],
    /// Its reflected and refracted rays.
    pub children: Vec<TreeRay>,
}

impl TreeRay {
    /// Rays in the tree, this one included.
    pub fn count(&self) -> usize {
        1 + self.children.iter().map(TreeRay::count).sum::<usize>()
    }
}

fn light_kind(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Directional { .. } => "directional",
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
    }
}

impl WhittedIntegrator<'_> {
    /// The ray tree of the camera ray `ray`, drawing `samples` of its pixel's sequences.
    pub fn trace_tree<A: Accelerator>(&self, accel: &A, ray: &Ray, samples: PathSamples) -> TreeRay {
        let mut stats = RenderStats::new(false);
        let path = self.camera_path(samples);
        self.tree_node(accel, ray, TreeRayKind::Primary, &path, Vec3::ONE, &mut stats)
    }

    /// One ray and its subtree, contributions relative to this ray (the parent rescales them).
    fn tree_node<A: Accelerator>(
        &self,
        accel: &A,
        ray: &Ray,
        kind: TreeRayKind,
        path: &PathState,
        weight: Vec3,
        stats: &mut RenderStats,
    ) -> TreeRay {
        let mut node = TreeRay {
            kind,
            depth: path.depth,
            origin: ray.origin.to_array(),
            direction: ray.direction.to_array(),
            weight: weight.to_array(),
            hit: None,
            lights: Vec::new(),
            surface: [0.0; 3],
            fresnel: None,
            sky_visible: None,
            emitters: None,
            radiance: self.miss(ray).to_array(),
            contribution: self.miss(ray).to_array(),
            children: Vec::new(),
        };
        let Some(hit) = self.closest_hit(accel, ray, RayKind::Secondary, stats) else {
            return node;
        };
        let hp = self.hit_point(accel, ray, &hit, path, stats);
        let si = &hp.si;
        let instance = &self.scene.instances[si.instance as usize];
        node.hit = Some(TreeHit {
            t: hit.t,
            point: si.p.to_array(),
            normal: hp.n.to_array(),
            front_face: si.front_face,
            instance: si.instance,
            instance_name: instance.name.clone(),
            mesh_name: self.scene.meshes[instance.mesh as usize].name.clone(),
            triangle: hit.triangle,
            material: si.material,
            material_name: self.scene.materials[si.material as usize].name.clone(),
        });
        // Local light, light by light, as `local_light` does it.
        let mut local = LocalLight {
            primary: self.unlit(&hp),
            specular: Vec3::ZERO,
        };
        for index in 0..self.lights.len() {
            let record = self.tree_light(accel, index, &hp, &mut local, stats);
            node.lights.push(record);
        }
        if self.scene.sky != Vec3::ZERO {
            let visible = self.sky_visible(accel, &hp, stats);
            local.primary += self.sky_light(&hp, visible);
            node.sky_visible = Some(visible.element_sum() / 3.0);
        }
        local.primary += self.environment_light(accel, &hp, stats);
        if let Some(emitters) = &self.area_lights {
            let (emitted, tallies) = self.emitted_light_by_surface(accel, &hp, stats);
            local.primary += emitted.local.primary;
            local.specular += emitted.local.specular;
            let occluded = |rays: u32, reached: f32| if rays > 0 { 1.0 - reached / rays as f32 } else { 0.0 };
            let surfaces = tallies
                .iter()
                .map(|t| TreeEmitterSurface {
                    name: self.surface_name(t.geometry),
                    samples: t.light.samples,
                    shadow_rays: t.light.shadow_rays,
                    occluded: occluded(t.light.shadow_rays, t.light.reached),
                    added: t.light.local.total().to_array(),
                })
                .collect();
            node.emitters = Some(TreeEmitters {
                triangles: emitters.len(),
                samples: emitted.samples,
                shadow_rays: emitted.shadow_rays,
                occluded: occluded(emitted.shadow_rays, emitted.reached),
                added: emitted.local.total().to_array(),
                surfaces,
            });
        }
        let response = self.surface(ray, &hp, local, path, stats);
        let color = response.color;
        node.surface = color.to_array();
        node.fresnel = response.reflectance.map(|r| TreeFresnel {
            reflectance: r,
            transmittance: 1.0 - r,
        });
        let mut radiance = color;
        // In the order `SurfaceResponse::children` gives them (the render sums them so).
        let (reflected, refracted) = response.split();
        let children = reflected
            .map(|c| (TreeRayKind::Reflected, c))
            .chain(refracted.map(|c| (TreeRayKind::Refracted, c)));
        for (kind, child) in children {
            // The falloff depends on the child's hit distance: trace first, then scale.
            let mut sub = self.tree_node(accel, &child.ray, kind, &child.state, child.weight, stats);
            let t = sub.hit.as_ref().map_or(f32::INFINITY, |h| h.t);
            let l = Vec3::from_array(sub.radiance);
            radiance += child.weight * l * self.along(&child.state, t);
            rescale(&mut sub, child.weight * self.along(&child.state, t));
            node.children.push(sub);
        }
        node.radiance = radiance.to_array();
        node.contribution = radiance.to_array();
        node
    }

    /// An emissive primitive's name for the tree: `mesh/material`.
    fn surface_name(&self, geometry: u32) -> String {
        let g = self.geometry.table().get(geometry);
        let mesh = &self.scene.meshes[self.scene.instances[g.instance as usize].mesh as usize];
        let material = mesh.primitives[g.primitive as usize].material as usize;
        let material = self.scene.materials.get(material).map_or("", |m| m.name.as_str());
        format!("{}/{material}", mesh.name)
    }

    /// Light `index` at `hp`, as `local_light` adds it to `local`: what became of it and what it
    /// added.
    fn tree_light<A: Accelerator>(
        &self,
        accel: &A,
        index: usize,
        hp: &HitPoint,
        local: &mut LocalLight,
        stats: &mut RenderStats,
    ) -> TreeLight {
        let light = &self.lights[index];
        let before = (local.total(), culled_counts(stats));
        let mut record = TreeLight {
            index,
            name: light.name.clone(),
            kind: light_kind(&light.kind),
            verdict: LightVerdict::Used,
            shadow_ray: None,
            added: [0.0; 3],
        };
        match self.request(index, hp, &mut local.primary, stats) {
            None => record.verdict = LightVerdict::Culled(cull_reason(before.1, culled_counts(stats))),
            Some(arrival) => {
                let shadow = hp.si.shadow_ray(arrival.to_light, light.position());
                let samples_before = stats.light_samples;
                let visibility = self.visibility(accel, index, hp, &arrival, stats);
                let samples = (stats.light_samples - samples_before).max(1) as u32;
                self.add_light((index, arrival), hp, visibility, local, stats);
                // Coloured transmittance (a tinted volume) is reported by its mean.
                let visibility_mean = visibility.element_sum() / 3.0;
                record.verdict = if visibility.max_element() <= 0.0 {
                    LightVerdict::Occluded
                } else if visibility.min_element() < 1.0 {
                    LightVerdict::Dimmed(visibility_mean)
                } else {
                    LightVerdict::Used
                };
                record.shadow_ray = Some(TreeShadowRay {
                    origin: shadow.origin.to_array(),
                    direction: shadow.direction.to_array(),
                    t_max: shadow.t_max,
                    visibility: visibility_mean,
                    samples,
                });
            }
        }
        record.added = (local.total() - before.0).to_array();
        record
    }
}

/// Multiplies the contributions of a subtree built with a unit factor by `factor`.
fn rescale(node: &mut TreeRay, factor: Vec3) {
    node.contribution = (Vec3::from_array(node.contribution) * factor).to_array();
    for c in &mut node.children {
        rescale(c, factor);
    }
}

fn culled_counts(s: &RenderStats) -> [u64; 5] {
    [
        s.lights_skipped_range,
        s.lights_skipped_cone,
        s.lights_skipped_faint,
        s.lights_skipped_behind,
        s.lights_skipped_unseen,
    ]
}

fn cull_reason(before: [u64; 5], after: [u64; 5]) -> String {
    let reasons = [
        "out of range",
        "outside the spot cone",
        "too faint to matter",
        "the surface faces away from it",
        "no learning point of its cell saw it (left out by roulette)",
    ];
    (0..5)
        .find(|&k| after[k] > before[k])
        .map_or("culled", |k| reasons[k])
        .to_string()
}
