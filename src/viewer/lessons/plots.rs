//! Lesson figures as data: named series of points in a plane, with a title and
//! axis labels. The Lessons window draws them with egui_plot, `volscope lesson N
//! --figures` with plotters (PNG and SVG, `figures.rs`), so a figure is computed
//! once and looks the same on screen and on a slide.
//!
//! How it works: [`probe_plot`] turns a pinned ray probe into the transmittance
//! along the ray (the fine curve and the marcher's samples), which every lesson
//! with a probe shows; [`phase_polar_plot`] samples the Henyey-Greenstein
//! function of a scene's g (and the isotropic circle to compare) as a polar
//! curve, p(θ)·(cos θ, sin θ), with θ measured from the direction of travel.

use crate::medium::phase::{INV_4PI, henyey_greenstein};
use crate::probe::Probe;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesStyle {
    /// Points joined by a line.
    Line,
    /// Markers only.
    Points,
}

/// One named series of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotSeries {
    /// Its legend entry.
    pub label: String,
    /// (x, y) points, in order.
    pub points: Vec<[f64; 2]>,
    /// How it is drawn.
    pub style: SeriesStyle,
}

/// A figure: series in one plane.
#[derive(Clone, Debug, PartialEq)]
pub struct LessonPlot {
    /// A file stem for it (`probe`, `phase_polar`): letters, digits and `_`.
    pub name: &'static str,
    /// Its caption.
    pub title: String,
    /// The x axis' description, with units.
    pub x_label: String,
    /// The y axis' description, with units.
    pub y_label: String,
    /// The curves.
    pub series: Vec<PlotSeries>,
    /// Draw x and y at one scale (a polar plot's circle stays round).
    pub equal_aspect: bool,
}

impl LessonPlot {
    /// The smallest box holding every point, as (x_min, x_max, y_min, y_max),
    /// widened where it is degenerate; `None` without points or with a
    /// non-finite one.
    pub fn bounds(&self) -> Option<(f64, f64, f64, f64)> {
        let mut b: Option<(f64, f64, f64, f64)> = None;
        for p in self.series.iter().flat_map(|s| &s.points) {
            if !p[0].is_finite() || !p[1].is_finite() {
                return None;
            }
            b = Some(match b {
                None => (p[0], p[0], p[1], p[1]),
                Some((a, c, d, e)) => (a.min(p[0]), c.max(p[0]), d.min(p[1]), e.max(p[1])),
            });
        }
        // A flat series (a constant transmittance) still gets a visible range.
        b.map(|(x0, x1, y0, y1)| {
            let widen = |lo: f64, hi: f64| if hi - lo > 1e-12 { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
            let (x0, x1) = widen(x0, x1);
            let (y0, y1) = widen(y0, y1);
            (x0, x1, y0, y1)
        })
    }
}

/// The transmittance from the eye along a probed ray: the fine curve (the
/// integral the marcher estimates) and, for the ray marcher, its samples.
/// Luminance-free: the green channel, as the probe panel shows it.
pub fn probe_plot(p: &Probe) -> LessonPlot {
    let mut series = vec![PlotSeries {
        label: "T(t), fine midpoint sum".into(),
        points: p.curve.iter().map(|c| [f64::from(c.t), f64::from(c.transmittance.y)]).collect(),
        style: SeriesStyle::Line,
    }];
    if !p.samples.is_empty() {
        series.push(PlotSeries {
            label: format!("T before each of the {} samples", p.samples.len()),
            points: p.samples.iter().map(|s| [f64::from(s.t), f64::from(s.transmittance.y)]).collect(),
            style: SeriesStyle::Points,
        });
    }
    series.push(PlotSeries {
        label: "density d(t)".into(),
        points: p.curve.iter().map(|c| [f64::from(c.t), f64::from(c.density)]).collect(),
        style: SeriesStyle::Line,
    });
    LessonPlot {
        name: "probe",
        title: format!("Ray probe at pixel ({}, {}): t0 = {:.3}, t1 = {:.3}", p.pixel.0, p.pixel.1, p.t0, p.t1),
        x_label: "t along the camera ray (scene units)".into(),
        y_label: "transmittance from t0 (green); density".into(),
        series,
        equal_aspect: false,
    }
}

/// Points per polar curve.
const POLAR_POINTS: usize = 361;

/// The phase function of asymmetry `g` as a polar curve p(θ)·(cos θ, sin θ) in
/// the plane of scattering, θ from the direction of travel (+x), beside the
/// isotropic 1/(4π) circle. Forward scattering (g > 0) bulges toward +x.
pub fn phase_polar_plot(g: f32) -> LessonPlot {
    let curve = |f: &dyn Fn(f32) -> f32| -> Vec<[f64; 2]> {
        (0..POLAR_POINTS)
            .map(|i| {
                let theta = std::f64::consts::TAU * i as f64 / (POLAR_POINTS - 1) as f64;
                let p = f64::from(f(theta.cos() as f32));
                [p * theta.cos(), p * theta.sin()]
            })
            .collect()
    };
    LessonPlot {
        name: "phase_polar",
        title: format!("Henyey-Greenstein phase function, g = {g:.2} (polar, per steradian)"),
        x_label: "p(θ) cos θ  (θ from the direction of travel, 1/sr)".into(),
        y_label: "p(θ) sin θ  (1/sr)".into(),
        series: vec![
            PlotSeries {
                label: format!("HG, g = {g:.2}"),
                points: curve(&|c| henyey_greenstein(g, c)),
                style: SeriesStyle::Line,
            },
            PlotSeries { label: "isotropic, 1/(4π)".into(), points: curve(&|_| INV_4PI), style: SeriesStyle::Line },
        ],
        equal_aspect: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_polar_plot_bulges_forward_for_positive_g_and_is_a_circle_at_zero() {
        let forward = phase_polar_plot(0.7);
        let hg = &forward.series[0].points;
        let (front, back) = (hg[0][0], hg[POLAR_POINTS / 2][0]);
        assert!(front > 10.0 * -back, "front {front}, back {back}");
        let iso = &phase_polar_plot(0.0).series[0].points;
        for p in iso {
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            assert!((r - f64::from(INV_4PI)).abs() < 1e-6, "{r}");
        }
    }

    #[test]
    fn bounds_cover_every_point_and_widen_a_flat_series() {
        let plot = LessonPlot {
            name: "t",
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: vec![PlotSeries {
                label: String::new(),
                points: vec![[0.0, 1.0], [2.0, 1.0]],
                style: SeriesStyle::Line,
            }],
            equal_aspect: false,
        };
        assert_eq!(plot.bounds(), Some((0.0, 2.0, 0.5, 1.5)));
        let mut bad = plot.clone();
        bad.series[0].points.push([f64::NAN, 0.0]);
        assert_eq!(bad.bounds(), None);
    }
}
