//! Uniform sampling of the solid angle a triangle subtends (Arvo 1995, "Stratified sampling of
//! spherical triangles"): directions from a point spread evenly over the spherical triangle
//! that the triangle's corners project to, so a nearby emitter's samples carry equal weight
//! instead of the 1/d² spread that sampling its area gives.

use glam::Vec3;

/// Below this many steradians a triangle is treated as degenerate: the sampling's angles are
/// then too close to each other for single precision.
const MIN_SOLID_ANGLE: f32 = 1e-5;

/// The spherical triangle of a triangle seen from a point: its corners' unit directions, the
/// angle at its first corner, the cosine of the arc between its first two corners, and its
/// area (the solid angle).
#[derive(Clone, Copy, Debug)]
pub(super) struct SphericalTriangle {
    a: Vec3,
    b: Vec3,
    c: Vec3,
    alpha: f32,
    cos_c: f32,
    /// Solid angle in steradians.
    pub(super) solid_angle: f32,
}

impl SphericalTriangle {
    /// The spherical triangle of corners `corners` seen from `p`; `None` when it is degenerate
    /// (`p` in the triangle's plane or on a corner, or rounding leaves no area).
    pub(super) fn new(p: Vec3, corners: [Vec3; 3]) -> Option<SphericalTriangle> {
        let [a, b, c] = corners.map(|q| (q - p).try_normalize());
        let (a, b, c) = (a?, b?, c?);
        // The angle at A between the great circles to B and to C: that of their planes' normals.
        let ab = a.cross(b).try_normalize()?;
        let ac = a.cross(c).try_normalize()?;
        let alpha = ab.dot(ac).clamp(-1.0, 1.0).acos();
        // The area by Van Oosterom and Strackee's formula, which does not cancel as the angle
        // sum α + β + γ − π does, and is 0 for a point in the triangle's plane.
        let solid_angle = 2.0 * a.dot(b.cross(c)).abs().atan2(1.0 + a.dot(b) + b.dot(c) + c.dot(a));
        if !(solid_angle > MIN_SOLID_ANGLE && solid_angle.is_finite()) {
            return None;
        }
        Some(SphericalTriangle {
            a,
            b,
            c,
            alpha,
            cos_c: a.dot(b),
            solid_angle,
        })
    }

    /// The unit direction that `(u1, u2)` (each in [0, 1)) maps to, uniform over the solid
    /// angle: `u1` picks the sub-triangle of the area it names, `u2` the point along the arc
    /// from the second corner to its far edge.
    pub(super) fn sample(&self, [u1, u2]: [f32; 2]) -> Vec3 {
        let (a, b) = (self.a, self.b);
        let sub_area = u1 * self.solid_angle;
        let (s, t) = (sub_area - self.alpha).sin_cos();
        let (sin_alpha, cos_alpha) = self.alpha.sin_cos();
        let u = t - cos_alpha;
        let v = s + sin_alpha * self.cos_c;
        let q = (((v * t - u * s) * cos_alpha - v) / ((v * s + u * t) * sin_alpha)).clamp(-1.0, 1.0);
        // The far corner of the sub-triangle, on the arc from A to C.
        let c_hat = q * a + (1.0 - q * q).max(0.0).sqrt() * orthogonal_part(self.c, a);
        let z = 1.0 - u2 * (1.0 - c_hat.dot(b));
        (z * b + (1.0 - z * z).max(0.0).sqrt() * orthogonal_part(c_hat, b)).normalize()
    }
}

/// The unit part of `v` orthogonal to the unit vector `axis` (zero when `v` lies along it).
fn orthogonal_part(v: Vec3, axis: Vec3) -> Vec3 {
    (v - v.dot(axis) * axis).normalize_or_zero()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_octant_is_an_eighth_of_the_sphere_and_samples_fill_it_evenly() {
        let t = SphericalTriangle::new(Vec3::ZERO, [Vec3::X, Vec3::Y, Vec3::Z]).unwrap();
        assert!((t.solid_angle - std::f32::consts::FRAC_PI_2).abs() < 1e-5);
        // Uniform over the octant: every direction inside it, and each component's mean is
        // ∫ x dω / (π/2) over the octant = (π/4) / (π/2) = 1/2.
        let n = 1 << 12;
        let mut mean = Vec3::ZERO;
        for j in 0..n {
            let u = [0, 1].map(|d| sobol_burley::sample(j, d, 3));
            let w = t.sample(u);
            assert!(w.min_element() >= -1e-5 && (w.length() - 1.0).abs() < 1e-5, "{w}");
            mean += w / n as f32;
        }
        assert!((mean - Vec3::splat(0.5)).abs().max_element() < 2e-3, "{mean}");
    }

    #[test]
    fn a_small_triangle_subtends_the_closed_form_solid_angle() {
        // Van Oosterom & Strackee: tan(Ω/2) = |a·(b×c)| / (abc + (a·b)c + (a·c)b + (b·c)a).
        let exact = |p: Vec3, q: [Vec3; 3]| {
            let [a, b, c] = q.map(|v| (v - p).as_dvec3());
            let (la, lb, lc) = (a.length(), b.length(), c.length());
            let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
            2.0 * a.dot(b.cross(c)).abs().atan2(den)
        };
        let corners = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.1, 0.0, 1.0),
            Vec3::new(0.0, 0.1, 1.0),
        ];
        let t = SphericalTriangle::new(Vec3::ZERO, corners).unwrap();
        let expected = exact(Vec3::ZERO, corners);
        assert!(
            (f64::from(t.solid_angle) / expected - 1.0).abs() < 1e-3,
            "{} {expected}",
            t.solid_angle
        );
        assert!(SphericalTriangle::new(corners[0], corners).is_none(), "on a corner");
        assert!(
            SphericalTriangle::new(Vec3::new(5.0, 5.0, 1.0), corners).is_none(),
            "in its plane"
        );
        let far = corners.map(|c| c + Vec3::new(0.0, 0.0, 999.0));
        assert!(
            SphericalTriangle::new(Vec3::ZERO, far).is_none(),
            "too small to resolve"
        );
    }
}
