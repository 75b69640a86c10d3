//! Reflection, refraction and Fresnel: the optics of a Whitted ray tracer.
//!
//! Conventions: `d` is the incoming unit direction (towards the surface), `n` the unit normal on
//! the side `d` arrives from (`d·n < 0`), `eta = n_incident / n_transmitted`.

use glam::Vec3;

/// Law of reflection: r = d − 2(d·n)n.
#[inline]
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - 2.0 * d.dot(n) * n
}

/// Snell's law in vector form; `None` on total internal reflection (sin θt > 1).
#[inline]
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(eta * d + (eta * cos_i - cos_t) * n)
}

/// The critical angle (radians) from a medium of index `n_from` into `n_to`, if any.
pub fn critical_angle(n_from: f32, n_to: f32) -> Option<f32> {
    (n_from > n_to).then(|| (n_to / n_from).asin())
}

/// Which Fresnel formula weights reflection against refraction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FresnelModel {
    /// Schlick's approximation (default).
    #[default]
    Schlick,
    /// The exact Fresnel equations for unpolarised light.
    Exact,
}

impl std::str::FromStr for FresnelModel {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "schlick" => Ok(FresnelModel::Schlick),
            "exact" => Ok(FresnelModel::Exact),
            other => Err(crate::Error::Invalid(format!(
                "unknown Fresnel model {other:?}; expected schlick or exact"
            ))),
        }
    }
}

impl std::fmt::Display for FresnelModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FresnelModel::Schlick => "schlick",
            FresnelModel::Exact => "exact",
        })
    }
}

/// Reflectance R at a dielectric interface for incidence cosine `cos_i` (≥ 0) going from index
/// `n_i` into `n_t`; the transmittance is `1 − R` (total internal reflection gives R = 1).
pub fn fresnel(model: FresnelModel, cos_i: f32, n_i: f32, n_t: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = n_i / n_t;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    match model {
        FresnelModel::Schlick => {
            let r0 = ((n_i - n_t) / (n_i + n_t)).powi(2);
            // Going into a lower index, Schlick's formula needs the transmitted angle.
            let c = if n_i > n_t { cos_t } else { cos_i };
            r0 + (1.0 - r0) * (1.0 - c).powi(5)
        }
        FresnelModel::Exact => {
            let rs = (n_i * cos_i - n_t * cos_t) / (n_i * cos_i + n_t * cos_t);
            let rp = (n_t * cos_i - n_i * cos_t) / (n_t * cos_i + n_i * cos_t);
            0.5 * (rs * rs + rp * rp)
        }
    }
}

/// Schlick's approximation for a coloured reflector with normal-incidence reflectance `f0`.
pub fn schlick_color(f0: Vec3, cos_i: f32) -> Vec3 {
    f0 + (Vec3::ONE - f0) * (1.0 - cos_i.clamp(0.0, 1.0)).powi(5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflection_by_hand() {
        let d = Vec3::new(1.0, -1.0, 0.0).normalize();
        let r = reflect(d, Vec3::Y);
        assert!((r - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
        // Normal incidence reflects straight back; the angle to the normal is preserved.
        assert!((reflect(-Vec3::Z, Vec3::Z) - Vec3::Z).length() < 1e-7);
        let d = Vec3::new(0.3, -0.8, 0.5).normalize();
        let n = Vec3::new(0.1, 1.0, -0.2).normalize();
        assert!((reflect(d, n).dot(n) + d.dot(n)).abs() < 1e-6);
    }

    #[test]
    fn refraction_obeys_snell() {
        // 45° from air into glass: sin θt = sin 45° / 1.5.
        let d = Vec3::new(1.0, -1.0, 0.0).normalize();
        let t = refract(d, Vec3::Y, 1.0 / 1.5).unwrap();
        assert!((t.length() - 1.0).abs() < 1e-6);
        let sin_t = t.x; // the tangential component
        assert!((sin_t - (45f32.to_radians().sin() / 1.5)).abs() < 1e-6);
        assert!(t.y < 0.0, "continues through the surface");
        // Hand-computed: t = (0.4714045, -0.8819171, 0).
        assert!((t - Vec3::new(0.471_404_5, -0.881_917_1, 0.0)).length() < 1e-6, "{t}");
        // Normal incidence passes straight through.
        assert!((refract(-Vec3::Y, Vec3::Y, 1.0 / 1.33).unwrap() + Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn total_internal_reflection_beyond_the_critical_angle() {
        let crit = critical_angle(1.5, 1.0).unwrap();
        assert!((crit - (1.0f32 / 1.5).asin()).abs() < 1e-7);
        assert!((crit.to_degrees() - 41.810_31).abs() < 1e-3);
        assert!(critical_angle(1.0, 1.5).is_none());
        let at = |deg: f32| Vec3::new(deg.to_radians().sin(), -deg.to_radians().cos(), 0.0);
        assert!(refract(at(crit.to_degrees() - 0.05), Vec3::Y, 1.5).is_some());
        assert!(refract(at(crit.to_degrees() + 0.05), Vec3::Y, 1.5).is_none());
        for model in [FresnelModel::Schlick, FresnelModel::Exact] {
            assert_eq!(fresnel(model, (crit + 0.01).cos(), 1.5, 1.0), 1.0);
        }
    }

    #[test]
    fn fresnel_closed_forms_and_energy() {
        // Normal incidence: R = ((n1-n2)/(n1+n2))² for both models: 0.04 for glass.
        for model in [FresnelModel::Schlick, FresnelModel::Exact] {
            assert!((fresnel(model, 1.0, 1.0, 1.5) - 0.04).abs() < 1e-6);
            assert!(
                (fresnel(model, 0.0, 1.0, 1.5) - 1.0).abs() < 1e-6,
                "grazing incidence reflects all"
            );
            for i in 0..=100 {
                let c = i as f32 / 100.0;
                let r = fresnel(model, c, 1.0, 1.5);
                let t = 1.0 - r;
                assert!((0.0..=1.0).contains(&r) && (r + t - 1.0).abs() < 1e-7);
            }
        }
        // Brewster's angle: the exact p-polarised reflectance vanishes, so R = Rs/2 there.
        let brewster = 1.5f32.atan();
        let (ci, n1, n2) = (brewster.cos(), 1.0f32, 1.5f32);
        let ct = (1.0 - (n1 / n2 * brewster.sin()).powi(2)).sqrt();
        let rs = ((n1 * ci - n2 * ct) / (n1 * ci + n2 * ct)).powi(2);
        assert!((fresnel(FresnelModel::Exact, ci, n1, n2) - 0.5 * rs).abs() < 1e-6);
    }

    #[test]
    fn schlick_tracks_exact_at_small_contrast_and_departs_at_large() {
        // Largest |Schlick − exact| for incidence angles up to `max_deg`.
        let max_diff = |n2: f32, max_deg: u32| {
            (0..=max_deg * 10)
                .map(|tenth| {
                    let c = (tenth as f32 / 10.0).to_radians().cos();
                    (fresnel(FresnelModel::Schlick, c, 1.0, n2) - fresnel(FresnelModel::Exact, c, 1.0, n2)).abs()
                })
                .fold(0.0f32, f32::max)
        };
        let small = max_diff(1.1, 45);
        let glass = max_diff(1.5, 45);
        let large = max_diff(8.0, 45);
        assert!(small < 1e-3, "index 1.1: {small}");
        assert!(glass < 1e-2, "index 1.5: {glass}");
        assert!(large > 5.0 * small && large > 8e-3, "index 8: {large}");
        // Towards grazing incidence Schlick departs even at small contrast (0.13 at 75° for
        // n = 1.1), which is why the exact formula is offered.
        assert!(max_diff(1.1, 75) > 0.1);
    }
}
