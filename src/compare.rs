//! Image error against a reference: RMSE and PSNR of the display-encoded values, and NVIDIA's
//! ꟻLIP (LDR-ꟻLIP, through the `nv-flip` crate, for a 0.7 m viewing distance on a 0.7 m wide
//! 3840-pixel monitor: its default 67 pixels per degree), with a per-pixel error heat map.
//!
//! Both images are compared as they are displayed: linear values clamped to [0, 1] and
//! sRGB-encoded to 8 bits, so a PNG and the EXR of the same render compare as equal.

use crate::error::{Error, Result};
use crate::film::Film;
use serde::Serialize;

/// How far a test image is from a reference.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImageMetrics {
    /// Root-mean-square error of the display values (0–1 scale, all channels).
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB (peak 1); infinite for identical images.
    pub psnr_db: f64,
    /// Mean ꟻLIP error (0 = identical, 1 = as different as can be perceived).
    pub flip_mean: f64,
}

/// The display encoding of `film` (sRGB, 8 bits, row-major RGB).
fn display(film: &Film) -> Vec<u8> {
    film.to_srgb8()
}

fn check_sizes(reference: &Film, test: &Film) -> Result<()> {
    if (reference.width(), reference.height()) != (test.width(), test.height()) {
        return Err(Error::Invalid(format!(
            "images differ in size: reference {}x{}, test {}x{}",
            reference.width(),
            reference.height(),
            test.width(),
            test.height()
        )));
    }
    if reference.width() == 0 || reference.height() == 0 {
        return Err(Error::Invalid("images have no pixels".into()));
    }
    Ok(())
}

/// RMSE and PSNR of two display encodings.
fn rmse_psnr(a: &[u8], b: &[u8]) -> (f64, f64) {
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| {
            let d = (f64::from(x) - f64::from(y)) / 255.0;
            d * d
        })
        .sum();
    let rmse = (sum / a.len() as f64).sqrt();
    let psnr = if rmse == 0.0 {
        f64::INFINITY
    } else {
        -20.0 * rmse.log10()
    };
    (rmse, psnr)
}

/// The ꟻLIP error map (one value per pixel, 0–1).
fn flip_map(reference: &[u8], test: &[u8], width: u32, height: u32) -> nv_flip::FlipImageFloat {
    let r = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let t = nv_flip::FlipImageRgb8::with_data(width, height, test);
    nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE)
}

/// Compares `test` against `reference`.
pub fn compare(reference: &Film, test: &Film) -> Result<ImageMetrics> {
    compare_with_map(reference, test).map(|(e, _)| e)
}

/// Compares `test` against `reference` and returns the ꟻLIP heat map too (the magma colour
/// map of the per-pixel error, as ꟻLIP's own tool draws it).
pub fn compare_with_map(reference: &Film, test: &Film) -> Result<(ImageMetrics, Film)> {
    check_sizes(reference, test)?;
    let (w, h) = (reference.width(), reference.height());
    let (a, b) = (display(reference), display(test));
    let (rmse, psnr_db) = rmse_psnr(&a, &b);
    let map = flip_map(&a, &b, w, h);
    let flip_mean = f64::from(nv_flip::FlipPool::from_image(&map).mean());
    let colours = map.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    let mut heat = Film::new(w, h);
    for (px, rgb) in heat.pixels_mut().iter_mut().zip(colours.chunks_exact(3)) {
        *px = glam::Vec3::new(
            crate::color::decode_srgb8(rgb[0]),
            crate::color::decode_srgb8(rgb[1]),
            crate::color::decode_srgb8(rgb[2]),
        );
    }
    Ok((
        ImageMetrics {
            rmse,
            psnr_db,
            flip_mean,
        },
        heat,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn flat(w: u32, h: u32, c: Vec3) -> Film {
        let mut f = Film::new(w, h);
        f.pixels_mut().fill(c);
        f
    }

    #[test]
    fn identical_images_have_no_error() {
        let mut a = flat(32, 24, Vec3::splat(0.2));
        a.set(5, 5, Vec3::ONE);
        let e = compare(&a, &a).unwrap();
        assert_eq!(e.rmse, 0.0);
        assert!(e.psnr_db.is_infinite());
        assert!(e.flip_mean < 1e-6, "{}", e.flip_mean);
    }

    #[test]
    fn rmse_and_psnr_follow_their_formulas() {
        // Linear 0.5 encodes to sRGB 188, linear 0.0 to 0: every channel differs by 188/255.
        let (a, b) = (flat(8, 8, Vec3::ZERO), flat(8, 8, Vec3::splat(0.5)));
        let e = compare(&a, &b).unwrap();
        let d = 188.0 / 255.0;
        assert!((e.rmse - d).abs() < 1e-12);
        assert!((e.psnr_db - (-20.0 * f64::log10(d))).abs() < 1e-9);
        // Half the pixels wrong: RMSE scales by √½.
        let mut c = a.clone();
        for y in 0..4 {
            for x in 0..8 {
                c.set(x, y, Vec3::splat(0.5));
            }
        }
        let half = compare(&a, &c).unwrap();
        assert!((half.rmse - d * 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn flip_grows_with_the_difference_and_maps_to_heat() {
        let base = flat(64, 64, Vec3::splat(0.3));
        let small = flat(64, 64, Vec3::splat(0.32));
        let large = flat(64, 64, Vec3::splat(0.9));
        let (e_small, _) = compare_with_map(&base, &small).unwrap();
        let (e_large, heat) = compare_with_map(&base, &large).unwrap();
        assert!(e_small.flip_mean > 0.0 && e_small.flip_mean < e_large.flip_mean);
        // The magma map is dark for no error and bright for much: the large error is brighter.
        let (_, calm) = compare_with_map(&base, &base).unwrap();
        assert!(heat.get(32, 32).length() > calm.get(32, 32).length());
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let err = compare(&flat(4, 4, Vec3::ZERO), &flat(4, 5, Vec3::ZERO)).unwrap_err();
        assert!(
            err.to_string().contains("4x4") && err.to_string().contains("4x5"),
            "{err}"
        );
    }
}
