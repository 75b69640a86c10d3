//! The time-against-error plot of a quality sweep (log–log, one colour per scene, Pareto points
//! filled), drawn with plotters into an RGB buffer.

use super::quality::QualityPoint;
use crate::error::{Error, Result};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::OnceLock;

/// Registers a sans-serif font for plot labels once; false when none could be read (the plot
/// is then drawn without text).
fn font_ready() -> bool {
    static READY: OnceLock<bool> = OnceLock::new();
    *READY.get_or_init(|| {
        // `RAYME_PLOT_FONT`, `RAYME_FONT`, or DejaVu Sans.
        let path = crate::text::font_path(Some("RAYME_PLOT_FONT"));
        match std::fs::read(&path) {
            Ok(bytes) => {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
            }
            Err(_) => false,
        }
    })
}

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Invalid(format!("cannot draw the plot: {e}"))
}

/// Draws the plot; returns RGB8 pixels of `width` × `height` and whether labels were drawn.
pub fn time_error_plot(points: &[QualityPoint], width: u32, height: u32) -> Result<(Vec<u8>, bool)> {
    let mut buf = vec![255u8; (width * height * 3) as usize];
    let labels = font_ready();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let (t_min, t_max) = bounds(points.iter().map(|p| p.time_ms).filter(|&v| positive(v)));
        let (e_min, e_max) = bounds(points.iter().map(|p| p.error.flip_mean).filter(|&v| positive(v)));
        let mut builder = ChartBuilder::on(&root);
        builder.margin(20);
        if labels {
            builder
                .caption("render time against error (vs reference)", ("sans-serif", 22))
                .x_label_area_size(45)
                .y_label_area_size(70);
        }
        let mut chart = builder
            .build_cartesian_2d((t_min..t_max).log_scale(), (e_min..e_max).log_scale())
            .map_err(plot_err)?;
        if labels {
            chart
                .configure_mesh()
                .x_desc("time per frame (ms)")
                .y_desc("mean FLIP error")
                .draw()
                .map_err(plot_err)?;
        }
        let mut scenes: Vec<&str> = points.iter().map(|p| p.scene.as_str()).collect();
        scenes.dedup();
        for (k, scene) in scenes.iter().enumerate() {
            let colour = Palette99::pick(k).to_rgba();
            let mine: Vec<&QualityPoint> = points
                .iter()
                .filter(|p| p.scene == *scene && positive(p.time_ms) && positive(p.error.flip_mean))
                .collect();
            let series = chart
                .draw_series(mine.iter().map(|p| {
                    let style = if p.pareto {
                        colour.filled()
                    } else {
                        colour.stroke_width(1)
                    };
                    Circle::new((p.time_ms, p.error.flip_mean), 5, style)
                }))
                .map_err(plot_err)?;
            if labels {
                series
                    .label(*scene)
                    .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
            }
            let mut front: Vec<(f64, f64)> = mine
                .iter()
                .filter(|p| p.pareto)
                .map(|p| (p.time_ms, p.error.flip_mean))
                .collect();
            front.sort_by(|a, b| a.0.total_cmp(&b.0));
            chart.draw_series(LineSeries::new(front, colour)).map_err(plot_err)?;
        }
        if labels {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok((buf, labels))
}

/// A log-friendly range around the values (a decade each side when there is only one).
fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() || hi <= 0.0 {
        return (1e-3, 1.0);
    }
    (lo / 1.5, hi * 1.5)
}
