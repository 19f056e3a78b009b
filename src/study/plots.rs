//! The study's PNG plots, drawn with plotters' bitmap backend and egui's default
//! font (so no system fonts are needed).
//!
//! - `error_vs_time.png`: RMSE after the fixed frame count against milliseconds per
//!   frame, log-log, one colour per family, the Pareto front joined.
//! - `error_vs_steps.png`: the deterministic convergence of each quadrature, with
//!   the fitted order in the legend.
//! - `termination_bias.png`: mean bias of cut-off and roulette against threshold,
//!   with the reference's noise band.

use super::{Convergence, Group, Reference, Row, pareto_front};
use plotters::prelude::*;
use std::path::Path;

/// A plot that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("drawing {path}: {message}")]
pub struct PlotError {
    path: String,
    message: String,
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

fn err(path: &Path) -> impl Fn(String) -> PlotError + '_ {
    move |message| PlotError { path: path.display().to_string(), message }
}

/// A white 900 x 600 bitmap at `path`, with the font registered.
fn canvas(path: &Path) -> Result<DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>, PlotError> {
    register_font();
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| err(path)(x.to_string()))?;
    Ok(root)
}

fn colour(g: Group) -> RGBColor {
    match g {
        Group::Steps => RGBColor(31, 119, 180),
        Group::NoJitter => RGBColor(148, 103, 189),
        Group::LightSteps => RGBColor(44, 160, 44),
        Group::Termination => RGBColor(214, 39, 40),
        Group::Bake => RGBColor(255, 127, 14),
    }
}

fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 1e-6..1.0;
    }
    lo * 0.7..hi * 1.4
}

/// Error against time per frame with the Pareto front.
pub fn error_vs_time(
    path: &Path,
    rows: &[Row],
    reference: &Reference,
    title: &str,
    frames: u32,
) -> Result<(), PlotError> {
    let e = err(path);
    let root = canvas(path)?;
    let xr = log_range(rows.iter().map(|r| r.ms_per_frame));
    let yr = log_range(rows.iter().map(|r| r.fixed_frames.rmse).chain([reference.noise_rms]));
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{title}: error after {frames} frames against time per frame"), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.clone().log_scale(), yr.log_scale())
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("ms per frame")
        .y_desc("RMSE against the reference")
        .x_label_formatter(&|v| format!("{v:.2}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|x| e(x.to_string()))?;
    for g in [Group::Steps, Group::NoJitter, Group::LightSteps, Group::Termination, Group::Bake] {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.config.group == g && r.fixed_frames.rmse > 0.0)
            .map(|r| (r.ms_per_frame, r.fixed_frames.rmse))
            .collect();
        if pts.is_empty() {
            continue;
        }
        let c = colour(g);
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))
            .map_err(|x| e(x.to_string()))?
            .label(g.name())
            .legend(move |(x, y)| Circle::new((x, y), 4, c.filled()));
    }
    let front: Vec<(f64, f64)> =
        pareto_front(rows).iter().map(|&i| (rows[i].ms_per_frame, rows[i].fixed_frames.rmse)).collect();
    chart
        .draw_series(LineSeries::new(front, BLACK.stroke_width(1)))
        .map_err(|x| e(x.to_string()))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK));
    let noise = reference.noise_rms;
    chart
        .draw_series(LineSeries::new(vec![(xr.start, noise), (xr.end, noise)], BLACK.mix(0.4).stroke_width(1)))
        .map_err(|x| e(x.to_string()))?
        .label("reference noise")
        .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.mix(0.4)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    root.present().map_err(|x| e(x.to_string()))
}

/// Deterministic error against step count with fitted orders.
pub fn error_vs_steps(path: &Path, series: &[Convergence], title: &str) -> Result<(), PlotError> {
    let e = err(path);
    let root = canvas(path)?;
    let xr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0 as f64)));
    let yr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{title}: convergence with step count (pixel centres, no jitter)"), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.log_scale(), yr.log_scale())
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("steps")
        .y_desc("RMSE against 2x the reference steps")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|x| e(x.to_string()))?;
    for (s, c) in series.iter().zip([RGBColor(214, 39, 40), RGBColor(31, 119, 180)]) {
        let pts: Vec<(f64, f64)> = s.points.iter().filter(|p| p.1 > 0.0).map(|p| (p.0 as f64, p.1)).collect();
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled()))).map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))
            .map_err(|x| e(x.to_string()))?
            .label(format!("{} (fitted order {:.2})", s.quadrature, s.order))
            .legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    root.present().map_err(|x| e(x.to_string()))
}

/// Mean bias of cut-off and roulette against threshold.
pub fn termination_bias(
    path: &Path,
    rows: &[Row],
    reference: &Reference,
    title: &str,
    frames: u32,
) -> Result<(), PlotError> {
    let e = err(path);
    let root = canvas(path)?;
    let parse = |label: &str| {
        label.split("below ").nth(1).and_then(|s| s.split(',').next()).and_then(|s| s.trim().parse::<f64>().ok())
    };
    let pick = |name: &str, c: RGBColor, keep: &dyn Fn(&str) -> bool| {
        let mut pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.config.group == Group::Termination && keep(&r.config.label))
            .filter_map(|r| parse(&r.config.label).map(|t| (t, r.fixed_frames.mean_bias)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        (name.to_string(), c, pts)
    };
    let series = vec![
        pick("cut-off", RGBColor(214, 39, 40), &|l| l.starts_with("cut-off")),
        pick("roulette, d 2", RGBColor(31, 119, 180), &|l| l.starts_with("roulette") && l.ends_with("d 2")),
        pick("roulette, d 10", RGBColor(44, 160, 44), &|l| l.starts_with("roulette") && l.ends_with("d 10")),
    ];
    let xr = log_range(series.iter().flat_map(|s| s.2.iter().map(|p| p.0)));
    let ymax = series.iter().flat_map(|s| s.2.iter().map(|p| p.1.abs())).fold(1e-9, f64::max) * 1.3;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{title}: mean bias of early termination"), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.clone().log_scale(), -ymax..ymax)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("transmittance threshold")
        .y_desc("mean (image - reference)")
        .x_label_formatter(&|v| format!("{v:.3}"))
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .draw()
        .map_err(|x| e(x.to_string()))?;
    // Two standard errors of a mean over all pixels and channels, taking the
    // configuration's per-pixel noise as the reference's scaled to its frame count.
    let n = (reference.image.pixels.len() * 3).max(1) as f64;
    let band = 2.0 * reference.noise_rms * (1.0 + reference.frames as f64 / frames.max(1) as f64).sqrt() / n.sqrt();
    chart
        .draw_series(std::iter::once(Rectangle::new([(xr.start, -band), (xr.end, band)], BLACK.mix(0.1).filled())))
        .map_err(|x| e(x.to_string()))?
        .label("2 standard errors of the mean bias")
        .legend(|(x, y)| Rectangle::new([(x - 10, y - 5), (x + 10, y + 5)], BLACK.mix(0.1).filled()));
    for (name, c, pts) in series {
        if pts.is_empty() {
            continue;
        }
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled()))).map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))
            .map_err(|x| e(x.to_string()))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    root.present().map_err(|x| e(x.to_string()))
}
