//! The lessons' figures as data ([`crate::plot::Chart`]s with a file name):
//! the Lessons panel draws them with egui_plot, `volscope lesson N --figures`
//! writes them as PNG and SVG through [`crate::plot`], so a figure is computed
//! once and shows the same curves on screen and on a slide.
//!
//! How it works: [`probe_plot`] turns a pinned ray probe into the transmittance
//! along the ray (the fine curve and the marcher's samples) and the density,
//! which every lesson with a probe shows; [`phase_polar_plot`] samples the
//! Henyey-Greenstein function of a scene's g (and the isotropic circle to
//! compare) as a polar curve, p(θ)·(cos θ, sin θ), with θ measured from the
//! direction of travel. Their series take the palette's colours in turn.

use crate::medium::phase::{INV_4PI, henyey_greenstein};
use crate::plot::{Axis, Chart, Marker, Series, Shape, Style, palette};
use crate::probe::Probe;

/// A lesson's figure: a chart and the name of its files.
#[derive(Clone, Debug, PartialEq)]
pub struct LessonPlot {
    /// A file stem for it (`probe`, `phase_polar`): letters, digits and `_`.
    pub name: &'static str,
    /// What it shows.
    pub chart: Chart,
}

/// A curve of a lesson figure, in the `i`-th colour of the palette.
fn curve(i: usize, label: String, points: Vec<[f64; 2]>) -> Series {
    Series::new(label, points, Style::Line { colour: palette::cycle(i), width_px: 2 })
}

/// The transmittance from the eye along a probed ray: the fine curve (the
/// integral the marcher estimates) and, for the ray marcher, its samples.
/// Luminance-free: the green channel, as the probe panel shows it.
pub fn probe_plot(p: &Probe) -> LessonPlot {
    let title = format!("Ray probe at pixel ({}, {}): t0 = {:.3}, t1 = {:.3}", p.pixel.0, p.pixel.1, p.t0, p.t1);
    let mut chart = Chart::new(
        title,
        Axis::linear("t along the camera ray (scene units)"),
        Axis::linear("transmittance from t0 (green); density"),
    );
    let fine = p.curve.iter().map(|c| [f64::from(c.t), f64::from(c.transmittance.y)]).collect();
    chart.series.push(curve(0, "T(t), fine midpoint sum".into(), fine));
    if !p.samples.is_empty() {
        let marker = Marker::filled(Shape::Circle, 3, palette::cycle(chart.series.len()));
        chart.series.push(Series::new(
            format!("T before each of the {} samples", p.samples.len()),
            p.samples.iter().map(|s| [f64::from(s.t), f64::from(s.transmittance.y)]).collect(),
            Style::Markers(marker),
        ));
    }
    let density = p.curve.iter().map(|c| [f64::from(c.t), f64::from(c.density)]).collect();
    chart.series.push(curve(chart.series.len(), "density d(t)".into(), density));
    LessonPlot { name: "probe", chart }
}

/// Points per polar curve.
const POLAR_POINTS: usize = 361;

/// The phase function of asymmetry `g` as a polar curve p(θ)·(cos θ, sin θ) in
/// the plane of scattering, θ from the direction of travel (+x), beside the
/// isotropic 1/(4π) circle. Forward scattering (g > 0) bulges toward +x.
pub fn phase_polar_plot(g: f32) -> LessonPlot {
    let polar = |f: &dyn Fn(f32) -> f32| -> Vec<[f64; 2]> {
        (0..POLAR_POINTS)
            .map(|i| {
                let theta = std::f64::consts::TAU * i as f64 / (POLAR_POINTS - 1) as f64;
                let p = f64::from(f(theta.cos() as f32));
                [p * theta.cos(), p * theta.sin()]
            })
            .collect()
    };
    let mut chart = Chart::new(
        format!("Henyey-Greenstein phase function, g = {g:.2} (polar, per steradian)"),
        Axis::linear("p(θ) cos θ  (θ from the direction of travel, 1/sr)"),
        Axis::linear("p(θ) sin θ  (1/sr)"),
    );
    chart.series = vec![
        curve(0, format!("HG, g = {g:.2}"), polar(&|c| henyey_greenstein(g, c))),
        curve(1, "isotropic, 1/(4π)".into(), polar(&|_| INV_4PI)),
    ];
    chart.equal_aspect = true;
    LessonPlot { name: "phase_polar", chart }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_polar_plot_bulges_forward_for_positive_g_and_is_a_circle_at_zero() {
        let forward = phase_polar_plot(0.7);
        let hg = &forward.chart.series[0].points;
        let (front, back) = (hg[0][0], hg[POLAR_POINTS / 2][0]);
        assert!(front > 10.0 * -back, "front {front}, back {back}");
        let iso = &phase_polar_plot(0.0).chart.series[0].points;
        for p in iso {
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            assert!((r - f64::from(INV_4PI)).abs() < 1e-6, "{r}");
        }
    }
}
