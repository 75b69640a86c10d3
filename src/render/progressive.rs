//! Progressive rendering: a quick preview of the whole image first, then the final image in
//! interleaved shares of its tiles, so that every intermediate film is a complete picture that
//! sharpens where the final tiles have landed, and the last one is exactly the one-pass render.

use super::tiles::TileShare;
use super::{AntiAliasing, RenderStats, Renderer};
use crate::error::Result;
use crate::film::Film;

/// How a progressive render ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// Every pass ran: the film equals [`Renderer::render`]'s.
    Complete,
    /// Interrupted after this many of the final passes (the rest of the film holds the preview).
    Interrupted(u32),
}

impl<'a> Renderer<'a> {
    /// The preview: no anti-aliasing, camera rays and their shadow rays only, one sample per
    /// light with a size, emitter, sky and ambient occlusion.
    pub fn preview(&self) -> Renderer<'a> {
        let mut preview = self.clone();
        preview.aa = AntiAliasing::None;
        preview.settings.max_depth = 0;
        preview.settings.light_samples = 1;
        preview.share = None;
        preview
    }

    /// Renders pass `pass` of a progressive render into `film`: pass 0 is the preview over the
    /// whole film, pass k (1 ≤ k ≤ `shares`) lands share k − 1 of `shares` interleaved shares
    /// of the final tiles (see [`TileShare`]). Each tile's pixels do not depend on the other
    /// tiles, so after passes 0..=`shares` the film equals the one-pass render bit for bit.
    pub fn render_pass(&self, film: &mut Film, pass: u32, shares: u32) -> Result<RenderStats> {
        if pass == 0 {
            return self.render_preview(film);
        }
        let share = TileShare {
            index: pass - 1,
            count: shares,
        };
        self.clone().share(share).render_into(film)
    }

    /// The preview over the whole of `film`, at the [`Renderer::preview_scale`]: with a scale
    /// k > 1, rendered at 1/k of the size (rounded up, same field of view) and each pixel
    /// taking the value of the preview pixel it lies in.
    fn render_preview(&self, film: &mut Film) -> Result<RenderStats> {
        let k = self.preview_scale;
        if k <= 1 {
            return self.preview().render_into(film);
        }
        self.check_film(film)?;
        let (w, h) = (self.width.div_ceil(k), self.height.div_ceil(k));
        let mut small = Film::new(w, h);
        let stats = self.preview().resolution(w, h).render_into(&mut small)?;
        let (width, k, w) = (film.width() as usize, k as usize, w as usize);
        let mut upsample = || {
            use rayon::prelude::*;
            // Each band of k rows is the first row k times; a row is each preview pixel k times.
            film.pixels_mut()
                .par_chunks_mut(width * k)
                .zip(small.pixels().par_chunks(w))
                .for_each(|(band, from)| {
                    let (first, rest) = band.split_at_mut(width);
                    for (block, &value) in first.chunks_mut(k).zip(from) {
                        block.fill(value);
                    }
                    for row in rest.chunks_mut(width) {
                        row.copy_from_slice(first);
                    }
                });
        };
        match self.pool {
            Some(pool) => pool.install(upsample),
            None => upsample(),
        }
        Ok(stats)
    }

    /// Renders every pass of [`Renderer::render_pass`] in turn, calling `on_pass(film, shares
    /// done, passes)` after the preview (0 done) and after each share. A set interrupt flag
    /// ([`Renderer::interrupt_flag`]) stops it within a tile.
    pub fn render_progressive(
        &self,
        passes: u32,
        mut on_pass: impl FnMut(&Film, u32, u32) -> Result<()>,
    ) -> Result<(Film, RenderStats, Progress)> {
        self.validate()?;
        let passes = passes.max(1);
        let mut film = Film::new(self.width, self.height);
        let mut stats = RenderStats::new(self.profile);
        for pass in 0..=passes {
            stats.merge(&self.render_pass(&mut film, pass, passes)?);
            if self.is_interrupted() {
                return Ok((film, stats, Progress::Interrupted(pass.saturating_sub(1))));
            }
            on_pass(&film, pass, passes)?;
        }
        Ok((film, stats, Progress::Complete))
    }
}
