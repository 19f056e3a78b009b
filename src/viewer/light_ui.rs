//! The Light and display panel (light direction as angles and a drag pad,
//! irradiance, background and whether it lights the medium, exposure, tone map)
//! and the Camera panel. Ranges come from [`crate::limits::panel`].
//!
//! How it works: the irradiance and the background are each a colour and a
//! strength ([`colour_strength_ui`]) on a logarithmic rail fitted around the
//! loaded scene's value; angles, exposure (already in stops, a logarithm) and
//! the field of view stay linear.

use super::highlight::mark;
use super::orbit::{angles_of, dir_of};
use super::widgets::colour_strength_ui;
use crate::limits::panel;
use crate::scene::{Scene, Tonemap};
use egui::{ComboBox, Slider, Ui};

/// Light direction (angles and a drag pad), irradiance, background (and whether
/// it lights the medium), exposure; `loaded` is the scene as loaded, around
/// whose irradiance and background the rails are fitted.
pub fn light_ui(ui: &mut Ui, scene: &mut Scene, loaded: &Scene) {
    let (mut az, mut el) = angles_of(scene.light.dir_to_light);
    let before = (az, el);
    // Linear: angles, equal drags turning the light by equal angles.
    let azimuth = ui
        .add(Slider::new(&mut az, -180.0..=180.0).text("light azimuth °"))
        .on_hover_text("Direction toward the light: angle about +y, 0 = toward the camera's default side (+z)");
    let elevation =
        ui.add(Slider::new(&mut el, -89.9..=89.9).text("light elevation °")).on_hover_text("Angle above the horizon");
    mark(ui, "light.dir_to_light", azimuth.union(elevation));
    // Drag pad: x is azimuth, y is elevation.
    let (rect, resp) = ui.allocate_exact_size(egui::vec2(120.0, 60.0), egui::Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    painter.rect_stroke(rect, 2.0, ui.visuals().widgets.inactive.fg_stroke, egui::StrokeKind::Inside);
    let to_pos = |az: f64, el: f64| {
        egui::pos2(
            rect.left() + ((az + 180.0) / 360.0) as f32 * rect.width(),
            rect.bottom() - ((el + 90.0) / 180.0) as f32 * rect.height(),
        )
    };
    painter.circle_filled(to_pos(az, el), 4.0, ui.visuals().selection.bg_fill);
    if let Some(p) = resp.interact_pointer_pos().filter(|_| resp.dragged() || resp.clicked()) {
        az = (((p.x - rect.left()) / rect.width()) as f64 * 360.0 - 180.0).clamp(-180.0, 180.0);
        el = (((rect.bottom() - p.y) / rect.height()) as f64 * 180.0 - 90.0).clamp(-89.9, 89.9);
    }
    resp.on_hover_text("Drag to move the light: left-right is azimuth, up-down is elevation");
    if (az, el) != before {
        scene.light.dir_to_light = dir_of(az, el);
    }

    let irradiance = colour_strength_ui(
        ui,
        &mut scene.light.irradiance,
        "irradiance",
        &panel::VALUE,
        loaded.light.irradiance.max_channel(),
        "Irradiance E on a plane perpendicular to the light (largest channel; the button sets the colour)",
    );
    mark(ui, "light.irradiance", irradiance);
    let background = colour_strength_ui(
        ui,
        &mut scene.background,
        "background",
        &panel::VALUE,
        loaded.background.max_channel(),
        "Radiance behind the volume, seen through it (largest channel; the button sets the colour); with \
         \"lights the medium\", the strength of the environment",
    );
    let lights = ui.horizontal(|ui| {
        // Under the background's row, indented: "[x] lights the medium".
        ui.add_space(ui.spacing().indent);
        ui.checkbox(&mut scene.background_lights, "lights the medium").on_hover_text(
            "The background becomes a uniform environment (a sky) that lights the medium too, as in the \
             white furnace; off, it is only seen through the volume. Buys the sky's soft fill light in \
             shadowed parts. Costs the ray marcher one phase-sampled shadow ray (light steps of lookups) per \
             sample; volpath gets it almost free where paths escape, plus one shadow ray at a path's last \
             allowed bounce",
        );
    });
    mark(ui, "background", background | lights.response);
    // Linear: stops are already the logarithm (base 2) of the display's scale.
    let exposure = ui
        .add(Slider::new(&mut scene.display.exposure, panel::EXPOSURE_STOPS).text("exposure (stops)"))
        .on_hover_text("Display only: radiance * 2^exposure before the tone map; does not restart accumulation");
    mark(ui, "display.exposure", exposure);
    ComboBox::from_label("tone map")
        .selected_text(match scene.display.tonemap {
            Tonemap::Clamp => "clamp",
            Tonemap::Reinhard => "Reinhard",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut scene.display.tonemap, Tonemap::Clamp, "clamp");
            ui.selectable_value(&mut scene.display.tonemap, Tonemap::Reinhard, "Reinhard");
        });
}

/// Camera field of view; returns true when "reset camera" was clicked.
pub fn camera_ui(ui: &mut Ui, scene: &mut Scene) -> bool {
    ui.add(Slider::new(&mut scene.camera.fov_y_deg, panel::FOV_Y_DEG).text("fov y °"))
        .on_hover_text("Vertical field of view");
    ui.button("Reset camera (R)").on_hover_text("Back to the scene's camera").clicked()
}
