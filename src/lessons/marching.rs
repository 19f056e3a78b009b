//! Lesson 4, forward and backward marching: the same sum in two orders. The
//! check renders the running scene twice at 32x32 for one frame on the CPU, once
//! marched from the eye and once from the far end, and reports the largest
//! relative difference of their pixels.

use super::{AbCompare, CheckInput, CheckResult, Lesson, max_relative_difference, no_plots, render_variant};

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 4,
    title: "Forward and backward marching",
    text: "The marcher splits the ray into steps. Each step k has an attenuation a_k = e^(−σ_t Δt) \
           and adds its in-scattered light S_k. Forward marching starts at the eye: it keeps the \
           transmittance T from the eye and adds T·S_k, then multiplies T by a_k. Backward marching \
           starts at the far end: it keeps the radiance L arriving from behind and replaces it \
           by a_k·L + S_k, step by step toward the eye.\n\n\
           Both compute the same sum, only the order of the products differs, so the images agree \
           to rounding. Only forward marching can stop early: it knows at every step how little \
           of what lies further can still reach the eye (T), so once T is tiny the rest can be \
           dropped (cutoff) or gambled on (roulette). Backward marching does not know the \
           transmittance to the eye until it arrives there, so every step may still matter.",
    formula: "L = Σ_k T_k S_k + T_N L_bg,   T_k = Π_(j<k) a_j   (forward)\nL ← a_k L + S_k, from k = N−1 down to 0   (backward)",
    what_to_try: &[
        "Switch march between forward and backward: the image does not change.",
        "Set termination to cutoff with a large threshold: the forward image darkens, and the check (which also renders backward) fails.",
        "Set termination to roulette: forward stays unbiased but noisy; backward has nothing to terminate.",
    ],
    preset: "homogeneous_sphere",
    overrides: &["render.jitter=false", "render.march=forward"],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &["render.march", "render.termination"],
    compare: Some(AbCompare {
        a_label: "forward",
        a: &["render.march=forward"],
        b_label: "backward",
        b: &["render.march=backward"],
    }),
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// The largest relative difference of a forward and a backward render; passes at <= 1e-5.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let render =
        |march: &str| render_variant(i.scene, &[&format!("render.march={march}"), "render.jitter=false"], 32, 1);
    let (forward, backward) = match (render("forward"), render("backward")) {
        (Ok(f), Ok(b)) => (f, b),
        (Err(e), _) | (_, Err(e)) => return Some(CheckResult::new(false, format!("could not render: {e}"))),
    };
    let worst = max_relative_difference(&forward, &backward, 1e-6)?;
    Some(CheckResult::new(
        worst <= 1e-5,
        format!(
            "32x32, 1 frame: the largest relative difference of forward and backward is {worst:.2e} (passes at <= 1e-5)"
        ),
    ))
}
