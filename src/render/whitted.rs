//! Whitted's recursive ray tracing with OpenGL's light model.
//!
//! At each hit: OpenGL/Phong local shading from every light that can reach the point (shadow
//! rays only for those; `direct`, `emitted`, `sky`), the diffuse texture applied by its OpenGL
//! texture mode, then a mirror ray weighted by the material's reflectance, and for transparent
//! materials a reflected and a refracted ray weighted by Fresnel (R + T = 1; `secondary`).
//! Recursion ends at the maximum depth or when a ray's weight falls below the minimum
//! contribution. This module holds the settings, the per-material facts, and the radiance of
//! camera rays, one at a time or a batch with its children traced together.

use super::area_lights::AreaLights;
use super::environment::EnvironmentSampler;
use super::interaction::HitPoint;
use super::interaction::{ShadingGeometry, SurfaceInteraction};
use super::lighting::{LightConstants, LocalLight};
use super::media::Media;
use super::optics::FresnelModel;
use super::path_samples::{CameraSamples, PathSamples};
use super::paths::{ChildRay, PathState};
use super::shading_material::ShadingMaterial;
use super::shadow_batch::ShadowScratch;
use super::skip::SkipWork;
use super::sky_guide::SkyGuide;
use super::stats::{RayKind, RenderStats};
use super::surface_material::{cone_lod, phong_material, UniformPbr};
use super::walk_regions::WalkRegions;
use crate::accel::{Accelerator, Hit};
use crate::math::{Ray, SampleSeed};
use crate::scene::{AlphaMode, Light, LightKind, Material, Scene, TextureMode};
use crate::texture::{Filter, Texture};
use glam::{Vec3, Vec4};
use std::sync::Arc;

/// Distance (scene units) over which a transparent material's `opacity` is the fraction of
/// light a shadow ray loses: light travelling `d` inside keeps (1 − opacity)^(d / this).
pub const SHADOW_REFERENCE_THICKNESS: f32 = 1.0;

/// Parameters of the Whitted integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WhittedSettings {
    /// Rays deeper than this (primary = depth 0) are not traced.
    pub max_depth: u32,
    /// A secondary ray whose weight (largest channel) is below this is not traced.
    pub min_contribution: f32,
    /// Fresnel formula at dielectric interfaces.
    pub fresnel: FresnelModel,
    /// Multiplies every reflection weight.
    pub reflection_scale: f32,
    /// Multiplies every refraction weight.
    pub refraction_scale: f32,
    /// The original method's dimming of secondary contributions with distance: a secondary ray's
    /// radiance is multiplied by 1 / (1 + falloff × distance). 0 (the default) turns it off,
    /// since radiance does not fade in empty space.
    pub secondary_falloff: f32,
    /// Texture filtering.
    pub texture_filter: Filter,
    /// Radiance of rays that hit nothing (unless the scene's environment map is seen).
    pub background: Vec3,
    /// Whether rays that miss see what surrounds the scene (its environment map, else its
    /// sky), when it has one, rather than the background.
    pub environment_visible: bool,
    /// Shadow rays per light with a size (a sphere light, a sun's disc), points on the
    /// emissive surfaces, rays towards the sky, and ambient-occlusion rays, per shading point
    /// of a camera ray; hits deeper on a path take a share in proportion to its weight, at
    /// least 1 (default [`DEFAULT_LIGHT_SAMPLES`](super::light_samples::DEFAULT_LIGHT_SAMPLES),
    /// for one camera sample a pixel;
    /// [`default_light_samples`](super::light_samples::default_light_samples) suits it to an
    /// anti-aliasing mode).
    pub light_samples: u32,
    /// Most glossy rays a blurred reflection or refraction takes at the first glossy surface
    /// (see `glossy`); 0 makes every surface a perfect mirror.
    pub glossy_samples: u32,
    /// Ambient occlusion (OSPRay SciVis's): the ambient reflectance is scaled by the
    /// cosine-weighted share of the hemisphere that no surface hides within this distance.
    /// `None`: OpenGL's unoccluded ambient term.
    pub ambient_occlusion: Option<f32>,
    /// Whether sky rays follow a guide learnt before the render where it finds the sky (see
    /// `sky_guide`), half of them; else all follow the cosine lobe.
    pub sky_guide: bool,
    /// Which unneeded work to skip (all by default).
    pub skip: SkipWork,
    /// Which independent scramble of the sample sequences the render draws (0 by default).
    pub seed: SampleSeed,
}

impl Default for WhittedSettings {
    fn default() -> Self {
        WhittedSettings {
            max_depth: 5,
            min_contribution: 1.0 / 256.0,
            fresnel: FresnelModel::Schlick,
            reflection_scale: 1.0,
            refraction_scale: 1.0,
            secondary_falloff: 0.0,
            texture_filter: Filter::Trilinear,
            background: Vec3::new(0.05, 0.05, 0.08),
            environment_visible: true,
            light_samples: super::light_samples::DEFAULT_LIGHT_SAMPLES,
            glossy_samples: super::glossy::DEFAULT_GLOSSY_SAMPLES,
            ambient_occlusion: None,
            sky_guide: true,
            skip: SkipWork::ALL,
            seed: SampleSeed::default(),
        }
    }
}

impl WhittedSettings {
    /// These settings at the reference quality's depth and contribution cut
    /// ([`super::REFERENCE_MAX_DEPTH`], [`super::REFERENCE_MIN_CONTRIBUTION`]); the reference's
    /// sampling is [`super::AntiAliasing::Reference`].
    pub fn reference(self) -> WhittedSettings {
        WhittedSettings {
            max_depth: super::REFERENCE_MAX_DEPTH,
            min_contribution: super::REFERENCE_MIN_CONTRIBUTION,
            ..self
        }
    }
}

/// Per-material facts decided once per scene, so each hit does only the work it needs.
#[derive(Clone, Copy, Debug)]
pub(super) struct MaterialInfo {
    /// Mirror weight of the opaque part (annotation or estimate × opacity × reflection scale).
    pub(super) mirror: Vec3,
    /// 1 − opacity.
    pub(super) transparency: f32,
    /// Index of refraction (given or default).
    pub(super) ior: f32,
    /// Beer-Lambert absorption per world unit inside.
    pub(super) absorption: Vec3,
    /// Texture index, if the material has a texture that loaded.
    pub(super) texture: Option<u32>,
    /// Texels (width × height) of that texture, scaled by the UV transform's area scale.
    pub(super) texel_area: f32,
    /// The hit material of a Phong material (before vertex colours).
    pub(super) phong: ShadingMaterial,
    /// True for glTF metallic-roughness materials (their base colour texture is applied per
    /// texel, not by the OpenGL texture modes).
    pub(super) pbr: bool,
    /// Textures a hit of a per-texel material looks up (the normal or bump map apart).
    pub(super) texture_lookups: u64,
    /// True for materials evaluated per texel beyond the diffuse texture: glTF
    /// metallic-roughness, MTL maps, normal and bump maps.
    pub(super) per_texel: bool,
    /// True when a closest-hit ray may go through it (single-sided, or alpha-masked).
    pub(super) may_pass: bool,
    /// True for a BLEND material: a hit covers only its alpha.
    pub(super) blend: bool,
    /// True when its lobe blurs its reflections (see `glossy::blurs`).
    pub(super) glossy: bool,
    /// Its hit material worked out once, for a glTF material that is the same everywhere
    /// but for its mirror weight (`None` when the shading skip for untextured materials is
    /// off: the per-hit path then shows what the skip saves).
    pub(super) uniform_pbr: Option<UniformPbr>,
}

/// Reusable buffers for [`WhittedIntegrator::radiance_batch`] (one per worker, so batches
/// allocate nothing once warm).
#[derive(Default)]
pub(crate) struct BatchScratch {
    pub(super) points: Vec<HitPoint>,
    pub(super) index: Vec<u32>,
    pub(super) local: Vec<LocalLight>,
    pub(super) children: Vec<(u32, ChildRay)>,
    pub(super) child_rays: Vec<Ray>,
    pub(super) child_hits: Vec<Option<Hit>>,
    pub(super) child_points: Vec<HitPoint>,
    pub(super) child_local: Vec<LocalLight>,
    pub(super) shadow: ShadowScratch,
}

/// The Whitted integrator for one scene.
pub struct WhittedIntegrator<'a> {
    pub(super) scene: &'a Scene,
    pub(super) geometry: ShadingGeometry<'a>,
    pub(super) lights: Vec<Light>,
    /// Per-light constants of the arrival test, in `lights` order.
    pub(super) light_constants: Vec<LightConstants>,
    pub(super) settings: WhittedSettings,
    pub(super) materials: Vec<MaterialInfo>,
    /// True when some material lets camera and secondary rays through (see `pass_through`).
    pub(super) any_pass_through: bool,
    /// True when some material has an alpha mask, which shadow rays go through too.
    pub(super) any_cut_out: bool,
    /// The scene's emissive triangles, when some emit.
    pub(super) area_lights: Option<AreaLights>,
    /// The scene's environment map's sampling distribution, when it has one.
    pub(super) environment: Option<EnvironmentSampler>,
    /// Where the sky is seen from, learnt from the view before the render (`None` without a
    /// sky, before learning, or when the settings turn it off); shared by the passes of a
    /// progressive render, which see the same view.
    pub(super) sky_guide: Option<Arc<SkyGuide>>,
    /// Where shadow rays must walk through surfaces (around transparent or non-casting ones,
    /// or everywhere when the skip is off).
    pub(super) walk: WalkRegions,
    /// Angle subtended by one pixel (ray-cone spread of camera rays).
    pixel_spread: f32,
    /// A 1×1 white texture: what an untextured lookup costs when the shading skip is off.
    pub(super) white: Texture,
}

impl<'a> WhittedIntegrator<'a> {
    /// Prepares `scene` for rendering; `eye` places the headlight used when the scene has no
    /// light and no sky, and `pixel_spread` is the angle one pixel subtends.
    pub fn new(scene: &'a Scene, settings: WhittedSettings, eye: Vec3, pixel_spread: f32) -> Self {
        let geometry = ShadingGeometry::new(scene);
        let area_lights = AreaLights::of(scene, geometry.table());
        // A scene without lights gets a headlight, unless a sky, an environment or an emissive
        // lamp lights it.
        let lit = scene.sky != Vec3::ZERO
            || scene.environment.is_some()
            || area_lights.as_ref().is_some_and(AreaLights::lights_the_scene);
        let lights = if scene.lights.is_empty() && !lit {
            vec![Light {
                name: "headlight".into(),
                ..Light::point(eye, Vec3::ONE)
            }]
        } else {
            scene.lights.clone()
        };
        let materials: Vec<MaterialInfo> = scene
            .materials
            .iter()
            .map(|m: &Material| {
                let texture = m.diffuse_texture.filter(|&t| (t as usize) < scene.textures.len());
                let texel_area = texture.map_or(0.0, |t| {
                    let tex = &scene.textures[t as usize];
                    (tex.width() * tex.height()) as f32 * m.uv_transform.area_scale()
                });
                let mirror = m.mirror_reflectance() * m.opacity * settings.reflection_scale;
                MaterialInfo {
                    mirror,
                    transparency: 1.0 - m.opacity,
                    ior: m.index_of_refraction(),
                    absorption: m.absorption,
                    texture,
                    texel_area,
                    phong: phong_material(m, Vec4::ONE, mirror),
                    pbr: m.pbr.is_some(),
                    texture_lookups: match (&m.pbr, &m.phong_maps) {
                        (Some(pbr), _) => pbr.texture_count(),
                        (None, Some(maps)) => maps.texture_count(),
                        (None, None) => 0,
                    },
                    per_texel: m.pbr.is_some()
                        || m.phong_maps.is_some()
                        || m.normal_map.is_some()
                        || m.bump_map.is_some(),
                    may_pass: m.lets_rays_pass(),
                    blend: m.alpha_mode == AlphaMode::Blend,
                    glossy: super::glossy::blurs(m),
                    uniform_pbr: UniformPbr::of(m, settings.reflection_scale).filter(|_| settings.skip.untextured),
                }
            })
            .collect();
        // Shadow rays walk near surfaces that dim light: transparent, or BLEND coverage (alpha
        // masks are the any-hit query's own filter).
        let walk = WalkRegions::of(
            scene,
            |m| materials[m as usize].transparency > 0.0 || materials[m as usize].blend,
            !settings.skip.shadows,
        );
        let any_pass_through = materials.iter().any(|m| m.may_pass);
        let any_cut_out = scene
            .materials
            .iter()
            .any(|m| matches!(m.alpha_mode, AlphaMode::Mask { .. }));
        WhittedIntegrator {
            scene,
            geometry,
            area_lights,
            light_constants: lights.iter().map(LightConstants::of).collect(),
            lights,
            settings,
            materials,
            any_pass_through,
            any_cut_out,
            environment: scene.environment.as_ref().map(EnvironmentSampler::new),
            sky_guide: None,
            walk,
            pixel_spread,
            white: Texture::new("white", 1, 1, vec![Vec4::ONE]),
        }
    }

    /// Whether the light at a hit is estimated from samples whose results can differ widely and
    /// rarely (a window of sky seen by a few rays, a lamp behind an edge): the scene has
    /// lights with a size, emissive surfaces, a sky or an environment, or the settings ask for
    /// ambient occlusion. Glossy reflections and a lens blur what they sample instead, and
    /// pixels whose samples blur spread like edges.
    pub fn samples_light(&self) -> bool {
        self.lights.iter().any(Light::has_size)
            || self.area_lights.is_some()
            || self.scene.sky != Vec3::ZERO
            || self.environment.is_some()
            || self.settings.ambient_occlusion.is_some()
    }

    /// Whether the render should learn a sky guide first: the settings allow it, and the scene
    /// has a sky to steer rays towards, or a parallel light (a sun) whose shadow rays the guide
    /// may spare where it never reaches.
    pub(crate) fn wants_sky_guide(&self) -> bool {
        let suns = self.settings.skip.unseen_suns
            && self
                .lights
                .iter()
                .any(|light| matches!(light.kind, LightKind::Directional { .. }));
        self.settings.sky_guide && (self.scene.sky != Vec3::ZERO || suns)
    }

    /// This integrator steering its sky rays by `guide`.
    pub(super) fn with_sky_guide(self, guide: Option<Arc<SkyGuide>>) -> Self {
        WhittedIntegrator {
            sky_guide: guide,
            ..self
        }
    }

    /// The parameters in use.
    pub fn settings(&self) -> &WhittedSettings {
        &self.settings
    }

    /// The lights in use (the scene's, or the headlight).
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// Radiance along a camera ray whose closest hit the caller already traced, drawing
    /// `samples` of its pixel's sequences.
    pub fn radiance<A: Accelerator>(
        &self,
        accel: &A,
        ray: &Ray,
        samples: PathSamples,
        hit: Option<Hit>,
        stats: &mut RenderStats,
    ) -> Vec3 {
        self.shade(accel, ray, hit, &self.camera_path(samples), stats)
    }

    /// Radiance along many camera rays at once (their closest hits already traced), written to
    /// `out`. Equal to [`WhittedIntegrator::radiance`] per ray, but the shadow rays of all the
    /// camera hits are traced together, light by light, and so are their reflected and refracted
    /// rays (and those rays' shadow rays), as coherent batches for packet backends
    /// ([`Accelerator::occluded_coherent`]); deeper rays recurse one at a time.
    pub(crate) fn radiance_batch<A: Accelerator>(
        &self,
        accel: &A,
        (rays, samples): (&[Ray], &CameraSamples),
        hits: &[Option<Hit>],
        out: &mut Vec<Vec3>,
        scratch: &mut BatchScratch,
        stats: &mut RenderStats,
    ) {
        out.clear();
        // Misses see what surrounds the scene; hits are shaded below.
        let start = stats.clock();
        match self.uniform_miss() {
            Some(background) => out.extend(hits.iter().map(|h| if h.is_some() { Vec3::ZERO } else { background })),
            None => out.extend(rays.iter().zip(hits).map(|(r, h)| match h {
                None => self.miss(r),
                Some(_) => Vec3::ZERO,
            })),
        }
        stats.add_time(start, |t| &mut t.background_ns);
        let s = scratch;
        s.points.clear();
        s.index.clear();
        for (i, (ray, hit)) in rays.iter().zip(hits).enumerate() {
            if let Some(hit) = hit {
                s.points.push(self.hit_point(
                    accel,
                    ray,
                    hit,
                    &self.camera_path(samples.path_samples(i, self.settings.seed)),
                    stats,
                ));
                s.index.push(i as u32);
            }
        }
        self.local_light_batch(accel, &s.points, true, &mut s.local, &mut s.shadow, stats);
        // The camera hits' own colour, and their children in order (reflected, then refracted).
        s.children.clear();
        for (k, &i) in s.index.iter().enumerate() {
            let i = i as usize;
            let path = self.camera_path(s.points[k].samples);
            let response = self.surface(&rays[i], &s.points[k], s.local[k], &path, stats);
            out[i] = response.color;
            if response.has_children() {
                s.children.extend(response.children().map(|c| (i as u32, c)));
            }
        }
        if s.children.is_empty() {
            return;
        }
        s.child_rays.clear();
        s.child_rays.extend(s.children.iter().map(|(_, c)| c.ray));
        s.child_hits.clear();
        s.child_hits.resize(s.child_rays.len(), None);
        let (child_rays, child_hits) = (&s.child_rays, &mut s.child_hits);
        self.closest_hits(accel, child_rays, child_hits, RayKind::Secondary, stats);
        s.child_points.clear();
        for ((ray, hit), (_, child)) in s.child_rays.iter().zip(&s.child_hits).zip(&s.children) {
            if let Some(hit) = hit {
                s.child_points
                    .push(self.hit_point(accel, ray, hit, &child.state, stats));
            }
        }
        self.local_light_batch(accel, &s.child_points, true, &mut s.child_local, &mut s.shadow, stats);
        let mut next = 0;
        for (j, (i, child)) in s.children.iter().enumerate() {
            let (l, t) = match s.child_hits[j] {
                Some(hit) => {
                    let k = next;
                    next += 1;
                    let l = self.finish(
                        accel,
                        &child.ray,
                        &s.child_points[k],
                        s.child_local[k],
                        &child.state,
                        stats,
                    );
                    (l, hit.t)
                }
                None => (self.miss(&child.ray), f32::INFINITY),
            };
            out[*i as usize] += child.weight * l * self.along(&child.state, t);
        }
    }

    /// The radiance of `ray` when it hits nothing: the environment map it looks into, else the
    /// sky, else (or when they are not to be seen) the background.
    pub(super) fn miss(&self, ray: &Ray) -> Vec3 {
        match self.visible_environment() {
            Some(map) => map.radiance(ray.direction),
            None => self.background_seen(),
        }
    }

    /// What every ray that hits nothing sees, when that does not depend on its direction (no
    /// environment map in view): the sky, else the background.
    pub(super) fn uniform_miss(&self) -> Option<Vec3> {
        self.visible_environment().is_none().then(|| self.background_seen())
    }

    /// The environment map misses see, if any.
    fn visible_environment(&self) -> Option<&crate::scene::EnvironmentMap> {
        self.scene
            .environment
            .as_ref()
            .filter(|_| self.settings.environment_visible)
    }

    /// What misses see without an environment map: the sky when it is visible, else the
    /// background.
    fn background_seen(&self) -> Vec3 {
        if self.settings.environment_visible && self.scene.sky != Vec3::ZERO {
            self.scene.sky
        } else {
            self.settings.background
        }
    }

    /// The state of a camera ray drawing `samples` of its pixel's sequences.
    pub(super) fn camera_path(&self, samples: PathSamples) -> PathState {
        PathState {
            samples,
            depth: 0,
            weight: Vec3::ONE,
            share: 1.0,
            media: Media::default(),
            cone_width: 0.0,
            cone_spread: self.pixel_spread,
        }
    }

    fn trace<A: Accelerator>(&self, accel: &A, ray: &Ray, path: &PathState, stats: &mut RenderStats) -> (Vec3, f32) {
        let hit = self.closest_hit(accel, ray, RayKind::Secondary, stats);
        let t = hit.map_or(f32::INFINITY, |h| h.t);
        (self.shade(accel, ray, hit, path, stats), t)
    }

    fn shade<A: Accelerator>(
        &self,
        accel: &A,
        ray: &Ray,
        hit: Option<Hit>,
        path: &PathState,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let Some(hit) = hit else {
            return self.miss(ray);
        };
        let hp = self.hit_point(accel, ray, &hit, path, stats);
        let local = self.local_light(accel, &hp, stats);
        self.finish(accel, ray, &hp, local, path, stats)
    }

    /// Completes the shading of a hit whose local lighting `(primary, specular)` is known:
    /// texture, then the reflected and refracted rays, traced one at a time.
    fn finish<A: Accelerator>(
        &self,
        accel: &A,
        ray: &Ray,
        hp: &HitPoint,
        local: LocalLight,
        path: &PathState,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let response = self.surface(ray, hp, local, path, stats);
        let mut color = response.color;
        for child in response.children() {
            let (l, t) = self.trace(accel, &child.ray, &child.state, stats);
            color += child.weight * l * self.along(&child.state, t);
        }
        color
    }

    /// The colour `local` light gives the hit once its texture applies (OpenGL's modes on the
    /// primary part; a PBR material's textures were applied per texel already), weighed by its
    /// opacity, with the specular highlight added.
    pub(super) fn textured(&self, hp: &HitPoint, local: LocalLight, cone_width: f32, stats: &mut RenderStats) -> Vec3 {
        let si = &hp.si;
        let material = &self.scene.materials[si.material as usize];
        let info = &self.materials[si.material as usize];
        let mut primary = local.primary;
        if info.pbr {
            // Its textures were applied per texel when the hit was reconstructed.
        } else if let Some(texel) = self.mode_texel(hp, cone_width) {
            stats.texture_lookups += 1;
            primary = apply_texture(material.texture_mode, primary, texel, material.blend_color);
        } else if self.settings.skip.untextured {
            stats.texture_lookups_skipped += 1;
        } else {
            // The work an untextured material would cost without the skip: a white texel.
            let texel = self.white.sample(si.uv, 0.0, self.settings.texture_filter);
            stats.texture_lookups += 1;
            primary = apply_texture(TextureMode::Modulate, primary, texel, material.blend_color);
        }
        primary * material.opacity + local.specular
    }

    /// What reaches a ray's origin of the light it brings back from distance `t`: the
    /// secondary falloff and the absorption of the volume it travels in.
    pub(super) fn along(&self, state: &PathState, t: f32) -> Vec3 {
        let absorbed = match state.media.current() {
            Some(m) if self.materials[m as usize].absorption != Vec3::ZERO => {
                (-self.materials[m as usize].absorption * t).exp()
            }
            _ => Vec3::ONE,
        };
        absorbed * self.falloff(t)
    }

    pub(super) fn falloff(&self, t: f32) -> f32 {
        if self.settings.secondary_falloff > 0.0 && t.is_finite() {
            1.0 / (1.0 + self.settings.secondary_falloff * t)
        } else {
            1.0
        }
    }

    /// The texel for the hit, filtered by the ray cone's footprint (Akenine-Möller et al. 2019:
    /// λ = ½·log2(texels × uv area / world area) + log2(cone width / |cos θ|)).
    /// The texel an OpenGL texture mode applies at `hp` (footprint `cone_width`); `None` for
    /// an untextured material and for a PBR one, whose textures apply per texel.
    pub(super) fn mode_texel(&self, hp: &HitPoint, cone_width: f32) -> Option<Vec4> {
        let si = &hp.si;
        let info = &self.materials[si.material as usize];
        let texture = info.texture.filter(|_| !info.pbr)?;
        let material = &self.scene.materials[si.material as usize];
        Some(self.texel(texture, si, info, material, hp.n.dot(hp.v), cone_width))
    }

    fn texel(
        &self,
        texture: u32,
        si: &SurfaceInteraction,
        info: &MaterialInfo,
        m: &Material,
        cos_theta: f32,
        cone_width: f32,
    ) -> Vec4 {
        let tex = &self.scene.textures[texture as usize];
        let lod = cone_lod(info.texel_area, si.uv_area, si.world_area, cone_width, cos_theta);
        tex.sample(m.uv_transform.apply(si.uv), lod, self.settings.texture_filter)
    }
}

/// OpenGL's texture environment: how the texel (`Ct`, `At`) combines with the lit colour `Cf`
/// (specular is added afterwards, as with `GL_SEPARATE_SPECULAR_COLOR`).
pub fn apply_texture(mode: TextureMode, lit: Vec3, texel: Vec4, blend_color: Vec3) -> Vec3 {
    let ct = texel.truncate();
    match mode {
        TextureMode::Modulate => lit * ct,
        TextureMode::Replace => ct,
        TextureMode::Blend => lit * (Vec3::ONE - ct) + blend_color * ct,
        TextureMode::Decal => lit * (1.0 - texel.w) + ct * texel.w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texture_modes_follow_opengl() {
        let lit = Vec3::new(0.5, 0.4, 0.2);
        let texel = Vec4::new(0.2, 0.6, 1.0, 0.25);
        let cc = Vec3::new(1.0, 0.0, 0.5);
        assert!((apply_texture(TextureMode::Modulate, lit, texel, cc) - Vec3::new(0.1, 0.24, 0.2)).length() < 1e-6);
        assert_eq!(
            apply_texture(TextureMode::Replace, lit, texel, cc),
            Vec3::new(0.2, 0.6, 1.0)
        );
        let blend = apply_texture(TextureMode::Blend, lit, texel, cc);
        assert!((blend - Vec3::new(0.5 * 0.8 + 0.2, 0.4 * 0.4, 0.5)).length() < 1e-6);
        let decal = apply_texture(TextureMode::Decal, lit, texel, cc);
        assert!((decal - (lit * 0.75 + Vec3::new(0.2, 0.6, 1.0) * 0.25)).length() < 1e-6);
    }
}
