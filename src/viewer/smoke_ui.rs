//! The Medium panel's controls of a smoke simulation: resolution, buoyancy,
//! vorticity, dissipation and the emitter, each a key of the smoke table.
//!
//! How it works: the simulation plays on the timeline (play, pause, step; frame
//! n is the state after n solver steps). A change of any control here restarts
//! the simulation: the playhead goes back to the first frame, so the new
//! settings take effect from rest and the image follows at once (stepping from
//! rest to a late frame would take seconds). Reset does the same without a
//! change. The sliders cover what is useful to look at; the scene file and
//! `--set` reach the whole range the solver validates.

use super::highlight::mark;
use crate::scene::SmokeDesc;
use egui::{Slider, Ui};

/// Resolutions offered (the longest axis; the others keep the scene's proportions).
const RESOLUTIONS: [u32; 5] = [32, 48, 64, 96, 128];

/// Draws the smoke controls; true when the simulation must restart.
pub fn smoke_ui(ui: &mut Ui, s: &mut SmokeDesc) -> bool {
    let mut restart = false;
    ui.horizontal(|ui| {
        ui.label(format!("Smoke simulation, {} x {} x {} cells", s.resolution[0], s.resolution[1], s.resolution[2]))
            .on_hover_text("A stable-fluids solver filling the box volume; play it on the timeline under the image");
        restart |=
            ui.button("Reset").on_hover_text("Back to the first frame: the smoke starts again from rest").clicked();
    });
    let longest = *s.resolution.iter().max().unwrap_or(&64);
    let mut chosen = longest;
    let r = egui::ComboBox::from_label("resolution").selected_text(format!("{longest}")).show_ui(ui, |ui| {
        for r in RESOLUTIONS {
            ui.selectable_value(&mut chosen, r, format!("{r} on the longest axis"));
        }
    });
    mark(ui, "medium.density.resolution", r.response.on_hover_text("Cells along the box's longest axis"));
    if chosen != longest {
        s.resolution = s.resolution.map(|a| ((a as f64 * chosen as f64 / longest as f64).round() as u32).max(4));
        restart = true;
    }
    let mut slider = |ui: &mut Ui,
                      key: &'static str,
                      value: &mut f64,
                      range: std::ops::RangeInclusive<f64>,
                      label: &str,
                      tip: &str| {
        let r = ui.add(Slider::new(value, range).text(label).clamping(egui::SliderClamping::Never)).on_hover_text(tip);
        restart |= r.changed();
        mark(ui, key, r);
    };
    slider(
        ui,
        "medium.density.buoyancy_beta",
        &mut s.buoyancy_beta,
        0.0..=0.01,
        "heat lift",
        "Buoyancy's temperature weight beta: hot smoke rises by beta (T - T_ambient), world units per s^2 per kelvin",
    );
    slider(
        ui,
        "medium.density.buoyancy_alpha",
        &mut s.buoyancy_alpha,
        0.0..=1.0,
        "weight",
        "Buoyancy's density weight alpha: dense smoke sinks by alpha d",
    );
    slider(
        ui,
        "medium.density.vorticity",
        &mut s.vorticity,
        0.0..=2.0,
        "vorticity",
        "Vorticity confinement epsilon: puts back the small swirls the grid smooths away",
    );
    slider(
        ui,
        "medium.density.density_dissipation",
        &mut s.density_dissipation,
        0.0..=2.0,
        "density decay /s",
        "The smoke fades as exp(-k t)",
    );
    slider(
        ui,
        "medium.density.temperature_dissipation",
        &mut s.temperature_dissipation,
        0.0..=4.0,
        "cooling /s",
        "The temperature relaxes toward the ambient as exp(-k t)",
    );
    ui.label("Emitter");
    let e = &mut s.emitter;
    slider(
        ui,
        "medium.density.emitter.density_rate",
        &mut e.density_rate,
        0.0..=20.0,
        "density /s",
        "Density added per second inside the emitter (where its noise is 1)",
    );
    slider(
        ui,
        "medium.density.emitter.temperature_k",
        &mut e.temperature_k,
        300.0..=3000.0,
        "temperature K",
        "What the emitter heats the smoke to; drives buoyancy and blackbody emission",
    );
    slider(
        ui,
        "medium.density.emitter.radius",
        &mut e.radius,
        0.02..=0.8,
        "radius",
        "The emitter sphere's radius, world units",
    );
    restart
}
