//! `rayme compare`: error of an image against a reference.

use super::print_stdout;
use clap::Args;
use rayme::atomic_write::PendingOutput;
use rayme::compare::compare_with_map;
use rayme::error::Result;
use rayme::image_io::{load_film, write_film, ImageFormat};
use std::path::PathBuf;

/// `rayme compare` arguments.
#[derive(Args)]
pub struct CompareArgs {
    /// The reference image (.png or .exr), e.g. from `rayme render --reference`.
    pub reference: PathBuf,
    /// The image to measure.
    pub test: PathBuf,
    /// Write the ꟻLIP error heat map here (.png or .exr).
    #[arg(long, value_name = "FILE")]
    pub heatmap: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Prints RMSE, PSNR and mean ꟻLIP of `test` against `reference`.
pub fn compare(args: CompareArgs) -> Result<()> {
    let pending = match &args.heatmap {
        Some(p) => {
            ImageFormat::from_path(p)?;
            Some(PendingOutput::create(p)?)
        }
        None => None,
    };
    let reference = load_film(&args.reference)?;
    let test = load_film(&args.test)?;
    let (error, heat) = compare_with_map(&reference, &test).map_err(|e| {
        rayme::Error::Invalid(format!(
            "cannot compare {} with {}: {e}",
            args.reference.display(),
            args.test.display()
        ))
    })?;
    if let Some(p) = pending {
        write_film(&heat, p)?;
    }
    if args.json {
        print_stdout(&(serde_json::to_string_pretty(&error).expect("serialises") + "\n"));
    } else {
        print_stdout(&format!(
            "rmse {:.6}\npsnr {:.2} dB\nflip {:.6}\n",
            error.rmse, error.psnr_db, error.flip_mean
        ));
    }
    Ok(())
}
