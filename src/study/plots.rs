//! The study's plots as [`Chart`]s of the one chart layer ([`crate::plot`]),
//! in its report look; the CLI writes them as PNG.
//!
//! - `error_vs_time.png`: RMSE after the fixed frame count against milliseconds per
//!   frame, log-log, one colour per family, the Pareto front joined.
//! - `error_vs_steps.png`: the deterministic convergence of each quadrature, with
//!   the fitted order in the legend.
//! - `termination_bias.png`: mean bias of cut-off and roulette against threshold,
//!   with the reference's noise band.
//! - `bounces.png` (scenes that scatter): volpath's mean radiance at max_bounces
//!   1 to 64 relative to the 64-bounce image, with two standard errors.
//! - `time_to_1pct.png`: the companion of `error_vs_time.png`, every
//!   configuration's time to 1 % relative RMSE ([`time_to`]) on a log axis, one
//!   line per configuration in sweep order, coloured by family; hollow markers
//!   are extrapolated along the curve's tail, crosses at the right "not
//!   reached".
//!
//! How it works: each function picks its rows, computes the points and the
//! axes' ranges ([`log_range`] for the logarithmic ones) and returns the chart;
//! every family has one colour of the [`palette`] ([`colour`]).
//! `error_vs_time.png` and `time_to_1pct.png` hold the rows compared with the
//! ray marcher's reference: the marcher's groups as circles, volpath's
//! single-scattering groups as triangles. The bounce sweep has another
//! reference and only its own plot.

use super::{Convergence, Group, Reference, ReferenceKind, Row, pareto_front};
use crate::convergence::{Method, TimeTo};
use crate::plot::{Axis, Chart, Colour, LegendPlace, Look, Marker, Series, Shape, Style, Ticks, log_range, palette};

/// A chart of the report look, 900 x 600 pixels, its legend at the middle right.
fn report(title: String, x: Axis, y: Axis) -> Chart {
    Chart { legend: LegendPlace::MiddleRight, look: Look::REPORT, ..Chart::new(title, x, y) }
}

/// Filled circles of radius 4 joined by a line 2 px wide, in `c`.
fn points_and_line(label: impl Into<String>, points: Vec<[f64; 2]>, c: Colour) -> Series {
    Series::new(label, points, Style::LineAndMarkers { marker: Marker::filled(Shape::Circle, 4, c), width_px: 2 })
}

/// A thin line in `c` (reference levels, the Pareto front).
fn thin_line(label: impl Into<String>, points: Vec<[f64; 2]>, c: Colour) -> Series {
    Series::new(label, points, Style::Line { colour: c, width_px: 1 })
}

/// The colour of a family of configurations.
pub fn colour(g: Group) -> Colour {
    match g {
        Group::Steps => palette::BLUE,
        Group::NoJitter => palette::PURPLE,
        Group::LightSteps => palette::GREEN,
        Group::Termination => palette::RED,
        Group::Bake => palette::ORANGE,
        Group::Sampler => palette::OLIVE,
        Group::SkipEmpty => palette::NAVY,
        Group::Volpath => palette::CYAN,
        Group::Transmittance => palette::BROWN,
        Group::Majorant => palette::PINK,
        Group::Bounces => palette::GREY,
    }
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
pub fn error_vs_time(inputs: &RowsPlot) -> Chart {
    let RowsPlot { rows, reference, title, frames } = *inputs;
    let marcher = |r: &&Row| r.config.group.reference() == ReferenceKind::Marcher;
    let xr = log_range(rows.iter().filter(marcher).map(|r| r.ms_per_frame));
    let yr = log_range(rows.iter().filter(marcher).map(|r| r.fixed_frames.rmse).chain([reference.noise_rms]));
    let mut chart = report(
        format!("{title}: error after {frames} frames against time per frame"),
        Axis::log("ms per frame", xr.clone(), Ticks::Decimals(2)),
        Axis::log("RMSE against the reference", yr, Ticks::Exponent(0)),
    );
    for g in Group::ALL.into_iter().filter(|g| g.reference() == ReferenceKind::Marcher) {
        let pts: Vec<[f64; 2]> = rows
            .iter()
            .filter(|r| r.config.group == g && r.fixed_frames.rmse > 0.0)
            .map(|r| [r.ms_per_frame, r.fixed_frames.rmse])
            .collect();
        if pts.is_empty() {
            continue;
        }
        let marker = match g.is_volpath() {
            true => Marker::filled(Shape::Triangle, 6, colour(g)),
            false => Marker::filled(Shape::Circle, 4, colour(g)),
        };
        chart.series.push(Series::new(g.name(), pts, Style::Markers(marker)));
    }
    let front = pareto_front(rows).iter().map(|&i| [rows[i].ms_per_frame, rows[i].fixed_frames.rmse]).collect();
    chart.series.push(thin_line("Pareto front", front, palette::BLACK));
    let noise = reference.noise_rms;
    chart.series.push(thin_line("reference noise", vec![[xr.start, noise], [xr.end, noise]], palette::BLACK.mix(0.4)));
    chart
}

/// Pixels per configuration in [`time_to`]'s plot.
const TIME_TO_ROW_PX: u32 = 18;
/// Width of [`time_to`]'s configuration labels.
const TIME_TO_LABEL_PX: u32 = 340;
/// Width of the legend beside [`time_to`]'s chart.
const TIME_TO_LEGEND_PX: u32 = 250;

/// Time to `target` relative RMSE ([`crate::convergence::Curve::time_to`]) of
/// every row compared with the ray marcher's reference: one line per
/// configuration, in sweep order from the top, reaching its time on a log axis,
/// coloured by family (circles the marcher's, triangles volpath's); filled
/// markers are measured or interpolated times, hollow ones extrapolated along
/// the tail slope, and a cross at the right edge marks a target not reached (a
/// bias floor). The legend stands beside the chart. The study writes it for
/// 1 % as `time_to_1pct.png`.
pub fn time_to(inputs: &RowsPlot, target: f64) -> Chart {
    let RowsPlot { rows, title, .. } = *inputs;
    let rows: Vec<&Row> = rows.iter().filter(|r| r.config.group.reference() == ReferenceKind::Marcher).collect();
    let times: Vec<Option<TimeTo>> = rows.iter().map(|r| r.curve.time_to(target)).collect();
    let n = rows.len().max(1);
    let reached = log_range(times.iter().flatten().map(|t| t.secs));
    // A column on the right for the crosses of "not reached".
    let (x0, x1) = (reached.start, reached.end * 4.0);
    let x_not_reached = reached.end * 2.0;
    let mut chart = Chart {
        size_px: (1200, (130 + TIME_TO_ROW_PX * n as u32).max(400)),
        legend: LegendPlace::Beside { width_px: TIME_TO_LEGEND_PX },
        look: Look { y_label_area_px: TIME_TO_LABEL_PX, ..Look::REPORT },
        ..Chart::new(
            format!("{title}: time to {} % relative RMSE", 100.0 * target),
            Axis::log("seconds of rendering (the frames' own time), log scale", x0..x1, Ticks::Seconds),
            Axis::categories(rows.iter().map(|r| r.config.label.clone()).collect()),
        )
    };
    let mut groups: Vec<Group> = Vec::new();
    for (i, (r, t)) in rows.iter().zip(&times).enumerate() {
        let y = (n - 1 - i) as f64;
        let g = r.config.group;
        if !groups.contains(&g) {
            groups.push(g);
        }
        let c = colour(g);
        let Some(t) = t else {
            let cross = Marker::outline(Shape::Cross, 5, c, 2);
            chart.series.push(Series::new("", vec![[x_not_reached, y]], Style::Markers(cross)));
            continue;
        };
        let bar = Style::Line { colour: c.mix(0.6), width_px: 3 };
        chart.series.push(Series::new("", vec![[x0, y], [t.secs, y]], bar));
        let outline = (t.method == Method::Extrapolated).then_some(2);
        // Triangles for volpath's groups, circles for the marcher's.
        let (shape, size) = if g.is_volpath() { (Shape::Triangle, 6) } else { (Shape::Circle, 5) };
        let marker = Marker { shape, size_px: size, colour: c, outline_px: outline };
        chart.series.push(Series::new("", vec![[t.secs, y]], Style::Markers(marker)));
    }
    // The legend: the families present, then the key to the markers.
    for g in groups {
        chart.series.push(Series::key(g.name(), Style::Line { colour: colour(g), width_px: 3 }));
    }
    let grey = palette::DARK_GREY;
    chart.series.extend([
        Series::key("", Style::Gap),
        Series::key("measured or interpolated", Style::Markers(Marker::filled(Shape::Circle, 5, grey))),
        Series::key("extrapolated (tail slope)", Style::Markers(Marker::outline(Shape::Circle, 5, grey, 2))),
        Series::key("volpath", Style::Markers(Marker::filled(Shape::Triangle, 6, grey))),
        Series::key("not reached (bias floor)", Style::Markers(Marker::outline(Shape::Cross, 5, grey, 2))),
    ]);
    chart
}

/// Deterministic error against step count with fitted orders.
pub fn error_vs_steps(series: &[Convergence], title: &str) -> Chart {
    let xr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0 as f64)));
    let yr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let mut chart = report(
        format!("{title}: convergence with step count (pixel centres, no jitter)"),
        Axis::log("steps", xr, Ticks::Decimals(0)),
        Axis::log("RMSE against 2x the reference steps", yr, Ticks::Exponent(0)),
    );
    for (s, c) in series.iter().zip([palette::RED, palette::BLUE]) {
        let pts = s.points.iter().filter(|p| p.1 > 0.0).map(|p| [p.0 as f64, p.1]).collect();
        chart.series.push(points_and_line(format!("{} (fitted order {:.2})", s.quadrature, s.order), pts, c));
    }
    chart
}

/// Mean bias of cut-off and roulette against threshold.
pub fn termination_bias(inputs: &RowsPlot) -> Chart {
    let RowsPlot { rows, reference, title, frames } = *inputs;
    let parse = |label: &str| {
        label.split("below ").nth(1).and_then(|s| s.split(',').next()).and_then(|s| s.trim().parse::<f64>().ok())
    };
    let pick = |name: &str, c: Colour, keep: &dyn Fn(&str) -> bool| {
        let mut pts: Vec<[f64; 2]> = rows
            .iter()
            .filter(|r| r.config.group == Group::Termination && keep(&r.config.label))
            .filter_map(|r| parse(&r.config.label).map(|t| [t, r.fixed_frames.mean_bias]))
            .collect();
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
        points_and_line(name, pts, c)
    };
    let series = [
        pick("cut-off", palette::RED, &|l| l.starts_with("cut-off")),
        pick("roulette, d 2", palette::BLUE, &|l| l.starts_with("roulette") && l.ends_with("d 2")),
        pick("roulette, d 10", palette::GREEN, &|l| l.starts_with("roulette") && l.ends_with("d 10")),
    ];
    let xr = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p[0])));
    let ymax = series.iter().flat_map(|s| s.points.iter().map(|p| p[1].abs())).fold(1e-9, f64::max) * 1.3;
    let mut chart = report(
        format!("{title}: mean bias of early termination"),
        Axis::log("transmittance threshold", xr.clone(), Ticks::Decimals(3)),
        Axis::linear("mean (image - reference)").with_range(-ymax..ymax, Ticks::Exponent(1)),
    );
    // Two standard errors of a mean over all pixels and channels, taking the
    // configuration's per-pixel noise as the reference's scaled to its frame count.
    let n = (reference.image.pixels.len() * 3).max(1) as f64;
    let band = 2.0 * reference.noise_rms * (1.0 + reference.frames as f64 / frames.max(1) as f64).sqrt() / n.sqrt();
    chart.series.push(Series::new(
        "2 standard errors of the mean bias",
        vec![[xr.start, -band], [xr.end, band]],
        Style::Band { colour: palette::BLACK.mix(0.1) },
    ));
    chart.series.extend(series.into_iter().filter(|s| !s.points.is_empty()));
    chart
}

/// The max_bounces a bounce row renders with.
fn max_bounces(row: &Row) -> Option<f64> {
    row.config.overrides.iter().find_map(|o| o.strip_prefix("render.max_bounces=")).and_then(|v| v.parse().ok())
}

/// volpath's mean radiance against max_bounces, relative to the image at
/// [`super::BOUNCE_REFERENCE`] bounces (`reference`), with two standard errors.
pub fn bounces(rows: &[Row], reference: &Reference, title: &str) -> Chart {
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
    let mut chart = report(
        format!("{title}: light by scattering order (volpath)"),
        Axis::log("max_bounces", xr.clone(), Ticks::Decimals(0)),
        Axis::linear(format!("mean radiance, % of {} bounces", super::BOUNCE_REFERENCE))
            .with_range(0.0..ymax, Ticks::Percent),
    );
    let c = colour(Group::Bounces);
    let bars = pts.iter().flat_map(|&(x, y, s)| [[x, y - s], [x, y + s]]).collect();
    chart.series.push(Series::new("", bars, Style::Segments { colour: c, width_px: 2 }));
    chart.series.push(points_and_line("volpath, mean radiance", pts.iter().map(|p| [p.0, p.1]).collect(), c));
    let level = vec![[xr.start, 100.0], [xr.end, 100.0]];
    chart.series.push(thin_line(
        format!("{} bounces (the reference)", super::BOUNCE_REFERENCE),
        level,
        palette::BLACK.mix(0.4),
    ));
    chart
}
