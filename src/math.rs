//! Shared geometric utilities: rays, bounding boxes, orthonormal frames.

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

/// A ray segment `origin + t * direction` for `t` in `[t_min, t_max]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Its direction (unit length for camera, shadow and secondary rays).
    pub direction: Vec3,
    /// Start of the valid segment.
    pub t_min: f32,
    /// End of the valid segment (`f32::INFINITY` for an unbounded ray).
    pub t_max: f32,
}

impl Ray {
    /// An unbounded ray starting at `origin`.
    pub fn new(origin: Vec3, direction: Vec3) -> Ray {
        Ray {
            origin,
            direction,
            t_min: 0.0,
            t_max: f32::INFINITY,
        }
    }

    /// A ray limited to `t` in `[0, t_max]`.
    pub fn segment(origin: Vec3, direction: Vec3, t_max: f32) -> Ray {
        Ray {
            origin,
            direction,
            t_min: 0.0,
            t_max,
        }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.direction
    }
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds3 {
    /// Minimum corner.
    pub min: Vec3,
    /// Maximum corner.
    pub max: Vec3,
}

impl Default for Bounds3 {
    fn default() -> Self {
        Bounds3::EMPTY
    }
}

impl Bounds3 {
    /// The empty box (union identity).
    pub const EMPTY: Bounds3 = Bounds3 {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// True when the box contains no point.
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// Grows the box to contain `p`.
    pub fn include(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// The union of two boxes.
    pub fn union(&self, other: &Bounds3) -> Bounds3 {
        Bounds3 {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The box's centre.
    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// The length of the box's diagonal.
    pub fn diagonal(&self) -> f32 {
        if self.is_empty() {
            0.0
        } else {
            (self.max - self.min).length()
        }
    }

    /// The box around the eight transformed corners of this one.
    pub fn transformed(&self, m: &Mat4) -> Bounds3 {
        if self.is_empty() {
            return *self;
        }
        let mut out = Bounds3::EMPTY;
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            );
            out.include(m.transform_point3(c));
        }
        out
    }
}

/// A right-handed orthonormal basis around a unit vector `n` (Duff et al. 2017, branchless).
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A 32-bit integer hash (lowbias32) used for seeded, reproducible sampling.
#[inline]
pub fn hash32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Maps a hash to a float in [0, 1).
#[inline]
pub fn unit_float(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// A cosine-distributed direction about the unit normal `n` from two uniforms in [0, 1).
pub fn cosine_direction(n: Vec3, u1: f32, u2: f32) -> Vec3 {
    let (t, b) = orthonormal_basis(n);
    let r = u1.sqrt();
    let phi = std::f32::consts::TAU * u2;
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt()).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal_for_many_normals() {
        for i in 0..1000u32 {
            let n = Vec3::new(
                unit_float(hash32(3 * i)) - 0.5,
                unit_float(hash32(3 * i + 1)) - 0.5,
                unit_float(hash32(3 * i + 2)) - 0.5,
            )
            .normalize();
            let (t, b) = orthonormal_basis(n);
            assert!((t.length() - 1.0).abs() < 1e-5 && (b.length() - 1.0).abs() < 1e-5);
            assert!(t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5 && t.dot(b).abs() < 1e-5);
            assert!((t.cross(b) - n).length() < 1e-4, "right-handed");
        }
    }

    #[test]
    fn cosine_directions_have_cosine_mean() {
        // E[cos θ] for a cosine-weighted hemisphere is 2/3.
        let n = Vec3::new(0.3, -0.5, 0.8).normalize();
        let count = 20000u32;
        let mean: f32 = (0..count)
            .map(|i| cosine_direction(n, unit_float(hash32(2 * i)), unit_float(hash32(2 * i + 1))).dot(n))
            .sum::<f32>()
            / count as f32;
        assert!((mean - 2.0 / 3.0).abs() < 0.01, "mean cos {mean}");
    }

    #[test]
    fn transformed_bounds_contain_transformed_corners() {
        let b = Bounds3 {
            min: Vec3::new(-1.0, 0.0, 2.0),
            max: Vec3::new(1.0, 3.0, 4.0),
        };
        let m = Mat4::from_rotation_y(0.7) * Mat4::from_translation(Vec3::new(5.0, 0.0, 0.0));
        let t = b.transformed(&m);
        let p = m.transform_point3(Vec3::new(1.0, 3.0, 4.0));
        assert!(p.cmpge(t.min - 1e-5).all() && p.cmple(t.max + 1e-5).all());
        assert!(Bounds3::EMPTY.is_empty() && !b.is_empty());
    }
}
