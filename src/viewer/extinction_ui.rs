//! The medium's coefficients as extinction and albedo, the other way the scene
//! conventions give them: sigma_t = sigma_a + sigma_s and albedo = sigma_s /
//! sigma_t per channel.
//!
//! How it works: the section reads the medium's sigma_a and sigma_s as
//! (sigma_t, albedo) ([`crate::scene::MediumDesc::extinction`]) and writes an
//! edit back through [`crate::scene::MediumDesc::set_extinction`], so the scene
//! keeps one pair of coefficients (the renderers' sigma_a and sigma_s). Dragging
//! the albedo at a fixed extinction changes only how sigma_t splits: volpath's
//! paths stay the same, and the worker shows the image at the new albedo at once,
//! reweighted from its accumulation by scattering order (`worker_albedo.rs`),
//! while frames at the new value accumulate. Extinction spans decades (a
//! logarithmic rail fitted around the loaded value); the albedo is linear in
//! [0, 1], never rounded (a cloud's 0.999 and 0.99 differ by a factor of ten
//! in absorption; drawing the slider must not move a loaded 0.997506), grey or
//! one per channel (the scattering colour).

use super::highlight::mark;
use super::log_slider::log_slider_ui;
use crate::limits::panel;
use crate::scene::{MediumDesc, Rgb};
use egui::{Slider, Ui};

const EXTINCTION_TIP: &str = "sigma_t: extinction coefficient per unit length at density 1, absorption plus \
    scattering. It sets how far light gets into the medium and where paths scatter";

const ALBEDO_TIP: &str = "Albedo: the share of extinction that scatters (sigma_s / sigma_t); the rest is \
    absorbed. Clouds are 0.99 to 0.9999, smoke 0.3 to 0.9. With volpath the image at a new albedo is shown at \
    once, reweighted order by order from the frames so far, while frames at the new value render";

/// One value per channel or grey, on linear sliders in [0, 1].
fn albedo_channels_ui(ui: &mut Ui, albedo: &mut Rgb, rgb: &mut bool) -> egui::Response {
    let mut row = ui.horizontal(|ui| {
        let mut grey = albedo.0[0];
        let head = if *rgb {
            ui.label("albedo")
        } else {
            ui.add(Slider::new(&mut grey, 0.0..=1.0).text("albedo")).on_hover_text(ALBEDO_TIP)
        };
        // Only a real edit writes: drawing must not round the scene's value.
        if !*rgb && head.changed() && grey != albedo.0[0] {
            *albedo = Rgb::grey(grey);
        }
        let toggle = ui.checkbox(rgb, "RGB").on_hover_text("Give each channel its own albedo: the scattering colour");
        if toggle.changed() && !*rgb {
            *albedo = Rgb::grey(albedo.0[0]);
        }
        head | toggle
    });
    if *rgb {
        for (c, name) in albedo.0.iter_mut().zip(["r", "g", "b"]) {
            let r = ui.add(Slider::new(c, 0.0..=1.0).text(format!("albedo {name}")));
            row.inner |= r.on_hover_text(ALBEDO_TIP);
        }
    }
    row.inner
}

/// Extinction (grey; per channel only as the scene holds it) and albedo of `m`,
/// rails fitted around `loaded`'s; `rgb` edits the albedo per channel.
pub fn extinction_ui(ui: &mut Ui, m: &mut MediumDesc, loaded: &MediumDesc, rgb: &mut bool) {
    let before = m.extinction();
    let (mut sigma_t, mut albedo) = before;
    let loaded_t = loaded.extinction().0.max_channel();
    let reference = if loaded_t > 0.0 { loaded_t } else { 1.0 };
    let t = if sigma_t.is_grey() {
        let mut grey = sigma_t.0[0];
        let r = log_slider_ui(ui, &mut grey, "sigma_t", &panel::VALUE, reference, EXTINCTION_TIP);
        if r.changed() {
            sigma_t = Rgb::grey(grey);
        }
        r
    } else {
        ui.label(format!(
            "sigma_t = [{:.4}, {:.4}, {:.4}] (per channel: edit it as sigma_a, sigma_s)",
            sigma_t.0[0], sigma_t.0[1], sigma_t.0[2]
        ))
    };
    mark(ui, "medium.sigma_t", t);
    let a = albedo_channels_ui(ui, &mut albedo, rgb);
    mark(ui, "medium.albedo", a);
    // Only an edit writes (a split rewritten unchanged could move sigma_a by
    // an ulp and restart the render); the sliders keep both in range, so the
    // split is always accepted.
    if (sigma_t, albedo) != before && m.set_extinction(sigma_t, albedo).is_err() {
        ui.colored_label(ui.visuals().error_fg_color, "extinction or albedo out of range");
    }
}
