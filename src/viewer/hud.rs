//! The viewer's on-screen status lines: text (see [`crate::text`]; `RAYME_VIEW_FONT` also
//! names a font) over a darkened band at the top of the frame. Without a font the lines are
//! left out (the window title carries the same status).

use crate::text::TextPainter;

/// Text size in pixels.
const TEXT_PX: f32 = 14.0;

/// The status overlay.
pub struct Hud {
    painter: Option<TextPainter>,
}

impl Hud {
    /// Loads the font; a missing or unreadable font leaves the overlay without text.
    pub fn load() -> Hud {
        Hud {
            painter: TextPainter::load(Some("RAYME_VIEW_FONT")),
        }
    }

    /// Whether text can be drawn.
    pub fn has_font(&self) -> bool {
        self.painter.is_some()
    }

    /// Draws `lines` over the top of `pixels` (0RGB, row-major, `width` wide).
    pub fn draw(&self, pixels: &mut [u32], width: usize, lines: &[String]) {
        let Some(painter) = &self.painter else {
            return;
        };
        if width == 0 {
            return;
        }
        let height = pixels.len() / width;
        let line_h = painter.line_height(TEXT_PX).ceil() as usize + 2;
        let band = (line_h * lines.len() + 4).min(height);
        for p in &mut pixels[..band * width] {
            // Halve each channel: a translucent dark band that keeps the text readable.
            *p = (*p >> 1) & 0x007f_7f7f;
        }
        for (row, line) in lines.iter().enumerate() {
            let baseline = 2.0 + (row * line_h) as f32 + painter.ascent(TEXT_PX);
            painter.draw(line, TEXT_PX, 6.0, baseline, |px, py, coverage| {
                if px < 0 || py < 0 || px as usize >= width || py as usize >= band {
                    return;
                }
                let p = &mut pixels[py as usize * width + px as usize];
                let blend = |shift: u32| {
                    let c = ((*p >> shift) & 0xff) as f32;
                    ((c + (255.0 - c) * coverage) as u32) << shift
                };
                *p = blend(16) | blend(8) | blend(0);
            });
        }
    }
}
