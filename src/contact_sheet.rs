//! A contact sheet: rendered images in a grid, each labelled with its name underneath, so a
//! person can check a set of models at a glance (`rayme gallery`). An image that could not be
//! made is a dark red tile carrying the reason.

use crate::film::Film;
use crate::text::TextPainter;

/// Label text size, pixels.
const LABEL_PX: f32 = 13.0;
/// Height of the label strip under each image, pixels.
const LABEL_HEIGHT: u32 = 20;
/// Space between tiles and around the sheet, pixels.
const GAP: u32 = 4;
/// The sheet's background.
const BACKGROUND: [u8; 3] = [24, 24, 28];
/// A failed tile's fill.
const FAILED: [u8; 3] = [90, 16, 16];

/// One cell of the sheet.
pub struct Tile {
    /// Shown under the image (a file name).
    pub label: String,
    /// The rendered image, or why there is none.
    pub image: std::result::Result<Film, String>,
}

/// The grid's shape.
#[derive(Clone, Copy, Debug)]
pub struct ContactSheet {
    /// Tiles per row.
    pub columns: u32,
    /// Width of each image, pixels.
    pub tile_width: u32,
    /// Height of each image, pixels.
    pub tile_height: u32,
}

/// An 8-bit sRGB image, row-major RGB.
pub struct Rgb8Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 3` bytes.
    pub rgb: Vec<u8>,
}

impl Rgb8Image {
    fn filled(width: u32, height: u32, color: [u8; 3]) -> Rgb8Image {
        Rgb8Image {
            width,
            height,
            rgb: color.repeat((width * height) as usize),
        }
    }

    fn fill(&mut self, x0: u32, y0: u32, w: u32, h: u32, color: [u8; 3]) {
        for y in y0..(y0 + h).min(self.height) {
            for x in x0..(x0 + w).min(self.width) {
                let i = ((y * self.width + x) * 3) as usize;
                self.rgb[i..i + 3].copy_from_slice(&color);
            }
        }
    }

    /// `text` in white from (`x`, top `y`), clipped to `max_width` (an ellipsis marks a cut).
    fn label(&mut self, painter: &TextPainter, text: &str, x: u32, y: u32, max_width: u32) {
        let fitted = fit(painter, text, max_width as f32);
        let baseline = y as f32 + painter.ascent(LABEL_PX);
        let (x_max, y_max) = ((x + max_width).min(self.width), self.height);
        painter.draw(&fitted, LABEL_PX, x as f32, baseline, |px, py, coverage| {
            if px < i64::from(x) || py < 0 || px >= i64::from(x_max) || py >= i64::from(y_max) {
                return;
            }
            let i = ((py as u32 * self.width + px as u32) * 3) as usize;
            for c in &mut self.rgb[i..i + 3] {
                *c = (f32::from(*c) + (255.0 - f32::from(*c)) * coverage) as u8;
            }
        });
    }
}

/// `text`, shortened from the front with a leading ellipsis until it fits `max_width` (the end
/// of a file name tells files apart).
fn fit(painter: &TextPainter, text: &str, max_width: f32) -> String {
    if painter.width(text, LABEL_PX) <= max_width {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    for start in 1..chars.len() {
        let candidate: String = std::iter::once('…').chain(chars[start..].iter().copied()).collect();
        if painter.width(&candidate, LABEL_PX) <= max_width {
            return candidate;
        }
    }
    String::new()
}

impl ContactSheet {
    /// About as many rows as columns for `count` tiles.
    pub fn columns_for(count: usize) -> u32 {
        (count as f64).sqrt().ceil().max(1.0) as u32
    }

    /// Lays `tiles` out row by row. Images of another size than the tile are drawn from their
    /// top-left corner, clipped. Labels need `painter`; without one they are left out.
    pub fn compose(&self, tiles: &[Tile], painter: Option<&TextPainter>) -> Rgb8Image {
        let columns = self.columns.max(1);
        let rows = (tiles.len() as u32).div_ceil(columns).max(1);
        let cell_w = self.tile_width + GAP;
        let cell_h = self.tile_height + LABEL_HEIGHT + GAP;
        let mut sheet = Rgb8Image::filled(GAP + columns * cell_w, GAP + rows * cell_h, BACKGROUND);
        for (i, tile) in tiles.iter().enumerate() {
            let (x0, y0) = (GAP + (i as u32 % columns) * cell_w, GAP + (i as u32 / columns) * cell_h);
            match &tile.image {
                Ok(film) => {
                    let srgb = film.to_srgb8();
                    for y in 0..film.height().min(self.tile_height) {
                        for x in 0..film.width().min(self.tile_width) {
                            let from = ((y * film.width() + x) * 3) as usize;
                            let to = (((y0 + y) * sheet.width + x0 + x) * 3) as usize;
                            sheet.rgb[to..to + 3].copy_from_slice(&srgb[from..from + 3]);
                        }
                    }
                }
                Err(why) => {
                    sheet.fill(x0, y0, self.tile_width, self.tile_height, FAILED);
                    if let Some(p) = painter {
                        sheet.label(p, why, x0 + 4, y0 + 4, self.tile_width.saturating_sub(8));
                    }
                }
            }
            if let Some(p) = painter {
                sheet.label(p, &tile.label, x0, y0 + self.tile_height + 3, self.tile_width);
            }
        }
        sheet
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn tiles_land_in_their_cells_and_failures_are_red() {
        let mut white = Film::new(8, 6);
        for p in white.pixels_mut() {
            *p = Vec3::ONE;
        }
        let tiles = vec![
            Tile {
                label: "a".into(),
                image: Ok(white),
            },
            Tile {
                label: "b".into(),
                image: Err("broken".into()),
            },
            Tile {
                label: "c".into(),
                image: Ok(Film::new(8, 6)),
            },
        ];
        let sheet = ContactSheet {
            columns: 2,
            tile_width: 8,
            tile_height: 6,
        }
        .compose(&tiles, None);
        let cell_w = 8 + GAP;
        let cell_h = 6 + LABEL_HEIGHT + GAP;
        assert_eq!((sheet.width, sheet.height), (GAP + 2 * cell_w, GAP + 2 * cell_h));
        let at = |x: u32, y: u32| {
            let i = ((y * sheet.width + x) * 3) as usize;
            [sheet.rgb[i], sheet.rgb[i + 1], sheet.rgb[i + 2]]
        };
        assert_eq!(at(GAP, GAP), [255, 255, 255], "first tile, top-left");
        assert_eq!(at(GAP + cell_w + 7, GAP + 5), FAILED, "second tile, bottom-right");
        assert_eq!(at(GAP, GAP + cell_h), [0, 0, 0], "third tile starts the second row");
        assert_eq!(at(0, 0), BACKGROUND);
        assert_eq!(ContactSheet::columns_for(10), 4);
    }
}
