//! Lesson 6, banding and jitter. With a fixed step length the number of steps
//! along a ray jumps by one where the chord crosses a multiple of it, and so does
//! the marcher's error: rings. Jittering each sample inside its step turns that
//! structured error into noise that averages away over frames.
//!
//! The check renders the running scene at 64x64 on the CPU with pixel jitter off,
//! once with jitter off (1 frame: it is deterministic) and once with jitter on
//! for [`JITTER_FRAMES`] frames, and compares a banding measure of the centre row:
//! the mean absolute second difference of the pixels whose rays hit the volume
//! ([`banding`]). A smooth row scores near 0, a jump scores its height twice.

use super::{AbCompare, CheckInput, CheckResult, Lesson, no_plots, render_variant};
use crate::output::RgbImage;
use crate::render_scene::RenderScene;

/// Frames accumulated for the jittered render of the check.
pub const JITTER_FRAMES: u32 = 64;

/// The reference's step as a fraction of the scene's: its bands are 8 times
/// finer and far fainter, at any step length the panel offers.
const REFERENCE_STEP_FRACTION: f64 = 1.0 / 8.0;

/// The reference's step when the scene sets none (it marches a step count).
const REFERENCE_STEP_DEFAULT: f64 = 0.01;

/// The size of the check's renders.
const SIZE: u32 = 64;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 6,
    title: "Banding and jitter",
    text: "Here each step is at most half a unit long, so a ray through the unit sphere takes \
           N = ceil(d / Δs) steps: 4 through the middle, fewer toward the rim. Where the chord d \
           crosses a multiple of Δs, N jumps by one and the marcher's error jumps with it: \
           concentric bands. Every frame puts its samples at the same points, so accumulating \
           frames never removes them.\n\n\
           Jitter puts each sample at a random point of its step instead of its middle. One \
           frame is then noisy, but the expected value of each step's estimate is the integral \
           over the step, so the bands dissolve into noise that falls as frames accumulate.",
    formula: "N = ⌈d / Δs⌉,   t_k = t_0 + (k + ξ_k)·Δt,   ξ_k ~ U[0, 1)   (ξ_k = ½ without jitter)",
    what_to_try: &[
        "Look at the rings with jitter off, then turn jitter on and let the frames accumulate.",
        "Shorten the step length: the bands get finer and fainter, at a cost per frame.",
        "Pin the probe on a band edge and toggle jitter: the sample markers start to move.",
    ],
    preset: "scratchapixel_homogeneous",
    overrides: &["render.step_length=0.5", "render.jitter=false", "render.pixel_jitter=false"],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &["render.step_length", "render.jitter"],
    compare: Some(AbCompare {
        a_label: "jitter off",
        a: &["render.jitter=false"],
        b_label: "jitter on",
        b: &["render.jitter=true"],
    }),
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// The mean absolute second difference of the centre row of `image` minus
/// `reference` (both rendered of `scene` at one size: the reference's smooth
/// curvature cancels, the bands stay), over the pixels whose rays hit the
/// volume; `None` when the sizes differ or fewer than three in a row hit.
pub fn banding(scene: &RenderScene, image: &RgbImage, reference: &RgbImage) -> Option<f32> {
    let (w, h) = (image.width, image.height);
    if (reference.width, reference.height) != (w, h) {
        return None;
    }
    let y = h / 2;
    let hits = |x: u32| scene.shape.intersect(&scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h)).is_some();
    let value = |x: u32| {
        let i = (y * w + x) as usize;
        let p = image.pixels[i] - reference.pixels[i];
        (p.x + p.y + p.z) / 3.0
    };
    let terms: Vec<f32> = (1..w.saturating_sub(1))
        .filter(|&x| hits(x - 1) && hits(x) && hits(x + 1))
        .map(|x| (value(x - 1) - 2.0 * value(x) + value(x + 1)).abs())
        .collect();
    (!terms.is_empty()).then(|| terms.iter().sum::<f32>() / terms.len() as f32)
}

/// Banding with jitter off against on after [`JITTER_FRAMES`] frames; passes when jitter lowers it.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let render = |jitter: bool, frames: u32| {
        render_variant(i.scene, &[&format!("render.jitter={jitter}"), "render.pixel_jitter=false"], SIZE, frames)
    };
    let step = i.scene.scene.render.step_length.map_or(REFERENCE_STEP_DEFAULT, |s| s * REFERENCE_STEP_FRACTION);
    let reference_step = format!("render.step_length={step}");
    let fine = render_variant(i.scene, &[&reference_step, "render.jitter=false", "render.pixel_jitter=false"], SIZE, 1);
    let (off, on, fine) = match (render(false, 1), render(true, JITTER_FRAMES), fine) {
        (Ok(a), Ok(b), Ok(c)) => (a, b, c),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
            return Some(CheckResult::new(false, format!("could not render: {e}")));
        }
    };
    let (Some(b_off), Some(b_on)) = (banding(i.scene, &off, &fine), banding(i.scene, &on, &fine)) else {
        return Some(CheckResult::new(false, "the centre row misses the volume"));
    };
    Some(CheckResult::new(
        b_on < b_off,
        format!(
            "banding (mean |second difference| of the centre row minus a reference at an eighth of the step): jitter off {b_off:.2e}, \
             on after {JITTER_FRAMES} frames {b_on:.2e} (passes when jitter lowers it)"
        ),
    ))
}
