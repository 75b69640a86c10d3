//! rayme's one material type: OpenGL/Phong parameters plus the ray-tracing annotations.

use glam::Vec3;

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
    /// Path of the diffuse texture image (MTL `map_Kd`, glTF base colour texture URI).
    pub diffuse_texture: Option<String>,
    /// How the diffuse texture is applied.
    pub texture_mode: TextureMode,
    /// The colour `Blend` mode blends towards.
    pub blend_color: Vec3,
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
            texture_mode: TextureMode::Modulate,
            blend_color: Vec3::ZERO,
        }
    }
}
