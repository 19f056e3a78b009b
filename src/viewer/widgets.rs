//! Small widgets the panels share: a combo box over named choices with a
//! tooltip each, and a bake resolution (on/off and its cells).

use crate::limits::panel;
use egui::{ComboBox, Slider, Ui};

/// A bake resolution: a checkbox for on/off and, when on, a slider inside the
/// range the renderer accepts (a resolution of 1 is no grid).
pub(super) fn bake_ui(ui: &mut Ui, res: &mut u32, label: &str, tip: &str) -> egui::Response {
    ui.horizontal(|ui| {
        let mut on = *res != 0;
        if ui.checkbox(&mut on, label).on_hover_text(tip).changed() {
            *res = if on { 128u32.clamp(*panel::BAKE_RES.start(), *panel::BAKE_RES.end()) } else { 0 };
        }
        if on {
            *res = (*res).clamp(*panel::BAKE_RES.start(), *panel::BAKE_RES.end());
            ui.add(Slider::new(res, panel::BAKE_RES).text(format!("{label} cells"))).on_hover_text(tip);
        }
    })
    .response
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
