//! Partial films for renders split across processes or machines: `rayme render --tiles K/N`
//! renders share K of N (every N-th tile, starting at tile K, row-major) into a partial file
//! that records its pixel window, and [`merge`] assembles the shares into the film one process
//! would have rendered, bit for bit.
//!
//! A partial file is the line `RAYME-PART 1`, one line of JSON ([`PartHeader`]), then each
//! tile's linear RGB pixels as little-endian `f32`, tile by tile in the header's order, rows
//! top to bottom.

use crate::error::{Error, Result};
use crate::film::Film;
use crate::film::{MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE};
use crate::render::{Tile, TileShare, TILE_SIZE};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The first line of every partial file.
const MAGIC: &[u8] = b"RAYME-PART 1\n";

/// What a partial file says about itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartHeader {
    /// Width of the whole image.
    pub width: u32,
    /// Height of the whole image.
    pub height: u32,
    /// The share this file holds.
    pub share: TileShare,
    /// Tile side the image was split with.
    pub tile_size: u32,
    /// The render's settings (scene, camera, backend, integrator, AA), so that shares of
    /// different renders are never merged.
    pub settings: String,
    /// The pixel windows held, `[x0, y0, x1, y1]` (exclusive ends), in data order.
    pub tiles: Vec<[u32; 4]>,
}

/// One share of a render: its header and the pixels of its tiles.
#[derive(Clone, Debug, PartialEq)]
pub struct PartialFilm {
    /// The header.
    pub header: PartHeader,
    /// The tiles' pixels, tile by tile, rows top to bottom.
    pub pixels: Vec<Vec3>,
}

impl PartialFilm {
    /// The tiles of `film` that `share` holds (the rest of the film is ignored).
    pub fn from_film(film: &Film, share: TileShare, settings: &str) -> PartialFilm {
        let mut tiles = Vec::new();
        let mut pixels = Vec::new();
        for t in share.select(crate::render::tiles(film.width(), film.height())) {
            tiles.push([t.x0, t.y0, t.x1, t.y1]);
            for y in t.y0..t.y1 {
                pixels.extend((t.x0..t.x1).map(|x| film.get(x, y)));
            }
        }
        PartialFilm {
            header: PartHeader {
                width: film.width(),
                height: film.height(),
                share,
                tile_size: TILE_SIZE,
                settings: settings.to_string(),
                tiles,
            },
            pixels,
        }
    }

    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        out.extend(serde_json::to_vec(&self.header).expect("header serialises"));
        out.push(b'\n');
        out.reserve(self.pixels.len() * 12);
        for p in &self.pixels {
            for c in p.to_array() {
                out.extend(c.to_le_bytes());
            }
        }
        out
    }

    /// Writes the file atomically (no half-written part is ever left at `path`).
    pub fn write(&self, path: &Path) -> Result<()> {
        crate::atomic_write::write_atomically(path, &self.to_bytes())
    }

    /// Reads and checks a partial file: the magic line, the header, tiles inside the image,
    /// exactly the pixel data the tiles need, and finite values.
    pub fn read(path: &Path) -> Result<PartialFilm> {
        let bytes = crate::files::read(path, crate::files::FileRole::Part)?;
        Self::from_bytes(&bytes).map_err(|m| Error::parse(path, m))
    }

    fn from_bytes(bytes: &[u8]) -> std::result::Result<PartialFilm, String> {
        let rest = bytes
            .strip_prefix(MAGIC)
            .ok_or("not a rayme partial render (no RAYME-PART 1 line)")?;
        let end = rest
            .iter()
            .position(|&b| b == b'\n')
            .ok_or("header line is not terminated")?;
        let header: PartHeader = serde_json::from_slice(&rest[..end]).map_err(|e| format!("bad header: {e}"))?;
        let (w, h) = (header.width, header.height);
        if w == 0
            || h == 0
            || w > MAX_IMAGE_SIDE
            || h > MAX_IMAGE_SIDE
            || u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS
        {
            return Err(format!("image size {w}x{h} is empty or too large"));
        }
        if header.share.count == 0 || header.share.index >= header.share.count {
            return Err(format!("share {} is not K/N with K < N", header.share));
        }
        let mut area = 0u64;
        for t in &header.tiles {
            let [x0, y0, x1, y1] = *t;
            if x0 >= x1 || y0 >= y1 || x1 > w || y1 > h {
                return Err(format!("tile {t:?} is empty or outside the {w}x{h} image"));
            }
            area += u64::from(x1 - x0) * u64::from(y1 - y0);
        }
        let data = &rest[end + 1..];
        if data.len() as u64 != area * 12 {
            return Err(format!(
                "holds {} bytes of pixels, its tiles need {} (truncated or corrupt)",
                data.len(),
                area * 12
            ));
        }
        let floats: Vec<f32> = data
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        if floats.iter().any(|v| !v.is_finite()) {
            return Err("holds a NaN or infinite pixel value".into());
        }
        let pixels = floats.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        Ok(PartialFilm { header, pixels })
    }
}

/// Assembles the films of `parts` (each with the path it came from, for errors) into the whole
/// image. Refuses parts of different images or settings, tiles that are not the image's tiles,
/// a tile held twice, and missing tiles, naming the files and the shares involved.
pub fn merge(parts: &[(PathBuf, PartialFilm)]) -> Result<Film> {
    let Some((first_path, first)) = parts.first() else {
        return Err(Error::Invalid("merge needs at least one partial file".into()));
    };
    let h0 = &first.header;
    let grid = crate::render::tiles(h0.width, h0.height);
    let index_of: std::collections::HashMap<[u32; 4], usize> = grid
        .iter()
        .enumerate()
        .map(|(i, t)| ([t.x0, t.y0, t.x1, t.y1], i))
        .collect();
    let mut owner: Vec<Option<&Path>> = vec![None; grid.len()];
    let mut film = Film::new(h0.width, h0.height);
    for (path, part) in parts {
        let h = &part.header;
        if (h.width, h.height, h.share.count, h.tile_size) != (h0.width, h0.height, h0.share.count, h0.tile_size) {
            return Err(Error::parse(
                path,
                format!(
                    "is share {} of a {}x{} image in {}-pixel tiles; {} is share {} of {}x{} in {}-pixel tiles",
                    h.share,
                    h.width,
                    h.height,
                    h.tile_size,
                    first_path.display(),
                    h0.share,
                    h0.width,
                    h0.height,
                    h0.tile_size
                ),
            ));
        }
        if h.settings != h0.settings {
            return Err(Error::parse(
                path,
                format!(
                    "was rendered with other settings than {}:\n  {}\n  {}",
                    first_path.display(),
                    h.settings,
                    h0.settings
                ),
            ));
        }
        let mut offset = 0;
        for t in &h.tiles {
            let &i = index_of
                .get(t)
                .ok_or_else(|| Error::parse(path, format!("tile {t:?} is not one of the image's tiles")))?;
            if let Some(other) = owner[i] {
                return Err(Error::parse(
                    path,
                    format!(
                        "overlaps {}: both hold tile {t:?} (share {} given twice?)",
                        other.display(),
                        h.share
                    ),
                ));
            }
            owner[i] = Some(path);
            let tile: &Tile = &grid[i];
            for y in tile.y0..tile.y1 {
                for x in tile.x0..tile.x1 {
                    film.set(x, y, part.pixels[offset]);
                    offset += 1;
                }
            }
        }
    }
    let missing: Vec<usize> = (0..grid.len()).filter(|&i| owner[i].is_none()).collect();
    if !missing.is_empty() {
        let mut shares: Vec<usize> = missing.iter().map(|i| i % h0.share.count as usize).collect();
        shares.sort_unstable();
        shares.dedup();
        let list: Vec<String> = shares.iter().map(|s| format!("{s}/{}", h0.share.count)).collect();
        return Err(Error::Invalid(format!(
            "{} of {} tiles are missing: no file holds share {}",
            missing.len(),
            grid.len(),
            list.join(", ")
        )));
    }
    Ok(film)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn film(w: u32, h: u32) -> Film {
        let mut f = Film::new(w, h);
        for y in 0..h {
            for x in 0..w {
                f.set(x, y, Vec3::new(x as f32, y as f32, (x * y) as f32 * 0.001));
            }
        }
        f
    }

    fn parts(f: &Film, n: u32) -> Vec<(PathBuf, PartialFilm)> {
        (0..n)
            .map(|k| {
                let part = PartialFilm::from_film(f, TileShare { index: k, count: n }, "s");
                let bytes = part.to_bytes();
                (PathBuf::from(format!("p{k}")), PartialFilm::from_bytes(&bytes).unwrap())
            })
            .collect()
    }

    #[test]
    fn shares_merge_back_to_the_film() {
        for (w, h, n) in [(100, 70, 4), (33, 33, 1), (64, 64, 3), (1, 1, 2)] {
            let f = film(w, h);
            let p = parts(&f, n);
            assert_eq!(merge(&p).unwrap(), f, "{w}x{h} in {n}");
            let held: usize = p.iter().map(|(_, q)| q.header.tiles.len()).sum();
            assert_eq!(held, crate::render::tiles(w, h).len());
        }
    }

    #[test]
    fn merge_refuses_missing_overlapping_and_foreign_parts() {
        let f = film(100, 70);
        let mut p = parts(&f, 4);
        let err = merge(&p[..3]).unwrap_err().to_string();
        assert!(err.contains("share 3/4") && err.contains("missing"), "{err}");
        p.push(p[1].clone());
        let err = merge(&p).unwrap_err().to_string();
        assert!(err.contains("overlaps p1") && err.contains("1/4"), "{err}");
        p.pop();
        p[2].1.header.settings = "other".into();
        let err = merge(&p).unwrap_err().to_string();
        assert!(err.starts_with("p2") && err.contains("other settings"), "{err}");
        let q = parts(&film(90, 70), 4);
        let err = merge(&[p[0].clone(), q[1].clone()]).unwrap_err().to_string();
        assert!(err.contains("90x70") && err.contains("100x70"), "{err}");
        assert!(merge(&[]).is_err());
    }

    #[test]
    fn malformed_files_are_refused() {
        let good = PartialFilm::from_film(&film(40, 40), TileShare { index: 1, count: 2 }, "s").to_bytes();
        assert!(PartialFilm::from_bytes(&good).is_ok());
        assert!(PartialFilm::from_bytes(b"PNG....")
            .unwrap_err()
            .contains("not a rayme partial"));
        let truncated = PartialFilm::from_bytes(&good[..good.len() - 5]).unwrap_err();
        assert!(truncated.contains("truncated"), "{truncated}");
        let mut nan = good.clone();
        let n = nan.len();
        nan[n - 4..].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(PartialFilm::from_bytes(&nan).unwrap_err().contains("NaN"));
        let header_end = MAGIC.len() + good[MAGIC.len()..].iter().position(|&b| b == b'\n').unwrap();
        let text = String::from_utf8_lossy(&good[..header_end]).to_string();
        let outside = text.replace("[32,32,40,40]", "[32,32,41,40]");
        assert_ne!(outside, text);
        let mut bytes = outside.into_bytes();
        bytes.extend_from_slice(&good[text.len()..]);
        assert!(PartialFilm::from_bytes(&bytes).unwrap_err().contains("outside"));
        for bad in ["", "1", "4/4", "-1/4", "1/0", "a/b", "1/2/3"] {
            assert!(bad.parse::<TileShare>().is_err(), "{bad}");
        }
        assert_eq!("3/4".parse::<TileShare>().unwrap(), TileShare { index: 3, count: 4 });
    }
}
