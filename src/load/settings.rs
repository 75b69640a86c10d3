//! Scene-settings files: lights and ambient light for formats that carry none (OBJ), or extra
//! lights for any scene. JSON:
//!
//! ```json
//! { "ambient": [0.2, 0.2, 0.2], "sky": [0.3, 0.4, 0.5],
//!   "lights": [
//!     {"type": "point", "position": [0, 5, 0], "color": [1, 1, 1], "attenuation": [1, 0, 0.01]},
//!     {"type": "spot", "position": [2, 4, 2], "direction": [-1, -2, -1], "cutoff_deg": 30, "exponent": 8},
//!     {"type": "directional", "direction": [0.3, -1, 0.2], "diffuse": [0.5, 0.5, 0.5]}
//!   ],
//!   "camera": {"eye": [3, 3, 5], "target": [0, 0, 0], "up": [0, 1, 0], "vfov_deg": 40},
//!   "asset_root": "." }
//! ```
//!
//! Per light: `color` sets diffuse and specular unless they are given; `ambient` defaults to
//! black, `attenuation` (constant, linear, quadratic) to [1, 0, 0], `range` to none; `radius`
//! (point and spot) and `angular_diameter_deg` (directional) give the light a size and soft
//! shadows. Lights are
//! added to the scene's own; the camera is used when the scene file has none. `rayme render` reads `SCENE.rayme.json` next to the scene when it
//! exists, or the file given with `--settings`.

use crate::error::{Error, Result};
use crate::scene::{Light, LightKind, Scene};
use glam::Vec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A light as written in a settings file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    /// `point`, `spot` or `directional`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Position (point and spot).
    pub position: Option<Vec3>,
    /// Direction the light travels (spot axis, directional).
    pub direction: Option<Vec3>,
    /// Diffuse and specular colour when those are not given (default white).
    pub color: Option<Vec3>,
    /// Ambient colour.
    pub ambient: Option<Vec3>,
    /// Diffuse colour.
    pub diffuse: Option<Vec3>,
    /// Specular colour.
    pub specular: Option<Vec3>,
    /// Constant, linear and quadratic attenuation.
    pub attenuation: Option<[f32; 3]>,
    /// Spot half-angle in degrees (0–90).
    pub cutoff_deg: Option<f32>,
    /// Spot exponent (0–128).
    pub exponent: Option<f32>,
    /// Distance beyond which the light has no effect.
    pub range: Option<f32>,
    /// Radius of a point or spot light's sphere (soft shadows; default 0, a point).
    pub radius: Option<f32>,
    /// Angular diameter in degrees of a directional light's disc (soft shadows; the sun's is
    /// 0.53; default 0, parallel light).
    pub angular_diameter_deg: Option<f32>,
    /// A name for messages.
    pub name: Option<String>,
}

/// The content of a settings file.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// Global ambient light (OpenGL `GL_LIGHT_MODEL_AMBIENT`).
    pub ambient: Option<Vec3>,
    /// A uniform sky's radiance (traced: occluded by the scene).
    pub sky: Option<Vec3>,
    /// Lights to add.
    #[serde(default)]
    pub lights: Vec<LightSpec>,
    /// A camera for scenes whose file has none (OBJ); unknown keys are errors.
    #[serde(default, deserialize_with = "strict_camera")]
    pub camera: Option<crate::camera::CameraSpec>,
    /// A folder the scene's referenced files must lie in (relative to the settings file's
    /// folder); it narrows any root set elsewhere, never widens it.
    pub asset_root: Option<PathBuf>,
}

/// A settings file's camera, refusing keys a camera does not have (a typo would otherwise be
/// ignored silently).
fn strict_camera<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<crate::camera::CameraSpec>, D::Error> {
    use serde::de::Error as _;
    let value = serde_json::Value::deserialize(d)?;
    if let Some(map) = value.as_object() {
        let keys = crate::camera::CameraSpec::KEYS;
        if let Some(unknown) = map.keys().find(|k| !keys.contains(&k.as_str())) {
            return Err(D::Error::custom(format!(
                "unknown camera key {unknown:?}; expected {}",
                keys.join(", ")
            )));
        }
    }
    serde_json::from_value(value).map(Some).map_err(D::Error::custom)
}

impl LightSpec {
    /// Converts to a light, checking every value.
    pub fn to_light(&self) -> std::result::Result<Light, String> {
        let name = self.name.clone().unwrap_or_default();
        let need = |v: Option<Vec3>, what: &str| v.ok_or_else(|| format!("{} light needs \"{what}\"", self.kind));
        let unit = |v: Vec3, what: &str| {
            v.try_normalize()
                .ok_or_else(|| format!("light {what} is zero or not finite"))
        };
        let kind = match self.kind.as_str() {
            "point" => LightKind::Point {
                position: need(self.position, "position")?,
            },
            "directional" => LightKind::Directional {
                direction: unit(need(self.direction, "direction")?, "direction")?,
            },
            "spot" => {
                let cutoff_deg = self.cutoff_deg.unwrap_or(45.0);
                let exponent = self.exponent.unwrap_or(0.0);
                if !(0.0..=90.0).contains(&cutoff_deg) || !(0.0..=128.0).contains(&exponent) {
                    return Err(format!(
                        "spot cutoff_deg {cutoff_deg} must be in 0..90 and exponent {exponent} in 0..128"
                    ));
                }
                LightKind::Spot {
                    position: need(self.position, "position")?,
                    direction: unit(need(self.direction, "direction")?, "direction")?,
                    cutoff_deg,
                    exponent,
                }
            }
            other => {
                return Err(format!(
                    "unknown light type {other:?}; expected point, spot or directional"
                ))
            }
        };
        let color = self.color.unwrap_or(Vec3::ONE);
        let light = Light {
            name,
            kind,
            ambient: self.ambient.unwrap_or(Vec3::ZERO),
            diffuse: self.diffuse.unwrap_or(color),
            specular: self.specular.unwrap_or(color),
            attenuation: self.attenuation.unwrap_or([1.0, 0.0, 0.0]),
            range: self.range,
            radius: self.radius.unwrap_or(0.0),
            angular_diameter_deg: self.angular_diameter_deg.unwrap_or(0.0),
        };
        let directional = matches!(light.kind, LightKind::Directional { .. });
        if directional && self.radius.is_some() {
            return Err(
                "\"radius\" is for point and spot lights; a directional light takes \"angular_diameter_deg\"".into(),
            );
        }
        if !directional && self.angular_diameter_deg.is_some() {
            return Err(
                "\"angular_diameter_deg\" is for directional lights; point and spot lights take \"radius\"".into(),
            );
        }
        validate_light(&light)?;
        Ok(light)
    }
}

/// A directional light's disc stays within a hemisphere.
const MAX_ANGULAR_DIAMETER_DEG: f32 = 180.0;

/// Checks a light's values are finite and physically meaningful.
pub fn validate_light(light: &Light) -> std::result::Result<(), String> {
    let vectors = match light.kind {
        LightKind::Point { position } => vec![position],
        LightKind::Directional { direction } => vec![direction],
        LightKind::Spot {
            position, direction, ..
        } => vec![position, direction],
    };
    let colours = [light.ambient, light.diffuse, light.specular];
    if !vectors.iter().chain(&colours).all(|v| v.is_finite()) || !light.attenuation.iter().all(|a| a.is_finite()) {
        return Err("light has a non-finite value".into());
    }
    if colours.iter().any(|c| c.min_element() < 0.0) || light.attenuation.iter().any(|&a| a < 0.0) {
        return Err("light colours and attenuation must not be negative".into());
    }
    if !matches!(light.kind, LightKind::Directional { .. }) && light.attenuation.iter().all(|&a| a == 0.0) {
        return Err("attenuation [0, 0, 0] would divide by zero".into());
    }
    if light.range.is_some_and(|r| !(r > 0.0 && r.is_finite())) {
        return Err("range must be positive".into());
    }
    validate_light_size(light)
}

/// Checks a light's `radius` and `angular_diameter_deg`.
pub fn validate_light_size(light: &Light) -> std::result::Result<(), String> {
    if !(light.radius >= 0.0 && light.radius.is_finite()) {
        return Err(format!("radius {} must be finite and not negative", light.radius));
    }
    if !(0.0..MAX_ANGULAR_DIAMETER_DEG).contains(&light.angular_diameter_deg) {
        return Err(format!(
            "angular_diameter_deg {} must be at least 0 and below {MAX_ANGULAR_DIAMETER_DEG}",
            light.angular_diameter_deg
        ));
    }
    Ok(())
}

impl Settings {
    /// Reads a settings file.
    pub fn load(path: &Path) -> Result<Settings> {
        let text = crate::files::read_text(path, crate::files::FileRole::Settings)?;
        let settings: Settings =
            serde_json::from_str(&text).map_err(|e| Error::parse(path, format!("not a settings file: {e}")))?;
        for (i, l) in settings.lights.iter().enumerate() {
            l.to_light()
                .map_err(|m| Error::parse(path, format!("light {i}: {m}")))?;
        }
        if settings
            .ambient
            .is_some_and(|a| !a.is_finite() || a.min_element() < 0.0)
        {
            return Err(Error::parse(path, "ambient must be finite and not negative"));
        }
        if settings.sky.is_some_and(|a| !a.is_finite() || a.min_element() < 0.0) {
            return Err(Error::parse(path, "sky must be finite and not negative"));
        }
        if let Some(c) = &settings.camera {
            c.validate().map_err(|m| Error::parse(path, format!("camera: {m}")))?;
        }
        let mut settings = settings;
        if let Some(root) = settings.asset_root.take() {
            let dir = path.parent().unwrap_or_else(|| Path::new("."));
            settings.asset_root = Some(dir.join(root));
        }
        Ok(settings)
    }

    /// The settings file that belongs to `scene_path` (`SCENE.rayme.json`), if there is one
    /// (of any kind: reading one that is not a regular file is then an error).
    pub fn sibling_of(scene_path: &Path) -> Option<PathBuf> {
        let p = scene_path.with_extension("rayme.json");
        p.exists().then_some(p)
    }

    /// Adds the lights to `scene`, sets its ambient light, and gives it the camera when it has
    /// none.
    pub fn apply(&self, scene: &mut Scene) {
        if let Some(a) = self.ambient {
            scene.ambient = a;
        }
        if let Some(sky) = self.sky {
            scene.sky = sky;
        }
        if let (Some(c), true) = (self.camera, scene.cameras.is_empty()) {
            scene.cameras.push(c);
        }
        scene
            .lights
            .extend(self.lights.iter().filter_map(|l| l.to_light().ok()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_parse_and_validate() {
        let s: Settings = serde_json::from_str(
            r#"{"ambient": [0.1, 0.1, 0.1], "lights": [
                {"type": "point", "position": [0, 5, 0], "color": [1, 0.5, 0.25]},
                {"type": "spot", "position": [1, 1, 1], "direction": [0, -2, 0], "cutoff_deg": 20, "exponent": 4, "diffuse": [0, 1, 0]},
                {"type": "directional", "direction": [0, -1, 0]}]}"#,
        )
        .unwrap();
        let lights: Vec<Light> = s.lights.iter().map(|l| l.to_light().unwrap()).collect();
        assert_eq!(lights[0].specular, Vec3::new(1.0, 0.5, 0.25));
        assert_eq!(lights[1].diffuse, Vec3::Y);
        assert_eq!(lights[1].specular, Vec3::ONE);
        assert!(matches!(lights[1].kind, LightKind::Spot { direction, .. } if direction == -Vec3::Y));
        let mut scene = Scene::default();
        s.apply(&mut scene);
        assert_eq!((scene.lights.len(), scene.ambient), (3, Vec3::splat(0.1)));
        for bad in [
            r#"{"type": "point"}"#,
            r#"{"type": "spot", "position": [0,0,0], "direction": [0,0,0]}"#,
            r#"{"type": "spot", "position": [0,0,0], "direction": [0,1,0], "cutoff_deg": 120}"#,
            r#"{"type": "point", "position": [0,0,0], "attenuation": [0,0,0]}"#,
            r#"{"type": "laser", "position": [0,0,0]}"#,
        ] {
            let spec: LightSpec = serde_json::from_str(bad).unwrap();
            assert!(spec.to_light().is_err(), "{bad}");
        }
        assert!(
            serde_json::from_str::<Settings>(r#"{"lites": []}"#).is_err(),
            "unknown keys are typos"
        );
    }
}
