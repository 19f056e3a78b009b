//! The sampler combo in the Integrator panel (`render.sampler`): how each
//! pixel's random numbers relate across frames and pixels.
//!
//! How it works: drawn by `integrator_ui` for both integrators (both draw their
//! numbers through the same samplers, see `src/rng.rs`). The options are
//! [`SamplerKind::ALL`], in that order, each with a tooltip saying what it costs
//! and what it buys. The combo edits the scene like every other control, so the
//! worker link sees a changed scene and restarts the accumulation.

use super::widgets::choice_ui;
use crate::rng::SamplerKind;
use egui::Ui;

/// The combo's own tooltip.
const SAMPLER_TIP: &str = "How each pixel's random numbers relate across frames and pixels, for both \
    integrators. Every sampler converges to the same image, at nearly the same cost per frame; they differ \
    in how fast the error falls and what it looks like. Each option's tooltip says more";

/// The panel's name of a sampler (the scene file's name, with a space for `_`).
fn label(kind: SamplerKind) -> &'static str {
    match kind {
        SamplerKind::Independent => "independent",
        SamplerKind::Sobol => "sobol",
        SamplerKind::BlueNoise => "blue noise",
    }
}

/// What a sampler costs and buys.
fn tip(kind: SamplerKind) -> &'static str {
    match kind {
        SamplerKind::Independent => {
            "Fresh random numbers every frame (white noise): the plain Monte Carlo estimate, whose error \
             falls as 1/sqrt(frames) (slope -0.5 on the convergence plot against a reference)"
        }
        SamplerKind::Sobol => {
            "An Owen-scrambled Sobol sequence across the frames of each pixel: every dimension is stratified, \
             so on smooth regions the error falls faster than 1/sqrt(frames), for about 8 % more time per frame \
             (scratchapixel_noise at 512x512). Where the integrand has edges or many dimensions matter \
             (long volpath paths) it gains less"
        }
        SamplerKind::BlueNoise => {
            "A 64x64 blue-noise mask offsets a stratified sequence per pixel: at a few frames the error looks \
             like fine, even grain without blotches, good for screenshots and previews; across frames each \
             pixel is stratified too. About 30 % more time per frame than independent on a cloud \
             (scratchapixel_noise at 512x512: its numbers are computed one at a time)"
        }
    }
}

/// The sampler combo, editing `sampler` (`render.sampler`).
pub fn sampler_ui(ui: &mut Ui, sampler: &mut SamplerKind) -> egui::Response {
    let options = SamplerKind::ALL.map(|k| (k, label(k), tip(k)));
    choice_ui(ui, "sampler", sampler, &options).on_hover_text(SAMPLER_TIP)
}
