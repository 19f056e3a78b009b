//! Lesson 10, speed against accuracy. Every setting buys accuracy with time;
//! the study (`volscope study`) measures the trade over hundreds of
//! configurations, and the viewer's convergence plot shows it live for the
//! settings on screen.
//!
//! The check renders the running scene at 32x32, one frame without jitter, at
//! [`STEP_LADDER`] steps and at [`REFERENCE_STEPS`], times each, and reports
//! each rung's relative RMS error and milliseconds: the front the study plots.
//! It passes when the error falls as the steps grow (the marcher converges).

use super::{CheckInput, CheckResult, Lesson, no_plots, relative_rmse, render_with, volume_pixels};
use std::time::Instant;

/// The steps the check tries.
pub const STEP_LADDER: [u32; 4] = [8, 16, 32, 64];

/// The reference's steps.
const REFERENCE_STEPS: u32 = 1024;

/// The size of the check's renders.
const SIZE: u32 = 32;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 10,
    title: "Speed against accuracy",
    text: "What a user waits for is not a frame but the time until the image is right: until its \
           error, against what infinitely many steps and frames would give, is below what the eye \
           or the slide can tell. Steps cost time per frame and lower the bias; frames cost time \
           and lower the noise; jitter and the sampler decide how fast noise falls; baking trades \
           memory and a start-up cost for cheaper steps.\n\n\
           The Convergence section plots the running image's change per frame. The check walks \
           the steps up a ladder and prints the error and time of each rung: the best settings \
           lie on the front where no other setting is both faster and more accurate. \
           `volscope study` measures the whole front and `volscope bench --time-to-error` the \
           time to 1 %.",
    formula: "error(N) ≈ C·N^(−p)   (p = 1 Riemann, p = 2 energy-conserving)\ntime ≈ N·(cost per step)\ntime to 1 % = min over settings of time(frames, N) with error < 1 %",
    what_to_try: &[
        "Open the Convergence section and let the frames accumulate; then double the steps and compare.",
        "Turn jitter on at 16 steps: banding becomes noise, and the error falls with frames instead of steps.",
        "Run `volscope study` and open its error_vs_time.png for the whole front.",
    ],
    preset: "scratchapixel_noise",
    overrides: &[],
    probe_at: None,
    check,
    reads_accumulation: false,
    controls: &["render.steps", "render.jitter", "render.sampler", "convergence"],
    compare: None,
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// Error and time per rung; passes when the error falls rung by rung.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let render = |steps: u32| {
        let start = Instant::now();
        let image = render_with(i.scene, SIZE, 1, |s| {
            s.steps = steps;
            s.step_length = None;
            s.jitter = false;
            s.pixel_jitter = false;
        });
        (image, start.elapsed().as_secs_f64() * 1e3)
    };
    let (reference, _) = render(REFERENCE_STEPS);
    let pixels = volume_pixels(i.scene, SIZE, SIZE);
    let mut rungs = Vec::new();
    for steps in STEP_LADDER {
        let (image, ms) = render(steps);
        let Some(err) = relative_rmse(&image, &reference, &pixels) else {
            return Some(CheckResult::new(false, "the volume is black"));
        };
        rungs.push((steps, err, ms));
    }
    let falls = rungs.windows(2).all(|w| w[1].1 < w[0].1);
    let table: Vec<String> =
        rungs.iter().map(|(n, e, ms)| format!("{n} steps {:.2} % in {ms:.1} ms", e * 100.0)).collect();
    Some(CheckResult::new(
        falls,
        format!(
            "{SIZE}x{SIZE}, one frame, relative RMS error against {REFERENCE_STEPS} steps: {} (passes when the \
             error falls as the steps grow)",
            table.join(", ")
        ),
    ))
}
