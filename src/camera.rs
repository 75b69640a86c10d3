//! Cameras: the JSON description users save and reuse, and the pinhole camera built from it.

use crate::error::{Error, Result};
use crate::math::{hash32, unit_float, Bounds3, Ray, SampleSeed};
use crate::sobol;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A camera as stored in a camera file: `{"eye":[..],"target":[..],"up":[..],"vfov_deg":..}`,
/// with `"aperture_radius"` and `"focus_distance"` for depth of field.
/// Other keys (the shared view files carry a `light`) are ignored.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: Vec3,
    /// The point looked at.
    pub target: Vec3,
    /// Up direction (need not be orthogonal to the view direction).
    #[serde(default = "default_up")]
    pub up: Vec3,
    /// Vertical field of view in degrees.
    #[serde(default = "default_vfov")]
    pub vfov_deg: f32,
    /// Radius of a thin lens, in world units: 0 (the default) is a pinhole, everything sharp;
    /// above 0, only the focal plane is.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub aperture_radius: f32,
    /// Depth of the focal plane along the view axis (as in Mitsuba and pbrt, not a sphere
    /// around the eye); default: the target's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub focus_distance: Option<f32>,
}

fn is_zero(v: &f32) -> bool {
    *v == 0.0
}

fn default_up() -> Vec3 {
    Vec3::Y
}

fn default_vfov() -> f32 {
    45.0
}

impl CameraSpec {
    /// The keys a camera is written with (settings files refuse others; camera files ignore
    /// them, as the shared view files carry a `light`).
    pub const KEYS: [&'static str; 6] = ["eye", "target", "up", "vfov_deg", "aperture_radius", "focus_distance"];

    /// Reads a camera file.
    pub fn load(path: &Path) -> Result<CameraSpec> {
        let text = crate::files::read_text(path, crate::files::FileRole::Camera)?;
        let spec: CameraSpec =
            serde_json::from_str(&text).map_err(|e| Error::parse(path, format!("not a camera file: {e}")))?;
        spec.validate().map_err(|why| Error::parse(path, why))?;
        Ok(spec)
    }

    /// Loads a camera file holding one camera or a JSON list of cameras (an animation's or a
    /// shot list's frames), each checked.
    pub fn load_all(path: &Path) -> Result<Vec<CameraSpec>> {
        let text = crate::files::read_text(path, crate::files::FileRole::Camera)?;
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum OneOrMany {
            One(CameraSpec),
            Many(Vec<CameraSpec>),
        }
        let cameras = match serde_json::from_str(&text) {
            Ok(OneOrMany::One(c)) => vec![c],
            Ok(OneOrMany::Many(list)) => list,
            Err(_) => {
                // Report the error of the likelier form.
                let e = if text.trim_start().starts_with('[') {
                    serde_json::from_str::<Vec<CameraSpec>>(&text).err()
                } else {
                    serde_json::from_str::<CameraSpec>(&text).err()
                };
                let e = e.map_or_else(|| "not a camera file".to_string(), |e| e.to_string());
                return Err(Error::parse(path, format!("not a camera file or list of cameras: {e}")));
            }
        };
        if cameras.is_empty() {
            return Err(Error::parse(path, "holds an empty list of cameras"));
        }
        for (i, c) in cameras.iter().enumerate() {
            c.validate()
                .map_err(|why| Error::parse(path, format!("camera {i}: {why}")))?;
        }
        Ok(cameras)
    }

    /// Writes the camera as JSON.
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("camera serialises");
        crate::atomic_write::write_atomically(path, text.as_bytes())
    }

    /// Checks the camera can form a view: finite values, eye ≠ target, up not along the view.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let finite = self.eye.is_finite() && self.target.is_finite() && self.up.is_finite();
        if !finite || !self.vfov_deg.is_finite() {
            return Err("camera has a non-finite value".into());
        }
        let forward = self.target - self.eye;
        if forward.length_squared() == 0.0 {
            return Err("camera eye and target are the same point".into());
        }
        if forward.normalize().cross(self.up).length_squared() < 1e-12 {
            return Err("camera up vector is parallel to the view direction (or zero)".into());
        }
        if !(self.aperture_radius >= 0.0 && self.aperture_radius.is_finite()) {
            return Err(format!(
                "aperture radius {} must be finite and not negative",
                self.aperture_radius
            ));
        }
        if self.focus_distance.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
            return Err("focus distance must be positive".into());
        }
        if !(self.vfov_deg > 0.0 && self.vfov_deg < 180.0) {
            return Err(format!(
                "vertical field of view {} is not in (0, 180) degrees",
                self.vfov_deg
            ));
        }
        Ok(())
    }

    /// A view of the whole of `bounds` from the front, above and to the right.
    pub fn framing(bounds: &Bounds3) -> CameraSpec {
        let vfov_deg = 45.0f32;
        if bounds.is_empty() {
            return CameraSpec {
                eye: Vec3::new(0.0, 0.0, 5.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                vfov_deg,
                aperture_radius: 0.0,
                focus_distance: None,
            };
        }
        let center = bounds.center();
        let radius = (0.5 * bounds.diagonal()).max(1e-6);
        let distance = radius / (0.5 * vfov_deg.to_radians()).sin();
        let direction = Vec3::new(0.45, 0.35, 1.0).normalize();
        CameraSpec {
            eye: center + direction * distance,
            target: center,
            up: Vec3::Y,
            vfov_deg,
            aperture_radius: 0.0,
            focus_distance: None,
        }
    }
}

/// Decorrelates the lens samples from other sequences seeded by pixel.
const LENS_SEED: u32 = 0x1e45_0f0c;

/// A point of the unit disc from two numbers in [0, 1), area-preserving (Shirley and Chiu's
/// concentric map, so strata of the square stay compact on the disc).
fn concentric_disk([u, v]: [f32; 2]) -> [f32; 2] {
    let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    if a == 0.0 && b == 0.0 {
        return [0.0, 0.0];
    }
    let quarter = std::f32::consts::FRAC_PI_4;
    let (r, theta) = if a.abs() > b.abs() {
        (a, quarter * (b / a))
    } else {
        (b, 2.0 * quarter - quarter * (a / b))
    };
    [r * theta.cos(), r * theta.sin()]
}

/// A perspective camera for a given image size: a pinhole, or with an aperture a thin lens
/// (pbrt's model: a ray through a lens point towards where the pinhole ray meets the focal
/// plane). Pixel (x, y) covers [x, x+1) × [y, y+1), y down.
#[derive(Clone, Copy, Debug)]
pub struct PerspectiveCamera {
    eye: Vec3,
    forward: Vec3,
    /// Right axis scaled by tan(fov/2)·aspect.
    right: Vec3,
    /// Up axis scaled by tan(fov/2).
    up: Vec3,
    width: f32,
    height: f32,
    lens: Option<ThinLens>,
}

/// A thin lens: its radius and its focal plane's depth along the view axis.
#[derive(Clone, Copy, Debug)]
struct ThinLens {
    radius: f32,
    focus_distance: f32,
}

impl PerspectiveCamera {
    /// Builds the camera for a `width` × `height` image.
    pub fn new(spec: &CameraSpec, width: u32, height: u32) -> PerspectiveCamera {
        let forward = (spec.target - spec.eye).normalize();
        let right = forward.cross(spec.up).normalize();
        let up = right.cross(forward);
        let tan_half = (0.5 * spec.vfov_deg.to_radians()).tan();
        let aspect = width as f32 / height as f32;
        let lens = (spec.aperture_radius > 0.0).then(|| ThinLens {
            radius: spec.aperture_radius,
            focus_distance: spec
                .focus_distance
                .unwrap_or_else(|| (spec.target - spec.eye).dot(forward)),
        });
        PerspectiveCamera {
            eye: spec.eye,
            forward,
            right: right * (tan_half * aspect),
            up: up * tan_half,
            width: width as f32,
            height: height as f32,
            lens,
        }
    }

    /// `pinhole`, the ray through the lens centre, moved to the lens point that `sample` (two
    /// numbers in [0, 1)) picks, aimed at the same point of the focal plane.
    #[inline]
    fn through_lens(&self, pinhole: Ray, sample: [f32; 2]) -> Ray {
        let Some(lens) = self.lens else {
            return pinhole;
        };
        let [dx, dy] = concentric_disk(sample);
        let focus = pinhole.origin + pinhole.direction * (lens.focus_distance / pinhole.direction.dot(self.forward));
        let origin = self.eye + lens.radius * (dx * self.right.normalize() + dy * self.up.normalize());
        Ray::new(origin, (focus - origin).normalize())
    }

    /// Whether rays pass through a lens of some size (their origins spread over it).
    pub fn has_lens(&self) -> bool {
        self.lens.is_some()
    }

    /// The unit-direction ray through image position (`px`, `py`) in pixels (through the lens
    /// centre).
    #[inline]
    pub fn ray(&self, px: f32, py: f32) -> Ray {
        let u = 2.0 * px / self.width - 1.0;
        let v = 1.0 - 2.0 * py / self.height;
        Ray::new(self.eye, (self.forward + self.right * u + self.up * v).normalize())
    }

    /// Whether a ray through the image rectangle [`x0`, `x1`] × [`y0`, `y1`] (pixels) may meet
    /// `bounds`. Conservative: false only when the box lies wholly outside the pyramid of those
    /// rays, grown by a pixel on every side (far more than the rounding of ray directions). A
    /// camera with a lens always answers true (its rays do not share an apex).
    pub fn region_may_see(&self, [x0, y0, x1, y1]: [f32; 4], bounds: &Bounds3) -> bool {
        if self.lens.is_some() {
            return true;
        }
        if bounds.is_empty() {
            return false;
        }
        let direction = |px: f32, py: f32| {
            let u = 2.0 * px / self.width - 1.0;
            let v = 1.0 - 2.0 * py / self.height;
            self.forward + self.right * u + self.up * v
        };
        let (x0, y0, x1, y1) = (x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0);
        let corners = [
            direction(x0, y0),
            direction(x1, y0),
            direction(x1, y1),
            direction(x0, y1),
        ];
        let centre = direction(0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let box_corners: [Vec3; 8] = std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { bounds.min.x } else { bounds.max.x },
                if i & 2 == 0 { bounds.min.y } else { bounds.max.y },
                if i & 4 == 0 { bounds.min.z } else { bounds.max.z },
            ) - self.eye
        });
        (0..4).all(|i| {
            // The side plane through the eye and two neighbouring corner rays, facing inwards.
            let n = corners[i].cross(corners[(i + 1) % 4]);
            let n = if n.dot(centre) < 0.0 { -n } else { n };
            box_corners.iter().any(|&q| n.dot(q) >= 0.0)
        })
    }

    /// The unit view direction.
    pub fn forward(&self) -> Vec3 {
        self.forward
    }

    /// The rays through `offsets` within each pixel of `pixels`, pixel-major, appended to `out`.
    /// Bit-identical to [`PerspectiveCamera::ray`] for each, but computed a block at a time in
    /// plain arrays so the compiler vectorises the square roots and divisions.
    /// With a lens, the k-th offset of a pixel takes the k-th point of an Owen-scrambled Sobol
    /// sequence seeded by the pixel (and `seed`), so a pixel's samples spread evenly over the
    /// lens.
    pub fn rays_into(&self, pixels: &[(u32, u32)], offsets: &[[f32; 2]], seed: SampleSeed, out: &mut Vec<Ray>) {
        out.reserve(pixels.len() * offsets.len());
        let first = out.len();
        let positions = pixels
            .iter()
            .flat_map(|&(x, y)| offsets.iter().map(move |o| [x as f32 + o[0], y as f32 + o[1]]));
        self.rays_through(positions, out);
        self.add_lens_samples((pixels, seed), 0..offsets.len() as u32, &mut out[first..]);
    }

    /// The rays through samples `range` of each pixel of `pixels`, pixel-major, at the image
    /// `positions` (pixels) in that order, appended to `out`. With a lens, sample k of a pixel
    /// takes the k-th point of its lens sequence, as in [`PerspectiveCamera::rays_into`].
    pub fn rays_at_samples(
        &self,
        pixels: &[(u32, u32)],
        range: std::ops::Range<u32>,
        positions: &[[f32; 2]],
        seed: SampleSeed,
        out: &mut Vec<Ray>,
    ) {
        debug_assert_eq!(positions.len(), pixels.len() * range.len());
        out.reserve(positions.len());
        let first = out.len();
        self.rays_through(positions.iter().copied(), out);
        self.add_lens_samples((pixels, seed), range, &mut out[first..]);
    }

    /// Moves `rays` (samples `range` of each of `pixels`, pixel-major) through the lens, sample
    /// k of a pixel through point k of the pixel's Owen-scrambled Sobol sequence on the lens.
    fn add_lens_samples(
        &self,
        (pixels, seed): (&[(u32, u32)], SampleSeed),
        range: std::ops::Range<u32>,
        rays: &mut [Ray],
    ) {
        if self.lens.is_none() {
            return;
        }
        let samples = pixels.iter().flat_map(|&(x, y)| {
            let seed = seed.reseed(hash32(x ^ hash32(y ^ LENS_SEED)));
            range.clone().map(move |k| {
                // A pixel's later lens samples go round its sequence again.
                let [u1, u2, ..] = sobol::sample_4d(k % sobol::SEQUENCE_LENGTH, seed);
                [u1, u2]
            })
        });
        for (ray, sample) in rays.iter_mut().zip(samples) {
            *ray = self.through_lens(*ray, sample);
        }
    }

    /// The rays through the image positions `positions` (in pixels), appended to `out`;
    /// bit-identical to [`PerspectiveCamera::ray`] for each.
    /// With a lens, each position's lens point comes from a hash of the position.
    pub fn rays_at(&self, positions: &[[f32; 2]], out: &mut Vec<Ray>) {
        out.reserve(positions.len());
        let first = out.len();
        self.rays_through(positions.iter().copied(), out);
        if self.lens.is_some() {
            for (ray, [x, y]) in out[first..].iter_mut().zip(positions) {
                let h = hash32(x.to_bits() ^ hash32(y.to_bits() ^ LENS_SEED));
                *ray = self.through_lens(*ray, [unit_float(h), unit_float(hash32(h))]);
            }
        }
    }

    /// The rays through `positions`, gathered into blocks for [`PerspectiveCamera::block_rays`].
    fn rays_through(&self, positions: impl Iterator<Item = [f32; 2]>, out: &mut Vec<Ray>) {
        const BLOCK: usize = 64;
        let (mut px, mut py) = ([0f32; BLOCK], [0f32; BLOCK]);
        let mut n = 0;
        for [x, y] in positions {
            px[n] = x;
            py[n] = y;
            n += 1;
            if n == BLOCK {
                self.block_rays(&px, &py, out);
                n = 0;
            }
        }
        self.block_rays(&px[..n], &py[..n], out);
    }

    /// Rays through the image positions `px`, `py` (straight-line loops over arrays, which the
    /// compiler vectorises).
    fn block_rays(&self, px: &[f32], py: &[f32], out: &mut Vec<Ray>) {
        const BLOCK: usize = 64;
        let n = px.len().min(py.len()).min(BLOCK);
        let (mut dx, mut dy, mut dz) = ([0f32; BLOCK], [0f32; BLOCK], [0f32; BLOCK]);
        let (f, r, up) = (self.forward, self.right, self.up);
        for k in 0..n {
            let u = 2.0 * px[k] / self.width - 1.0;
            let v = 1.0 - 2.0 * py[k] / self.height;
            // The same operations, in the same order, as `forward + right * u + up * v`.
            dx[k] = f.x + r.x * u + up.x * v;
            dy[k] = f.y + r.y * u + up.y * v;
            dz[k] = f.z + r.z * u + up.z * v;
        }
        // glam's normalize: v * (1 / sqrt(v·v)).
        for k in 0..n {
            let inv = 1.0 / (dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]).sqrt();
            dx[k] *= inv;
            dy[k] *= inv;
            dz[k] *= inv;
        }
        out.extend((0..n).map(|k| Ray::new(self.eye, Vec3::new(dx[k], dy[k], dz[k]))));
    }

    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// Projects a world point to pixel coordinates, if it is in front of the camera.
    pub fn project(&self, p: Vec3) -> Option<(f32, f32)> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let u = d.dot(self.right) / (z * self.right.length_squared());
        let v = d.dot(self.up) / (z * self.up.length_squared());
        Some(((u + 1.0) * 0.5 * self.width, (1.0 - v) * 0.5 * self.height))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_region_that_cannot_see_a_box_has_no_ray_meeting_it() {
        let spec = CameraSpec {
            eye: Vec3::new(0.3, 1.0, 5.0),
            target: Vec3::new(-0.2, 0.4, 0.0),
            ..CameraSpec::framing(&Bounds3::EMPTY)
        };
        let camera = PerspectiveCamera::new(&spec, 128, 96);
        let boxes = [
            Bounds3 {
                min: Vec3::new(-0.5, 0.0, -0.5),
                max: Vec3::new(0.5, 0.8, 0.5),
            },
            // Behind the eye: no region sees it.
            Bounds3 {
                min: Vec3::new(-0.5, 0.5, 6.0),
                max: Vec3::new(0.5, 1.5, 7.0),
            },
        ];
        let (mut blind, mut seeing) = (0, 0);
        for bounds in &boxes {
            for ty in 0..12 {
                for tx in 0..16 {
                    let region = [
                        tx as f32 * 8.0,
                        ty as f32 * 8.0,
                        tx as f32 * 8.0 + 8.0,
                        ty as f32 * 8.0 + 8.0,
                    ];
                    let meets = (0..=16).any(|i| {
                        (0..=16).any(|j| {
                            let ray = camera.ray(region[0] + i as f32 * 0.5, region[1] + j as f32 * 0.5);
                            bounds.may_be_hit_by(&ray)
                        })
                    });
                    let may = camera.region_may_see(region, bounds);
                    assert!(may || !meets, "region {region:?} sees {bounds:?}");
                    blind += usize::from(!may);
                    seeing += usize::from(meets);
                }
            }
        }
        // The test is not vacuous: some regions see the first box, and most cannot.
        assert!(seeing > 10 && blind > 192, "{seeing} seeing, {blind} blind");
        let lens = CameraSpec {
            aperture_radius: 0.1,
            ..spec
        };
        let camera = PerspectiveCamera::new(&lens, 128, 96);
        assert!(
            camera.region_may_see([0.0, 0.0, 8.0, 8.0], &boxes[1]),
            "a lens is not culled"
        );
    }

    #[test]
    fn keys_are_the_fields_a_camera_is_written_with() {
        let lens = CameraSpec {
            aperture_radius: 0.1,
            focus_distance: Some(3.0),
            ..CameraSpec::framing(&Bounds3::EMPTY)
        };
        let written = serde_json::to_value(lens).unwrap();
        let mut fields: Vec<&str> = written.as_object().unwrap().keys().map(String::as_str).collect();
        let mut keys = CameraSpec::KEYS.to_vec();
        fields.sort();
        keys.sort();
        assert_eq!(fields, keys);
    }

    #[test]
    fn batched_rays_are_bit_identical_to_single_rays() {
        let spec = CameraSpec {
            eye: Vec3::new(1.0, 2.0, 3.0),
            target: Vec3::new(-0.3, 0.1, 0.2),
            up: Vec3::Y,
            vfov_deg: 47.0,
            aperture_radius: 0.0,
            focus_distance: None,
        };
        let cam = PerspectiveCamera::new(&spec, 37, 23);
        let pixels: Vec<(u32, u32)> = (0..23).flat_map(|y| (0..37).map(move |x| (x, y))).collect();
        let offsets = [[0.5, 0.5], [0.125, 0.875], [0.9, 0.1]];
        let mut rays = Vec::new();
        cam.rays_into(&pixels, &offsets, SampleSeed::default(), &mut rays);
        assert_eq!(rays.len(), pixels.len() * offsets.len());
        let single = pixels
            .iter()
            .flat_map(|&(x, y)| offsets.iter().map(move |o| (x as f32 + o[0], y as f32 + o[1])))
            .map(|(px, py)| cam.ray(px, py));
        for (a, b) in rays.iter().zip(single) {
            assert_eq!(
                a.direction.to_array().map(f32::to_bits),
                b.direction.to_array().map(f32::to_bits)
            );
            assert_eq!(a.origin, b.origin);
        }
        // The same rays from their image positions (a count that is not a multiple of the block).
        let positions: Vec<[f32; 2]> = pixels
            .iter()
            .flat_map(|&(x, y)| offsets.iter().map(move |o| [x as f32 + o[0], y as f32 + o[1]]))
            .collect();
        let mut at = Vec::new();
        cam.rays_at(&positions, &mut at);
        assert_ne!(positions.len() % 64, 0);
        assert_eq!(at.len(), rays.len());
        for (a, b) in at.iter().zip(&rays) {
            assert_eq!(
                a.direction.to_array().map(f32::to_bits),
                b.direction.to_array().map(f32::to_bits)
            );
        }
    }

    fn spec() -> CameraSpec {
        CameraSpec {
            eye: Vec3::new(1.0, 2.0, 3.0),
            target: Vec3::new(-2.0, 0.5, -4.0),
            up: Vec3::Y,
            vfov_deg: 50.0,
            aperture_radius: 0.0,
            focus_distance: None,
        }
    }

    #[test]
    fn centre_ray_points_at_target_and_corner_ray_matches_fov() {
        let cam = PerspectiveCamera::new(&spec(), 200, 100);
        let s = spec();
        let centre = cam.ray(100.0, 50.0);
        assert!((centre.direction - (s.target - s.eye).normalize()).length() < 1e-6);
        // The top-centre ray is vfov/2 away from the view axis.
        let top = cam.ray(100.0, 0.0);
        let angle = top.direction.dot(centre.direction).acos().to_degrees();
        assert!((angle - 25.0).abs() < 1e-3, "angle {angle}");
    }

    #[test]
    fn project_inverts_ray() {
        let cam = PerspectiveCamera::new(&spec(), 320, 180);
        for &(x, y) in &[(0.5, 0.5), (100.25, 33.0), (319.0, 179.5)] {
            let p = cam.ray(x, y).at(7.5);
            let (px, py) = cam.project(p).unwrap();
            assert!((px - x).abs() < 1e-3 && (py - y).abs() < 1e-3, "{px},{py} vs {x},{y}");
        }
    }

    #[test]
    fn framing_sees_every_corner() {
        let b = Bounds3 {
            min: Vec3::new(-3.0, 0.0, -1.0),
            max: Vec3::new(5.0, 2.0, 9.0),
        };
        let cam = PerspectiveCamera::new(&CameraSpec::framing(&b), 100, 100);
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
            );
            let (x, y) = cam.project(c).unwrap();
            assert!(
                (0.0..=100.0).contains(&x) && (0.0..=100.0).contains(&y),
                "corner {c} at {x},{y}"
            );
        }
    }

    #[test]
    fn invalid_cameras_are_rejected() {
        let mut s = spec();
        s.target = s.eye;
        assert!(s.validate().is_err());
        let mut s = spec();
        s.up = (s.target - s.eye) * 2.0;
        assert!(s.validate().is_err());
        let mut s = spec();
        s.vfov_deg = f32::NAN;
        assert!(s.validate().is_err());
        assert!(spec().validate().is_ok());
    }

    #[test]
    fn shared_view_file_format_parses() {
        let text = r#"{"eye": [-94.38, 92.0, -87.99], "target": [-7.425, 15.16, -1.04], "up": [0, 1, 0], "vfov_deg": 50, "light": [-182.19, 229.81, 80.46]}"#;
        let s: CameraSpec = serde_json::from_str(text).unwrap();
        assert_eq!(s.vfov_deg, 50.0);
        assert_eq!(s.eye, Vec3::new(-94.38, 92.0, -87.99));
    }
}
