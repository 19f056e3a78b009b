//! The ray marcher's controls in the Integrator panel: steps, empty-space
//! skipping, light steps, jitter, marching direction, quadrature, termination and
//! the light bake.
//!
//! How it works: drawn by `integrator_ui` only while `render.integrator` is the
//! ray marcher. Empty-space skipping, light steps and the light bake appear only
//! for a heterogeneous medium (a homogeneous one has closed-form light
//! transmittance and no empty cells to skip), termination settings only for
//! forward marching, the threshold only with termination on and d only for
//! roulette. Ranges come from [`crate::limits::panel`].

use super::integrator_ui::{bake_ui, choice_ui};
use crate::limits::panel;
use crate::scene::{March, Quadrature, RenderSettings, Termination};
use egui::{Slider, Ui};

/// The ray marcher's settings; `heterogeneous` when the density is not constant.
pub fn ray_march_ui(ui: &mut Ui, r: &mut RenderSettings, heterogeneous: bool) {
    ui.add(Slider::new(&mut r.steps, panel::STEPS).logarithmic(true).text("steps"))
        .on_hover_text("Subsegments per camera ray between its entry t0 and exit t1; more is slower and more accurate");
    if heterogeneous {
        ui.checkbox(&mut r.skip_empty, "skip empty space").on_hover_text(skip_empty_tip(r.majorant_res));
        ui.add(Slider::new(&mut r.light_steps, panel::LIGHT_STEPS).logarithmic(true).text("light steps"))
            .on_hover_text("Subsegments per ray toward the light where its transmittance is marched");
    }
    ui.checkbox(&mut r.jitter, "jitter").on_hover_text(
        "Sample a uniformly random point of each subsegment (else its middle): trades banding for noise that averages out",
    );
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
        termination_ui(ui, r);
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

/// The tooltip of "skip empty space", naming the majorant resolution in use.
fn skip_empty_tip(majorant_res: i64) -> String {
    format!(
        "Skip the subsegments that lie wholly in cells of the majorant grid whose density bound is 0, \
         without looking the density up. The image is the same bit for bit (a sample in such a cell has \
         density 0); what it saves is lookups, most where much of the volume is empty, and it costs a DDA \
         walk of the grid per ray. Which cells are empty is decided on the grid volpath tracks against: \
         {majorant_res} cells along the longest axis (render.majorant_res, set among volpath's controls); \
         a finer grid finds more empty space"
    )
}

/// Termination, its threshold and roulette's d (forward marching).
fn termination_ui(ui: &mut Ui, r: &mut RenderSettings) {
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
        ui.add(Slider::new(&mut r.roulette_threshold, panel::ROULETTE_THRESHOLD).logarithmic(true).text("threshold"))
            .on_hover_text("Transmittance below which termination acts");
    }
    if r.termination == Termination::Roulette {
        ui.add(Slider::new(&mut r.roulette_d, panel::ROULETTE_D).logarithmic(true).text("d"))
            .on_hover_text("Survive with probability 1/d and multiply the transmittance by d");
    }
}
