//! The study's PNG plots, drawn with plotters' bitmap backend and egui's default
//! font (so no system fonts are needed).
//!
//! - `error_vs_time.png`: RMSE after the fixed frame count against milliseconds per
//!   frame, log-log, one colour per family, the Pareto front joined.
//! - `error_vs_steps.png`: the deterministic convergence of each quadrature, with
//!   the fitted order in the legend.
//! - `termination_bias.png`: mean bias of cut-off and roulette against threshold,
//!   with the reference's noise band.
//! - `bounces.png` (scenes that scatter): volpath's mean radiance at max_bounces
//!   1 to 64 relative to the 64-bounce image, with two standard errors.
//!
//! `error_vs_time.png` holds the rows compared with the ray marcher's reference:
//! the marcher's groups as circles, volpath's single-scattering groups as
//! triangles. The bounce sweep has another reference and only its own plot.

use super::{Convergence, Group, Reference, ReferenceKind, Row, pareto_front};
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
use std::path::Path;

/// A chart with f64 axes (linear or logarithmic) on a bitmap.
type Chart<'a, X, Y> = ChartContext<'a, BitMapBackend<'a>, Cartesian2d<X, Y>>;
/// The drawing area of a plot.
type Root<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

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

/// How an axis writes its tick values.
type TickFormat<'f> = &'f dyn Fn(&f64) -> String;

/// An f64 axis, linear or logarithmic, whose ticks plotters can format.
trait Axis: Ranged<ValueType = f64> + ValueFormatter<f64> {}
impl<T: Ranged<ValueType = f64> + ValueFormatter<f64>> Axis for T {}

/// The chart of a plot: its caption, label areas and axis ranges.
fn chart<'a, X: AsRangedCoord<Value = f64>, Y: AsRangedCoord<Value = f64>>(
    root: &Root<'a>,
    path: &Path,
    caption: String,
    x: X,
    y: Y,
) -> Result<Chart<'a, X::CoordDescType, Y::CoordDescType>, PlotError> {
    ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)
        .map_err(|x| err(path)(x.to_string()))
}

/// Draws the axes with their descriptions and tick formats.
fn mesh<X: Axis, Y: Axis>(
    chart: &mut Chart<X, Y>,
    path: &Path,
    (x_desc, y_desc): (&str, &str),
    (x_fmt, y_fmt): (TickFormat, TickFormat),
) -> Result<(), PlotError> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(x_fmt)
        .y_label_formatter(y_fmt)
        .draw()
        .map_err(|x| err(path)(x.to_string()))
}

/// One series as points joined by a line, with its legend entry.
fn points_and_line<X: Axis, Y: Axis>(
    chart: &mut Chart<X, Y>,
    path: &Path,
    pts: Vec<(f64, f64)>,
    c: RGBColor,
    label: String,
) -> Result<(), PlotError> {
    let e = err(path);
    chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled()))).map_err(|x| e(x.to_string()))?;
    chart
        .draw_series(LineSeries::new(pts, c.stroke_width(2)))
        .map_err(|x| e(x.to_string()))?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], c.stroke_width(2)));
    Ok(())
}

/// Draws the legend and writes the file.
fn finish<X: Axis, Y: Axis>(mut chart: Chart<X, Y>, root: &Root, path: &Path) -> Result<(), PlotError> {
    let e = err(path);
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    root.present().map_err(|x| e(x.to_string()))
}

fn colour(g: Group) -> RGBColor {
    match g {
        Group::Steps => RGBColor(31, 119, 180),
        Group::NoJitter => RGBColor(148, 103, 189),
        Group::LightSteps => RGBColor(44, 160, 44),
        Group::Termination => RGBColor(214, 39, 40),
        Group::Bake => RGBColor(255, 127, 14),
        Group::Volpath => RGBColor(23, 190, 207),
        Group::Transmittance => RGBColor(140, 86, 75),
        Group::Majorant => RGBColor(227, 119, 194),
        Group::Bounces => RGBColor(127, 127, 127),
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

/// What the plots of the sweep's rows draw from.
#[derive(Clone, Copy, Debug)]
pub struct RowsPlot<'a> {
    /// The measured configurations.
    pub rows: &'a [Row],
    /// The reference they were compared with.
    pub reference: &'a Reference,
    /// The scene's name, for captions.
    pub title: &'a str,
    /// The fixed frame count of the rows' errors.
    pub frames: u32,
}

/// Error against time per frame with the Pareto front, for the rows compared
/// with the ray marcher's reference.
pub fn error_vs_time(path: &Path, inputs: &RowsPlot) -> Result<(), PlotError> {
    let RowsPlot { rows, reference, title, frames } = *inputs;
    let e = err(path);
    let root = canvas(path)?;
    let marcher = |r: &&Row| r.config.group.reference() == ReferenceKind::Marcher;
    let xr = log_range(rows.iter().filter(marcher).map(|r| r.ms_per_frame));
    let yr = log_range(rows.iter().filter(marcher).map(|r| r.fixed_frames.rmse).chain([reference.noise_rms]));
    let caption = format!("{title}: error after {frames} frames against time per frame");
    let mut chart = chart(&root, path, caption, xr.clone().log_scale(), yr.log_scale())?;
    let fmt = (&(|v: &f64| format!("{v:.2}")) as &dyn Fn(&f64) -> String, &(|v: &f64| format!("{v:.0e}")) as _);
    mesh(&mut chart, path, ("ms per frame", "RMSE against the reference"), fmt)?;
    for g in Group::ALL.into_iter().filter(|g| g.reference() == ReferenceKind::Marcher) {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.config.group == g && r.fixed_frames.rmse > 0.0)
            .map(|r| (r.ms_per_frame, r.fixed_frames.rmse))
            .collect();
        if pts.is_empty() {
            continue;
        }
        let c = colour(g);
        if g.is_volpath() {
            chart
                .draw_series(pts.iter().map(|p| TriangleMarker::new(*p, 6, c.filled())))
                .map_err(|x| e(x.to_string()))?
                .label(g.name())
                .legend(move |(x, y)| TriangleMarker::new((x, y), 6, c.filled()));
        } else {
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))
                .map_err(|x| e(x.to_string()))?
                .label(g.name())
                .legend(move |(x, y)| Circle::new((x, y), 4, c.filled()));
        }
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
    finish(chart, &root, path)
}

/// Deterministic error against step count with fitted orders.
pub fn error_vs_steps(path: &Path, series: &[Convergence], title: &str) -> Result<(), PlotError> {
    let root = canvas(path)?;
    let xr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0 as f64)));
    let yr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let caption = format!("{title}: convergence with step count (pixel centres, no jitter)");
    let mut chart = chart(&root, path, caption, xr.log_scale(), yr.log_scale())?;
    let fmt = (&(|v: &f64| format!("{v:.0}")) as &dyn Fn(&f64) -> String, &(|v: &f64| format!("{v:.0e}")) as _);
    mesh(&mut chart, path, ("steps", "RMSE against 2x the reference steps"), fmt)?;
    for (s, c) in series.iter().zip([RGBColor(214, 39, 40), RGBColor(31, 119, 180)]) {
        let pts: Vec<(f64, f64)> = s.points.iter().filter(|p| p.1 > 0.0).map(|p| (p.0 as f64, p.1)).collect();
        points_and_line(&mut chart, path, pts, c, format!("{} (fitted order {:.2})", s.quadrature, s.order))?;
    }
    finish(chart, &root, path)
}

/// Mean bias of cut-off and roulette against threshold.
pub fn termination_bias(path: &Path, inputs: &RowsPlot) -> Result<(), PlotError> {
    let RowsPlot { rows, reference, title, frames } = *inputs;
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
    let caption = format!("{title}: mean bias of early termination");
    let mut chart = chart(&root, path, caption, xr.clone().log_scale(), -ymax..ymax)?;
    let fmt = (&(|v: &f64| format!("{v:.3}")) as &dyn Fn(&f64) -> String, &(|v: &f64| format!("{v:.1e}")) as _);
    mesh(&mut chart, path, ("transmittance threshold", "mean (image - reference)"), fmt)?;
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
        if !pts.is_empty() {
            points_and_line(&mut chart, path, pts, c, name)?;
        }
    }
    finish(chart, &root, path)
}

/// The max_bounces a bounce row renders with.
fn max_bounces(row: &Row) -> Option<f64> {
    row.config.overrides.iter().find_map(|o| o.strip_prefix("render.max_bounces=")).and_then(|v| v.parse().ok())
}

/// volpath's mean radiance against max_bounces, relative to the image at
/// [`super::BOUNCE_REFERENCE`] bounces (`reference`), with two standard errors.
pub fn bounces(path: &Path, rows: &[Row], reference: &Reference, title: &str) -> Result<(), PlotError> {
    let e = err(path);
    let root = canvas(path)?;
    let m = reference.mean.max(1e-300);
    let pts: Vec<(f64, f64, f64)> = rows
        .iter()
        .filter(|r| r.config.group == Group::Bounces)
        .filter_map(|r| {
            let rel = 100.0 * (r.fixed_frames.reference_mean + r.fixed_frames.mean_bias) / m;
            max_bounces(r).map(|b| (b, rel, 200.0 * super::report::relative_mean_error(r, reference)))
        })
        .collect();
    let xr = log_range(pts.iter().map(|p| p.0));
    let ymax = pts.iter().map(|p| p.1 + p.2).fold(100.0, f64::max) * 1.1;
    let caption = format!("{title}: light by scattering order (volpath)");
    let mut chart = chart(&root, path, caption, xr.clone().log_scale(), 0.0..ymax)?;
    let fmt = (&(|v: &f64| format!("{v:.0}")) as &dyn Fn(&f64) -> String, &(|v: &f64| format!("{v:.0}%")) as _);
    let y_desc = format!("mean radiance, % of {} bounces", super::BOUNCE_REFERENCE);
    mesh(&mut chart, path, ("max_bounces", &y_desc), fmt)?;
    let c = colour(Group::Bounces);
    chart
        .draw_series(pts.iter().map(|&(x, y, s)| PathElement::new(vec![(x, y - s), (x, y + s)], c.stroke_width(2))))
        .map_err(|x| e(x.to_string()))?;
    points_and_line(&mut chart, path, pts.iter().map(|p| (p.0, p.1)).collect(), c, "volpath, mean radiance".into())?;
    chart
        .draw_series(LineSeries::new(vec![(xr.start, 100.0), (xr.end, 100.0)], BLACK.mix(0.4).stroke_width(1)))
        .map_err(|x| e(x.to_string()))?
        .label(format!("{} bounces (the reference)", super::BOUNCE_REFERENCE))
        .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.mix(0.4)));
    finish(chart, &root, path)
}
