//! volpath's controls in the Integrator panel: max bounces, the shadow-ray
//! transmittance estimator, and the majorant grid's resolution and scale.
//!
//! How it works: drawn by `integrator_ui` only while `render.integrator` is
//! volpath. Max bounces is a logarithmic slider ([`log_slider_ui`], 0 at its
//! left end) over the panel's range plus a number field that takes any count
//! the renderer accepts (up to 1,000,000); the slider only clamps what is
//! dragged, so a typed count beyond its end stays. The majorant cells and scale
//! are logarithmic sliders too (each step a ratio). The
//! estimator and the majorant controls appear only for a heterogeneous density:
//! a homogeneous medium has closed-form transmittance on its shadow rays and one
//! exact majorant. Each tooltip says what the setting costs and what it buys.

use super::highlight::mark;
use super::log_slider::{NO_REFERENCE, log_slider_ui};
use super::widgets::choice_ui;
use crate::limits::{self, panel};
use crate::scene::{RenderSettings, TransmittanceEstimator};
use egui::{DragValue, Ui};

const MAX_BOUNCES_TIP: &str = "Scattering events per path: 0 leaves emission and the background seen through \
    the medium, 1 is single scattering (the ray marcher's physics), and each further order adds the light \
    scattered once more. A thin medium needs a few; a dense, bright (high albedo) cloud needs tens, and the \
    white furnace all of them. Costs one more free flight and shadow ray per bounce a path survives to; \
    Russian roulette ends dim paths after 3 bounces at no bias";

const ESTIMATOR_TIP: &str = "How volpath estimates transmittance along shadow rays (toward the light and, at \
    the last bounce, toward the environment)";

const MAJORANT_RES_TIP: &str = "Majorant grid cells along the volume's longest axis: each cell bounds the \
    density inside it. A finer majorant hugs the density, so fewer null collisions (density lookups) in thin \
    regions and empty space skipped for free, but more DDA steps per ray and a larger grid to build. \
    1 is one bound for the whole volume. The image is the same (unbiased) at every resolution";

const MAJORANT_SCALE_TIP: &str = "Multiplies every majorant (a teaching knob): the image stays the same \
    (unbiased), but tentative collisions come that many times more often and almost all are null, so each \
    frame costs more lookups for no gain. Shows what a loose bound costs";

/// volpath's settings; `heterogeneous` when the density is not constant.
pub fn volpath_ui(ui: &mut Ui, r: &mut RenderSettings, heterogeneous: bool) {
    let bounces =
        log_slider_ui(ui, &mut r.max_bounces, "max bounces", &panel::MAX_BOUNCES, NO_REFERENCE, MAX_BOUNCES_TIP);
    mark(ui, "render.max_bounces", bounces);
    ui.horizontal(|ui| {
        let l = ui.label("max bounces, typed");
        ui.add(DragValue::new(&mut r.max_bounces).range(limits::MAX_BOUNCES)).labelled_by(l.id).on_hover_text(format!(
            "Type any count from 0 to {}: the slider stops at {}. {MAX_BOUNCES_TIP}",
            limits::MAX_BOUNCES.end(),
            panel::MAX_BOUNCES.max
        ));
    });
    if !heterogeneous {
        ui.label("Homogeneous medium: closed-form transmittance, one exact majorant.").on_hover_text(
            "Shadow rays need no estimator (their transmittance is exp(-sigma_t d length)) and the \
             majorant is the density itself: the estimator and majorant controls apply to heterogeneous \
             densities only",
        );
        return;
    }
    let estimator = choice_ui(
        ui,
        "transmittance",
        &mut r.transmittance,
        &[
            (
                TransmittanceEstimator::Ratio,
                "ratio tracking",
                "Multiplies (1 - sigma_t / sigma_maj) at every tentative collision: lower variance than \
                 delta tracking at the same lookups, never 0 unless the medium is as dense as its bound",
            ),
            (
                TransmittanceEstimator::Delta,
                "delta tracking",
                "1 if the shadow ray gets through, 0 at its first real collision: the noisiest estimate, \
                 but it stops at that collision, so dense media cost fewer lookups",
            ),
            (
                TransmittanceEstimator::ResidualRatio,
                "residual ratio tracking",
                "Removes each majorant cell's minimum density analytically (exp of the control) and \
                 ratio-tracks only the rest: best where the medium has a floor (exact, no lookups, \
                 where it is as dense as its minimum); like ratio tracking where the minimum is 0",
            ),
        ],
    )
    .on_hover_text(ESTIMATOR_TIP);
    mark(ui, "render.transmittance", estimator);
    let cells =
        log_slider_ui(ui, &mut r.majorant_res, "majorant cells", &panel::MAJORANT_RES, NO_REFERENCE, MAJORANT_RES_TIP);
    mark(ui, "render.majorant_res", cells);
    let scale = log_slider_ui(
        ui,
        &mut r.majorant_scale,
        "majorant scale",
        &panel::MAJORANT_SCALE,
        NO_REFERENCE,
        MAJORANT_SCALE_TIP,
    );
    mark(ui, "render.majorant_scale", scale);
}
