//! Progressive rendering: a quick preview of the whole image first, then the final image in
//! interleaved shares of its tiles, so that every intermediate film is a complete picture that
//! sharpens where the final tiles have landed, and the last one is exactly the one-pass render.

use super::{AntiAliasing, RenderStats, Renderer};
use crate::error::Result;
use crate::film::Film;
use crate::partial::TileShare;

/// How a progressive render ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// Every pass ran: the film equals [`Renderer::render`]'s.
    Complete,
    /// Cancelled after this many of the final passes (the rest of the film holds the preview).
    Cancelled(u32),
}

impl<'a> Renderer<'a> {
    /// The preview: no anti-aliasing, camera rays and their shadow rays only.
    pub fn preview(&self) -> Renderer<'a> {
        let mut preview = self.clone();
        preview.aa = AntiAliasing::None;
        preview.settings.max_depth = 0;
        preview.share = None;
        preview
    }

    /// Renders the preview, then the final image in `passes` interleaved shares of its tiles
    /// (see [`TileShare`]), calling `on_pass(film, passes done, passes)` after the preview
    /// (0 done) and after each share. Each tile's pixels do not depend on the other tiles, so
    /// after the last pass the film equals the one-pass render bit for bit. A set cancel flag
    /// ([`Renderer::cancel`]) stops it within a tile.
    pub fn render_progressive(
        &self,
        passes: u32,
        mut on_pass: impl FnMut(&Film, u32, u32) -> Result<()>,
    ) -> Result<(Film, RenderStats, Progress)> {
        self.validate()?;
        let passes = passes.max(1);
        let mut film = Film::new(self.width, self.height);
        let mut stats = self.preview().render_into(&mut film)?;
        if self.is_cancelled() {
            return Ok((film, stats, Progress::Cancelled(0)));
        }
        on_pass(&film, 0, passes)?;
        for index in 0..passes {
            let share = self.clone().share(TileShare { index, count: passes });
            stats.merge(&share.render_into(&mut film)?);
            if self.is_cancelled() {
                return Ok((film, stats, Progress::Cancelled(index)));
            }
            on_pass(&film, index + 1, passes)?;
        }
        Ok((film, stats, Progress::Complete))
    }
}
