//! Lesson 5, the phase function: how scattered light is spread over directions.
//! The scene is the back-lit cloud with strong forward scattering (g = 0.8).
//!
//! The check integrates the scene's phase function over the sphere by the
//! midpoint rule in cos θ ([`COSINE_POINTS`] points, f64): its integral must be
//! 1 and its mean cosine g (both within 1e-3; the points crowd toward the
//! peak, see [`normalisation_and_mean_cosine`]). It also renders the cloud at 32x32 with g as set and
//! with g = 0 and reports how much brighter forward scattering makes it seen
//! against the light. The lesson's figure is the polar plot of p.

use super::plots::phase_polar_plot;
use super::{AbCompare, CheckInput, CheckResult, Lesson, LessonPlot, mean_over, render_with, volume_pixels};
use crate::medium::phase::PhaseFunction;
use crate::render_scene::RenderScene;

/// Midpoints in cos θ of the check's integrals.
const COSINE_POINTS: usize = 200_000;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 5,
    title: "The phase function",
    text: "When light scatters, the phase function p(θ) says where it goes: the probability per \
           steradian of leaving at the angle θ from the direction it travelled. It integrates to 1 \
           over the sphere, so scattering moves light around without making or losing any. The \
           isotropic function is 1/(4π) in every direction.\n\n\
           Henyey-Greenstein has one parameter, g, the mean cosine of the scattering angle: g > 0 \
           sends light onward (clouds, g ≈ 0.8), g < 0 back where it came from, and g = 0 is \
           isotropic. Here the sun is behind the cloud: with g = 0.8 most of its light keeps going \
           toward the camera, and the thin edges, where it is scattered once and escapes, glow: \
           the silver lining. The polar plot shows p for the current g.",
    formula: "p_HG(θ) = (1 − g²) / (4π (1 + g² − 2g cos θ)^(3/2))\n∫ p dω = 1,   ∫ p cos θ dω = g",
    what_to_try: &[
        "Set g to 0: the silver lining fades; the cloud is lit evenly from behind.",
        "Set g to −0.5: light turns back toward the sun and the cloud goes dark from here.",
        "Move the light to the camera's side with g = 0.8: now the cloud looks dull; with g < 0 it brightens.",
    ],
    preset: "backlit_anisotropic",
    overrides: &[],
    probe_at: None,
    check,
    reads_accumulation: false,
    controls: &["medium.g", "light.dir_to_light"],
    compare: Some(AbCompare {
        a_label: "g = 0 (isotropic)",
        a: &["medium.g=0.0"],
        b_label: "g = 0.8",
        b: &["medium.g=0.8"],
    }),
    plots,
    images: None,
    figure_pair: None,
};

/// The polar plot of the scene's phase function.
fn plots(scene: &RenderScene) -> Vec<LessonPlot> {
    vec![phase_polar_plot(scene.medium.phase.g())]
}

/// ∫ p dω and ∫ p cos θ dω of `phase`, by the midpoint rule in u on
/// cos θ = 1 − 2u⁴ (mirrored for g < 0): the points crowd toward the forward
/// (backward) peak, whose width in cos θ is about (1 − |g|)²/(2|g|), so that
/// peaks up to |g| = 0.99 are resolved by thousands of points.
pub fn normalisation_and_mean_cosine(phase: &PhaseFunction) -> (f64, f64) {
    let forward = match *phase {
        PhaseFunction::Isotropic => true,
        PhaseFunction::HenyeyGreenstein { g } => g >= 0.0,
    };
    let du = 1.0 / COSINE_POINTS as f64;
    let (mut total, mut first) = (0.0, 0.0);
    for k in 0..COSINE_POINTS {
        let u = (k as f64 + 0.5) * du;
        let from_peak = 2.0 * u.powi(4);
        let mu = if forward { 1.0 - from_peak } else { -1.0 + from_peak };
        let weight = 8.0 * u.powi(3) * du;
        let p = f64::from(phase.eval(mu as f32));
        total += p * weight;
        first += p * mu * weight;
    }
    (std::f64::consts::TAU * total, std::f64::consts::TAU * first)
}

/// Normalisation and mean cosine within 1e-3; reports the brightening.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let g = f64::from(i.scene.medium.phase.g());
    let (total, mean_cos) = normalisation_and_mean_cosine(&i.scene.medium.phase);
    let pixels = volume_pixels(i.scene, 32, 32);
    let with_g = mean_over(&render_with(i.scene, 32, 1, |_| {}), &pixels);
    let mut isotropic = i.scene.clone();
    isotropic.medium.phase = PhaseFunction::Isotropic;
    let without = mean_over(&render_with(&isotropic, 32, 1, |_| {}), &pixels);
    // Seen toward the light (cos > 0 between the view and the light) forward
    // scattering (g > 0) brightens the cloud, away from it darkens it; near
    // g·cos = 0 the rendered ratio has no predicted side.
    let view = i.scene.camera.world_from_camera.z_axis;
    let predicted = g * f64::from(view.dot(i.scene.light.dir_to_light));
    let ratio = with_g / without.max(f64::MIN_POSITIVE);
    let side_ok = predicted.abs() < 0.05 || (ratio - 1.0) * predicted > 0.0;
    let side = if predicted >= 0.05 {
        "brighter, as forward scattering toward the camera predicts"
    } else if predicted <= -0.05 {
        "darker, as scattering away from the camera predicts"
    } else {
        "either way: g·cos(view, light) is near 0"
    };
    Some(CheckResult::new(
        (total - 1.0).abs() <= 1e-3 && (mean_cos - g).abs() <= 1e-3 && side_ok,
        format!(
            "∫p dω = {total:.5}, ∫p cos θ dω = {mean_cos:.4} for g = {g:.3} (passes within 1e-3); the cloud is \
             {ratio:.2} times as bright as with isotropic scattering (passes when {side})"
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_check_integral_finds_unit_mass_and_mean_cosine_g_up_to_0999() {
        for g in [-0.999f32, -0.99, -0.5, 0.0, 0.3, 0.8, 0.95, 0.99, 0.999] {
            let (total, mean_cos) = normalisation_and_mean_cosine(&PhaseFunction::from_g(g));
            assert!((total - 1.0).abs() < 1e-3, "g {g}: total {total}");
            assert!((mean_cos - f64::from(g)).abs() < 1e-3, "g {g}: mean cosine {mean_cos}");
        }
    }
}
