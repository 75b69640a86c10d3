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

    /// The box grown on every side by `relative` × (its largest extent plus its largest
    /// coordinate magnitude): enough that a single-precision slab test against it
    /// ([`Bounds3::may_be_hit_by`]) errs only towards "may hit" for rays that meet the
    /// original box. The empty box stays empty.
    pub fn padded(&self, relative: f32) -> Bounds3 {
        if self.is_empty() {
            return *self;
        }
        let scale = (self.max - self.min).max_element() + self.min.abs().max(self.max.abs()).max_element();
        let pad = Vec3::splat(relative * scale);
        Bounds3 {
            min: self.min - pad,
            max: self.max + pad,
        }
    }

    /// Whether the segment `[t_min, t_max]` of `ray` may meet the box (the slab test). A
    /// direction component of zero is handled by the infinities of its reciprocal; a
    /// non-finite ray answers "may hit", so callers that skip work on `false` stay correct.
    #[inline]
    pub fn may_be_hit_by(&self, ray: &Ray) -> bool {
        let inv = ray.direction.recip();
        let t0 = (self.min - ray.origin) * inv;
        let t1 = (self.max - ray.origin) * inv;
        let near = t0.min(t1).max_element().max(ray.t_min);
        let far = t0.max(t1).min_element().min(ray.t_max);
        near.partial_cmp(&far) != Some(std::cmp::Ordering::Greater)
    }

    /// Whether `p` lies in the box (boundary included).
    pub fn contains_point(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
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

/// Which independent scramble of the sample sequences a render draws (`--seed`): every
/// per-pixel (or per-position) seed of a sequence (camera positions, lens, lights, sky,
/// glossy lobes...) goes through [`SampleSeed::reseed`]. Seed 0, the default, leaves them as
/// they are; renders with different seeds have independent noise of the same distribution, so
/// their average converges like one render with their samples together.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SampleSeed(pub u32);

impl SampleSeed {
    /// Decorrelates the seeds' hashes from the positions' hashes they are mixed into.
    const SALT: u32 = 0x2c1b_3c6d;

    /// The sequence seed `hash` as this render draws it: unchanged for seed 0, else rehashed
    /// with the seed.
    #[inline]
    pub fn reseed(self, hash: u32) -> u32 {
        match self.0 {
            0 => hash,
            seed => hash32(hash ^ hash32(seed ^ Self::SALT)),
        }
    }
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
    fn slab_test_never_misses_a_point_of_the_box() {
        let b = Bounds3 {
            min: Vec3::new(-3.0, 0.0, 1000.0),
            max: Vec3::new(5.0, 0.0, 1002.0), // flat in y, far from the origin
        };
        let padded = b.padded(1e-4);
        let r = |k: u32| unit_float(hash32(k));
        let (mut hit, mut missed) = (0, 0);
        for i in 0..20_000u32 {
            // A point of the box (its faces and edges often), and an origin anywhere around.
            let snap = |u: f32| {
                if u < 0.2 {
                    0.0
                } else if u > 0.8 {
                    1.0
                } else {
                    u
                }
            };
            let t = Vec3::new(snap(r(7 * i)), snap(r(7 * i + 1)), snap(r(7 * i + 2)));
            let inside = b.min + (b.max - b.min) * t;
            let o = b.center() + 40.0 * (Vec3::new(r(7 * i + 3), r(7 * i + 4), r(7 * i + 5)) - 0.5);
            // Some rays run exactly parallel to an axis plane.
            let mut d = inside - o;
            if i % 5 == 0 {
                d[(i / 5 % 3) as usize] = 0.0;
            }
            let Some(dir) = d.try_normalize() else { continue };
            let ray = Ray::new(o, dir);
            let reaches = (o + dir * (inside - o).dot(dir) - inside).length() < 1e-3 * 40.0;
            if reaches {
                assert!(padded.may_be_hit_by(&ray), "{ray:?} through {inside}");
                hit += 1;
            }
            // The same ray stopped well short of the box misses it (origins outside the box).
            if !padded.contains_point(o) {
                let dist = (inside - o).length();
                let short = Ray::segment(o, dir, 0.5 * (dist - 2.0 * b.diagonal()).max(0.0));
                if dist > 3.0 * b.diagonal() {
                    assert!(!padded.may_be_hit_by(&short), "{short:?}");
                    missed += 1;
                }
            }
        }
        assert!(hit > 5_000 && missed > 1_000, "{hit} {missed}");
        // A ray leaving the box's side, away from it, misses.
        let away = Ray::new(b.center() + (b.diagonal() + 1.0) * Vec3::Y, Vec3::Y);
        assert!(!padded.may_be_hit_by(&away));
        // Rays along the flat box's own plane, and non-finite rays, may hit.
        assert!(padded.may_be_hit_by(&Ray::new(Vec3::new(-50.0, 0.0, 1001.0), Vec3::X)));
        assert!(padded.may_be_hit_by(&Ray::new(Vec3::splat(f32::NAN), Vec3::X)));
        assert!(Bounds3::EMPTY.padded(1e-4).is_empty());
    }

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
