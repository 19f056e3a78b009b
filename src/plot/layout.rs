//! The numbers of a chart's layout, apart from any drawing: the ranges an
//! axis shows, how its ticks read, and where a legend fits.
//!
//! How it works: a linear axis without a fixed range shows the data's
//! [`bounds`] [`pad`]ded by 4 % ([`equal_aspect_ranges`] widens the shorter
//! one when a unit must be as long on both axes), a logarithmic one
//! [`log_range`]. [`tick_label`] writes a tick value as an axis' [`Ticks`]
//! asks. A legend's size is estimated from its labels ([`legend_px`]) and
//! [`free_corner`] finds the first corner of the plotting area where a box of
//! that size covers no point (lines sampled between their points).

use super::Ticks;
use plotters::chart::SeriesLabelPosition;

/// The gap between a legend and the plotting area's edge, in pixels.
pub const LEGEND_GAP_PX: f64 = 10.0;

/// A box (x0, x1, y0, y1).
pub type Bounds = (f64, f64, f64, f64);

/// The smallest box holding `points`, each side widened by 0.5 where it is
/// degenerate (a constant transmittance still gets a visible range); `None`
/// without points or with a non-finite one.
pub fn bounds<'a>(points: impl Iterator<Item = &'a [f64; 2]>) -> Option<Bounds> {
    let mut b: Option<Bounds> = None;
    for p in points {
        if !p[0].is_finite() || !p[1].is_finite() {
            return None;
        }
        b = Some(match b {
            None => (p[0], p[0], p[1], p[1]),
            Some((a, c, d, e)) => (a.min(p[0]), c.max(p[0]), d.min(p[1]), e.max(p[1])),
        });
    }
    b.map(|(x0, x1, y0, y1)| {
        let widen = |lo: f64, hi: f64| if hi - lo > 1e-12 { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
        let (x0, x1) = widen(x0, x1);
        let (y0, y1) = widen(y0, y1);
        (x0, x1, y0, y1)
    })
}

/// `bounds` (x0, x1, y0, y1) widened by `fraction` of each span on both sides.
pub fn pad((x0, x1, y0, y1): Bounds, fraction: f64) -> Bounds {
    let (dx, dy) = ((x1 - x0) * fraction, (y1 - y0) * fraction);
    (x0 - dx, x1 + dx, y0 - dy, y1 + dy)
}

/// Axis ranges holding `bounds` (x0, x1, y0, y1) at one scale on a plotting area
/// of `px` (width, height) pixels: the range that is short for its side is
/// widened about its centre, so a unit is as many pixels on x as on y.
pub fn equal_aspect_ranges((x0, x1, y0, y1): Bounds, px: (u32, u32)) -> Bounds {
    let (w, h) = (f64::from(px.0.max(1)), f64::from(px.1.max(1)));
    let per_px = ((x1 - x0) / w).max((y1 - y0) / h);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hw, hh) = (per_px * w / 2.0, per_px * h / 2.0);
    (cx - hw, cx + hw, cy - hh, cy + hh)
}

/// A logarithmic axis' range for `values`: from 0.7 times the smallest
/// positive finite one to 1.4 times the largest (1e-6 to 1 without any).
pub fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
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

/// The tick value `v` of an axis spanning `span`, written as `ticks` says.
pub fn tick_label(ticks: Ticks, v: f64, span: f64) -> String {
    match ticks {
        Ticks::Auto => auto_tick(v, span),
        Ticks::Decimals(d) => format!("{v:.d$}"),
        Ticks::Exponent(d) => format!("{v:.d$e}"),
        Ticks::Percent => format!("{v:.0}%"),
        Ticks::Seconds => seconds_tick(v),
    }
}

/// A tick value with as many decimals as an axis spanning `span` needs.
fn auto_tick(v: f64, span: f64) -> String {
    let decimals =
        if span > 0.0 && span.is_finite() { (2.0 - span.log10().floor()).clamp(0.0, 6.0) as usize } else { 2 };
    let s = format!("{v:.decimals$}");
    // "-0.00" reads as 0.
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// Seconds for a tick: "20 ms", "1.5 s".
fn seconds_tick(v: f64) -> String {
    let trim = |t: String| if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t };
    if v >= 1.0 { format!("{} s", trim(format!("{v:.2}"))) } else { format!("{} ms", trim(format!("{:.3}", v * 1e3))) }
}

/// The estimated (width, height) in pixels of a legend of `labels` in a font
/// of `font_px`; `None` without labels.
pub fn legend_px<'a>(labels: impl Iterator<Item = &'a str>, font_px: u32) -> Option<(f64, f64)> {
    let labels: Vec<&str> = labels.filter(|l| !l.is_empty()).collect();
    let chars = labels.iter().map(|l| l.chars().count()).max()?;
    let font = f64::from(font_px);
    Some((50.0 + 0.5 * font * chars as f64, (font + 9.0) * labels.len() as f64 + 10.0))
}

/// Points of a series for [`free_corner`]: whether they are joined by lines
/// (sampled between them), and the points in the axes' linear coordinates.
pub type Occupied = (bool, Vec<(f64, f64)>);

/// The first corner (upper right, upper left, lower right, lower left) where a
/// legend of `size` pixels covers no point of `series` (lines sampled between
/// their points), on a plotting area of `px` pixels showing `ranges`
/// (x0, x1, y0, y1).
pub fn free_corner(
    series: &[Occupied],
    (x0, x1, y0, y1): Bounds,
    px: (u32, u32),
    (lw, lh): (f64, f64),
) -> Option<SeriesLabelPosition> {
    let (w, h) = (f64::from(px.0), f64::from(px.1));
    // Pixel coordinates from the upper left, as the legend is placed.
    let to_px = |(x, y): (f64, f64)| ((x - x0) / (x1 - x0) * w, (y1 - y) / (y1 - y0) * h);
    let mut pixels: Vec<(f64, f64)> = Vec::new();
    for (joined, pts) in series {
        pixels.extend(pts.iter().map(|p| to_px(*p)));
        if *joined {
            for pair in pts.windows(2) {
                let (a, b) = (to_px(pair[0]), to_px(pair[1]));
                pixels.extend((1..8).map(|k| {
                    let t = f64::from(k) / 8.0;
                    (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                }));
            }
        }
    }
    // The legend's box with a little room around it.
    let (bw, bh) = (lw + 2.0 * LEGEND_GAP_PX, lh + 2.0 * LEGEND_GAP_PX);
    let corners = [
        (SeriesLabelPosition::UpperRight, w - bw, 0.0),
        (SeriesLabelPosition::UpperLeft, 0.0, 0.0),
        (SeriesLabelPosition::LowerRight, w - bw, h - bh),
        (SeriesLabelPosition::LowerLeft, 0.0, h - bh),
    ];
    corners
        .into_iter()
        .find(|(_, cx, cy)| !pixels.iter().any(|p| p.0 >= *cx && p.0 <= cx + bw && p.1 >= *cy && p.1 <= cy + bh))
        .map(|c| c.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_aspect_widens_the_short_range_about_its_centre() {
        // A square box on a 2:1 area: x doubles, y stays.
        assert_eq!(equal_aspect_ranges((-1.0, 1.0, -1.0, 1.0), (200, 100)), (-2.0, 2.0, -1.0, 1.0));
        // A wide box on a square area: y widens about 0.5.
        assert_eq!(equal_aspect_ranges((0.0, 4.0, 0.0, 1.0), (100, 100)), (0.0, 4.0, -1.5, 2.5));
        // Units per pixel agree on both axes, and the box is inside.
        let b = (0.3, 0.9, -2.0, 5.0);
        let (x0, x1, y0, y1) = equal_aspect_ranges(b, (731, 467));
        assert!(((x1 - x0) / 731.0 - (y1 - y0) / 467.0).abs() < 1e-12);
        assert!(x0 <= b.0 && x1 >= b.1 && y0 <= b.2 && y1 >= b.3);
        // A zero-sized area does not divide by zero.
        let (x0, x1, _, _) = equal_aspect_ranges((0.0, 1.0, 0.0, 1.0), (0, 0));
        assert!(x0.is_finite() && x1.is_finite());
    }

    #[test]
    fn the_legend_goes_to_the_first_empty_corner_or_none() {
        let r = (0.0, 1.0, 0.0, 1.0);
        let size = (100.0, 50.0);
        // A point in the upper right: the upper left is free.
        let upper_right = [(false, vec![(0.95, 0.95)])];
        assert_eq!(free_corner(&upper_right, r, (400, 300), size), Some(SeriesLabelPosition::UpperLeft));
        // A line along the top edge and one along the bottom take every corner
        // (the line is sampled between its two points).
        let edges = [(true, vec![(0.0, 0.98), (1.0, 0.98)]), (true, vec![(0.0, 0.02), (1.0, 0.02)])];
        assert_eq!(free_corner(&edges, r, (400, 300), size), None);
        assert!(legend_px(["", ""].into_iter(), 15).is_none());
    }

    #[test]
    fn ticks_read_as_asked() {
        assert_eq!(tick_label(Ticks::Auto, -0.0001, 1.0), "0.00");
        assert_eq!(tick_label(Ticks::Auto, 12.5, 100.0), "12");
        assert_eq!(tick_label(Ticks::Exponent(0), 0.002, 1.0), "2e-3");
        assert_eq!(tick_label(Ticks::Percent, 85.2, 1.0), "85%");
        assert_eq!(tick_label(Ticks::Seconds, 0.02, 1.0), "20 ms");
        assert_eq!(tick_label(Ticks::Seconds, 1.5, 1.0), "1.5 s");
        assert_eq!(log_range([0.0, 1.0, 10.0].into_iter()), 0.7..14.0);
    }
}
