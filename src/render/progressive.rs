//! Progressive rendering: a quick preview of the whole image first, then the final image in
//! passes, so that every intermediate film is a complete picture and the last one is exactly
//! the one-pass render. A fixed sample count (`--spp N`) accumulates: each pass adds the next
//! range of every pixel's samples ([`sample_passes`]: 1, 1, 2, 4… samples, doubling up to 8
//! or about a sixteenth of the count a pass), so the whole image converges at once. Other
//! anti-aliasing modes land the final tiles in interleaved shares.

use super::tiles::{sample_passes, TileShare};
use super::{AntiAliasing, LearntGuide, RenderStats, Renderer, TileWork};
use crate::error::{Error, Result};
use crate::film::Film;
use std::ops::Range;

/// How a progressive render ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// Every pass ran: the film equals [`Renderer::render`]'s.
    Complete,
    /// Interrupted after `done` of the `passes` final passes (the film holds the last complete
    /// pass's image: the preview where a share's tiles have not landed, or the mean of the
    /// samples added so far).
    Interrupted {
        /// Final passes done.
        done: u32,
        /// Final passes in all.
        passes: u32,
    },
}

/// A progressive render under way: what its passes carry from one to the next, and which
/// comes next. [`Renderer::progression`] starts one; [`Progression::render_next`] renders its
/// passes in turn, with the same renderer settings each time.
pub struct Progression {
    plan: PassPlan,
    /// Final passes done; `None` before the preview.
    done: Option<u32>,
    /// The view's sky guide, once the first final pass has learnt it (the later ones reuse
    /// it); `None` before.
    guide: Option<LearntGuide>,
}

/// How the final passes split the work.
enum PassPlan {
    /// Each pass lands one of `count` interleaved shares of the final tiles.
    Shares { count: u32 },
    /// Each pass adds one range of every pixel's samples to `sums`.
    Samples { ranges: Vec<Range<u32>>, sums: Film },
}

impl Progression {
    /// Final passes, after the preview.
    pub fn passes(&self) -> u32 {
        match &self.plan {
            PassPlan::Shares { count } => *count,
            PassPlan::Samples { ranges, .. } => ranges.len() as u32,
        }
    }

    /// Final passes done; `None` before the preview.
    pub fn done(&self) -> Option<u32> {
        self.done
    }

    /// Whether every pass has run: the film is the one-pass render.
    pub fn is_complete(&self) -> bool {
        self.done == Some(self.passes())
    }

    /// For a render that accumulates samples: the samples per pixel the film holds so far and
    /// the final count (`None` for tile shares).
    pub fn samples(&self) -> Option<(u32, u32)> {
        let PassPlan::Samples { ranges, .. } = &self.plan else {
            return None;
        };
        let have = match self.done {
            None | Some(0) => 0,
            Some(k) => ranges[k as usize - 1].end,
        };
        Some((have, ranges.last().map_or(0, |r| r.end)))
    }

    /// Skips the preview, for a film nobody looks at before it is final (a background render).
    pub fn skip_preview(mut self) -> Progression {
        self.done = Some(self.done.unwrap_or(0));
        self
    }

    /// Renders the next pass into `film` with `renderer` (the one that started the
    /// progression): the preview over the whole film first, then each final pass. After an
    /// interrupted pass ([`Renderer::is_interrupted`]) the film keeps the previous pass's
    /// image and the progression does not advance.
    pub fn render_next(&mut self, renderer: &Renderer, film: &mut Film) -> Result<RenderStats> {
        let Some(done) = self.done else {
            let stats = renderer.render_preview(film)?;
            if !renderer.is_interrupted() {
                self.done = Some(0);
            }
            return Ok(stats);
        };
        if self.is_complete() {
            return Err(Error::Invalid("the progressive render is complete".into()));
        }
        let stats = match &mut self.plan {
            PassPlan::Shares { count } => {
                let share = TileShare {
                    index: done,
                    count: *count,
                };
                renderer
                    .clone()
                    .share(share)
                    .run_tiles_sharing(film, TileWork::Final, &mut self.guide)?
            }
            PassPlan::Samples { ranges, sums } => {
                let range = ranges[done as usize].clone();
                let end = range.end;
                renderer.check_film(film)?;
                // Every tile, as the shares plan lands every share whatever the renderer's own.
                let mut whole = renderer.clone();
                whole.share = None;
                let stats = whole.run_tiles_sharing(sums, TileWork::AddSamples(range), &mut self.guide)?;
                if !renderer.is_interrupted() {
                    renderer.install(|| mean_of_sums(film, sums, end))?;
                }
                stats
            }
        };
        if !renderer.is_interrupted() {
            self.done = Some(done + 1);
        }
        Ok(stats)
    }
}

/// `film` = `sums` / `count`, pixel by pixel, as a one-pass render divides its sums.
fn mean_of_sums(film: &mut Film, sums: &Film, count: u32) {
    use rayon::prelude::*;
    film.pixels_mut()
        .par_chunks_mut(4096)
        .zip(sums.pixels().par_chunks(4096))
        .for_each(|(out, sums)| {
            for (o, &s) in out.iter_mut().zip(sums) {
                *o = s / count as f32;
            }
        });
}

impl<'a> Renderer<'a> {
    /// The preview: no anti-aliasing, camera rays and their shadow rays only, one sample per
    /// light with a size, emitter, sky and ambient occlusion, and no sky guide to learn first.
    pub fn preview(&self) -> Renderer<'a> {
        let mut preview = self.clone();
        preview.aa = AntiAliasing::None;
        preview.settings.max_depth = 0;
        preview.settings.light_samples = 1;
        preview.settings.sky_guide = false;
        preview.share = None;
        preview
    }

    /// A progressive render of this renderer's image: with a fixed count of n ≥ 2 samples per
    /// pixel, one pass per range of [`sample_passes`]`(n)`; otherwise `shares` passes, each
    /// landing one interleaved share of the final tiles ([`TileShare`]; at least one). Each
    /// tile's pixels, and each pixel's samples, do not depend on the rest, so after the last
    /// pass the film equals the one-pass render bit for bit.
    pub fn progression(&self, shares: u32) -> Progression {
        let plan = match self.aa {
            AntiAliasing::Samples(n) if n >= 2 => PassPlan::Samples {
                ranges: sample_passes(n),
                sums: Film::new(self.width, self.height),
            },
            _ => PassPlan::Shares { count: shares.max(1) },
        };
        Progression {
            plan,
            done: None,
            guide: None,
        }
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
        self.install(|| {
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
        })?;
        Ok(stats)
    }

    /// Renders a whole [`Renderer::progression`] (`shares` for tile shares), calling
    /// `on_pass(film, final passes done, passes)` after the preview (0 done) and after each
    /// final pass. A set interrupt flag ([`Renderer::interrupt_flag`]) stops it within a tile.
    pub fn render_progressive(
        &self,
        shares: u32,
        mut on_pass: impl FnMut(&Film, u32, u32) -> Result<()>,
    ) -> Result<(Film, RenderStats, Progress)> {
        self.validate()?;
        let mut progression = self.progression(shares);
        let passes = progression.passes();
        let mut film = Film::new(self.width, self.height);
        let mut stats = RenderStats::new(self.profile);
        while !progression.is_complete() {
            stats.merge(&progression.render_next(self, &mut film)?);
            if self.is_interrupted() {
                let done = progression.done().unwrap_or(0);
                return Ok((film, stats, Progress::Interrupted { done, passes }));
            }
            on_pass(&film, progression.done().unwrap_or(0), passes)?;
        }
        Ok((film, stats, Progress::Complete))
    }
}
