//! An environment map: the radiance arriving from every direction, stored as an
//! equirectangular (latitude-longitude) image with +Y up. Column u = 0.5 is the direction −Z
//! (where a default glTF camera looks), u grows towards +X (u = 0.75), and row v = 0 is straight
//! up; `rotation_deg` turns the map about +Y, counter-clockwise seen from above.

use glam::Vec3;

/// An equirectangular environment map of linear RGB radiance.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    /// Columns (azimuth).
    pub width: u32,
    /// Rows (from straight up to straight down).
    pub height: u32,
    /// Radiance, row by row from the top.
    pub texels: Vec<Vec3>,
    /// Turn about +Y in degrees.
    pub rotation_deg: f32,
}

impl EnvironmentMap {
    /// A map of `width` × `height` texels (row by row from the top); `None` unless the size
    /// matches and every texel is finite and not negative.
    pub fn new(width: u32, height: u32, texels: Vec<Vec3>) -> Option<EnvironmentMap> {
        let valid = width > 0
            && height > 0
            && texels.len() == width as usize * height as usize
            && texels.iter().all(|t| t.is_finite() && t.min_element() >= 0.0);
        valid.then_some(EnvironmentMap {
            width,
            height,
            texels,
            rotation_deg: 0.0,
        })
    }

    /// The direction of map position (`u`, `v`) in [0, 1]².
    pub fn direction_of(&self, u: f32, v: f32) -> Vec3 {
        let phi = std::f32::consts::TAU * (u - 0.5) + self.rotation_deg.to_radians();
        let theta = std::f32::consts::PI * v;
        let s = theta.sin();
        Vec3::new(s * phi.sin(), theta.cos(), -s * phi.cos())
    }

    /// The map position (`u`, `v`) of direction `d` (unit).
    pub fn position_of(&self, d: Vec3) -> (f32, f32) {
        let phi = d.x.atan2(-d.z) - self.rotation_deg.to_radians();
        let u = (phi / std::f32::consts::TAU + 0.5).rem_euclid(1.0);
        let v = d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
        (u, v)
    }

    /// The texel (column, row) at map position (`u`, `v`).
    pub fn texel_at(&self, u: f32, v: f32) -> (u32, u32) {
        let x = ((u * self.width as f32) as u32).min(self.width - 1);
        let y = ((v * self.height as f32) as u32).min(self.height - 1);
        (x, y)
    }

    /// The radiance arriving from direction `d` (unit; the nearest texel).
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let (u, v) = self.position_of(d);
        let (x, y) = self.texel_at(u, v);
        self.texels[(y * self.width + x) as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_positions_invert_each_other_and_follow_the_documented_orientation() {
        let mut map = EnvironmentMap::new(8, 4, vec![Vec3::ONE; 32]).unwrap();
        assert!((map.direction_of(0.5, 0.5) - Vec3::NEG_Z).length() < 1e-6);
        assert!((map.direction_of(0.75, 0.5) - Vec3::X).length() < 1e-6);
        assert!((map.direction_of(0.3, 0.0) - Vec3::Y).length() < 1e-6);
        map.rotation_deg = 90.0;
        // Turned a quarter counter-clockwise seen from above: what was towards −Z is towards +X.
        assert!((map.direction_of(0.5, 0.5) - Vec3::X).length() < 1e-6);
        for (u, v) in [(0.1, 0.2), (0.6, 0.7), (0.95, 0.45)] {
            let (u2, v2) = map.position_of(map.direction_of(u, v));
            assert!((u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5, "{u} {v} -> {u2} {v2}");
        }
        assert!(EnvironmentMap::new(2, 2, vec![Vec3::ONE; 3]).is_none());
        assert!(EnvironmentMap::new(1, 1, vec![Vec3::NAN]).is_none());
    }
}
