//! Text for images the tools make (the viewer's status lines, contact-sheet labels): one line
//! laid out with a system TrueType font, handed out as pixel coverages for the caller to blend.
//! The font is DejaVu Sans (Debian's `fonts-dejavu-core`) unless `RAYME_FONT` names another;
//! without a font, text is left out.

use ab_glyph::{Font, FontVec, PxScale, ScaleFont};

/// Where the font is looked for when `RAYME_FONT` is not set.
pub const DEFAULT_FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// The font file to use: the one the tool's own variable `tool_env` names, else `RAYME_FONT`'s,
/// else [`DEFAULT_FONT`].
pub fn font_path(tool_env: Option<&str>) -> std::path::PathBuf {
    tool_env
        .and_then(std::env::var_os)
        .or_else(|| std::env::var_os("RAYME_FONT"))
        .map_or_else(|| DEFAULT_FONT.into(), Into::into)
}

/// A loaded font.
pub struct TextPainter {
    font: FontVec,
}

impl TextPainter {
    /// The font at [`font_path`]; `None` when it is missing or unreadable.
    pub fn load(tool_env: Option<&str>) -> Option<TextPainter> {
        let font = FontVec::try_from_vec(std::fs::read(font_path(tool_env)).ok()?).ok()?;
        Some(TextPainter { font })
    }

    /// Height of a line of `px`-pixel text (ascent + descent), in pixels.
    pub fn line_height(&self, px: f32) -> f32 {
        self.font.as_scaled(PxScale::from(px)).height()
    }

    /// Ascent of `px`-pixel text: from the top of a line to its baseline.
    pub fn ascent(&self, px: f32) -> f32 {
        self.font.as_scaled(PxScale::from(px)).ascent()
    }

    /// Lays out `text` at `px` pixels from (`x`, `baseline`) and calls `plot(x, y, coverage)`
    /// for every pixel a glyph touches. Returns the x where the text ends.
    pub fn draw(&self, text: &str, px: f32, x: f32, baseline: f32, mut plot: impl FnMut(i64, i64, f32)) -> f32 {
        let scaled = self.font.as_scaled(PxScale::from(px));
        let mut x = x;
        let mut last = None;
        for c in text.chars() {
            let id = self.font.glyph_id(c);
            if let Some(prev) = last {
                x += scaled.kern(prev, id);
            }
            let glyph = id.with_scale_and_position(PxScale::from(px), ab_glyph::point(x, baseline));
            x += scaled.h_advance(id);
            last = Some(id);
            let Some(outline) = self.font.outline_glyph(glyph) else {
                continue;
            };
            let bounds = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                plot(
                    bounds.min.x as i64 + i64::from(gx),
                    bounds.min.y as i64 + i64::from(gy),
                    coverage.clamp(0.0, 1.0),
                );
            });
        }
        x
    }

    /// The width `text` takes at `px` pixels.
    pub fn width(&self, text: &str, px: f32) -> f32 {
        self.draw(text, px, 0.0, 0.0, |_, _, _| {})
    }
}
