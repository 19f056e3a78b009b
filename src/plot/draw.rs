//! Drawing a [`Chart`] with plotters, on any backend: [`draw`]; and the two
//! files made from it, [`png`] (through [`crate::output::encode_png_rgb8`])
//! and [`svg`].
//!
//! How it works, in the order plotters is called (so that a PNG and an SVG of
//! one chart hold the same drawing):
//!
//! 1. The canvas is filled white; a legend [`LegendPlace::Beside`] the chart
//!    takes a column off its right edge.
//! 2. The title and the margin ([`Look`]: the title at the canvas' edge above
//!    the margin, or inside it), then the label areas and the plotting area.
//! 3. The ranges: an axis' own, or the data's ([`layout`]); a unit as long on
//!    both axes when asked; the legend's corner, with room made above the data
//!    when every corner is taken. Values no range can hold (near f64::MAX)
//!    give empty axes, since plotters' pixel coordinates would overflow.
//! 4. The mesh (ticks as each axis' [`super::Ticks`] write them; a
//!    categories axis has no ticks and its names are written beside it), the
//!    series in order, the legend.

use super::layout::{self, Bounds, LEGEND_GAP_PX};
use super::{Chart, Colour, LegendPlace, Look, Marker, Scale, Series, Shape, Style};
use crate::error::OutputError;
use crate::output::encode_png_rgb8;
use plotters::backend::RGBPixel;
use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A chart that could not be drawn or encoded.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters failed.
    #[error("drawing the chart {title:?}: {message}")]
    Draw {
        /// The chart's title.
        title: String,
        /// plotters' message.
        message: String,
    },
    /// The chart asks for what this layer does not draw.
    #[error("the chart {title:?}: {message}")]
    Unsupported {
        /// The chart's title.
        title: String,
        /// What it asks for.
        message: &'static str,
    },
    /// The PNG could not be encoded.
    #[error(transparent)]
    Encode(#[from] OutputError),
}

/// The font size of a categories axis' names and of a legend beside the chart.
const SIDE_FONT_PX: u32 = 13;

/// Registers egui's default font as plotters' "sans-serif" (once), so charts
/// need no system fonts.
fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Failing leaves plotters' own font lookup: the chart still draws.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

/// `chart` as PNG bytes, [`Chart::size_px`] pixels.
pub fn png(chart: &Chart) -> Result<Vec<u8>, PlotError> {
    let (w, h) = chart.size_px;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let backend =
            BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut buf, (w, h)).map_err(|x| draw_error(chart, x))?;
        let root = backend.into_drawing_area();
        draw(chart, &root)?;
        root.present().map_err(|x| draw_error(chart, x))?;
    }
    Ok(encode_png_rgb8(w, h, buf, Path::new("plot.png"))?)
}

/// `chart` as an SVG document on a [`Chart::size_px`] canvas.
pub fn svg(chart: &Chart) -> Result<String, PlotError> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, chart.size_px).into_drawing_area();
        draw(chart, &root)?;
        root.present().map_err(|x| draw_error(chart, x))?;
    }
    Ok(text)
}

fn draw_error(chart: &Chart, x: impl std::fmt::Display) -> PlotError {
    PlotError::Draw { title: chart.title.clone(), message: x.to_string() }
}

/// Draws `chart` on `root` (any plotters backend), as the module's doc says.
/// Does not present the backend.
pub fn draw<DB: DrawingBackend>(chart: &Chart, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
    if matches!(chart.x.scale, Scale::Categories(_)) {
        return Err(PlotError::Unsupported { title: chart.title.clone(), message: "categories go on the y axis" });
    }
    register_font();
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| draw_error(chart, x);
    root.fill(&WHITE).map_err(e)?;
    let (area, beside) = match chart.legend {
        LegendPlace::Beside { width_px } => {
            let (left, right) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(width_px));
            (left, Some(right))
        }
        _ => (root.clone(), None),
    };
    let look = &chart.look;
    let (m, title) = (look.margin_px as i32, ("sans-serif", look.title_px));
    let area = if look.title_outside_margin {
        area.titled(&chart.title, title).map_err(e)?.margin(m, m, m, m)
    } else {
        area.margin(m, m, m, m).titled(&chart.title, title).map_err(e)?
    };
    let mut points: Vec<Vec<(f64, f64)>> = chart.series.iter().map(finite_points).collect();
    let mut bounds = data_ranges(chart, &points);
    if ![bounds.1 - bounds.0, bounds.3 - bounds.2].iter().all(|s| s.is_finite() && *s < 1e300) {
        bounds = (0.0, 1.0, 0.0, 1.0);
        points.iter_mut().for_each(Vec::clear);
    }
    let linear = chart.x.scale == Scale::Linear && chart.y.scale == Scale::Linear;
    let labels = || chart.series.iter().map(|s| s.label.as_str());
    let free_corner = chart.legend == LegendPlace::FreeCorner;
    // The plotting area's size: a chart built without drawing anything.
    let px = if (chart.equal_aspect && linear) || free_corner {
        builder(&area, look).build_cartesian_2d(0.0..1.0, 0.0..1.0).map_err(e)?.plotting_area().dim_in_pixel()
    } else {
        (0, 0)
    };
    let ranges = |b: Bounds| if chart.equal_aspect && linear { layout::equal_aspect_ranges(b, px) } else { b };
    let mut r = ranges(bounds);
    let mut position = SeriesLabelPosition::MiddleRight;
    if free_corner && let Some(size) = layout::legend_px(labels(), look.legend_font_px) {
        position = SeriesLabelPosition::UpperRight;
        match layout::free_corner(&occupied(chart, &points, r), log_bounds(chart, r), px, size) {
            Some(c) => position = c,
            None => {
                // Every corner is taken: room above the data for the legend.
                let need = ((size.1 + 2.0 * LEGEND_GAP_PX) / f64::from(px.1.max(1))).clamp(0.0, 0.5);
                bounds.3 = if chart.y.scale == Scale::Log {
                    bounds.3 * (bounds.3 / bounds.2).powf(need / (1.0 - need))
                } else {
                    bounds.3 + (bounds.3 - bounds.2) * need / (1.0 - need)
                };
                r = ranges(bounds);
            }
        }
    }
    let to = Target { root, area: &area, beside: beside.as_ref(), chart, points: &points, ranges: r, position };
    let (x, y) = ((r.0..r.1), (r.2..r.3));
    match (&chart.x.scale, &chart.y.scale) {
        (Scale::Log, Scale::Log) => to.plot(x.log_scale(), y.log_scale()),
        (Scale::Log, _) => to.plot(x.log_scale(), y),
        (_, Scale::Log) => to.plot(x, y.log_scale()),
        _ => to.plot(x, y),
    }
    .map_err(e)
}

/// The chart builder of `look` on `area` (title and margin already applied).
fn builder<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>, look: &Look) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.x_label_area_size(look.x_label_area_px).y_label_area_size(look.y_label_area_px);
    b
}

/// The finite points of `s` (whole pairs for segments, the first two for a band).
fn finite_points(s: &Series) -> Vec<(f64, f64)> {
    let finite = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
    let pts: Vec<&[f64; 2]> = match s.style {
        Style::Segments { .. } => s.points.chunks_exact(2).filter(|ab| ab.iter().all(finite)).flatten().collect(),
        Style::Band { .. } => s.points.iter().take(2).filter(|p| finite(p)).collect(),
        _ => s.points.iter().filter(|p| finite(p)).collect(),
    };
    pts.into_iter().map(|p| (p[0], p[1])).collect()
}

/// The ranges (x0, x1, y0, y1) the axes show before any widening: their own,
/// or the data's (padded by 4 % on a linear axis, [`layout::log_range`] on a
/// logarithmic one).
fn data_ranges(chart: &Chart, points: &[Vec<(f64, f64)>]) -> Bounds {
    let all = || points.iter().flatten();
    let pairs: Vec<[f64; 2]> = all().map(|p| [p.0, p.1]).collect();
    let padded = layout::pad(layout::bounds(pairs.iter()).unwrap_or((0.0, 1.0, 0.0, 1.0)), 0.04);
    let pick = |axis: &super::Axis, linear: (f64, f64), values: Vec<f64>| match (axis.range, &axis.scale) {
        (Some(r), _) => r,
        (None, Scale::Log) => {
            let r = layout::log_range(values.into_iter());
            (r.start, r.end)
        }
        (None, _) => linear,
    };
    let (x0, x1) = pick(&chart.x, (padded.0, padded.1), all().map(|p| p.0).collect());
    let (y0, y1) = pick(&chart.y, (padded.2, padded.3), all().map(|p| p.1).collect());
    (x0, x1, y0, y1)
}

/// `v` along an axis of `scale` as the plotting area lays it out linearly.
fn linearised(scale: &Scale, v: f64) -> f64 {
    if *scale == Scale::Log { v.log10() } else { v }
}

/// `r` with logarithmic axes' ends in decades.
fn log_bounds(chart: &Chart, r: Bounds) -> Bounds {
    let (x, y) = (&chart.x.scale, &chart.y.scale);
    (linearised(x, r.0), linearised(x, r.1), linearised(y, r.2), linearised(y, r.3))
}

/// What each series covers, for the legend's corner, in [`log_bounds`]' coordinates.
fn occupied(chart: &Chart, points: &[Vec<(f64, f64)>], _: Bounds) -> Vec<layout::Occupied> {
    let (x, y) = (&chart.x.scale, &chart.y.scale);
    let joined = |s: &Style| matches!(s, Style::Line { .. } | Style::LineAndMarkers { .. } | Style::Segments { .. });
    chart
        .series
        .iter()
        .zip(points)
        .map(|(s, pts)| (joined(&s.style), pts.iter().map(|p| (linearised(x, p.0), linearised(y, p.1))).collect()))
        .collect()
}

/// A plotters colour.
fn rgba(c: Colour) -> RGBAColor {
    RGBAColor(c.r, c.g, c.b, c.alpha)
}

/// A marker's drawing style: filled or outlined.
fn marker_style(m: Marker) -> ShapeStyle {
    match m.outline_px {
        None => rgba(m.colour).filled(),
        Some(w) => rgba(m.colour).stroke_width(w),
    }
}

/// The text of category names and of a legend beside the chart.
fn side_text(h: HPos) -> TextStyle<'static> {
    ("sans-serif", SIDE_FONT_PX).into_font().color(&BLACK).pos(Pos::new(h, VPos::Center))
}

/// Where and what [`draw`] draws once the ranges are known.
struct Target<'t, DB: DrawingBackend> {
    root: &'t DrawingArea<DB, Shift>,
    /// The title and margin applied.
    area: &'t DrawingArea<DB, Shift>,
    /// The legend's column, for [`LegendPlace::Beside`].
    beside: Option<&'t DrawingArea<DB, Shift>>,
    chart: &'t Chart,
    /// Each series' finite points.
    points: &'t [Vec<(f64, f64)>],
    /// x0, x1, y0, y1.
    ranges: Bounds,
    /// The legend's position inside the plotting area.
    position: SeriesLabelPosition,
}

impl<DB: DrawingBackend> Target<'_, DB> {
    /// Builds the chart on axes `x` and `y` and draws the mesh, the category
    /// names, the series and the legend.
    fn plot<X, Y>(&self, x: X, y: Y) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let (chart, look, (x0, x1, y0, y1)) = (self.chart, &self.chart.look, self.ranges);
        let mut c = builder(self.area, look).build_cartesian_2d(x, y)?;
        let (x_ticks, y_ticks) = (chart.x.ticks, chart.y.ticks);
        let x_fmt = move |v: &f64| layout::tick_label(x_ticks, *v, x1 - x0);
        let y_fmt = move |v: &f64| layout::tick_label(y_ticks, *v, y1 - y0);
        let mut mesh = c.configure_mesh();
        if !chart.x.label.is_empty() {
            mesh.x_desc(chart.x.label.clone());
        }
        if !chart.y.label.is_empty() {
            mesh.y_desc(chart.y.label.clone());
        }
        mesh.x_label_formatter(&x_fmt);
        match &chart.y.scale {
            Scale::Categories(_) => mesh.y_labels(0).disable_y_mesh(),
            _ => mesh.y_label_formatter(&y_fmt),
        };
        if let Some(m) = look.mesh {
            mesh.label_style(("sans-serif", m.tick_font_px))
                .axis_desc_style(("sans-serif", m.desc_font_px))
                .bold_line_style(BLACK.mix(m.major_grid))
                .light_line_style(BLACK.mix(m.minor_grid));
        }
        mesh.draw()?;
        if let Scale::Categories(names) = &chart.y.scale {
            let n = names.len();
            for (i, name) in names.iter().enumerate() {
                let (px, py) = c.backend_coord(&(x0, (n - 1 - i) as f64));
                self.root.draw(&Text::new(name.clone(), (px - 8, py), side_text(HPos::Right)))?;
            }
        }
        let in_legend = self.beside.is_none();
        for (s, pts) in chart.series.iter().zip(self.points) {
            series(&mut c, s, pts, in_legend && !s.label.is_empty())?;
        }
        match self.beside {
            Some(area) => beside_legend(area, &chart.series),
            None if chart.series.iter().any(|s| !s.label.is_empty()) => c
                .configure_series_labels()
                .position(self.position.clone())
                .margin(LEGEND_GAP_PX as u32)
                .label_font(("sans-serif", look.legend_font_px))
                .background_style(WHITE.mix(look.legend_background))
                .border_style(BLACK)
                .draw(),
            None => Ok(()),
        }
    }
}

/// Draws series `s` (its finite points `pts`) on `c`, with its legend entry
/// when `labelled`.
fn series<DB: DrawingBackend, X, Y>(
    c: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    s: &Series,
    pts: &[(f64, f64)],
    labelled: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let line = |colour: Colour, w: u32| rgba(colour).stroke_width(w);
    let anno = match s.style {
        Style::Line { colour, width_px } => {
            let st = line(colour, width_px);
            let a = c.draw_series(LineSeries::new(pts.iter().copied(), st))?;
            labelled.then(|| a.legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], st)))
        }
        Style::Markers(m) => markers(c, m, pts, labelled)?,
        Style::LineAndMarkers { marker, width_px } => {
            markers(c, marker, pts, false)?;
            let st = line(marker.colour, width_px);
            let a = c.draw_series(LineSeries::new(pts.iter().copied(), st))?;
            labelled.then(|| a.legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], st)))
        }
        Style::Segments { colour, width_px } => {
            let st = line(colour, width_px);
            let a = c.draw_series(pts.chunks_exact(2).map(|ab| PathElement::new(vec![ab[0], ab[1]], st)))?;
            labelled.then(|| a.legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], st)))
        }
        Style::Band { colour } => {
            let st = rgba(colour).filled();
            let a = c.draw_series((pts.len() >= 2).then(|| Rectangle::new([pts[0], pts[1]], st)))?;
            labelled.then(|| a.legend(move |(x, y)| Rectangle::new([(x - 10, y - 5), (x + 10, y + 5)], st)))
        }
        Style::Gap => None,
    };
    if let Some(a) = anno {
        a.label(s.label.clone());
    }
    Ok(())
}

/// Draws marker `m` at each of `pts`; returns the series' annotation to label
/// when `labelled`.
fn markers<'c, 'a, DB: DrawingBackend, X, Y>(
    c: &'c mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    m: Marker,
    pts: &[(f64, f64)],
    labelled: bool,
) -> Result<Option<&'c mut SeriesAnno<'a, DB>>, DrawingAreaErrorKind<DB::ErrorType>>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let (st, size) = (marker_style(m), m.size_px);
    let a = match m.shape {
        Shape::Circle => c.draw_series(pts.iter().map(|p| Circle::new(*p, size, st)))?,
        Shape::Triangle => c.draw_series(pts.iter().map(|p| TriangleMarker::new(*p, size, st)))?,
        Shape::Cross => c.draw_series(pts.iter().map(|p| Cross::new(*p, size, st)))?,
    };
    if !labelled {
        return Ok(None);
    }
    Ok(Some(match m.shape {
        Shape::Circle => a.legend(move |p| Circle::new(p, size, st)),
        Shape::Triangle => a.legend(move |p| TriangleMarker::new(p, size, st)),
        Shape::Cross => a.legend(move |p| Cross::new(p, size, st)),
    }))
}

/// The legend in a column of its own: from 60 px down, a key and the label
/// of each labelled series, 20 px apart, 10 px more for a [`Style::Gap`].
fn beside_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut y = 60;
    for s in series {
        if s.style == Style::Gap {
            y += 10;
            continue;
        }
        if s.label.is_empty() {
            continue;
        }
        let line = |colour: Colour, w: u32| PathElement::new(vec![(8, y), (28, y)], rgba(colour).stroke_width(w));
        match s.style {
            Style::Line { colour, width_px } | Style::Segments { colour, width_px } => {
                area.draw(&line(colour, width_px))
            }
            Style::LineAndMarkers { marker, width_px } => area.draw(&line(marker.colour, width_px)),
            Style::Band { colour } => area.draw(&Rectangle::new([(8, y - 5), (28, y + 5)], rgba(colour).filled())),
            Style::Markers(m) => {
                let (st, size) = (marker_style(m), m.size_px);
                match m.shape {
                    Shape::Circle => area.draw(&Circle::new((18, y), size, st)),
                    Shape::Triangle => area.draw(&TriangleMarker::new((18, y), size, st)),
                    Shape::Cross => area.draw(&Cross::new((18, y), size, st)),
                }
            }
            Style::Gap => Ok(()),
        }?;
        area.draw(&Text::new(s.label.clone(), (40, y), side_text(HPos::Left)))?;
        y += 20;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{Axis, palette};
    use super::*;

    fn chart() -> Chart {
        let mut c = Chart::new("a test", Axis::linear("x"), Axis::linear("y"));
        c.series.push(Series::new(
            "line",
            vec![[0.0, 1.0], [1.0, 0.5]],
            Style::Line { colour: palette::BLUE, width_px: 2 },
        ));
        let dots = Marker::filled(Shape::Circle, 3, palette::RED);
        c.series.push(Series::new("dots", vec![[0.5, f64::NAN]], Style::Markers(dots)));
        c.equal_aspect = true;
        c
    }

    #[test]
    fn charts_draw_to_png_and_svg_even_without_finite_points() {
        let c = chart();
        let img = image::load_from_memory(&png(&c).unwrap()).unwrap();
        assert_eq!((img.width(), img.height()), c.size_px);
        let svg_text = svg(&c).unwrap();
        assert!(svg_text.starts_with("<svg") && svg_text.contains("<polyline"), "{svg_text}");
        let mut huge = c.clone();
        huge.series[0].points = vec![[-1e308, 0.0], [1e308, 1.0]];
        assert!(png(&huge).is_ok());
        let empty = Chart { series: Vec::new(), ..c };
        assert!(svg(&empty).unwrap().contains("</svg>"));
    }

    #[test]
    fn every_style_and_a_legend_beside_draw_on_log_and_category_axes() {
        let m = Marker::outline(Shape::Triangle, 6, palette::GREEN, 2);
        let mut c = Chart::new(
            "styles",
            Axis::log("x", 0.1..100.0, super::super::Ticks::Seconds),
            Axis::categories(vec!["a".into(), "b".into()]),
        );
        c.legend = LegendPlace::Beside { width_px: 200 };
        c.look = Look::REPORT;
        c.series = vec![
            Series::new("", vec![[1.0, 0.0], [10.0, 0.0]], Style::LineAndMarkers { marker: m, width_px: 2 }),
            Series::new(
                "",
                vec![[1.0, 1.0], [1.0, 0.5], [2.0, 1.0]],
                Style::Segments { colour: palette::RED, width_px: 2 },
            ),
            Series::new("band", vec![[0.2, 0.0], [50.0, 1.0]], Style::Band { colour: palette::BLACK.mix(0.1) }),
            Series::key("triangle", Style::Markers(m)),
            Series::key("", Style::Gap),
            Series::key("line", Style::Line { colour: palette::CYAN, width_px: 3 }),
        ];
        assert!(png(&c).is_ok());
        c.x.scale = Scale::Categories(Vec::new());
        assert!(matches!(png(&c), Err(PlotError::Unsupported { .. })));
    }
}
