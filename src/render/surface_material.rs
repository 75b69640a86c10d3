//! The material at one hit: Phong parameters after textures, vertex colours and, for glTF
//! materials, the metallic-roughness mapping per texel; and the shading normal after the
//! normal map.

use super::interaction::{SurfaceExtras, SurfaceInteraction};
use super::shading_material::{ShadingMaterial, SpecularLobe};
use crate::scene::{
    AlphaMode, BumpMap, Material, NormalMap, PbrMaterial, PbrPhong, PhongMaps, ScalarTexture, Scene, TextureRef,
};
use crate::texture::Filter;
use glam::{Vec3, Vec4};

/// What the per-hit evaluation needs besides the hit.
pub struct MaterialContext<'a> {
    /// The scene (materials, textures).
    pub scene: &'a Scene,
    /// Texture filtering.
    pub filter: Filter,
    /// Multiplies every reflection weight.
    pub reflection_scale: f32,
}

/// A texture lookup at a hit, filtered by the ray cone (as the diffuse texture's: Akenine-Möller
/// et al. 2019), in the slot's coordinate set and transform.
fn sample(ctx: &MaterialContext, r: &TextureRef, at: &PbrHit, cone_width: f32) -> Vec4 {
    let (si, cos_theta) = (at.si, at.cos_theta);
    let tex = &ctx.scene.textures[r.texture as usize];
    let (uv, uv_area) = if r.tex_coord == 1 {
        (at.extras.uv1, at.extras.uv1_area)
    } else {
        (si.uv, si.uv_area)
    };
    let texel_area = (tex.width() * tex.height()) as f32 * r.transform.area_scale();
    let lod = cone_lod(texel_area, uv_area, si.world_area, cone_width, cos_theta);
    tex.sample(r.transform.apply(uv), lod, ctx.filter)
}

/// A texture lookup's level of detail from the ray cone (Akenine-Möller et al. 2019):
/// λ = ½·log2(texels × uv area / world area) + log2(cone width / |cos θ|); 0 when the triangle
/// has no texture or world area, or the cone no width.
#[inline]
pub fn cone_lod(texel_area: f32, uv_area: f32, world_area: f32, cone_width: f32, cos_theta: f32) -> f32 {
    if uv_area > 0.0 && world_area > 0.0 && cone_width > 0.0 {
        0.5 * (texel_area * uv_area / world_area).log2() + (cone_width / cos_theta.abs().max(1e-4)).log2()
    } else {
        0.0
    }
}

/// A hit as the PBR evaluation sees it.
pub struct PbrHit<'a> {
    /// The surface point.
    pub si: &'a SurfaceInteraction,
    /// Its extra attributes.
    pub extras: &'a SurfaceExtras,
    /// N·V, the cosine between the shading normal and the viewer.
    pub cos_theta: f32,
}

/// A scalar map's value at a hit.
fn sample_scalar(ctx: &MaterialContext, r: &ScalarTexture, at: &PbrHit, cone_width: f32) -> f32 {
    r.channel.of(sample(ctx, &r.texture, at, cone_width))
}

/// [`phong_material`] with the MTL maps beyond the diffuse texture: `map_Ks` × Ks,
/// `map_Ns` × the shininess, `map_Ke` × Ke. The mirror weight stays the material's (the
/// reflectivity estimate from the untextured shininess).
pub fn mapped_phong_material(
    ctx: &MaterialContext,
    m: &Material,
    maps: &PhongMaps,
    at: &PbrHit,
    cone_width: f32,
    mirror: Vec3,
) -> ShadingMaterial {
    let mut out = phong_material(m, at.extras.color, mirror);
    if let Some(r) = &maps.specular {
        out.specular *= sample(ctx, r, at, cone_width).truncate();
    }
    if let Some(r) = &maps.shininess {
        out.shininess *= sample_scalar(ctx, r, at, cone_width);
    }
    if let Some(r) = &maps.emission {
        out.emission *= sample(ctx, r, at, cone_width).truncate();
    }
    out
}

/// The hit's material for a Phong material: its own parameters, with the vertex colour
/// multiplying ambient and diffuse; `mirror` is the material's precomputed mirror weight.
pub fn phong_material(m: &Material, color: Vec4, mirror: Vec3) -> ShadingMaterial {
    let (mut ambient, mut diffuse) = (m.ambient, m.diffuse);
    if color != Vec4::ONE {
        ambient *= color.truncate();
        diffuse *= color.truncate();
    }
    ShadingMaterial {
        ambient,
        occlusion: 1.0,
        diffuse,
        specular: m.specular,
        shininess: m.shininess,
        lobe: SpecularLobe::OpenGl,
        emission: m.emission,
        mirror,
        coverage: 1.0,
    }
}

/// The hit's material for a glTF material, per texel: base colour = factor × texture × vertex
/// colour; metallic and roughness = factors × the texture's blue and green; then
/// [`PbrMaterial::phong`]; ambient × occlusion (red, by its strength); emission × the emissive
/// texture; the mirror by Schlick's Fresnel at the viewing angle, unless the material's
/// `reflectiveColor` annotation sets it. `cos_theta` is N·V.
///
/// A clearcoat (KHR_materials_clearcoat) is a clear layer of index 1.5 over all that: it
/// reflects F = clearcoat × Schlick(0.04, N·V), as a mirror by the coat's smoothness
/// (1 − coat roughness)² (the rest of its rough reflection is left out until glossy
/// reflection exists), and everything below it is seen through 1 − F.
pub fn pbr_material(
    ctx: &MaterialContext,
    m: &Material,
    pbr: &PbrMaterial,
    at: &PbrHit,
    cone_width: f32,
) -> ShadingMaterial {
    let lookup = |slot: &Option<TextureRef>| slot.as_ref().map(|r| sample(ctx, r, at, cone_width));
    let cos_theta = at.cos_theta.max(0.0);
    let mut base = pbr.base_color * at.extras.color;
    if let Some(texel) = lookup(&pbr.base_color_texture) {
        base *= texel;
    }
    let mut emission = m.emission;
    if let Some(texel) = lookup(&pbr.emissive_texture) {
        emission *= texel.truncate();
    }
    let coverage = coverage(m, base.w);
    if pbr.unlit {
        return ShadingMaterial {
            ambient: Vec3::ZERO,
            occlusion: 1.0,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            shininess: 0.0,
            lobe: SpecularLobe::Normalized,
            emission: base.truncate(),
            mirror: Vec3::ZERO,
            coverage,
        };
    }
    let (mut metallic, mut roughness) = (pbr.metallic, pbr.roughness);
    match (&pbr.metallic_texture, &pbr.roughness_texture) {
        // glTF packs both in one texture: one lookup.
        (Some(mt), Some(rt)) if mt.texture == rt.texture => {
            let texel = sample(ctx, &mt.texture, at, cone_width);
            metallic *= mt.channel.of(texel);
            roughness *= rt.channel.of(texel);
        }
        (mt, rt) => {
            if let Some(mt) = mt {
                metallic *= sample_scalar(ctx, mt, at, cone_width);
            }
            if let Some(rt) = rt {
                roughness *= sample_scalar(ctx, rt, at, cone_width);
            }
        }
    }
    let phong = pbr.phong(base.truncate(), metallic, roughness, m.index_of_refraction());
    let occlusion = lookup(&pbr.occlusion_texture).map_or(1.0, |texel| 1.0 + pbr.occlusion_strength * (texel.x - 1.0));
    let mut out = lit_material(&phong, occlusion, emission, coverage);
    let mut mirror = mirror_seen(m.reflective_color, &phong, cos_theta);
    if pbr.clearcoat > 0.0 {
        let mut coat = pbr.clearcoat;
        if let Some(r) = &pbr.clearcoat_texture {
            coat *= sample_scalar(ctx, r, at, cone_width);
        }
        let mut coat_roughness = pbr.clearcoat_roughness;
        if let Some(r) = &pbr.clearcoat_roughness_texture {
            coat_roughness *= sample_scalar(ctx, r, at, cone_width);
        }
        let fresnel = coat * (0.04 + 0.96 * (1.0 - cos_theta).powi(5));
        let below = 1.0 - fresnel;
        out.diffuse *= below;
        out.specular *= below;
        out.ambient *= below;
        out.emission *= below;
        mirror = mirror * below + Vec3::splat(fresnel * (1.0 - coat_roughness).powi(2));
    }
    out.mirror = mirror * mirror_scale(m, coverage, ctx.reflection_scale);
    out
}

/// The share of a hit a material covers: BLEND's alpha, else all of it.
fn coverage(m: &Material, alpha: f32) -> f32 {
    if m.alpha_mode == AlphaMode::Blend {
        alpha.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// The hit material of a texel's metallic-roughness mapping, before a clearcoat and with no
/// mirror weight yet.
fn lit_material(phong: &PbrPhong, occlusion: f32, emission: Vec3, coverage: f32) -> ShadingMaterial {
    ShadingMaterial {
        ambient: phong.ambient * occlusion,
        occlusion,
        diffuse: phong.diffuse,
        specular: phong.specular,
        shininess: phong.shininess,
        lobe: SpecularLobe::Normalized,
        emission,
        mirror: Vec3::ZERO,
        coverage,
    }
}

/// The mirror reflectance seen at N·V = `cos_theta` (≥ 0): `reflective` (`reflectiveColor`),
/// else Schlick's on the mapping's mirror share.
fn mirror_seen(reflective: Option<Vec3>, phong: &PbrPhong, cos_theta: f32) -> Vec3 {
    reflective.unwrap_or_else(|| phong.mirror_at(cos_theta))
}

/// What a material's mirror reflectance is multiplied by: opacity × coverage × the reflection
/// scale.
fn mirror_scale(m: &Material, coverage: f32, reflection_scale: f32) -> f32 {
    m.opacity * coverage * reflection_scale
}

/// A glTF material that is the same at every hit but for its mirror weight: no textures, no
/// clearcoat, no normal or bump map, not unlit (and, per hit, a mesh without vertex colours,
/// tangents or a second UV set: `SurfaceInteraction::has_extras`). Its hit
/// material is [`pbr_material`]'s, worked out once; [`UniformPbr::at`] sets the mirror by
/// Schlick's Fresnel at N·V with the same arithmetic, so the two agree to the bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformPbr {
    /// The hit material, its mirror weight left at zero.
    material: ShadingMaterial,
    /// The metallic-roughness mapping of its factors.
    phong: PbrPhong,
    /// `reflectiveColor`'s mirror, which replaces Fresnel's.
    reflective: Option<Vec3>,
    /// [`mirror_scale`]'s factor for this material.
    mirror_scale: f32,
}

impl UniformPbr {
    /// `m`'s hit material worked out once, with every reflection weight × `reflection_scale`;
    /// `None` unless `m` is such a material.
    pub fn of(m: &Material, reflection_scale: f32) -> Option<UniformPbr> {
        let pbr = m.pbr.as_ref()?;
        if pbr.texture_count() > 0 || pbr.clearcoat > 0.0 || pbr.unlit || m.normal_map.is_some() || m.bump_map.is_some()
        {
            return None;
        }
        let base = pbr.base_color;
        let coverage = coverage(m, base.w);
        let phong = pbr.phong(base.truncate(), pbr.metallic, pbr.roughness, m.index_of_refraction());
        Some(UniformPbr {
            material: lit_material(&phong, 1.0, m.emission, coverage),
            phong,
            reflective: m.reflective_color,
            mirror_scale: mirror_scale(m, coverage, reflection_scale),
        })
    }

    /// The hit material seen at `cos_theta` = N·V.
    #[inline]
    pub fn at(&self, cos_theta: f32) -> ShadingMaterial {
        ShadingMaterial {
            mirror: mirror_seen(self.reflective, &self.phong, cos_theta.max(0.0)) * self.mirror_scale,
            ..self.material
        }
    }
}

/// The shading normal after a normal map, or `None` when the mesh has no tangent frame.
/// Tangent space is T, B = w·N × T, N with green +Y (OpenGL); on a back face the whole frame
/// turns with the normal, so the map's relief stays on the surface seen.
pub fn mapped_normal(ctx: &MaterialContext, map: &NormalMap, at: &PbrHit, cone_width: f32) -> Option<Vec3> {
    let si = at.si;
    if at.extras.tangent == Vec4::ZERO {
        return None;
    }
    let texel = sample(ctx, &map.texture, at, cone_width);
    let t = (texel.truncate() * 2.0 - Vec3::ONE) * Vec3::new(map.scale, map.scale, 1.0);
    // `si.ns` faces the ray; the frame of the side seen is the mesh's turned by that flip.
    let side = if si.front_face { 1.0 } else { -1.0 };
    let n = si.ns;
    let mesh_n = side * n;
    let tangent = at.extras.tangent.truncate();
    // Gram-Schmidt: interpolated frames are not orthogonal.
    let tangent = (tangent - mesh_n * mesh_n.dot(tangent)).try_normalize()?;
    let bitangent = at.extras.tangent.w * mesh_n.cross(tangent);
    (side * (tangent * t.x + bitangent * t.y) + n * t.z).try_normalize()
}

/// The shading normal after a bump map (pbrt's bump mapping): the surface p(u, v) displaced
/// to p + h(u, v)·n, with h = multiplier × height, has the normal ∂p'/∂u × ∂p'/∂v, where
/// ∂p'/∂u ≈ ∂p/∂u + (∂h/∂u)·n (the normal's own change is neglected). ∂h/∂u is a forward
/// difference of one texel. `dpdu`/`dpdv` are the triangle's world-space derivatives; `None`
/// without them (no texture coordinates).
pub fn bumped_normal(ctx: &MaterialContext, map: &BumpMap, at: &PbrHit, dpdu: Vec3, dpdv: Vec3) -> Option<Vec3> {
    let r = &map.height.texture;
    let tex = &ctx.scene.textures[r.texture as usize];
    let uv = if r.tex_coord == 1 { at.extras.uv1 } else { at.si.uv };
    let (du, dv) = (1.0 / tex.width() as f32, 1.0 / tex.height() as f32);
    let height = |offset: glam::Vec2| {
        let texel = tex.sample(r.transform.apply(uv + offset), 0.0, ctx.filter);
        map.multiplier * map.height.channel.of(texel)
    };
    let h = height(glam::Vec2::ZERO);
    let dhdu = (height(glam::Vec2::new(du, 0.0)) - h) / du;
    let dhdv = (height(glam::Vec2::new(0.0, dv)) - h) / dv;
    // Displace along the mesh's side of the normal (`ns` faces the ray), so a back face shows
    // the same relief from behind.
    let side = if at.si.front_face { 1.0 } else { -1.0 };
    let n = side * at.si.ns;
    let bumped = (dpdu + dhdu * n).cross(dpdv + dhdv * n).try_normalize()?;
    // The cross product's side follows the UV winding; return it on the side of `ns`.
    let winding = dpdu.cross(dpdv).dot(at.si.ns).signum();
    Some(winding * bumped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn hit_point() -> SurfaceInteraction {
        SurfaceInteraction {
            p: Vec3::ZERO,
            p_error: Vec3::ZERO,
            ng: Vec3::Y,
            ns: Vec3::Y,
            uv: Vec2::ZERO,
            world_area: 1.0,
            uv_area: 0.0,
            has_extras: false,
            front_face: true,
            material: 0,
            instance: 0,
        }
    }

    #[test]
    fn uniform_materials_match_the_per_hit_evaluation_to_the_bit() {
        let scene = Scene::default();
        let ctx = MaterialContext {
            scene: &scene,
            filter: Filter::default(),
            reflection_scale: 0.7,
        };
        let si = hit_point();
        let mut tried = 0;
        for (k, (metallic, roughness)) in [(0.0, 0.3), (1.0, 0.0), (1.0, 0.25), (0.4, 1.0), (0.0, 0.9)]
            .into_iter()
            .enumerate()
        {
            for blend in [false, true] {
                let mut m = Material {
                    pbr: Some(PbrMaterial {
                        base_color: Vec4::new(0.8, 0.3 + 0.1 * k as f32, 0.2, 0.6),
                        metallic,
                        roughness,
                        ..PbrMaterial::default()
                    }),
                    emission: Vec3::new(0.0, 2.0, 0.5),
                    opacity: 0.9,
                    alpha_mode: if blend { AlphaMode::Blend } else { AlphaMode::Opaque },
                    ..Material::default()
                };
                if k == 4 {
                    m.reflective_color = Some(Vec3::new(0.1, 0.2, 0.3));
                }
                let uniform = UniformPbr::of(&m, ctx.reflection_scale).expect("an untextured material is uniform");
                for cos_theta in [-0.2, 0.0, 0.05, 0.5, 0.999, 1.0] {
                    let at = PbrHit {
                        si: &si,
                        extras: &SurfaceExtras::NONE,
                        cos_theta,
                    };
                    let pbr = m.pbr.as_ref().unwrap();
                    assert_eq!(
                        uniform.at(cos_theta),
                        pbr_material(&ctx, &m, pbr, &at, 0.0),
                        "{k} {cos_theta}"
                    );
                    tried += 1;
                }
            }
        }
        assert_eq!(tried, 60);
        let coated = Material {
            pbr: Some(PbrMaterial {
                clearcoat: 0.5,
                ..PbrMaterial::default()
            }),
            ..Material::default()
        };
        assert!(UniformPbr::of(&coated, 1.0).is_none());
        assert!(UniformPbr::of(&Material::default(), 1.0).is_none());
    }
}
