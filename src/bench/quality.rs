//! Time against error (`rayme bench-quality`): renders a scene with a sweep of settings and
//! measures each against a reference render ([`crate::Renderer::reference`]), giving the table,
//! the Pareto front (no other setting is both faster and more accurate) and a plot.

use crate::accel::Accel;
use crate::camera::CameraSpec;
use crate::compare::{compare, ImageMetrics};
use crate::error::Result;
use crate::film::Film;
use crate::render::{AntiAliasing, RenderStats, Renderer, WhittedSettings};
use crate::scene::Scene;
use serde::Serialize;
use std::time::Instant;

/// One point of the sweep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct QualitySetting {
    /// Anti-aliasing.
    #[serde(serialize_with = "display")]
    pub aa: AntiAliasing,
    /// Adaptive AA threshold (ignored by the other modes).
    pub aa_threshold: f32,
    /// Maximum recursion depth.
    pub max_depth: u32,
    /// Minimum contribution.
    pub min_contribution: f32,
    /// Shadow samples per light with a size, sky rays and emitter points per shading point
    /// ([`WhittedSettings::light_samples`]).
    pub light_samples: u32,
}

fn display<S: serde::Serializer>(v: &AntiAliasing, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_str(v)
}

impl QualitySetting {
    /// A short label, e.g. `adaptive@0.05 d5 mc0.0039`, with `ls4` when the light samples are
    /// not the default.
    pub fn label(&self) -> String {
        let aa = if self.aa == AntiAliasing::Adaptive {
            format!("adaptive@{}", self.aa_threshold)
        } else {
            format!("aa {}", self.aa)
        };
        let mut label = format!("{aa} d{} mc{}", self.max_depth, self.min_contribution);
        if self.light_samples != WhittedSettings::default().light_samples {
            label += &format!(" ls{}", self.light_samples);
        }
        label
    }

    /// Whether this is one of the sweep's anti-aliasing points (at the default depth,
    /// contribution and light samples) rather than a depth or contribution point.
    pub fn is_aa_sweep(&self) -> bool {
        let d = WhittedSettings::default();
        self.max_depth == d.max_depth
            && self.min_contribution == d.min_contribution
            && self.light_samples == d.light_samples
    }

    /// The setting at the default depth, contribution and light samples with `aa`.
    fn with_aa(aa: AntiAliasing) -> QualitySetting {
        let d = WhittedSettings::default();
        QualitySetting {
            aa,
            aa_threshold: crate::render::DEFAULT_AA_THRESHOLD,
            max_depth: d.max_depth,
            min_contribution: d.min_contribution,
            light_samples: d.light_samples,
        }
    }
}

/// The standard sweep: anti-aliasing none/4/8/16 and adaptive at thresholds 0.2–0.02 (at the
/// default depth and contribution); max depth 1–8 and min contribution 1e-1–1e-4 (at adaptive
/// 0.05, so aliasing does not hide their effect).
pub fn standard_sweep() -> Vec<QualitySetting> {
    let base = QualitySetting::with_aa(AntiAliasing::None);
    let mut out = Vec::new();
    for aa in [
        AntiAliasing::None,
        AntiAliasing::X4,
        AntiAliasing::X8,
        AntiAliasing::X16,
    ] {
        out.push(QualitySetting { aa, ..base });
    }
    for t in [0.2, 0.14, 0.1, 0.07, 0.05, 0.02] {
        out.push(QualitySetting {
            aa: AntiAliasing::Adaptive,
            aa_threshold: t,
            ..base
        });
    }
    let adaptive = QualitySetting {
        aa: AntiAliasing::Adaptive,
        ..base
    };
    for depth in 1..=8 {
        if depth != base.max_depth {
            out.push(QualitySetting {
                max_depth: depth,
                ..adaptive
            });
        }
    }
    for mc in [1e-1, 1e-2, 1e-3, 1e-4] {
        out.push(QualitySetting {
            min_contribution: mc,
            ..adaptive
        });
    }
    out
}

/// Light samples the soft-light sweep takes at every sample count.
const SOFT_LIGHT_SAMPLES: [u32; 2] = [1, 4];

/// The soft-light sweep, for scenes lit by lights with a size, a sky or emitters, where the
/// error is noise: a fixed count of 1–64 samples per pixel with 1 and 4 light samples each,
/// 1, 4 and 16 samples per pixel with 16 light samples, and adaptive AA at 0.1, 0.05 and
/// 0.025 with 1 and 4. The most any setting takes per pixel and light is 256 samples, a
/// sixteenth of the reference's 256 × 16, so the reference's own noise is a quarter of the
/// best setting's.
pub fn soft_light_sweep() -> Vec<QualitySetting> {
    let mut out = Vec::new();
    for light_samples in SOFT_LIGHT_SAMPLES {
        for spp in [1, 2, 4, 8, 16, 32, 64] {
            out.push(QualitySetting {
                light_samples,
                ..QualitySetting::with_aa(AntiAliasing::Samples(spp))
            });
        }
    }
    for spp in [1, 4, 16] {
        out.push(QualitySetting {
            light_samples: 16,
            ..QualitySetting::with_aa(AntiAliasing::Samples(spp))
        });
    }
    for light_samples in SOFT_LIGHT_SAMPLES {
        for aa_threshold in [0.1, 0.05, 0.025] {
            out.push(QualitySetting {
                aa_threshold,
                light_samples,
                ..QualitySetting::with_aa(AntiAliasing::Adaptive)
            });
        }
    }
    out
}

/// One measured setting.
#[derive(Clone, Debug, Serialize)]
pub struct QualityPoint {
    /// Scene label.
    pub scene: String,
    /// The setting.
    pub setting: QualitySetting,
    /// Fastest render time over the rounds (ms).
    pub time_ms: f64,
    /// Rays per frame.
    pub rays: u64,
    /// Error against the reference.
    pub error: ImageMetrics,
    /// Whether no other point of the same scene is both faster and has a lower ꟻLIP error.
    pub pareto: bool,
}

/// What every render of the sweep shares.
pub struct QualityJob<'a> {
    /// Scene label for the report.
    pub name: String,
    /// The scene.
    pub scene: &'a Scene,
    /// Its acceleration structure.
    pub accel: &'a Accel<'a>,
    /// Camera.
    pub camera: CameraSpec,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Timing rounds (each setting keeps its fastest time).
    pub reps: usize,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
}

impl QualityJob<'_> {
    fn renderer(&self) -> Renderer<'_> {
        let renderer = Renderer::new(self.scene, self.accel)
            .camera(self.camera)
            .resolution(self.width, self.height);
        match self.threads {
            Some(t) => renderer.threads(t),
            None => renderer,
        }
    }

    /// The reference render and its time in ms.
    pub fn reference(&self) -> Result<(Film, f64)> {
        let start = Instant::now();
        let film = self.renderer().reference().render()?;
        Ok((film, start.elapsed().as_secs_f64() * 1e3))
    }

    /// One timed render of `s`: the film, the time in ms and the statistics.
    fn render(&self, s: &QualitySetting) -> Result<(Film, f64, RenderStats)> {
        let start = Instant::now();
        let (film, stats) = self
            .renderer()
            .anti_aliasing(s.aa)
            .aa_threshold(s.aa_threshold)
            .max_depth(s.max_depth)
            .min_contribution(s.min_contribution)
            .light_samples(s.light_samples)
            .render_with_stats()?;
        Ok((film, start.elapsed().as_secs_f64() * 1e3, stats))
    }

    /// Measures every setting against `reference`. The settings are timed in `reps` rounds,
    /// each round rendering every setting once, and each keeps its fastest time: on a shared
    /// machine noise only ever adds time, and interleaving spreads a slow spell over all the
    /// settings instead of one. The error is measured on the first round (renders are
    /// deterministic).
    pub fn sweep(&self, reference: &Film, settings: &[QualitySetting]) -> Result<Vec<QualityPoint>> {
        let mut points = Vec::new();
        for s in settings {
            let (film, time_ms, stats) = self.render(s)?;
            points.push(QualityPoint {
                scene: self.name.clone(),
                setting: *s,
                time_ms,
                rays: stats.total_rays(),
                error: compare(reference, &film)?,
                pareto: false,
            });
        }
        for _ in 1..self.reps {
            for p in &mut points {
                let (_, time_ms, _) = self.render(&p.setting)?;
                p.time_ms = p.time_ms.min(time_ms);
            }
        }
        mark_pareto(&mut points);
        Ok(points)
    }
}

/// Marks the points no other point beats on both time and ꟻLIP error.
pub fn mark_pareto(points: &mut [QualityPoint]) {
    let snapshot: Vec<(f64, f64)> = points.iter().map(|p| (p.time_ms, p.error.flip_mean)).collect();
    for (i, p) in points.iter_mut().enumerate() {
        let (t, e) = snapshot[i];
        p.pareto = !snapshot
            .iter()
            .enumerate()
            .any(|(j, &(tj, ej))| j != i && tj <= t && ej <= e && (tj < t || ej < e));
    }
}

/// The CSV table.
pub fn csv(points: &[QualityPoint]) -> String {
    let mut out = String::from(
        "scene,aa,aa_threshold,max_depth,min_contribution,light_samples,time_ms,rays,rmse,psnr_db,flip_mean,pareto\n",
    );
    for p in points {
        let s = &p.setting;
        out += &format!(
            "{},{},{},{},{},{},{:.3},{},{:.6},{:.3},{:.6},{}\n",
            p.scene,
            s.aa,
            s.aa_threshold,
            s.max_depth,
            s.min_contribution,
            s.light_samples,
            p.time_ms,
            p.rays,
            p.error.rmse,
            p.error.psnr_db,
            p.error.flip_mean,
            p.pareto
        );
    }
    out
}

/// The Markdown table, plus per scene the adaptive-against-16× comparison: the fastest
/// adaptive setting whose error is at most uniform 16×'s, and its time as a fraction of 16×'s.
pub fn markdown(points: &[QualityPoint]) -> String {
    let mut out = String::from(
        "| scene | setting | time ms | rays | RMSE | PSNR dB | ꟻLIP | Pareto |\n|---|---|---|---|---|---|---|---|\n",
    );
    for p in points {
        out += &format!(
            "| {} | {} | {:.1} | {} | {:.5} | {:.2} | {:.5} | {} |\n",
            p.scene,
            p.setting.label(),
            p.time_ms,
            p.rays,
            p.error.rmse,
            p.error.psnr_db,
            p.error.flip_mean,
            if p.pareto { "yes" } else { "" }
        );
    }
    out += "\n";
    for line in adaptive_vs_16x(points).into_iter().chain(convergence(points)) {
        out += &line;
        out += "\n";
    }
    out
}

/// How the error falls with a fixed sample count: the exponent of a least-squares fit of
/// log RMSE against log samples per pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence {
    /// RMSE ∝ spp^slope (−0.5 for independent noise).
    pub slope: f64,
    /// The exponent between the two largest counts alone: where the error has settled into
    /// its asymptotic fall (at a few samples, display clamping and aliasing flatten it).
    pub last_slope: f64,
    /// Fewest and most samples per pixel fitted.
    pub spp: (u32, u32),
}

/// The [`Convergence`] of `points` that take a fixed sample count (`None` with fewer than
/// three counts).
pub fn fit_convergence<'p>(points: impl IntoIterator<Item = &'p QualityPoint>) -> Option<Convergence> {
    let mut xy: Vec<(f64, f64, u32)> = points
        .into_iter()
        .filter_map(|p| match p.setting.aa {
            AntiAliasing::Samples(n) if p.error.rmse > 0.0 => Some(((n as f64).ln(), p.error.rmse.ln(), n)),
            _ => None,
        })
        .collect();
    xy.sort_by_key(|p| p.2);
    if xy.len() < 3 {
        return None;
    }
    let n = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / n,
        xy.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let [.., before, last] = xy[..] else {
        return None;
    };
    Some(Convergence {
        slope: sxy / sxx,
        last_slope: (last.1 - before.1) / (last.0 - before.0),
        spp: (xy[0].2, last.2),
    })
}

/// Per scene and light-sample count, how the RMSE falls with fixed sample counts.
pub fn convergence(points: &[QualityPoint]) -> Vec<String> {
    let mut groups: Vec<(&str, u32)> = points
        .iter()
        .filter(|p| matches!(p.setting.aa, AntiAliasing::Samples(_)))
        .map(|p| (p.scene.as_str(), p.setting.light_samples))
        .collect();
    groups.dedup();
    groups
        .into_iter()
        .filter_map(|(scene, light_samples)| {
            let group = points
                .iter()
                .filter(|p| p.scene == scene && p.setting.light_samples == light_samples);
            let c = fit_convergence(group)?;
            Some(format!(
                "- {scene}, {light_samples} light samples: RMSE falls as spp^{:.2} from {} to {} spp, as spp^{:.2} over the last doubling (independent noise: spp^-0.50)",
                c.slope, c.spp.0, c.spp.1, c.last_slope
            ))
        })
        .collect()
}

/// Per scene: how the adaptive settings compare with uniform 16× at the same depth and
/// contribution.
pub fn adaptive_vs_16x(points: &[QualityPoint]) -> Vec<String> {
    let mut scenes: Vec<&str> = points.iter().map(|p| p.scene.as_str()).collect();
    scenes.dedup();
    let d = WhittedSettings::default();
    scenes
        .into_iter()
        .filter_map(|scene| {
            let same = |p: &&QualityPoint| {
                p.scene == scene
                    && p.setting.max_depth == d.max_depth
                    && p.setting.min_contribution == d.min_contribution
                    && p.setting.light_samples == d.light_samples
            };
            let x16 = points.iter().filter(same).find(|p| p.setting.aa == AntiAliasing::X16)?;
            let best = points
                .iter()
                .filter(same)
                .filter(|p| p.setting.aa == AntiAliasing::Adaptive && p.error.flip_mean <= x16.error.flip_mean)
                .min_by(|a, b| a.time_ms.total_cmp(&b.time_ms));
            Some(match best {
                Some(a) => format!(
                    "- {scene}: adaptive@{} reaches 16x's error (ꟻLIP {:.5} <= {:.5}) in {:.2}x its time ({:.1} ms vs {:.1} ms)",
                    a.setting.aa_threshold,
                    a.error.flip_mean,
                    x16.error.flip_mean,
                    a.time_ms / x16.time_ms,
                    a.time_ms,
                    x16.time_ms
                ),
                None => format!(
                    "- {scene}: no adaptive threshold reached 16x's error (ꟻLIP {:.5})",
                    x16.error.flip_mean
                ),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(time_ms: f64, flip: f64) -> QualityPoint {
        QualityPoint {
            scene: "s".into(),
            setting: standard_sweep()[0],
            time_ms,
            rays: 0,
            error: ImageMetrics {
                rmse: flip,
                psnr_db: 0.0,
                flip_mean: flip,
            },
            pareto: false,
        }
    }

    #[test]
    fn convergence_fits_the_exponent_of_the_error_against_the_sample_count() {
        let sweep = soft_light_sweep();
        let mut points: Vec<QualityPoint> = sweep
            .iter()
            .filter(|s| s.light_samples == 4)
            .map(|s| {
                let mut p = point(1.0, 0.0);
                p.setting = *s;
                if let AntiAliasing::Samples(n) = s.aa {
                    p.error.rmse = 0.3 * (n as f64).powf(-0.62);
                }
                p
            })
            .collect();
        let c = fit_convergence(&points).unwrap();
        assert!(
            (c.slope + 0.62).abs() < 1e-9 && (c.last_slope + 0.62).abs() < 1e-9,
            "{c:?}"
        );
        assert_eq!(c.spp, (1, 64));
        let lines = convergence(&points);
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(lines[0].contains("4 light samples: RMSE falls as spp^-0.62 from 1 to 64 spp, as spp^-0.62"));
        // A floor at small counts flattens the fit but not the last doubling.
        for p in &mut points {
            if let AntiAliasing::Samples(n @ 1..=4) = p.setting.aa {
                p.error.rmse = 0.3 * 4f64.powf(-0.62) * (n as f64 / 4.0).powf(-0.1);
            }
        }
        let c = fit_convergence(&points).unwrap();
        assert!(c.slope > -0.55 && (c.last_slope + 0.62).abs() < 1e-9, "{c:?}");
        points.retain(|p| !matches!(p.setting.aa, AntiAliasing::Samples(n) if n > 2));
        assert_eq!(fit_convergence(&points), None, "two counts fit no exponent");
    }

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let mut p = vec![
            point(1.0, 0.5),
            point(2.0, 0.2),
            point(3.0, 0.3),
            point(4.0, 0.1),
            point(2.0, 0.6),
        ];
        mark_pareto(&mut p);
        let front: Vec<bool> = p.iter().map(|q| q.pareto).collect();
        assert_eq!(front, vec![true, true, false, true, false]);
    }

    #[test]
    fn sweep_covers_the_asked_ranges() {
        let s = standard_sweep();
        for aa in [
            AntiAliasing::None,
            AntiAliasing::X4,
            AntiAliasing::X8,
            AntiAliasing::X16,
        ] {
            assert!(s.iter().any(|q| q.aa == aa));
        }
        assert!((1..=8).all(|d| s.iter().any(|q| q.max_depth == d)));
        for mc in [1e-1f32, 1e-2, 1e-3, 1e-4] {
            assert!(s.iter().any(|q| q.min_contribution == mc));
        }
        assert!(s.iter().filter(|q| q.aa == AntiAliasing::Adaptive).count() >= 4);
        let aa: Vec<_> = s.iter().filter(|q| q.is_aa_sweep()).collect();
        assert_eq!(aa.len(), 10, "none, 4, 8, 16 and six adaptive thresholds");
        assert!(aa.iter().all(|q| q.max_depth == 5));
    }
}
