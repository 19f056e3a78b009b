//! The ray marcher's controls in the Integrator panel: steps (or a fixed step
//! length), empty-space
//! skipping, light steps, jitter, marching direction, quadrature, termination and
//! the light bake, and for an OpenVDB density the auto bake.
//!
//! How it works: drawn by `integrator_ui` only while `render.integrator` is the
//! ray marcher. Empty-space skipping, light steps and the light bake appear only
//! for a heterogeneous medium (a homogeneous one has closed-form light
//! transmittance and no empty cells to skip), termination settings only for
//! forward marching, the threshold only with termination on and d only for
//! roulette. Ranges come from [`crate::limits::panel`]; the counts, the step
//! length, the threshold and d are [`log_slider_ui`]s (each spans decades: the
//! threshold is a transmittance, but its useful values run from 0.001 to 0.1).

use super::highlight::mark;
use super::log_slider::{NO_REFERENCE, log_slider_ui};
use super::widgets::{bake_ui, choice_ui};
use crate::limits::panel;
use crate::scene::{March, Quadrature, RenderSettings, Termination};
use egui::Ui;

/// The ray marcher's settings; `heterogeneous` when the density is not constant,
/// `loaded` the settings as loaded (around which the threshold's rail is fitted).
pub fn ray_march_ui(ui: &mut Ui, r: &mut RenderSettings, loaded: &RenderSettings, heterogeneous: bool) {
    steps_ui(ui, r);
    if heterogeneous {
        let skip = ui.checkbox(&mut r.skip_empty, "skip empty space").on_hover_text(skip_empty_tip(r.majorant_res));
        mark(ui, "render.skip_empty", skip);
        let tip = "Subsegments per ray toward the light where its transmittance is marched";
        let light = log_slider_ui(ui, &mut r.light_steps, "light steps", &panel::LIGHT_STEPS, NO_REFERENCE, tip);
        mark(ui, "render.light_steps", light);
    }
    let jitter = ui.checkbox(&mut r.jitter, "jitter").on_hover_text(
        "Sample a uniformly random point of each subsegment (else its middle): trades banding for noise that averages out",
    );
    mark(ui, "render.jitter", jitter);
    let march = choice_ui(
        ui,
        "march",
        &mut r.march,
        &[
            (March::Forward, "forward", "From t0 to t1, carrying T"),
            (March::Backward, "backward", "From t1 to t0, compositing over what lies behind"),
        ],
    );
    mark(ui, "render.march", march);
    let quadrature = choice_ui(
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
    mark(ui, "render.quadrature", quadrature);
    if r.march == March::Backward {
        ui.label("Backward marching cannot terminate early: it starts at the far end.")
            .on_hover_text("Termination settings apply to forward marching only");
    } else {
        termination_ui(ui, r, loaded.roulette_threshold);
    }
    if heterogeneous {
        let bake = bake_ui(
            ui,
            &mut r.bake_light,
            "bake light",
            "Bake the optical depth toward the light into a grid (off: march light steps per sample)",
        );
        mark(ui, "render.bake_light", bake);
    }
}

/// The auto bake of an OpenVDB density (`render.auto_bake`), shown for a vdb
/// density only: what the build then bakes by itself is in the status bar's
/// density line.
pub fn auto_bake_ui(ui: &mut Ui, r: &mut RenderSettings) {
    let auto = ui.checkbox(&mut r.auto_bake, "auto bake").on_hover_text(
        "Bake the OpenVDB grid by itself: a dense copy of the voxels (the same image, cheaper lookups) and, \
         while \"bake light\" is off, the light depth at 4 cells a voxel. Off: the sparse grid is looked up \
         and the light marched as set above",
    );
    mark(ui, "render.auto_bake", auto);
    if r.auto_bake && r.bake_light == 0 {
        ui.weak("light bake chosen from the grid's voxels (status bar)");
    }
}

/// A default fixed step length when one is switched on: a 64th of the presets'
/// volume diameter of 2, as the default 64 steps give through the middle.
const DEFAULT_STEP_LENGTH: f64 = 2.0 / 64.0;

/// Steps per ray, or a fixed step length (`render.step_length`), which replaces
/// them: the number of steps then grows with the chord.
fn steps_ui(ui: &mut Ui, r: &mut RenderSettings) {
    let mut fixed = r.step_length.is_some();
    let toggle = ui.checkbox(&mut fixed, "fixed step length").on_hover_text(
        "March steps of one length (render.step_length) instead of a fixed number per ray: long chords \
         get more steps, and where a chord crosses a multiple of the length the count jumps by one",
    );
    if toggle.changed() {
        r.step_length = fixed.then_some(DEFAULT_STEP_LENGTH);
    }
    match &mut r.step_length {
        Some(length) => {
            // Edits stay in the rail's reach; a scene's own length outside it
            // (a vdb in world units) is kept until the slider is dragged.
            let tip = "Length Δs of each subsegment in scene units; a ray takes ceil(d / Δs) steps";
            let slider = log_slider_ui(ui, length, "step length", &panel::STEP_LENGTH, NO_REFERENCE, tip);
            mark(ui, "render.step_length", toggle.union(slider));
        }
        None => {
            let tip = "Subsegments per camera ray between its entry t0 and exit t1; more is slower and more accurate";
            let slider = log_slider_ui(ui, &mut r.steps, "steps", &panel::STEPS, NO_REFERENCE, tip);
            mark(ui, "render.steps", slider);
        }
    }
}

/// The tooltip of "skip empty space", naming the majorant resolution in use.
fn skip_empty_tip(majorant_res: i64) -> String {
    format!(
        "Skip the subsegments that lie wholly in cells of the majorant grid whose density bound is 0, \
         without looking the density up. The image is the same bit for bit (a sample in such a cell has \
         density 0); what it saves is lookups, where whole runs of 16 subsegments lie in empty cells (the \
         others are looked up eight at a time anyway), and it costs a DDA walk of the grid per ray: it \
         pays on sparse volumes. Which cells are empty is decided on the grid volpath tracks against: \
         {majorant_res} cells along the longest axis (render.majorant_res, set among volpath's controls); \
         a finer grid finds more empty space"
    )
}

/// Termination, its threshold (its rail fitted around `loaded_threshold`, the
/// loaded scene's) and roulette's d (forward marching).
fn termination_ui(ui: &mut Ui, r: &mut RenderSettings, loaded_threshold: f64) {
    let termination = choice_ui(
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
    mark(ui, "render.termination", termination);
    if r.termination != Termination::None {
        let tip = "Transmittance below which termination acts (0: never)";
        let threshold = log_slider_ui(
            ui,
            &mut r.roulette_threshold,
            "threshold",
            &panel::ROULETTE_THRESHOLD,
            loaded_threshold,
            tip,
        );
        mark(ui, "render.roulette_threshold", threshold);
    }
    if r.termination == Termination::Roulette {
        let tip = "Survive with probability 1/d and multiply the transmittance by d";
        let d = log_slider_ui(ui, &mut r.roulette_d, "d", &panel::ROULETTE_D, NO_REFERENCE, tip);
        mark(ui, "render.roulette_d", d);
    }
}
