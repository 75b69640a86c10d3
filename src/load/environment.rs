//! Environment maps from image files: an equirectangular image of linear radiance, OpenEXR
//! (`.exr`) or Radiance HDR (`.hdr`); an 8-bit image (PNG, JPEG) is read as sRGB. The
//! orientation is [`EnvironmentMap`]'s.

use crate::error::{Error, Result};
use crate::files::{read, FileRole};
use crate::scene::EnvironmentMap;
use glam::Vec3;
use std::path::Path;

/// Reads the environment map at `path`, turned by `rotation_deg` about +Y.
pub fn load_environment(path: &Path, rotation_deg: f32) -> Result<EnvironmentMap> {
    if !rotation_deg.is_finite() {
        return Err(Error::Invalid(format!(
            "environment rotation {rotation_deg} is not finite"
        )));
    }
    let bytes = read(path, FileRole::Environment)?;
    super::texture::probe(&bytes).map_err(|why| Error::parse(path, why))?;
    let decoded = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?
        .decode()
        .map_err(|e| Error::parse(path, format!("cannot read the environment map: {e}")))?;
    let linear = matches!(
        path.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("exr" | "hdr")
    );
    let (width, height) = (decoded.width(), decoded.height());
    let texels: Vec<Vec3> = if linear {
        decoded
            .to_rgb32f()
            .pixels()
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect()
    } else {
        let decode = crate::color::decode_srgb8;
        decoded
            .to_rgb8()
            .pixels()
            .map(|p| Vec3::new(decode(p[0]), decode(p[1]), decode(p[2])))
            .collect()
    };
    let mut map = EnvironmentMap::new(width, height, texels)
        .ok_or_else(|| Error::parse(path, "environment map has negative, infinite or NaN radiance"))?;
    map.rotation_deg = rotation_deg;
    Ok(map)
}
