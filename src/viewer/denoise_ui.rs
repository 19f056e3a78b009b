//! The Denoise section: whether the image shown is denoised, how strongly, and
//! a raw | denoised split.
//!
//! How it works: the switch and the sliders edit the scene's `[denoise]`
//! table, which changes only how the image is shown: the worker denoises its
//! raw accumulation for display ([`crate::denoise`]), and the accumulation
//! goes on untouched (`Scene::render_part` leaves the table out, so no edit
//! here restarts it). The split is the viewer's own view, not a scene key: the
//! raw mean on the left half, the denoised image on the right. The section is
//! shown for volpath scenes, whose noise the denoiser is made for, and for any
//! scene whose `[denoise]` turns it on.

use super::highlight::mark;
use crate::denoise::{ITERATIONS, STRENGTH, enabled_for};
use crate::scene::{IntegratorKind, Scene};
use egui::Ui;

const ENABLED_TIP: &str = "Show the image denoised: an edge-avoiding filter averages each pixel with \
    neighbours that agree with it within its noise (the per-pixel standard error of the mean), so smooth \
    multiple scattering loses its grain in a few frames while edges and exact background stay. Only what is \
    shown and saved is filtered: the accumulation stays raw and unbiased, and screenshots save both";

const STRENGTH_TIP: &str = "How different, in standard errors of the mean, two pixels may be and still be \
    averaged: higher removes more noise and blurs more detail that is still within the noise";

const ITERATIONS_TIP: &str = "Filter passes; pass i spaces its taps 2^i pixels apart, so 5 passes reach \
    about 60 pixels. More passes clean larger blotches at a larger cost per denoise";

const SPLIT_TIP: &str = "Raw mean on the left half of the image, denoised on the right: what the filter \
    removes and what it keeps";

/// Whether the Denoise section is shown for `scene`.
pub fn denoise_shown_for(scene: &Scene) -> bool {
    scene.render.integrator == IntegratorKind::Volpath || scene.denoise.and_then(|d| d.enabled) == Some(true)
}

/// Draws the section, editing `scene.denoise` and the viewer's `split`.
pub fn denoise_ui(ui: &mut Ui, scene: &mut Scene, split: &mut bool) {
    let before = scene.denoise.unwrap_or_default();
    let mut d = before;
    let mut on = enabled_for(scene);
    let switch = ui.checkbox(&mut on, "denoise the image shown").on_hover_text(ENABLED_TIP);
    if switch.changed() {
        d.enabled = Some(on);
    }
    mark(ui, "denoise.enabled", switch);
    ui.add_enabled_ui(on, |ui| {
        let strength = ui
            .add(
                egui::Slider::new(&mut d.strength, *STRENGTH.start() as f64..=*STRENGTH.end() as f64)
                    .logarithmic(true)
                    .text("strength (standard errors)"),
            )
            .on_hover_text(STRENGTH_TIP);
        mark(ui, "denoise.strength", strength);
        let passes = ui
            .add(
                egui::Slider::new(&mut d.iterations, *ITERATIONS.start() as i64..=*ITERATIONS.end() as i64)
                    .text("passes"),
            )
            .on_hover_text(ITERATIONS_TIP);
        mark(ui, "denoise.iterations", passes);
        ui.checkbox(split, "split: raw | denoised").on_hover_text(SPLIT_TIP);
    });
    if d != before {
        scene.denoise = Some(d);
    }
}

/// The denoise stage the worker should run for `scene`: `None` when off (or
/// when its settings are out of range, which the scene's build reports).
pub fn denoise_view(scene: &Scene, split: bool) -> Option<super::worker::DenoiseView> {
    let settings = crate::denoise::settings_for(scene).ok()?;
    enabled_for(scene).then_some(super::worker::DenoiseView { settings, split })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::denoise::DenoiseDesc;

    #[test]
    fn the_section_is_for_volpath_or_an_explicit_switch() {
        let mut scene = Scene::default();
        assert!(!denoise_shown_for(&scene) && denoise_view(&scene, false).is_none());
        scene.render.integrator = IntegratorKind::Volpath;
        assert!(denoise_shown_for(&scene));
        assert_eq!(denoise_view(&scene, true).map(|v| v.split), Some(true), "on by default for volpath");
        scene.denoise = Some(DenoiseDesc { enabled: Some(false), ..Default::default() });
        assert!(denoise_view(&scene, false).is_none(), "turned off");
        scene.render.integrator = IntegratorKind::RayMarch;
        scene.denoise = Some(DenoiseDesc { enabled: Some(true), ..Default::default() });
        assert!(denoise_shown_for(&scene) && denoise_view(&scene, false).is_some());
        scene.denoise = Some(DenoiseDesc { enabled: Some(true), strength: -1.0, ..Default::default() });
        assert!(denoise_view(&scene, false).is_none(), "out of range: the build says why");
    }
}
