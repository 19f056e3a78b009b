//! One chart layer for every chart volscope writes: the study's report plots,
//! the lessons' figures (the ray probe, the phase function) and their PNG and
//! SVG files for slides. Only this module knows plotters.
//!
//! How it works: a [`Chart`] is data: a title, a canvas size, an [`Axis`]
//! description for x and for y (linear, logarithmic or, on y, one row per
//! named category; a fixed range or one taken from the data; how the ticks
//! read), the [`Series`] (points, a legend label and a [`Style`]: a line,
//! markers, markers joined by a line, separate segments, a shaded band), where
//! the legend goes ([`LegendPlace`]) and the [`Look`] (a slide figure's or a
//! report's spacing and fonts). Colours come from one [`palette`]. [`draw()`]
//! draws a chart on any plotters backend (`draw.rs`), with the ranges, ticks
//! and legend placement of `layout.rs`; [`png`] and [`svg`] give a file's
//! bytes. egui's default font is registered as plotters' "sans-serif", so no
//! system font is needed and the PNG and the SVG look alike. The viewer's
//! egui_plot panels draw the same [`Series`] on screen.

mod draw;
mod layout;
pub mod palette;

pub use draw::{PlotError, draw, png, svg};
pub use layout::log_range;
pub use palette::Colour;

/// The canvas of a chart that does not ask for another, in pixels (900 x 600).
pub const DEFAULT_SIZE: (u32, u32) = (900, 600);

/// A chart: everything needed to draw it, and nothing drawn yet.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// The caption above it.
    pub title: String,
    /// The canvas' width and height in pixels (the PNG's size, the SVG's canvas).
    pub size_px: (u32, u32),
    /// The horizontal axis.
    pub x: Axis,
    /// The vertical axis.
    pub y: Axis,
    /// What is drawn, in order (later series over earlier ones); the legend
    /// lists the labelled ones in this order.
    pub series: Vec<Series>,
    /// Where the legend goes (drawn only when a series has a label).
    pub legend: LegendPlace,
    /// One unit is as long on both axes (the shorter range is widened): a
    /// polar plot's circle stays round. Only for two linear axes.
    pub equal_aspect: bool,
    /// Spacing and fonts.
    pub look: Look,
}

impl Chart {
    /// A chart titled `title` on `x` and `y`, without series:
    /// [`DEFAULT_SIZE`], the [`Look::FIGURE`] look, the legend in a free corner.
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Self {
            title: title.into(),
            size_px: DEFAULT_SIZE,
            x,
            y,
            series: Vec::new(),
            legend: LegendPlace::FreeCorner,
            equal_aspect: false,
            look: Look::FIGURE,
        }
    }

    /// The smallest box holding every point, as (x_min, x_max, y_min, y_max),
    /// widened by 0.5 on both sides where it is degenerate; `None` without
    /// points or with a non-finite one.
    pub fn bounds(&self) -> Option<(f64, f64, f64, f64)> {
        layout::bounds(self.series.iter().flat_map(|s| &s.points))
    }
}

/// One axis of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// What it measures, with units (none drawn when empty).
    pub label: String,
    /// How values are laid out along it.
    pub scale: Scale,
    /// The range shown, (low, high); `None`: the data's, padded by 4 % on
    /// each side on a linear axis ([`log_range`] on a logarithmic one).
    pub range: Option<(f64, f64)>,
    /// How its tick values are written.
    pub ticks: Ticks,
}

impl Axis {
    /// A linear axis described by `label`, its range taken from the data, its
    /// ticks with the decimals its span needs.
    pub fn linear(label: impl Into<String>) -> Self {
        Self { label: label.into(), scale: Scale::Linear, range: None, ticks: Ticks::Auto }
    }

    /// A logarithmic axis described by `label` showing `range`, its ticks
    /// written as `ticks` says.
    pub fn log(label: impl Into<String>, range: std::ops::Range<f64>, ticks: Ticks) -> Self {
        Self { label: label.into(), scale: Scale::Log, range: Some((range.start, range.end)), ticks }
    }

    /// A vertical axis of one row per name, the first at the top (row `i` is
    /// at y = n − 1 − i), each name written beside its row; no label.
    pub fn categories(names: Vec<String>) -> Self {
        let n = names.len().max(1) as f64;
        Self { label: String::new(), scale: Scale::Categories(names), range: Some((-0.5, n - 0.5)), ticks: Ticks::Auto }
    }

    /// This axis showing `range` and its ticks written as `ticks` says.
    pub fn with_range(self, range: std::ops::Range<f64>, ticks: Ticks) -> Self {
        Self { range: Some((range.start, range.end)), ticks, ..self }
    }
}

/// How values are laid out along an axis.
#[derive(Clone, Debug, PartialEq)]
pub enum Scale {
    /// Equal steps for equal differences.
    Linear,
    /// Equal steps for equal ratios (values must be positive).
    Log,
    /// One row per name (the y axis only): no ticks and no grid lines, the
    /// names written left of the plotting area.
    Categories(Vec<String>),
}

/// How an axis writes its tick values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ticks {
    /// As many decimals as the axis' span needs (2 for a span of 1 to 10,
    /// up to 6), "-0.00" written as 0.
    Auto,
    /// A fixed number of decimals (`0.25` for 2).
    Decimals(usize),
    /// Scientific notation with this many decimals (`2.5e-3` for 1).
    Exponent(usize),
    /// Whole percent (`85%`).
    Percent,
    /// Seconds: `20 ms`, `1.5 s`.
    Seconds,
}

/// One series of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Its legend entry (none when empty).
    pub label: String,
    /// (x, y) points, in order; non-finite ones are left out when drawn. For
    /// [`Style::Segments`] each pair is a segment, for [`Style::Band`] the
    /// first two are opposite corners.
    pub points: Vec<[f64; 2]>,
    /// How it is drawn.
    pub style: Style,
}

impl Series {
    /// A series of `points` drawn as `style`, listed in the legend as `label`.
    pub fn new(label: impl Into<String>, points: Vec<[f64; 2]>, style: Style) -> Self {
        Self { label: label.into(), points, style }
    }

    /// A legend entry for `style` that draws nothing on the chart (a key to
    /// colours or marker shapes used by unlabelled series).
    pub fn key(label: impl Into<String>, style: Style) -> Self {
        Self::new(label, Vec::new(), style)
    }
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Points joined by a line.
    Line {
        /// Its colour.
        colour: Colour,
        /// Its width in pixels.
        width_px: u32,
    },
    /// A marker at each point.
    Markers(Marker),
    /// A marker at each point, joined by a line over them in the marker's
    /// colour (the legend shows the line).
    LineAndMarkers {
        /// The markers (and the line's colour).
        marker: Marker,
        /// The line's width in pixels.
        width_px: u32,
    },
    /// Each pair of points joined by a segment of its own (error bars).
    Segments {
        /// Their colour.
        colour: Colour,
        /// Their width in pixels.
        width_px: u32,
    },
    /// A filled rectangle with the first two points at opposite corners.
    Band {
        /// Its colour.
        colour: Colour,
    },
    /// Nothing: in a legend beside the chart, a little space between entries.
    Gap,
}

/// A marker drawn at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marker {
    /// Its shape.
    pub shape: Shape,
    /// Its size (a circle's radius) in pixels.
    pub size_px: u32,
    /// Its colour.
    pub colour: Colour,
    /// Filled, or an outline of this width in pixels.
    pub outline_px: Option<u32>,
}

impl Marker {
    /// A filled marker.
    pub const fn filled(shape: Shape, size_px: u32, colour: Colour) -> Self {
        Self { shape, size_px, colour, outline_px: None }
    }

    /// An outlined marker, its outline `width_px` wide.
    pub const fn outline(shape: Shape, size_px: u32, colour: Colour, width_px: u32) -> Self {
        Self { shape, size_px, colour, outline_px: Some(width_px) }
    }
}

/// The shape of a [`Marker`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A circle.
    Circle,
    /// A triangle, point up.
    Triangle,
    /// A diagonal cross.
    Cross,
}

/// Where a chart's legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegendPlace {
    /// In the first corner of the plotting area where it covers no data (upper
    /// right, upper left, lower right, lower left); when every corner is
    /// taken, in the upper right with the y range raised to make room.
    FreeCorner,
    /// Inside the plotting area at the middle of its right edge.
    MiddleRight,
    /// In a column of its own right of the chart, `width_px` wide.
    Beside {
        /// The column's width in pixels.
        width_px: u32,
    },
}

/// A chart's spacing and fonts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// The title's font size in pixels.
    pub title_px: u32,
    /// The title sits at the canvas' top edge with the margin below it (a
    /// slide figure), rather than inside the margin (a report plot).
    pub title_outside_margin: bool,
    /// The margin around the chart in pixels.
    pub margin_px: u32,
    /// The height of the x axis' tick labels and description, in pixels.
    pub x_label_area_px: u32,
    /// The width of the y axis' tick labels and description (or its category
    /// names), in pixels.
    pub y_label_area_px: u32,
    /// Tick font size, description font size and the opacities of the major
    /// and minor grid lines; `None`: plotters' defaults (12 px, 0.2 and 0.1).
    pub mesh: Option<MeshLook>,
    /// The legend's font size in pixels.
    pub legend_font_px: u32,
    /// The opacity of the legend's white background.
    pub legend_background: f64,
}

/// The axes' fonts and grid of a [`Look`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshLook {
    /// Tick labels' font size in pixels.
    pub tick_font_px: u32,
    /// The axis descriptions' font size in pixels.
    pub desc_font_px: u32,
    /// The opacity of the major grid lines.
    pub major_grid: f64,
    /// The opacity of the minor grid lines.
    pub minor_grid: f64,
}

impl Look {
    /// A figure for slides (the lessons'): larger tick labels, a light grid.
    pub const FIGURE: Look = Look {
        title_px: 22,
        title_outside_margin: true,
        margin_px: 14,
        x_label_area_px: 50,
        y_label_area_px: 80,
        mesh: Some(MeshLook { tick_font_px: 14, desc_font_px: 16, major_grid: 0.15, minor_grid: 0.04 }),
        legend_font_px: 15,
        legend_background: 0.85,
    };

    /// A report plot (the study's): plotters' fonts and grid, a tighter margin.
    pub const REPORT: Look = Look {
        title_px: 22,
        title_outside_margin: false,
        margin_px: 12,
        x_label_area_px: 45,
        y_label_area_px: 80,
        mesh: None,
        legend_font_px: 12,
        legend_background: 0.8,
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_cover_every_point_and_widen_a_flat_series() {
        let line = Style::Line { colour: palette::BLUE, width_px: 2 };
        let mut chart = Chart::new("t", Axis::linear(""), Axis::linear(""));
        chart.series.push(Series::new("", vec![[0.0, 1.0], [2.0, 1.0]], line));
        assert_eq!(chart.bounds(), Some((0.0, 2.0, 0.5, 1.5)));
        chart.series[0].points.push([f64::NAN, 0.0]);
        assert_eq!(chart.bounds(), None);
    }

    #[test]
    fn categories_put_one_row_per_name_and_the_first_on_top() {
        let a = Axis::categories(vec!["a".into(), "b".into(), "c".into()]);
        assert_eq!(a.range, Some((-0.5, 2.5)));
        assert!(matches!(a.scale, Scale::Categories(ref n) if n.len() == 3));
    }

    #[test]
    fn mix_multiplies_the_opacity() {
        assert_eq!(palette::BLACK.mix(0.5).mix(0.5).alpha, 0.25);
        assert_eq!(palette::cycle(7), palette::RED);
    }
}
