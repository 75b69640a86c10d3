//! Camera motion for the viewer: orbit about a target, pan, zoom and fly, kept as yaw, pitch,
//! distance and target so that motions compose without drift and convert to a [`CameraSpec`].

use crate::camera::CameraSpec;
use glam::Vec3;

/// How far from straight up or down the orbit may pitch, in degrees (the view must never be
/// parallel to the up axis).
const PITCH_LIMIT_DEG: f32 = 89.0;

/// An orbit camera: the eye sits `distance` from `target`, in the direction given by `yaw` and
/// `pitch` about the `up` axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point orbited and looked at.
    pub target: Vec3,
    /// Eye distance from the target.
    pub distance: f32,
    /// Angle about `up`, degrees.
    pub yaw_deg: f32,
    /// Elevation above the plane normal to `up`, degrees.
    pub pitch_deg: f32,
    /// Unit up axis.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub vfov_deg: f32,
}

impl OrbitCamera {
    /// The orbit that reproduces `spec`'s view (up made unit; the eye direction's component
    /// along it becomes the pitch).
    pub fn from_spec(spec: &CameraSpec) -> OrbitCamera {
        let up = spec.up.normalize();
        let offset = spec.eye - spec.target;
        let distance = offset.length();
        let (a, b) = basis(up);
        let along = offset.dot(up);
        let flat = offset - along * up;
        let pitch_deg = along
            .atan2(flat.length())
            .to_degrees()
            .clamp(-PITCH_LIMIT_DEG, PITCH_LIMIT_DEG);
        let yaw_deg = flat.dot(b).atan2(flat.dot(a)).to_degrees();
        OrbitCamera {
            target: spec.target,
            distance,
            yaw_deg,
            pitch_deg,
            up,
            vfov_deg: spec.vfov_deg,
        }
    }

    /// The camera as a spec.
    pub fn spec(&self) -> CameraSpec {
        CameraSpec {
            eye: self.eye(),
            target: self.target,
            up: self.up,
            vfov_deg: self.vfov_deg,
            aperture_radius: 0.0,
            focus_distance: None,
        }
    }

    /// Eye position.
    pub fn eye(&self) -> Vec3 {
        let (a, b) = basis(self.up);
        let (yaw, pitch) = (self.yaw_deg.to_radians(), self.pitch_deg.to_radians());
        let dir = (a * yaw.cos() + b * yaw.sin()) * pitch.cos() + self.up * pitch.sin();
        self.target + dir * self.distance
    }

    /// Unit view direction.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye()).normalize()
    }

    /// Unit right axis of the view.
    pub fn right(&self) -> Vec3 {
        self.forward().cross(self.up).normalize()
    }

    /// Turns the eye about the target: `yaw` about the up axis, `pitch` towards it (degrees).
    pub fn orbit(&mut self, yaw_deg: f32, pitch_deg: f32) {
        self.yaw_deg = (self.yaw_deg + yaw_deg).rem_euclid(360.0);
        self.pitch_deg = (self.pitch_deg + pitch_deg).clamp(-PITCH_LIMIT_DEG, PITCH_LIMIT_DEG);
    }

    /// Moves eye and target together across the view, by fractions of the view's height at
    /// the target's distance (so a drag moves the scene with the mouse).
    pub fn pan(&mut self, right: f32, up: f32) {
        let height = 2.0 * self.distance * (0.5 * self.vfov_deg.to_radians()).tan();
        let view_up = self.right().cross(self.forward());
        self.target += (self.right() * right + view_up * up) * height;
    }

    /// Multiplies the distance to the target by `factor` (below 1 moves closer).
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).max(1e-4);
        }
    }

    /// Moves eye and target together in view space: `right`, `up` (world up) and `forward`,
    /// in world units.
    pub fn fly(&mut self, right: f32, up: f32, forward: f32) {
        self.target += self.right() * right + self.up * up + self.forward() * forward;
    }
}

/// Two unit axes completing `up` to a right-handed basis (a, b, up), chosen stably.
fn basis(up: Vec3) -> (Vec3, Vec3) {
    let helper = if up.z.abs() < 0.9 { Vec3::Z } else { Vec3::X };
    let a = helper.cross(up).normalize();
    (a, up.cross(a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> CameraSpec {
        CameraSpec {
            eye: Vec3::new(-94.38, 92.0, -87.99),
            target: Vec3::new(-7.425, 15.16, -1.04),
            up: Vec3::Y,
            vfov_deg: 50.0,
            aperture_radius: 0.0,
            focus_distance: None,
        }
    }

    #[test]
    fn a_spec_round_trips_and_motions_do_what_they_say() {
        let s = spec();
        let mut o = OrbitCamera::from_spec(&s);
        assert!((o.eye() - s.eye).length() < 1e-3, "{} vs {}", o.eye(), s.eye);
        let d = o.distance;
        // Orbiting keeps the distance to the target and moves the eye.
        o.orbit(90.0, 0.0);
        assert!(((o.eye() - o.target).length() - d).abs() < 1e-3);
        assert!((o.eye() - s.eye).length() > 10.0);
        // Four quarter turns come back.
        for _ in 0..3 {
            o.orbit(90.0, 0.0);
        }
        assert!((o.eye() - s.eye).length() < 1e-2);
        // Pitch is clamped short of the pole, so the camera stays valid.
        o.orbit(0.0, 500.0);
        assert!(o.pitch_deg <= 89.0 && o.spec().validate().is_ok());
        // Zoom scales the distance; pan and fly move eye and target together.
        let mut z = OrbitCamera::from_spec(&s);
        z.zoom(0.5);
        assert!((z.distance - d * 0.5).abs() < 1e-3);
        let mut p = OrbitCamera::from_spec(&s);
        let (eye, target) = (p.eye(), p.target);
        p.pan(0.1, 0.0);
        assert!(((p.eye() - eye) - (p.target - target)).length() < 1e-3);
        assert!((p.target - target).dot(p.right()) > 0.0, "panned right");
        let mut f = OrbitCamera::from_spec(&s);
        let eye = f.eye();
        f.fly(0.0, 0.0, 5.0);
        assert!(
            ((f.eye() - eye) - f.forward() * 5.0).length() < 1e-3,
            "flew forward 5 units"
        );
    }
}
