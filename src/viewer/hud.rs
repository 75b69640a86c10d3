//! The viewer's on-screen status lines: text drawn with a system TrueType font (DejaVu Sans,
//! or `RAYME_VIEW_FONT`) over a darkened band at the top of the frame. Without a font the
//! lines are left out (the window title carries the same status).

use ab_glyph::{Font, FontVec, PxScale, ScaleFont};

/// Where the font is looked for (`RAYME_VIEW_FONT` overrides).
const DEFAULT_FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Text size in pixels.
const TEXT_PX: f32 = 14.0;

/// The status overlay.
pub struct Hud {
    font: Option<FontVec>,
}

impl Hud {
    /// Loads the font; a missing or unreadable font leaves the overlay without text.
    pub fn load() -> Hud {
        let path = std::env::var("RAYME_VIEW_FONT").unwrap_or_else(|_| DEFAULT_FONT.into());
        let font = std::fs::read(path).ok().and_then(|b| FontVec::try_from_vec(b).ok());
        Hud { font }
    }

    /// Whether text can be drawn.
    pub fn has_font(&self) -> bool {
        self.font.is_some()
    }

    /// Draws `lines` over the top of `pixels` (0RGB, row-major, `width` wide).
    pub fn draw(&self, pixels: &mut [u32], width: usize, lines: &[String]) {
        let Some(font) = &self.font else {
            return;
        };
        if width == 0 {
            return;
        }
        let height = pixels.len() / width;
        let scaled = font.as_scaled(PxScale::from(TEXT_PX));
        let line_h = scaled.height().ceil() as usize + 2;
        let band = (line_h * lines.len() + 4).min(height);
        for p in &mut pixels[..band * width] {
            // Halve each channel: a translucent dark band that keeps the text readable.
            *p = (*p >> 1) & 0x007f_7f7f;
        }
        for (row, line) in lines.iter().enumerate() {
            let baseline = 2.0 + (row * line_h) as f32 + scaled.ascent();
            let mut x = 6.0f32;
            let mut last = None;
            for c in line.chars() {
                let id = font.glyph_id(c);
                if let Some(prev) = last {
                    x += scaled.kern(prev, id);
                }
                let glyph = id.with_scale_and_position(PxScale::from(TEXT_PX), ab_glyph::point(x, baseline));
                x += scaled.h_advance(id);
                last = Some(id);
                let Some(outline) = font.outline_glyph(glyph) else {
                    continue;
                };
                let bounds = outline.px_bounds();
                outline.draw(|gx, gy, coverage| {
                    let (px, py) = (bounds.min.x as i64 + i64::from(gx), bounds.min.y as i64 + i64::from(gy));
                    if px < 0 || py < 0 || px as usize >= width || py as usize >= band {
                        return;
                    }
                    let p = &mut pixels[py as usize * width + px as usize];
                    let blend = |shift: u32| {
                        let c = ((*p >> shift) & 0xff) as f32;
                        ((c + (255.0 - c) * coverage.clamp(0.0, 1.0)) as u32) << shift
                    };
                    *p = blend(16) | blend(8) | blend(0);
                });
            }
        }
    }
}
