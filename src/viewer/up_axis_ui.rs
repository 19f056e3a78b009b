//! The up-axis choice of a vdb density (Y up / Z up), beside the density grid
//! chooser in the Medium panel.
//!
//! How it works: the two buttons set [`VdbDesc::up`]; like the grid chooser,
//! the edit changes the scene description, which the viewer rebuilds from (the
//! file is read again, turned by `up` before the density's `transform` and
//! `fit`). volscope's world is Y-up; Blender writes Z-up files, Houdini and
//! EmberGen Y-up, so a Blender cache stands upright with "Z up".

use crate::scene::{UpAxis, VdbDesc};
use egui::Ui;

/// The tooltip: which tools write which axis.
pub const UP_AXIS_TIP: &str = "Which axis of the file points up. volscope's world is Y-up; Blender writes Z-up \
                               (a Blender cache lies on its side until turned), Houdini and EmberGen write Y-up. \
                               Z up turns the grid by -90 degrees about x, (x, y, z) -> (x, z, -y), before the \
                               density's transform and fit (medium.density.up)";

/// "up axis: (Y up) (Z up)" for `v`, changing `v.up`.
pub fn up_axis_ui(ui: &mut Ui, v: &mut VdbDesc) {
    ui.horizontal(|ui| {
        ui.label("up axis").on_hover_text(UP_AXIS_TIP);
        ui.selectable_value(&mut v.up, UpAxis::Y, "Y up").on_hover_text(UP_AXIS_TIP);
        ui.selectable_value(&mut v.up, UpAxis::Z, "Z up").on_hover_text(UP_AXIS_TIP);
    });
}
