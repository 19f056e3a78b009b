//! The convergence panel: how fast the accumulation's error falls, against frames
//! and seconds, and a compare mode against a stored reference image, so a user
//! sees what a setting costs and buys.
//!
//! The plotted "noise" is the RMS over pixels and channels of each pixel's
//! standard error of the mean (from the accumulator's sums of squares): it falls
//! as 1/sqrt(frames) for an unbiased setting. The RMSE against a stored reference
//! also shows bias: it levels off where the setting's bias is.
//!
//! Under the plots, each curve's fitted slope ([`crate::convergence::Curve::slope`],
//! least squares of ln(error) against ln(frames) over the plotted points) says how
//! fast it falls. The noise's slope is -0.5 for every sampler by construction (a
//! standard error from the sample variance assumes independent frames), so it
//! cannot show what a stratified sampler gains; the RMSE's slope can. The fit is
//! one pass over the history (a few thousand points at most) per redraw.

use super::log_slider::{NO_REFERENCE, log_slider_ui};
use super::worker::ConvergencePoint;
use crate::convergence::Curve;
use crate::display::CompareMode;
use egui::Ui;
use egui_plot::{Legend, Line, Plot, PlotPoints};

/// The two plots (log10 axes).
pub fn convergence_plots_ui(ui: &mut Ui, history: &[ConvergencePoint]) {
    let log = |v: f64| v.max(1e-12).log10();
    let series = |x: &dyn Fn(&ConvergencePoint) -> f64| -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let noise = history.iter().map(|p| [x(p), log(p.noise_rms)]).collect();
        let refe = history.iter().filter_map(|p| p.reference_rmse.map(|e| [x(p), log(e)])).collect();
        (noise, refe)
    };
    for (id, title, x) in [
        (
            "conv_frames",
            "log10 error against log10 frames",
            &(|p: &ConvergencePoint| (p.frames as f64).log10()) as &dyn Fn(&ConvergencePoint) -> f64,
        ),
        ("conv_secs", "log10 error against seconds", &|p: &ConvergencePoint| p.secs),
    ] {
        let (noise, refe) = series(x);
        ui.label(title);
        Plot::new(id).height(110.0).legend(Legend::default()).allow_scroll(false).show(ui, move |p| {
            p.line(Line::new("noise (RMS std. error)", PlotPoints::from(noise)));
            if !refe.is_empty() {
                p.line(Line::new("RMSE vs reference", PlotPoints::from(refe)));
            }
        });
    }
    slopes_ui(ui, history);
    if let Some(last) = history.last() {
        ui.label(format!(
            "{} frames, {:.1} s: noise {:.2e}{}",
            last.frames,
            last.secs,
            last.noise_rms,
            last.reference_rmse.map_or(String::new(), |e| format!(", RMSE vs reference {e:.2e}"))
        ));
    }
}

/// The fitted log-log slope against frames of `error` over the points that have
/// one (NaN for fewer than two points with an error above 0).
fn fitted_slope(history: &[ConvergencePoint], error: impl Fn(&ConvergencePoint) -> Option<f64>) -> f64 {
    let mut curve = Curve::default();
    for p in history {
        if let Some(e) = error(p) {
            curve.push(p.frames, p.secs, e);
        }
    }
    curve.slope()
}

/// One line per curve with its fitted slope, and what the slope is of.
fn slopes_ui(ui: &mut Ui, history: &[ConvergencePoint]) {
    let noise = fitted_slope(history, |p| Some(p.noise_rms));
    if noise.is_finite() {
        ui.label(format!("noise slope {noise:.2} (of the estimated std. error: -0.5 for any sampler)")).on_hover_text(
            "Least-squares slope of log(noise) against log(frames) over the plotted points. The noise is \
             estimated from each pixel's sample variance as if its frames were independent, so it falls \
             as 1/sqrt(frames) (-0.5) whatever the sampler; a sampler's true rate shows only in the RMSE \
             against a stored reference",
        );
    }
    let rmse = fitted_slope(history, |p| p.reference_rmse);
    if rmse.is_finite() {
        ui.label(format!("RMSE slope {rmse:.2} (-0.5: independent noise)")).on_hover_text(
            "Least-squares slope of log(RMSE vs reference) against log(frames) over the plotted points: \
             -0.5 for independent Monte Carlo noise, steeper where a stratified sampler pays off, toward 0 \
             where the setting's bias (or the reference's own noise) sets a floor",
        );
    }
}

/// Compare-mode controls; returns true when "store reference" was clicked and
/// false/true for "clear" through `clear`.
pub fn compare_ui(
    ui: &mut Ui,
    mode: &mut CompareMode,
    gain: &mut f32,
    reference: Option<&str>,
    clear: &mut bool,
) -> bool {
    let store = ui
        .button("Store current image as reference")
        .on_hover_text("Keep this image to compare later settings against (same resolution)")
        .clicked();
    match reference {
        Some(label) => {
            ui.horizontal(|ui| {
                ui.label(format!("reference: {label}"));
                *clear = ui.button("Clear").clicked();
            });
            egui::ComboBox::from_label("compare")
                .selected_text(match mode {
                    CompareMode::Off => "off",
                    CompareMode::Difference => "difference",
                    CompareMode::Split => "split screen",
                })
                .show_ui(ui, |ui| {
                    ui.selectable_value(mode, CompareMode::Off, "off");
                    ui.selectable_value(mode, CompareMode::Difference, "difference")
                        .on_hover_text("|image - reference| times the gain");
                    ui.selectable_value(mode, CompareMode::Split, "split screen")
                        .on_hover_text("Reference on the left half, current image on the right");
                });
            if *mode == CompareMode::Difference {
                let tip = "Multiplies the difference before display";
                log_slider_ui(ui, gain, "difference gain", &crate::limits::panel::DIFFERENCE_GAIN, NO_REFERENCE, tip);
            }
        }
        None => {
            ui.label("No reference stored.");
        }
    }
    store
}
