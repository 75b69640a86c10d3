//! OpenGL-style lights: directional, point and spot, with per-term colours and attenuation.

use glam::Vec3;

/// Where a light is and how it spreads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Parallel light travelling along `direction` (unit, world space).
    Directional {
        /// Direction the light travels in.
        direction: Vec3,
    },
    /// Light radiating from a point.
    Point {
        /// World-space position.
        position: Vec3,
    },
    /// A point light restricted to a cone.
    Spot {
        /// World-space position.
        position: Vec3,
        /// Unit axis of the cone.
        direction: Vec3,
        /// Half-angle of the cone in degrees (OpenGL `GL_SPOT_CUTOFF`, 0–90).
        cutoff_deg: f32,
        /// Falloff exponent towards the edge (OpenGL `GL_SPOT_EXPONENT`, 0–128).
        exponent: f32,
    },
}

/// A light with OpenGL's ambient/diffuse/specular colours and attenuation terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    /// Name from the file.
    pub name: String,
    /// Its placement and spread.
    pub kind: LightKind,
    /// Ambient contribution.
    pub ambient: Vec3,
    /// Diffuse contribution.
    pub diffuse: Vec3,
    /// Specular contribution.
    pub specular: Vec3,
    /// Constant, linear and quadratic attenuation coefficients.
    pub attenuation: [f32; 3],
    /// Distance beyond which the light has no effect (glTF `range`), if any.
    pub range: Option<f32>,
    /// Radius of a point or spot light's sphere, in world units: 0 is a point (hard shadows);
    /// above 0 the light keeps its intensity and casts soft shadows.
    pub radius: f32,
    /// Angular diameter in degrees of the disc a directional light is seen as (the sun's is
    /// 0.53): 0 is parallel light (hard shadows).
    pub angular_diameter_deg: f32,
}

impl Light {
    /// A white point light with no attenuation, the OpenGL default for `GL_LIGHT0`.
    pub fn point(position: Vec3, color: Vec3) -> Light {
        Light {
            name: String::new(),
            kind: LightKind::Point { position },
            ambient: Vec3::ZERO,
            diffuse: color,
            specular: color,
            attenuation: [1.0, 0.0, 0.0],
            range: None,
            radius: 0.0,
            angular_diameter_deg: 0.0,
        }
    }

    /// True for a light with a size (a sphere, or a directional light's disc): its shadows are
    /// soft, sampled over the solid angle it covers.
    pub fn has_size(&self) -> bool {
        match self.kind {
            LightKind::Directional { .. } => self.angular_diameter_deg > 0.0,
            LightKind::Point { .. } | LightKind::Spot { .. } => self.radius > 0.0,
        }
    }

    /// Position of a point or spot light (`None` for a directional light).
    pub fn position(&self) -> Option<Vec3> {
        match self.kind {
            LightKind::Directional { .. } => None,
            LightKind::Point { position } | LightKind::Spot { position, .. } => Some(position),
        }
    }
}
