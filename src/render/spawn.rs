//! Spawning secondary and shadow rays without self-intersection: the origin is pushed off the
//! surface by the floating-point error bound of the hit point (pbrt's method), not by a fixed
//! epsilon, so the offset scales with the coordinates and vanishes where the point is exact.

use crate::math::Ray;
use glam::Vec3;

/// pbrt's γ(n) = nε/(1 − nε) with ε = 2⁻²⁴, the bound on n rounding errors.
#[inline]
pub const fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5;
    (n as f32 * e) / (1.0 - n as f32 * e)
}

/// `p` moved along `n` (towards the side `w` points to) by the projection of its error box
/// `p_error` onto `n`, then rounded one ulp further away.
#[inline(always)]
pub fn offset_origin(p: Vec3, p_error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(p_error);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = p + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = po[i].next_up();
        } else if offset[i] < 0.0 {
            po[i] = po[i].next_down();
        }
    }
    po
}

/// A ray leaving the surface point (`p`, `p_error`, geometric normal `ng`) along unit `dir`.
#[inline]
pub fn spawn_ray(p: Vec3, p_error: Vec3, ng: Vec3, dir: Vec3) -> Ray {
    Ray::new(offset_origin(p, p_error, ng, dir), dir)
}

/// Relative margin by which shadow rays stop short of a point light.
pub const SHADOW_EPSILON: f32 = 1e-4;

/// A shadow ray from the surface point towards `target`: unit direction, stopping short of the
/// target by [`SHADOW_EPSILON`] of the distance. Returns the ray and the full distance. When the
/// offset origin reaches or passes the target (a light within the point's error bound), the
/// ray is empty (`t_max = 0`): nothing can lie between them.
#[inline]
pub fn spawn_ray_to(p: Vec3, p_error: Vec3, ng: Vec3, target: Vec3) -> (Ray, f32) {
    let to_target = target - p;
    // The offset's side and the final check need only the sign of a dot product with the
    // direction to the target, which its length does not change: the unit direction is
    // worked out only for the empty ray, off the common path's chain of square roots.
    let side = if to_target == Vec3::ZERO { ng } else { to_target };
    let origin = offset_origin(p, p_error, ng, side);
    let d = target - origin;
    let dist = d.length();
    // `d.try_normalize()`, from the length already taken.
    let inverse = 1.0 / dist;
    if inverse.is_finite() && inverse > 0.0 {
        let dir = d * inverse;
        if dir.dot(side) > 0.0 {
            return (Ray::segment(origin, dir, dist * (1.0 - SHADOW_EPSILON)), dist);
        }
    }
    (Ray::segment(origin, to_target.try_normalize().unwrap_or(ng), 0.0), 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_moves_to_the_requested_side_and_scales_with_error() {
        let p = Vec3::new(1000.0, 2.0, 3.0);
        let err = Vec3::splat(1e-3);
        let n = Vec3::Y;
        let up = offset_origin(p, err, n, Vec3::new(0.3, 1.0, 0.0));
        let down = offset_origin(p, err, n, Vec3::new(0.3, -1.0, 0.0));
        assert!(up.y > p.y && down.y < p.y);
        assert!((up.y - p.y) >= 1e-3 && (up.y - p.y) < 1.1e-3);
        assert_eq!(up.x, p.x, "no offset along a tangent direction");
        // An exact point (zero error) still moves by one ulp, never stays on the surface.
        let exact = offset_origin(p, Vec3::ZERO, n, n);
        assert_eq!(exact.y, p.y, "zero error: zero offset");
        assert!(gamma(3) > 0.0 && gamma(3) < 2e-7);
    }

    #[test]
    fn shadow_rays_leave_on_the_targets_side_towards_it() {
        let (p, err) = (Vec3::new(2.0, 0.0, 1.0), Vec3::splat(1e-3));
        for target in [
            Vec3::new(5.0, 3.0, 1.0),
            Vec3::new(5.0, -3.0, 1.0),
            Vec3::new(2.0, -0.5, 1.0),
        ] {
            let (ray, dist) = spawn_ray_to(p, err, Vec3::Y, target);
            assert_eq!(ray.origin.y > p.y, target.y > p.y, "offset towards {target}");
            assert!(ray.origin.y != p.y, "the origin leaves the surface");
            let d = target - ray.origin;
            assert!((ray.direction - d.normalize()).length() < 1e-6);
            assert!((dist - d.length()).abs() < 1e-5 && ray.t_max < dist);
        }
        // The target at the point itself: an empty ray along the normal.
        let (ray, dist) = spawn_ray_to(p, err, Vec3::Y, p);
        assert_eq!((ray.t_max, dist, ray.direction), (0.0, 0.0, Vec3::Y));
    }

    #[test]
    fn shadow_rays_stop_short_of_the_light() {
        let (ray, dist) = spawn_ray_to(Vec3::ZERO, Vec3::splat(1e-6), Vec3::Y, Vec3::new(0.0, 10.0, 0.0));
        assert!((dist - 10.0).abs() < 1e-4);
        assert!(ray.t_max < dist && ray.t_max > dist * (1.0 - 2.0 * SHADOW_EPSILON));
        assert!((ray.direction.length() - 1.0).abs() < 1e-6);
        // A light inside the error bound: an empty but well-formed ray, never NaN.
        let (ray, dist) = spawn_ray_to(
            Vec3::new(1e6, 0.0, 0.0),
            Vec3::splat(0.5),
            Vec3::Y,
            Vec3::new(1e6, 0.25, 0.0),
        );
        assert!(ray.direction.is_finite() && ray.origin.is_finite());
        assert_eq!((ray.t_max, dist), (0.0, 0.0));
    }
}
