//! Small widgets the panels share: a combo box over named choices with a
//! tooltip each, a bake resolution (on/off and its cells), and a colour with its
//! strength (the light's irradiance, the background, emission).
//!
//! How it works: the numbers are edited with [`log_slider_ui`], the panels'
//! logarithmic slider. A colour and strength splits an RGB value into its
//! largest channel (on the slider, its rail fitted around the loaded value) and
//! the colour divided by it (egui's colour button, 0 to 1 per channel); either
//! edit writes back colour times strength, and an untouched value is left as
//! it was.

use super::log_slider::{NO_REFERENCE, log_slider_ui};
use crate::limits::panel::{self, LogRail};
use crate::scene::Rgb;
use egui::{ComboBox, Ui};

/// A bake resolution: a checkbox for on/off and, when on, a logarithmic slider
/// inside the range the renderer accepts (a resolution of 1 is no grid; the
/// useful ones are octaves apart, 32 to 256).
pub(super) fn bake_ui(ui: &mut Ui, res: &mut u32, label: &str, tip: &str) -> egui::Response {
    let (min, max) = (panel::BAKE_RES.min_positive as u32, panel::BAKE_RES.max as u32);
    ui.horizontal(|ui| {
        let mut on = *res != 0;
        let toggle = ui.checkbox(&mut on, label).on_hover_text(tip);
        if toggle.changed() {
            *res = if on { 128u32.clamp(min, max) } else { 0 };
        }
        if on {
            *res = (*res).clamp(min, max);
            log_slider_ui(ui, res, &format!("{label} cells"), &panel::BAKE_RES, NO_REFERENCE, tip);
        }
    })
    .response
}

/// A colour and its strength: egui's colour button for `v` divided by its
/// largest channel, and that channel on a logarithmic slider over `rail`
/// fitted around `loaded` (the loaded scene's largest channel). Returns the
/// row's response, changed when `v` was.
pub(super) fn colour_strength_ui(
    ui: &mut Ui,
    v: &mut Rgb,
    label: &str,
    rail: &LogRail,
    loaded: f64,
    tip: &str,
) -> egui::Response {
    let mut strength = v.max_channel();
    let mut colour = if strength > 0.0 { v.0.map(|c| (c / strength) as f32) } else { [1.0; 3] };
    let row = ui.horizontal(|ui| {
        let c = ui.color_edit_button_rgb(&mut colour).on_hover_text(format!("Colour of the {label}"));
        let s = log_slider_ui(ui, &mut strength, label, rail, loaded, tip);
        if c.changed() || s.changed() {
            *v = Rgb(colour.map(|c| f64::from(c) * strength));
        }
        c | s
    });
    row.inner
}

/// A combo box over `options` (value, name, tooltip); returns the combo's
/// response (for a tooltip of its own).
pub(super) fn choice_ui<T: Copy + PartialEq>(
    ui: &mut Ui,
    label: &str,
    value: &mut T,
    options: &[(T, &str, &str)],
) -> egui::Response {
    let current = options.iter().find(|o| o.0 == *value).map_or("?", |o| o.1);
    ComboBox::from_label(label)
        .selected_text(current)
        .show_ui(ui, |ui| {
            for (v, name, tip) in options {
                ui.selectable_value(value, *v, *name).on_hover_text(*tip);
            }
        })
        .response
}
