//! The `rayme` command line: render, info, bench, bench-frame, compare, bench-quality, gallery,
//! merge, trace-pixel and view.
#![forbid(unsafe_code)]

mod cli;

use clap::{Parser, Subcommand};
use cli::bench::{BenchArgs, BenchFrameArgs};
use cli::render::RenderArgs;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "rayme",
    version,
    about = "A fast, accurate Whitted-style ray tracer (Embree 4 or a pure-Rust BVH)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (.obj, .gltf, .glb) to an image.
    Render(RenderArgs),
    /// Print a scene's triangle, instance, material and light counts, its bounds, and the
    /// backends this build has.
    Info(cli::info::InfoArgs),
    /// Measure BVH build time and ray throughput (primary, shadow, cosine-random rays).
    Bench(BenchArgs),
    /// Measure whole-frame render time (after load and build) per backend and variant
    /// (plain, profiled, no work skipping), side by side in alternating rounds.
    BenchFrame(BenchFrameArgs),
    /// Measure an image's error against a reference: RMSE, PSNR and mean FLIP, with an
    /// optional FLIP heat map.
    Compare(cli::compare::CompareArgs),
    /// Render scenes with a sweep of settings (AA, depth, min contribution) and measure time
    /// against error versus a reference render: CSV, Markdown, a plot and the Pareto front.
    #[command(mut_arg("width", |a| a.default_value("480")), mut_arg("height", |a| a.default_value("270")))]
    BenchQuality(cli::quality::QualityArgs),
    /// Render every scene file (.obj, .gltf, .glb) under a folder into one contact-sheet PNG
    /// labelled with the file names.
    #[command(mut_arg("width", |a| a.default_value("320")), mut_arg("height", |a| a.default_value("240")))]
    Gallery(cli::gallery::GalleryArgs),
    /// Assemble the partial renders of `rayme render --tiles K/N` into one image, refusing
    /// missing, overlapping or mismatched parts.
    Merge(cli::merge::MergeArgs),
    /// Print the full tree of rays of one pixel (or a few): kinds, hits, lights and why each
    /// was culled, occluded or used, Fresnel weights, contributions; --json, --overlay.
    TracePixel(cli::trace::TraceArgs),
    /// Open an interactive, progressive, ray-traced viewer: drag to orbit (shift or middle
    /// button: pan), wheel to zoom, hold the right button and W A S D Q E to fly; B backend,
    /// [ ] depth, M anti-aliasing, F reflections, T refractions, L depth of field, Ctrl+click
    /// focus there, S save camera, R render to a file, H status lines, Esc quit. --script/--max-frames/--screenshot/--headless drive it
    /// without a person.
    #[command(mut_arg("height", |a| a.default_value("360")))]
    View(cli::view::ViewArgs),
}

fn main() -> ExitCode {
    // A bug must still fail with one line, not a backtrace dump.
    // (Parser panics the loaders catch and report as errors stay quiet.)
    std::panic::set_hook(Box::new(|info| {
        if !rayme::load::is_catching_parser_panic() {
            eprintln!("rayme: internal error: {info}");
        }
    }));
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => cli::render::render(args),
        Command::Info(args) => cli::info::info(args),
        Command::Bench(args) => cli::bench::bench(args),
        Command::BenchFrame(args) => cli::bench::bench_frame(args),
        Command::Compare(args) => cli::compare::compare(args),
        Command::BenchQuality(args) => cli::quality::bench_quality(args),
        Command::Gallery(args) => cli::gallery::gallery(args),
        Command::Merge(args) => cli::merge::merge(args),
        Command::TracePixel(args) => cli::trace::trace_pixel(args),
        Command::View(args) => cli::view::view(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ rayme::Error::Interrupted(_)) => {
            eprintln!("rayme: {e}");
            // The shell's convention for a process ended by SIGINT.
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("rayme: error: {e}");
            ExitCode::FAILURE
        }
    }
}
