//! OpenGL's fixed-function light model, evaluated per light at a surface point, and the tests
//! that skip a light before any shadow ray is cast.

use super::shading_material::{ShadingMaterial, SpecularLobe};
use crate::scene::{Light, LightKind};
use glam::Vec3;

/// A light's attenuated intensity below this fraction of full scale counts as invisible.
pub const FAINT_LIGHT: f32 = 1.0 / 4096.0;

/// Why a light does not reach a point at all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unreachable {
    /// Farther than the light's range.
    OutOfRange,
    /// Outside a spot light's cone.
    OutsideCone,
    /// Attenuated below [`FAINT_LIGHT`].
    Faint,
}

/// How a light reaches a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightArrival {
    /// Unit direction from the point to the light.
    pub to_light: Vec3,
    /// Distance to the light (`f32::INFINITY` for directional lights).
    pub distance: f32,
    /// Light position, for point and spot lights.
    pub position: Option<Vec3>,
    /// OpenGL attenuation × spot factor.
    pub falloff: f32,
}

/// OpenGL's attenuation 1 / (constant + linear·d + quadratic·d²).
#[inline]
pub fn attenuation(coefficients: [f32; 3], d: f32) -> f32 {
    let [kc, kl, kq] = coefficients;
    1.0 / (kc + kl * d + kq * d * d)
}

/// OpenGL's spot factor with the cutoff given as its cosine.
#[inline]
fn spot_factor_cos(to_light: Vec3, axis: Vec3, cutoff_cos: f32, exponent: f32) -> f32 {
    let cos_angle = (-to_light).dot(axis);
    if cos_angle < cutoff_cos {
        0.0
    } else {
        cos_angle.max(0.0).powf(exponent)
    }
}

/// What [`arrive`] needs of a light that does not change from point to point, computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightConstants {
    /// Cosine of a spot light's cutoff angle (unused for other lights).
    pub cutoff_cos: f32,
    /// Largest channel of the ambient, diffuse and specular colours (for the faintness test).
    pub peak: f32,
}

impl LightConstants {
    /// The constants of `light`.
    pub fn of(light: &Light) -> LightConstants {
        let cutoff_cos = match light.kind {
            LightKind::Spot { cutoff_deg, .. } => cutoff_deg.to_radians().cos(),
            _ => -1.0,
        };
        let peak = light
            .diffuse
            .max_element()
            .max(light.specular.max_element())
            .max(light.ambient.max_element());
        LightConstants { cutoff_cos, peak }
    }
}

/// Where `light` comes from as seen from `p`, or why it cannot reach `p`.
#[cfg(test)]
pub fn arrive(light: &Light, p: Vec3) -> Result<LightArrival, Unreachable> {
    arrive_with(light, &LightConstants::of(light), p)
}

/// [`arrive`] with the light's constants computed beforehand (the renderer's path).
#[inline]
pub fn arrive_with(light: &Light, constants: &LightConstants, p: Vec3) -> Result<LightArrival, Unreachable> {
    let (to_light, distance, position, mut falloff) = match light.kind {
        LightKind::Directional { direction } => (-direction, f32::INFINITY, None, 1.0),
        LightKind::Point { position } | LightKind::Spot { position, .. } => {
            let d = position - p;
            let distance = d.length();
            if distance <= 0.0 || distance.is_nan() {
                // A light exactly at the point has no direction to shade with.
                return Err(Unreachable::Faint);
            }
            if light.range.is_some_and(|r| distance > r) {
                return Err(Unreachable::OutOfRange);
            }
            (
                d / distance,
                distance,
                Some(position),
                attenuation(light.attenuation, distance),
            )
        }
    };
    if let LightKind::Spot {
        direction, exponent, ..
    } = light.kind
    {
        let s = spot_factor_cos(to_light, direction, constants.cutoff_cos, exponent);
        if s == 0.0 {
            return Err(Unreachable::OutsideCone);
        }
        falloff *= s;
    }
    let peak = constants.peak;
    // NaN (0 × ∞ at a light on the surface) counts as faint too.
    if falloff * peak < FAINT_LIGHT || (falloff * peak).is_nan() {
        return Err(Unreachable::Faint);
    }
    Ok(LightArrival {
        to_light,
        distance,
        position,
        falloff,
    })
}

/// Unit direction from `p` towards `light`, whether or not the light reaches `p` (`None` for a
/// light exactly at `p`).
pub fn direction_to(light: &Light, p: Vec3) -> Option<Vec3> {
    match light.position() {
        None => match light.kind {
            LightKind::Directional { direction } => Some(-direction),
            _ => None,
        },
        Some(position) => (position - p).try_normalize(),
    }
}

/// Local (OpenGL) light at a hit, kept in two parts because only the first is textured:
/// emission + ambient + diffuse, and the specular highlight.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LocalLight {
    /// Emission, ambient and diffuse light (the texture modes apply to it).
    pub primary: Vec3,
    /// The specular highlight (added after the texture).
    pub specular: Vec3,
}

impl LocalLight {
    /// Both parts together.
    pub fn total(&self) -> Vec3 {
        self.primary + self.specular
    }
}

/// How a light that can reach a hit arrives there, before its shadow ray.
#[derive(Clone, Copy, Debug)]
pub struct Illumination {
    /// OpenGL attenuation × spot factor (0 when culling is off and the light cannot reach),
    /// times the weight of the shadow samples that a roulette kept.
    pub falloff: f32,
    /// Unit direction to the light.
    pub to_light: Vec3,
}

/// OpenGL's diffuse and specular terms of one light for unit normal `n`, unit view direction
/// `v` (towards the eye) and unit light direction `l`, before attenuation and shadowing:
/// diffuse = kd·Ld·max(N·L, 0); specular = ks·Ls·max(N·H, 0)^shininess with H = (L + V)/|L + V|
/// (OpenGL's half vector with a local viewer), and no specular where N·L ≤ 0; the
/// [`SpecularLobe::Normalized`] lobe also has the factor (shininess + 8)/8·(N·L). With
/// `skip_black_specular` the specular term of a black `ks` is not evaluated at all.
#[inline]
pub fn phong_terms(
    n: Vec3,
    v: Vec3,
    l: Vec3,
    light: &Light,
    material: &ShadingMaterial,
    skip_black_specular: bool,
) -> LocalLight {
    let n_dot_l = n.dot(l);
    if n_dot_l <= 0.0 {
        return LocalLight::default();
    }
    let diffuse = material.diffuse * light.diffuse * n_dot_l;
    let ks = material.specular;
    let specular = if skip_black_specular && ks == Vec3::ZERO {
        Vec3::ZERO
    } else {
        let h = (l + v).normalize_or_zero();
        let highlight = ks * light.specular * n.dot(h).max(0.0).powf(material.shininess);
        match material.lobe {
            SpecularLobe::OpenGl => highlight,
            SpecularLobe::Normalized => highlight * ((material.shininess + 8.0) / 8.0 * n_dot_l),
        }
    };
    LocalLight {
        primary: diffuse,
        specular,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(position: Vec3, attenuation: [f32; 3]) -> Light {
        Light {
            attenuation,
            ..Light::point(position, Vec3::ONE)
        }
    }

    #[test]
    fn attenuation_terms() {
        assert_eq!(attenuation([1.0, 0.0, 0.0], 7.0), 1.0);
        assert!((attenuation([0.0, 0.5, 0.0], 4.0) - 0.5).abs() < 1e-7);
        assert!((attenuation([0.0, 0.0, 1.0], 4.0) - 1.0 / 16.0).abs() < 1e-7);
        assert!((attenuation([1.0, 1.0, 1.0], 2.0) - 1.0 / 7.0).abs() < 1e-7);
    }

    #[test]
    fn range_cone_and_faintness_cull_lights() {
        let mut l = point(Vec3::new(0.0, 10.0, 0.0), [1.0, 0.0, 0.0]);
        l.range = Some(5.0);
        assert_eq!(arrive(&l, Vec3::ZERO), Err(Unreachable::OutOfRange));
        assert!(arrive(&l, Vec3::new(0.0, 6.0, 0.0)).is_ok());
        let faint = point(Vec3::new(0.0, 100.0, 0.0), [0.0, 0.0, 1.0]);
        assert_eq!(arrive(&faint, Vec3::ZERO), Err(Unreachable::Faint));
        let spot = Light {
            kind: LightKind::Spot {
                position: Vec3::new(0.0, 1.0, 0.0),
                direction: -Vec3::Y,
                cutoff_deg: 30.0,
                exponent: 2.0,
            },
            ..Light::point(Vec3::ZERO, Vec3::ONE)
        };
        // 29° off-axis is inside, 31° outside.
        let at = |deg: f32| Vec3::new(deg.to_radians().tan(), 0.0, 0.0);
        let inside = arrive(&spot, at(29.0)).unwrap();
        assert!((inside.falloff - 29f32.to_radians().cos().powi(2)).abs() < 1e-5);
        assert_eq!(arrive(&spot, at(31.0)), Err(Unreachable::OutsideCone));
        let sun = Light {
            kind: LightKind::Directional {
                direction: Vec3::new(0.0, -1.0, 0.0),
            },
            ..Light::point(Vec3::ZERO, Vec3::ONE)
        };
        let a = arrive(&sun, Vec3::new(5.0, 5.0, 5.0)).unwrap();
        assert_eq!((a.to_light, a.distance, a.falloff), (Vec3::Y, f32::INFINITY, 1.0));
    }

    #[test]
    fn phong_terms_by_hand() {
        let l = Light::point(Vec3::ZERO, Vec3::new(1.0, 0.5, 0.25));
        let n = Vec3::Y;
        let light_dir = Vec3::new(0.0, 1.0, 1.0).normalize();
        let view = Vec3::new(0.0, 1.0, -1.0).normalize(); // mirror direction: N·H = 1
        let mat = |diffuse: Vec3, lobe: SpecularLobe| ShadingMaterial {
            ambient: Vec3::ZERO,
            occlusion: 1.0,
            diffuse,
            specular: Vec3::ONE,
            shininess: 20.0,
            lobe,
            emission: Vec3::ZERO,
            mirror: Vec3::ZERO,
            coverage: 1.0,
        };
        let LocalLight {
            primary: d,
            specular: s,
        } = phong_terms(
            n,
            view,
            light_dir,
            &l,
            &mat(Vec3::splat(0.5), SpecularLobe::OpenGl),
            true,
        );
        let cos = 45f32.to_radians().cos();
        assert!((d - Vec3::new(0.5, 0.25, 0.125) * cos).length() < 1e-6);
        assert!((s - Vec3::new(1.0, 0.5, 0.25)).length() < 1e-5, "highlight peak");
        let LocalLight {
            primary: d2,
            specular: s2,
        } = phong_terms(
            n,
            view,
            light_dir,
            &l,
            &mat(Vec3::splat(0.5), SpecularLobe::Normalized),
            true,
        );
        assert_eq!(d2, d, "the lobe's shape leaves diffuse alone");
        assert!(
            (s2 - s * (28.0 / 8.0 * cos)).length() < 1e-5,
            "normalised peak (s + 8)/8 · N·L"
        );
        let LocalLight {
            primary: d,
            specular: s,
        } = phong_terms(n, view, -light_dir, &l, &mat(Vec3::ONE, SpecularLobe::OpenGl), true);
        assert_eq!((d, s), (Vec3::ZERO, Vec3::ZERO), "light below the horizon");
    }
}
