//! Lesson 7, stopping early: once the transmittance from the eye is small, what
//! lies further along the ray can add little. Cut-off stops there and loses
//! that little (biased dark); Russian roulette stops with probability 1 − 1/d
//! and multiplies the survivors by d, which keeps the expected value (unbiased,
//! noisier).
//!
//! The check renders the running scene [`SEEDS`] times at 32x32 for one frame,
//! jittered, each seed with termination off, cut-off and roulette. Per seed it
//! takes each image's mean over the sphere's pixels and the differences from
//! the seed's unterminated mean (paired: the jitter is the same, only the
//! termination differs), and reports their means and standard errors. The
//! lesson's point holds when cut-off's bias is negative and beyond 3 standard
//! errors while roulette's is within 3.

use super::{
    AbCompare, CheckInput, CheckResult, Lesson, mean_and_standard_error, mean_over, no_plots, render_with,
    volume_pixels,
};
use crate::scene::{March, Termination};

/// Independent renders (seeds) per termination.
const SEEDS: u32 = 24;

/// The size of the check's renders.
const SIZE: u32 = 32;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 7,
    title: "Stopping early",
    text: "Marching forward, the marcher knows the transmittance T from the eye at every step. \
           Once T is below a threshold, whatever lies further is seen through less than that \
           fraction, and stopping saves the rest of the steps. Cut-off simply stops: the light \
           beyond is lost, so the image is darker than it should be, always. That is a bias, and \
           no number of frames removes it.\n\n\
           Russian roulette plays a game instead: below the threshold, the ray survives with \
           probability 1/d and its T is multiplied by d. The expected value is unchanged (d × 1/d), \
           so the image converges to the right answer, at the price of noise where rays are \
           gambled. The sphere here is dense (σ_t = 6 per unit) so most rays fall below the \
           threshold of 0.1 halfway through it.",
    formula: "below T < ε:   cut-off: stop  (E[L] < L)\nroulette: continue with probability 1/d, T ← d·T; else stop   (E[L] = L)",
    what_to_try: &[
        "Switch between cut-off and roulette, and raise the threshold: cut-off darkens the sphere's core.",
        "With roulette, raise d: each frame is faster and noisier, and the mean stays the same.",
        "Lower the threshold to 0.001: cut-off's bias all but vanishes, and so does the time it saves.",
    ],
    preset: "homogeneous_sphere",
    overrides: &[
        "medium.sigma_a=1.0",
        "medium.sigma_s=5.0",
        "light.irradiance=12.0",
        "render.termination=roulette",
        "render.roulette_threshold=0.1",
        "render.roulette_d=4.0",
        "render.jitter=true",
    ],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &["render.termination", "render.roulette_threshold", "render.roulette_d"],
    compare: Some(AbCompare {
        a_label: "cut-off",
        a: &["render.termination=cutoff"],
        b_label: "Russian roulette",
        b: &["render.termination=roulette"],
    }),
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// Cut-off's and roulette's paired biases against no termination.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    if i.scene.settings.march == March::Backward {
        return Some(CheckResult::new(false, "backward marching cannot terminate: march forward"));
    }
    let pixels = volume_pixels(i.scene, SIZE, SIZE);
    let mean_of = |termination: Termination, seed: u32| {
        let image = render_with(i.scene, SIZE, 1, |s| {
            s.termination = termination;
            s.jitter = true;
            s.seed = seed;
        });
        mean_over(&image, &pixels)
    };
    let (mut cut, mut roulette, mut reference) = (Vec::new(), Vec::new(), 0.0);
    for seed in 0..SEEDS {
        let none = mean_of(Termination::None, seed);
        reference += none / f64::from(SEEDS);
        cut.push(mean_of(Termination::Cutoff, seed) - none);
        roulette.push(mean_of(Termination::Roulette, seed) - none);
    }
    let (cut_bias, cut_se) = mean_and_standard_error(&cut);
    let (rr_bias, rr_se) = mean_and_standard_error(&roulette);
    let threshold = i.scene.settings.roulette_threshold;
    // A zero standard error (nothing below the threshold) counts as "within".
    let sigmas = |bias: f64, se: f64| {
        if se > 0.0 {
            bias / se
        } else if bias == 0.0 {
            0.0
        } else {
            f64::INFINITY * bias.signum()
        }
    };
    let (cut_z, rr_z) = (sigmas(cut_bias, cut_se), sigmas(rr_bias, rr_se));
    Some(CheckResult::new(
        cut_z < -3.0 && rr_z.abs() <= 3.0,
        format!(
            "threshold {threshold}, {SEEDS} seeds, mean {reference:.4} without termination: cut-off bias \
             {cut_bias:+.2e} ({cut_z:+.1} standard errors), roulette {rr_bias:+.2e} ({rr_z:+.1}) \
             (passes when cut-off is below −3 and roulette within ±3)"
        ),
    ))
}
