//! rayme's one material type: OpenGL/Phong parameters plus the ray-tracing annotations.

use glam::{Mat3, Vec2, Vec3};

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

/// Index of refraction assumed for a transparent material that gives none: a compromise between
/// water (1.33) and glass (1.5).
pub const DEFAULT_REFRACTIVE_INDEX: f32 = 1.4;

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
}

impl Material {
    /// True when light passes through (opacity below 1).
    pub fn is_transparent(&self) -> bool {
        self.opacity < 1.0
    }

    /// Mirror reflectance of the opaque part: the `reflectiveColor` annotation when given, else
    /// [`reflectivity_from_shininess`] × the specular colour (a surface without a specular
    /// highlight does not mirror).
    pub fn mirror_reflectance(&self) -> Vec3 {
        self.reflective_color
            .unwrap_or_else(|| self.specular * reflectivity_from_shininess(self.shininess))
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
