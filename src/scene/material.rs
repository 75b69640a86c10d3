//! rayme's one material type: OpenGL/Phong parameters plus the ray-tracing annotations.

use glam::{Mat3, Vec2, Vec3, Vec4};

/// An affine map of texture coordinates (KHR_texture_transform: offset, rotation, scale).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform(pub Mat3);

impl UvTransform {
    /// No change.
    pub const IDENTITY: UvTransform = UvTransform(Mat3::IDENTITY);

    /// KHR_texture_transform's matrix: translation × rotation × scale.
    pub fn from_offset_rotation_scale(offset: Vec2, rotation: f32, scale: Vec2) -> UvTransform {
        let (s, c) = rotation.sin_cos();
        let t = Mat3::from_cols(Vec3::X, Vec3::Y, offset.extend(1.0));
        let r = Mat3::from_cols(Vec3::new(c, -s, 0.0), Vec3::new(s, c, 0.0), Vec3::Z);
        let sc = Mat3::from_diagonal(scale.extend(1.0));
        UvTransform(t * r * sc)
    }

    /// The transformed coordinates.
    #[inline]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        (self.0 * uv.extend(1.0)).truncate()
    }

    /// How much the map scales areas (for texture level of detail).
    pub fn area_scale(&self) -> f32 {
        let m = self.0;
        (m.x_axis.x * m.y_axis.y - m.x_axis.y * m.y_axis.x).abs()
    }
}

/// How a diffuse texture combines with the lit colour (the OpenGL fixed-function modes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TextureMode {
    /// Multiply the lit colour by the texel (OpenGL's default).
    #[default]
    Modulate,
    /// Use the texel instead of the lit colour.
    Replace,
    /// Blend the lit colour towards the blend colour by the texel.
    Blend,
    /// Blend the texel over the lit colour by the texel's alpha.
    Decal,
}

/// How a material's alpha (base colour alpha × texture alpha × vertex alpha) is used.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// Alpha is ignored.
    #[default]
    Opaque,
    /// Texels whose alpha is below the cutoff are not there: for camera, secondary and shadow
    /// rays alike (glTF MASK, OBJ `map_d`).
    Mask {
        /// The alpha below which a texel is cut out (glTF default 0.5).
        cutoff: f32,
    },
    /// Alpha is coverage (glTF BLEND): the surface takes alpha of the light and lets 1 − alpha
    /// pass straight through, without refraction.
    Blend,
}

/// Index of refraction assumed for a transparent material that gives none (OBJ without `Ni`): a
/// compromise between water (1.33) and glass (1.5).
pub const DEFAULT_REFRACTIVE_INDEX: f32 = 1.4;

/// glTF's index of refraction when a material has no KHR_materials_ior.
pub const GLTF_DEFAULT_IOR: f32 = 1.5;

/// Largest Blinn-Phong exponent a PBR roughness maps to (α ≈ 0.016): sharper highlights than
/// this are left to the mirror rays.
pub const MAX_PBR_SHININESS: f32 = 8192.0;

/// A texture as one material input uses it: the image, the texture-coordinate set, and the
/// coordinate transform (KHR_texture_transform).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into [`crate::scene::Scene::textures`].
    pub texture: u32,
    /// Texture-coordinate set: 0 (`TEXCOORD_0`) or 1 (`TEXCOORD_1`).
    pub tex_coord: u32,
    /// Applied to the coordinates before lookup.
    pub transform: UvTransform,
}

/// The channel a scalar map reads (MTL `-imfchan`; glTF fixes one per slot).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Red.
    Red,
    /// Green.
    Green,
    /// Blue.
    Blue,
    /// Alpha (MTL `m`, matte).
    Alpha,
    /// Rec. 709 luminance of red, green and blue (MTL `l`, the default of MTL scalar maps).
    Luminance,
}

impl Channel {
    /// The channel's value in a texel.
    #[inline]
    pub fn of(self, texel: Vec4) -> f32 {
        match self {
            Channel::Red => texel.x,
            Channel::Green => texel.y,
            Channel::Blue => texel.z,
            Channel::Alpha => texel.w,
            Channel::Luminance => crate::color::luminance(texel.truncate()),
        }
    }
}

/// One channel of a texture as a scalar material input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalarTexture {
    /// The texture and its coordinates.
    pub texture: TextureRef,
    /// The channel read.
    pub channel: Channel,
}

/// A tangent-space normal map (glTF `normalTexture`, MTL `norm`): linear RGB, green is +Y
/// (OpenGL's convention).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalMap {
    /// The map.
    pub texture: TextureRef,
    /// Scales the map's X and Y.
    pub scale: f32,
}

/// A height map that tilts the shading normal (MTL `bump`/`map_Bump`): the surface is
/// displaced along its normal by `multiplier` × height world units (pbrt's and Mitsuba's
/// bump mapping; Blender's Bump node at distance 1), so the tilt depends on how large the
/// texture is laid out in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BumpMap {
    /// The heights (linear, 0–1).
    pub height: ScalarTexture,
    /// MTL `-bm`: world units of displacement per unit of height.
    pub multiplier: f32,
}

/// The per-texel inputs of a classic (Phong) MTL material beyond `map_Kd`: each multiplies the
/// material's own value, as in the MTL specification.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PhongMaps {
    /// `map_Ks`: sRGB, multiplies `Ks`.
    pub specular: Option<TextureRef>,
    /// `map_Ns`: scalar, multiplies the shininess.
    pub shininess: Option<ScalarTexture>,
    /// `map_Ke`: sRGB, multiplies `Ke`.
    pub emission: Option<TextureRef>,
}

impl PhongMaps {
    /// How many textures a hit looks up.
    pub fn texture_count(&self) -> u64 {
        u64::from(self.specular.is_some()) + u64::from(self.shininess.is_some()) + u64::from(self.emission.is_some())
    }
}

/// The glTF metallic-roughness material: its factors and textures, mapped to Phong per texel
/// by [`PbrMaterial::phong`] when a hit is shaded.
#[derive(Clone, Debug, PartialEq)]
pub struct PbrMaterial {
    /// Linear RGBA base colour factor.
    pub base_color: Vec4,
    /// sRGB base colour texture (multiplies the factor and the vertex colour).
    pub base_color_texture: Option<TextureRef>,
    /// Metallic factor (0–1).
    pub metallic: f32,
    /// Perceptual roughness factor (0–1).
    pub roughness: f32,
    /// Multiplies the metallic factor (glTF: the metallic-roughness texture's blue channel;
    /// MTL `map_Pm`).
    pub metallic_texture: Option<ScalarTexture>,
    /// Multiplies the roughness factor (glTF: the metallic-roughness texture's green channel;
    /// MTL `map_Pr`).
    pub roughness_texture: Option<ScalarTexture>,
    /// Linear ambient-occlusion texture (red channel).
    pub occlusion_texture: Option<TextureRef>,
    /// How much of the occlusion applies: ambient × (1 + strength × (occlusion − 1)).
    pub occlusion_strength: f32,
    /// sRGB emissive texture (multiplies [`Material::emission`]).
    pub emissive_texture: Option<TextureRef>,
    /// KHR_materials_specular `specularFactor`: scales the dielectric reflection only.
    pub specular_factor: f32,
    /// KHR_materials_specular `specularColorFactor`: tints the dielectric reflection only.
    pub specular_color: Vec3,
    /// KHR_materials_clearcoat `clearcoatFactor` (MTL `Pc`): the strength of a clear,
    /// index-1.5 layer over the base.
    pub clearcoat: f32,
    /// Multiplies the clearcoat factor (red channel).
    pub clearcoat_texture: Option<ScalarTexture>,
    /// KHR_materials_clearcoat `clearcoatRoughnessFactor` (MTL `Pcr`).
    pub clearcoat_roughness: f32,
    /// Multiplies the clearcoat roughness (green channel).
    pub clearcoat_roughness_texture: Option<ScalarTexture>,
    /// KHR_materials_unlit: the base colour is emitted as it is, no light is computed.
    pub unlit: bool,
}

impl Default for PbrMaterial {
    /// glTF's defaults: white, fully metallic, fully rough, no textures.
    fn default() -> Self {
        PbrMaterial {
            base_color: Vec4::ONE,
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_texture: None,
            roughness_texture: None,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive_texture: None,
            specular_factor: 1.0,
            specular_color: Vec3::ONE,
            clearcoat: 0.0,
            clearcoat_texture: None,
            clearcoat_roughness: 0.0,
            clearcoat_roughness_texture: None,
            unlit: false,
        }
    }
}

/// The Phong parameters one texel of a [`PbrMaterial`] maps to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PbrPhong {
    /// Lambert reflectance.
    pub diffuse: Vec3,
    /// Reflectance of the energy-normalised Blinn-Phong lobe lit by the lights.
    pub specular: Vec3,
    /// The lobe's exponent.
    pub shininess: f32,
    /// Normal-incidence reflectance of the mirror part (traced by reflection rays; Fresnel
    /// raises it towards grazing angles).
    pub mirror: Vec3,
    /// Reflectance for the uniform ambient light: what the lobes that the lights reach reflect
    /// of light from every direction (diffuse + lobe; the mirror part sees the scene instead).
    pub ambient: Vec3,
    /// The share of F0 given to the mirror, (1 − roughness)².
    pub smoothness: f32,
}

impl PbrPhong {
    /// The mirror reflectance seen at `cos_theta` between the normal and the viewer: Schlick's
    /// Fresnel on the mirror's share of F0, rising to `smoothness` at grazing angles.
    pub fn mirror_at(&self, cos_theta: f32) -> Vec3 {
        let k = (1.0 - cos_theta.clamp(0.0, 1.0)).powi(5);
        self.mirror + (Vec3::splat(self.smoothness) - self.mirror) * k
    }
}

impl PbrMaterial {
    /// How many textures a hit looks up (base colour, metallic, roughness, occlusion,
    /// emission, clearcoat; one when metallic and roughness share a texture; the normal map
    /// is counted apart).
    pub fn texture_count(&self) -> u64 {
        let colors = [
            &self.base_color_texture,
            &self.occlusion_texture,
            &self.emissive_texture,
        ];
        let scalars = [
            &self.metallic_texture,
            &self.roughness_texture,
            &self.clearcoat_texture,
            &self.clearcoat_roughness_texture,
        ];
        let shared = match (&self.metallic_texture, &self.roughness_texture) {
            (Some(m), Some(r)) if m.texture == r.texture => 1,
            _ => 0,
        };
        (colors.iter().filter(|t| t.is_some()).count() + scalars.iter().filter(|t| t.is_some()).count()) as u64 - shared
    }

    /// Maps base colour, metallic and roughness (one texel's, after textures) to Phong, for a
    /// material of index of refraction `ior`:
    ///
    /// - specular colour at normal incidence F0 = mix(F0_dielectric, base, metallic), where
    ///   F0_dielectric = ((ior − 1)/(ior + 1))² × specularColor × specularFactor (0.04 for
    ///   glass-like 1.5): a metal reflects in its base colour, a dielectric about 4%, white;
    /// - diffuse = base × (1 − metallic) × (1 − F0_dielectric): the light a dielectric reflects
    ///   at its surface does not also enter it;
    /// - F0 is split between mirror rays and a normalised Blinn-Phong lobe by smoothness:
    ///   mirror = F0 × (1 − roughness)², lobe = F0 − mirror, with exponent 2/α² − 2 for
    ///   α = roughness² (Walter et al.'s Beckmann-to-Phong match), at most
    ///   [`MAX_PBR_SHININESS`].
    ///
    /// So a smooth metal is a mirror of its base colour; a rough one a broad lobe in its base
    /// colour (at roughness 1 the exponent is 0 and the lobe is Lambert-shaped); a rough
    /// dielectric is Lambert with albedo base × 0.96 + 0.04. Nothing but a black base colour
    /// makes it black.
    pub fn phong(&self, base: Vec3, metallic: f32, roughness: f32, ior: f32) -> PbrPhong {
        let metallic = metallic.clamp(0.0, 1.0);
        let roughness = roughness.clamp(0.0, 1.0);
        let f0_ior = ((ior - 1.0) / (ior + 1.0)).powi(2);
        let f0_dielectric = (Vec3::splat(f0_ior) * self.specular_color).min(Vec3::ONE) * self.specular_factor;
        let f0 = f0_dielectric.lerp(base, metallic);
        let diffuse = base * (1.0 - metallic) * (Vec3::ONE - f0_dielectric);
        let smoothness = (1.0 - roughness) * (1.0 - roughness);
        let mirror = f0 * smoothness;
        let specular = f0 - mirror;
        let alpha = roughness * roughness;
        let shininess = if alpha > 0.0 {
            (2.0 / (alpha * alpha) - 2.0).clamp(0.0, MAX_PBR_SHININESS)
        } else {
            MAX_PBR_SHININESS
        };
        PbrPhong {
            diffuse,
            specular,
            shininess,
            mirror,
            ambient: diffuse + specular,
            smoothness,
        }
    }
}

/// The original method's reflectivity estimate from the OpenGL shininess (0–128) alone: zero in
/// the lower half of the range, growing quadratically over the upper half to 1 (a perfect
/// mirror) at 128.
pub fn reflectivity_from_shininess(shininess: f32) -> f32 {
    let s = shininess.clamp(0.0, 128.0);
    if s <= 64.0 {
        0.0
    } else {
        ((s - 64.0) / 64.0).powi(2)
    }
}

/// A Phong-style material as ordinary interactive-graphics files describe it.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name from the file.
    pub name: String,
    /// Ambient reflectance (MTL `Ka`).
    pub ambient: Vec3,
    /// Diffuse reflectance (MTL `Kd`, glTF base colour).
    pub diffuse: Vec3,
    /// Specular reflectance (MTL `Ks`).
    pub specular: Vec3,
    /// Emitted colour (MTL `Ke`, glTF emissive).
    pub emission: Vec3,
    /// Phong exponent in OpenGL's 0–128 range (MTL `Ns` 0–1000 is scaled by 128/1000).
    pub shininess: f32,
    /// 1 = opaque, 0 = fully transparent (MTL `d`, or `1 - Tr`).
    pub opacity: f32,
    /// Index of refraction when the file gives one (MTL `Ni`, KHR_materials_ior).
    pub refractive_index: Option<f32>,
    /// Mirror-reflection colour and strength when the file gives one (annotation).
    pub reflective_color: Option<Vec3>,
    /// Whether surfaces with this material block shadow rays.
    pub cast_shadow: bool,
    /// MTL illumination model, if given.
    pub illum: Option<u32>,
    /// Index into [`crate::scene::Scene::textures`] of the diffuse (base colour) texture.
    pub diffuse_texture: Option<u32>,
    /// Texture-coordinate transform applied before lookup (KHR_texture_transform).
    pub uv_transform: UvTransform,
    /// How the diffuse texture is applied.
    pub texture_mode: TextureMode,
    /// The colour `Blend` mode blends towards.
    pub blend_color: Vec3,
    /// How alpha is used (only a material with an alpha source, a glTF base colour, has one).
    pub alpha_mode: AlphaMode,
    /// Whether back faces are seen. false (glTF `doubleSided: false`): camera and secondary
    /// rays pass through an opaque back face as if it were not there; shadow rays are still
    /// stopped, from either side, so a closed single-sided mesh casts its shadow.
    pub double_sided: bool,
    /// The glTF metallic-roughness inputs, for materials that have them: the hit is then shaded
    /// from these per texel (energy-normalised lobe) instead of from the Phong fields above,
    /// which hold the untextured equivalent.
    pub pbr: Option<PbrMaterial>,
    /// Per-texel inputs of a Phong material beyond the diffuse texture (MTL maps).
    pub phong_maps: Option<Box<PhongMaps>>,
    /// Tangent-space normal map.
    pub normal_map: Option<NormalMap>,
    /// Height map (applied when there is no normal map).
    pub bump_map: Option<BumpMap>,
    /// A scalar alpha map (MTL `map_d`) used by the alpha mode in place of the base colour's
    /// alpha.
    pub alpha_map: Option<ScalarTexture>,
    /// Beer-Lambert absorption per world unit of the volume inside a transparent material
    /// (KHR_materials_volume: −ln(attenuationColor) / attenuationDistance): light that travels
    /// d inside keeps exp(−absorption × d), for camera, secondary and shadow rays. Zero for a
    /// clear material.
    pub absorption: Vec3,
}

impl Material {
    /// True when light passes through (opacity below 1).
    pub fn is_transparent(&self) -> bool {
        self.opacity < 1.0
    }

    /// True when camera and secondary rays go through its back faces: single-sided and opaque
    /// (a transmissive surface's back faces stay, since refracted light leaves through them).
    pub fn culls_back_faces(&self) -> bool {
        !self.double_sided && !self.is_transparent()
    }

    /// True when rays may go through its surface as if it were not there: through back faces
    /// it culls, or where an alpha mask cuts it out. Acceleration backends consult a query's
    /// hit filter on such surfaces only.
    pub fn lets_rays_pass(&self) -> bool {
        self.culls_back_faces() || matches!(self.alpha_mode, AlphaMode::Mask { .. })
    }

    /// Mirror reflectance of the opaque part: the `reflectiveColor` annotation when given, else
    /// [`reflectivity_from_shininess`] × the specular colour (a surface without a specular
    /// highlight does not mirror).
    pub fn mirror_reflectance(&self) -> Vec3 {
        self.reflective_color
            .unwrap_or_else(|| self.specular * reflectivity_from_shininess(self.shininess))
    }

    /// KHR_materials_volume's absorption coefficient for light keeping `color` of itself after
    /// `distance` (zero for an infinite distance).
    pub fn absorption_for(color: Vec3, distance: f32) -> Vec3 {
        if distance.is_finite() && distance > 0.0 {
            -color.clamp(Vec3::splat(1e-6), Vec3::ONE).map(f32::ln) / distance
        } else {
            Vec3::ZERO
        }
    }

    /// The index of refraction: the file's (or annotation's), else [`DEFAULT_REFRACTIVE_INDEX`].
    pub fn index_of_refraction(&self) -> f32 {
        self.refractive_index.unwrap_or(DEFAULT_REFRACTIVE_INDEX)
    }
}

impl Default for Material {
    /// OpenGL's default material: grey ambient/diffuse, no specular, opaque.
    fn default() -> Self {
        Material {
            name: String::from("default"),
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            emission: Vec3::ZERO,
            shininess: 0.0,
            opacity: 1.0,
            refractive_index: None,
            reflective_color: None,
            cast_shadow: true,
            illum: None,
            diffuse_texture: None,
            uv_transform: UvTransform::IDENTITY,
            texture_mode: TextureMode::Modulate,
            blend_color: Vec3::ZERO,
            alpha_mode: AlphaMode::Opaque,
            double_sided: true,
            pbr: None,
            phong_maps: None,
            normal_map: None,
            bump_map: None,
            alpha_map: None,
            absorption: Vec3::ZERO,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflectivity_estimate_follows_the_original_rule() {
        assert_eq!(reflectivity_from_shininess(0.0), 0.0);
        assert_eq!(reflectivity_from_shininess(64.0), 0.0);
        assert!(
            (reflectivity_from_shininess(96.0) - 0.25).abs() < 1e-7,
            "half-way up is (1/2)²"
        );
        assert_eq!(reflectivity_from_shininess(128.0), 1.0);
        assert_eq!(reflectivity_from_shininess(500.0), 1.0, "clamped");
        let m = Material {
            specular: Vec3::splat(0.5),
            shininess: 112.0,
            ..Material::default()
        };
        assert!((m.mirror_reflectance() - Vec3::splat(0.5 * 0.5625)).length() < 1e-6);
        let annotated = Material {
            reflective_color: Some(Vec3::new(0.1, 0.2, 0.3)),
            ..m
        };
        assert_eq!(
            annotated.mirror_reflectance(),
            Vec3::new(0.1, 0.2, 0.3),
            "annotation wins"
        );
        let glass = Material {
            opacity: 0.1,
            ..Material::default()
        };
        assert_eq!(glass.index_of_refraction(), DEFAULT_REFRACTIVE_INDEX);
        const { assert!(DEFAULT_REFRACTIVE_INDEX > 1.33 && DEFAULT_REFRACTIVE_INDEX < 1.5) };
    }

    #[test]
    fn uv_transform_matches_khr_texture_transform() {
        let t = UvTransform::from_offset_rotation_scale(
            Vec2::new(0.5, 0.25),
            std::f32::consts::FRAC_PI_2,
            Vec2::new(2.0, 3.0),
        );
        // Scale, then rotate (glTF's rotation matrix [c s; -s c] acting on (2, 0) gives (0, -2)), then offset.
        let uv = t.apply(Vec2::new(1.0, 0.0));
        assert!((uv - Vec2::new(0.5, -1.75)).length() < 1e-6, "{uv}");
        assert!((t.area_scale() - 6.0).abs() < 1e-5);
    }
}
