//! The Integrator panel: steps, jitter, marching direction, quadrature,
//! termination, seed and bakes. Light steps and bakes appear only for a
//! heterogeneous medium, termination settings only for forward marching, d only
//! for roulette. Ranges come from [`crate::limits::panel`].

use crate::limits::panel;
use crate::scene::{DensityDesc, March, Quadrature, Scene, Termination};
use egui::{ComboBox, DragValue, Slider, Ui};

/// A bake resolution: a checkbox for on/off and, when on, a slider inside the
/// range the renderer accepts (a resolution of 1 is no grid).
fn bake_ui(ui: &mut Ui, res: &mut u32, label: &str, tip: &str) {
    ui.horizontal(|ui| {
        let mut on = *res != 0;
        if ui.checkbox(&mut on, label).on_hover_text(tip).changed() {
            *res = if on { 128u32.clamp(*panel::BAKE_RES.start(), *panel::BAKE_RES.end()) } else { 0 };
        }
        if on {
            *res = (*res).clamp(*panel::BAKE_RES.start(), *panel::BAKE_RES.end());
            ui.add(Slider::new(res, panel::BAKE_RES).text(format!("{label} cells"))).on_hover_text(tip);
        }
    });
}

/// A combo box over `options` (value, name, tooltip).
fn choice_ui<T: Copy + PartialEq>(ui: &mut Ui, label: &str, value: &mut T, options: &[(T, &str, &str)]) {
    let current = options.iter().find(|o| o.0 == *value).map_or("?", |o| o.1);
    ComboBox::from_label(label).selected_text(current).show_ui(ui, |ui| {
        for (v, name, tip) in options {
            ui.selectable_value(value, *v, *name).on_hover_text(*tip);
        }
    });
}

/// Integrator settings.
pub fn integrator_ui(ui: &mut Ui, scene: &mut Scene) {
    let heterogeneous = !matches!(scene.medium.density, DensityDesc::Constant(_));
    let r = &mut scene.render;
    ui.add(Slider::new(&mut r.steps, panel::STEPS).logarithmic(true).text("steps"))
        .on_hover_text("Subsegments per camera ray between its entry t0 and exit t1; more is slower and more accurate");
    if heterogeneous {
        ui.add(Slider::new(&mut r.light_steps, panel::LIGHT_STEPS).logarithmic(true).text("light steps"))
            .on_hover_text("Subsegments per ray toward the light where its transmittance is marched");
    }
    ui.checkbox(&mut r.jitter, "jitter").on_hover_text(
        "Sample a uniformly random point of each subsegment (else its middle): trades banding for noise that averages out",
    );
    ui.checkbox(&mut r.pixel_jitter, "pixel jitter")
        .on_hover_text("Send each frame's ray through a random point of the pixel (anti-aliasing); else its centre");
    choice_ui(
        ui,
        "march",
        &mut r.march,
        &[
            (March::Forward, "forward", "From t0 to t1, carrying T"),
            (March::Backward, "backward", "From t1 to t0, compositing over what lies behind"),
        ],
    );
    choice_ui(
        ui,
        "quadrature",
        &mut r.quadrature,
        &[
            (
                Quadrature::Riemann,
                "Riemann",
                "The lesson's sum: source * dx * T to the subsegment's far end (first order)",
            ),
            (
                Quadrature::EnergyConserving,
                "energy-conserving",
                "source * (1 - exp(-sigma_t dx)) / sigma_t: exact for a constant source (second order)",
            ),
        ],
    );
    if r.march == March::Backward {
        ui.label("Backward marching cannot terminate early: it starts at the far end.")
            .on_hover_text("Termination settings apply to forward marching only");
    } else {
        choice_ui(
            ui,
            "termination",
            &mut r.termination,
            &[
                (Termination::None, "none", "March to t1"),
                (Termination::Cutoff, "cut-off", "Stop below the threshold: fast, biased dark"),
                (
                    Termination::Roulette,
                    "Russian roulette",
                    "Below the threshold survive with probability 1/d, T *= d: unbiased",
                ),
            ],
        );
        if r.termination != Termination::None {
            ui.add(
                Slider::new(&mut r.roulette_threshold, panel::ROULETTE_THRESHOLD).logarithmic(true).text("threshold"),
            )
            .on_hover_text("Transmittance below which termination acts");
        }
        if r.termination == Termination::Roulette {
            ui.add(Slider::new(&mut r.roulette_d, panel::ROULETTE_D).logarithmic(true).text("d"))
                .on_hover_text("Survive with probability 1/d and multiply the transmittance by d");
        }
    }
    ui.horizontal(|ui| {
        let l = ui.label("seed");
        ui.add(DragValue::new(&mut r.seed)).labelled_by(l.id).on_hover_text("Seed of all random numbers");
    });
    if matches!(scene.medium.density, DensityDesc::Noise(_)) {
        bake_ui(
            ui,
            &mut r.bake_density,
            "bake density",
            "Bake the noise into a grid of this many cells along the longest axis (off: evaluate the noise directly, much slower)",
        );
    }
    if heterogeneous {
        bake_ui(
            ui,
            &mut r.bake_light,
            "bake light",
            "Bake the optical depth toward the light into a grid (off: march light steps per sample)",
        );
    }
}
