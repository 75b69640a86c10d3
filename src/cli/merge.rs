//! `rayme merge`: assemble the shares of a split render.

use clap::Args;
use rayme::atomic_write::PendingOutput;
use rayme::error::Result;
use rayme::partial::{merge as merge_parts, PartialFilm};
use std::path::PathBuf;

#[derive(Args)]
pub struct MergeArgs {
    /// Partial renders (.rpart) written by `rayme render --tiles K/N`, all N of them.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output image (.png or .exr).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// No summary line.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn merge(args: MergeArgs) -> Result<()> {
    rayme::image_io::ImageFormat::from_path(&args.output)?;
    let pending = PendingOutput::create(&args.output)?;
    let parts = args
        .parts
        .iter()
        .map(|p| PartialFilm::read(p).map(|f| (p.clone(), f)))
        .collect::<Result<Vec<_>>>()?;
    let film = merge_parts(&parts)?;
    rayme::image_io::write_film(&film, pending)?;
    if !args.quiet {
        eprintln!(
            "rayme: merged {} parts into {} ({}x{})",
            parts.len(),
            args.output.display(),
            film.width(),
            film.height()
        );
    }
    Ok(())
}
