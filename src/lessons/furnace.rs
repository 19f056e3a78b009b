//! Lesson 12, multiple scattering and the white furnace. In a medium that does
//! not absorb, lit by a uniform environment of radiance 1, light is neither made
//! nor lost, so every pixel must be exactly 1 whatever the density: any bias of
//! the integrator shows as the cloud's shape.
//!
//! The check reads the running accumulation: the mean over the pixels whose
//! rays meet the volume, over the sky's radiance, and its standard error (pixels are independent), and
//! passes when the mean is 1 within 3 standard errors (or 1e-3, for float
//! sums). It also renders 24x24 for four frames with one bounce and reports how
//! much light single scattering alone loses. It runs again as the frames
//! double.

use super::{
    AbCompare, CheckInput, CheckResult, FigurePair, Lesson, mean_and_standard_error, mean_over, no_plots, render_with,
    volume_pixels,
};
use crate::scene::IntegratorKind;

/// What float sums over many bounces may be off by: without absorption every
/// path returns 1 times factors that cancel, so the estimator has almost no
/// variance and rounding is what is left.
const FLOAT_TOLERANCE: f64 = 1e-3;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 12,
    title: "Multiple scattering and the white furnace",
    text: "Light scattered once can scatter again, and again: in a dense, bright cloud most of what \
           reaches the eye has bounced many times, and single scattering alone looks too dark and too \
           hard. volpath follows each path through all its bounces, with next-event estimation \
           toward the light at every one, until it escapes or Russian roulette ends it.\n\n\
           The white furnace tests that bookkeeping: a cloud that absorbs nothing (σ_a = 0) inside \
           a uniform sky of radiance 1 that lights it. Whatever enters must leave, so every pixel \
           is exactly 1, and an unbiased integrator shows a flat image with noise only. Cut the \
           bounces and the cloud appears, darker where paths would need more bounces to get out.",
    formula: "L(x, ω) = ∫ T(x, y) σ_s(y) ∫ p(ω, ω') L(y, ω') dω' dy + T L_env\nσ_a = 0, L_env = 1  ⇒  L ≡ 1",
    what_to_try: &[
        "Set max bounces to 1, then 2, 4, 16: the cloud appears, then fades back into the sky.",
        "Raise sigma_s: more bounces are needed and the single-scattering cloud gets darker.",
        "Give the cloud a little sigma_a: now light is lost and the image is no longer flat.",
    ],
    preset: "white_furnace",
    overrides: &[],
    probe_at: None,
    check,
    reads_accumulation: true,
    // The sky (`background`, in Light and display) is left unframed: with it,
    // the framed controls of three sections span 834 px, more than a laptop
    // window shows at once (measured at 1280x800).
    controls: &["render.max_bounces", "medium.sigma_s", "medium.sigma_a"],
    compare: None,
    plots: no_plots,
    images: None,
    figure_pair: Some(FigurePair {
        name: "bounces",
        caption: "the bright cloud of `ms_cloud` (albedo 0.9975, g 0.8) with one bounce, single scattering \
                  alone (dark grey), against 64 bounces (white): the light the furnace's flat image shows kept is \
                  the light single scattering loses",
        preset: "ms_cloud",
        sides: AbCompare {
            a_label: "1 bounce",
            a: &["render.max_bounces=1"],
            b_label: "64 bounces",
            b: &["render.max_bounces=64"],
        },
    }),
};

/// The running mean is 1 within 3 standard errors; reports one bounce's loss.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let mean = i.mean?;
    let s = i.scene;
    if s.settings.integrator != IntegratorKind::Volpath {
        return Some(CheckResult::new(false, "the ray marcher scatters once: choose volpath"));
    }
    if !s.background_lights || s.light.irradiance.max_element() > 0.0 {
        return Some(CheckResult::new(false, "a furnace is lit by the sky alone: sky lights the medium, sun off"));
    }
    // A uniform sky of radiance b makes every pixel b (per channel; compared as grey).
    let sky = f64::from(s.background.element_sum()) / 3.0;
    let pixels = volume_pixels(s, mean.width, mean.height);
    let values: Vec<f64> =
        pixels.iter().filter_map(|&k| mean.pixels.get(k)).map(|p| f64::from(p.x + p.y + p.z) / 3.0).collect();
    if values.is_empty() || sky <= 0.0 {
        return Some(CheckResult::new(false, "no pixel sees the cloud, or the sky is black"));
    }
    let (m, se) = mean_and_standard_error(&values);
    let (m, se) = (m / sky.max(f64::MIN_POSITIVE), se / sky.max(f64::MIN_POSITIVE));
    let one_bounce_pixels = volume_pixels(s, 24, 24);
    let single = mean_over(&render_with(s, 24, 4, |r| r.max_bounces = 1), &one_bounce_pixels) / sky;
    Some(CheckResult::new(
        (m - 1.0).abs() <= (3.0 * se).max(FLOAT_TOLERANCE),
        format!(
            "{} frames: mean over the cloud's {} pixels over the sky's radiance {m:.5}, 1 {:+.1e}, standard error \
             {se:.1e} (passes within 3 standard errors or {FLOAT_TOLERANCE:.0e}, for float sums); with one bounce \
             it is {single:.3}",
            i.frames,
            values.len(),
            m - 1.0
        ),
    ))
}
