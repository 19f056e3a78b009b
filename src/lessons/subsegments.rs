//! Lesson 2, marching the ray: the camera ray enters the volume at t0 and leaves
//! at t1, and the marcher cuts [t0, t1] into N subsegments of Δt = (t1 − t0)/N.
//! Each adds its in-scattered light times the transmittance so far; the
//! question is how to integrate the source over one subsegment.
//!
//! The check renders the running scene at 48x48 for one frame without jitter,
//! at its own step count with the Riemann sum and with the energy-conserving
//! quadrature, and against a reference of [`REFERENCE_STEPS`] steps, and
//! compares their relative RMS errors over the pixels that see the sphere.

use super::{AbCompare, CheckInput, CheckResult, Lesson, no_plots, relative_rmse, render_with, volume_pixels};
use crate::scene::Quadrature;

/// Steps of the check's reference: both quadratures agree to far below the
/// lesson's errors there.
const REFERENCE_STEPS: u32 = 2048;

/// The size of the check's renders.
const SIZE: u32 = 48;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 2,
    title: "Marching the ray",
    text: "The camera ray meets the volume's boundary twice: it enters at t0 and leaves at t1. \
           Between them the marcher takes N subsegments of length Δt = (t1 − t0)/N. Through each \
           one the light is dimmed by a = e^(−σ_t Δt), and light scattered toward the eye inside it \
           is added, weighted by the transmittance from the eye.\n\n\
           The Riemann sum adds the source times Δt, as if none of it were dimmed on its way out of \
           the subsegment. That is right only for thin subsegments: here the sphere is dense \
           (σ_t = 4.5 per unit), each of 4 steps through the middle is half a unit long, an optical \
           depth of 2.25, and the Riemann sum returns more light than the subsegment can let out. The energy-conserving weight integrates \
           e^(−σ_t s) over the subsegment exactly, (1 − a)/σ_t, so even a single step is never \
           brighter than its source.",
    formula: "Δt = (t1 − t0)/N\nRiemann:            L += T·σ_s·S·Δt\nenergy-conserving:  L += T·σ_s·S·(1 − e^(−σ_t Δt))/σ_t\nT ← T·e^(−σ_t Δt)",
    what_to_try: &[
        "Switch the quadrature to energy-conserving: the over-bright glow vanishes at 4 steps.",
        "Raise the steps to 64 and 512: the two quadratures converge to one image.",
        "Lower sigma_s to 0.5: the medium is thin and even the Riemann sum is close.",
    ],
    preset: "homogeneous_sphere",
    overrides: &[
        "medium.sigma_s=4.0",
        "render.steps=4",
        "render.quadrature=riemann",
        "render.jitter=false",
        "render.pixel_jitter=false",
    ],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &["render.steps", "render.quadrature", "medium.sigma_s"],
    compare: Some(AbCompare {
        a_label: "Riemann",
        a: &["render.quadrature=riemann"],
        b_label: "energy-conserving",
        b: &["render.quadrature=energy_conserving"],
    }),
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// The Riemann and energy-conserving errors at the scene's steps; passes when
/// the energy-conserving one is no larger.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let steps = match i.scene.settings.step_length {
        Some(l) => format!("steps of {l}"),
        None => format!("{} steps", i.scene.settings.steps),
    };
    // `None`: the scene's own steps (a count or a fixed length).
    let render = |q: Quadrature, reference: bool| {
        render_with(i.scene, SIZE, 1, |s| {
            s.quadrature = q;
            if reference {
                s.steps = REFERENCE_STEPS;
                s.step_length = None;
            }
            s.jitter = false;
            s.pixel_jitter = false;
        })
    };
    let reference = render(Quadrature::EnergyConserving, true);
    let pixels = volume_pixels(i.scene, SIZE, SIZE);
    let riemann = relative_rmse(&render(Quadrature::Riemann, false), &reference, &pixels);
    let energy = relative_rmse(&render(Quadrature::EnergyConserving, false), &reference, &pixels);
    let (Some(riemann), Some(energy)) = (riemann, energy) else {
        return Some(CheckResult::new(false, "the sphere is black: nothing scatters toward the eye"));
    };
    Some(CheckResult::new(
        energy <= riemann,
        format!(
            "{steps}, relative RMS error against {REFERENCE_STEPS} steps: Riemann {:.2} %, \
             energy-conserving {:.2} % (passes when energy-conserving is no worse)",
            riemann * 100.0,
            energy * 100.0
        ),
    ))
}
