//! The material at one hit, as lighting uses it: Phong parameters after textures, vertex
//! colours and the metallic-roughness mapping (made by [`super::surface_material`]).

use glam::Vec3;

/// How a hit's specular lobe is shaped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecularLobe {
    /// OpenGL's Blinn-Phong highlight ks·Ls·(N·H)^s, as interactive-graphics files mean it.
    OpenGl,
    /// Energy-normalised Blinn-Phong ks·Ls·(s + 8)/8·(N·H)^s·(N·L) (the BRDF (s + 8)/(8π)
    /// (N·H)^s in OpenGL's units, where diffuse is kd·Ld·(N·L)): a rough lobe neither gains
    /// nor loses energy as its exponent changes. PBR materials use it.
    Normalized,
}

/// The material at one hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingMaterial {
    /// Reflectance for ambient light (after ambient occlusion).
    pub ambient: Vec3,
    /// The occlusion texture's factor (1 without one): it scales the ambient reflectance
    /// (already applied) and the light of the sky.
    pub occlusion: f32,
    /// Diffuse reflectance.
    pub diffuse: Vec3,
    /// Specular reflectance of the highlight lobe.
    pub specular: Vec3,
    /// The lobe's exponent.
    pub shininess: f32,
    /// The lobe's shape.
    pub lobe: SpecularLobe,
    /// Emitted radiance.
    pub emission: Vec3,
    /// Weight of the mirror ray of the opaque part (after opacity and the reflection scale).
    pub mirror: Vec3,
    /// The share of the hit the surface covers (BLEND alpha; 1 otherwise): the rest of the
    /// light passes straight through.
    pub coverage: f32,
}
