//! Lesson 8, heterogeneous media: the density varies from point to point, here
//! an fBm of Perlin noise, so every sample looks it up and the light's
//! transmittance must be marched too (light steps), or baked.
//!
//! The check renders the running scene at 32x32 for one frame without jitter
//! twice: as it is (with its bakes, when it bakes, reusing them) and with the noise evaluated
//! at every sample and the light marched with at least [`DIRECT_LIGHT_STEPS`]
//! light steps (no bake), and reports the relative RMS
//! difference and the time of each. It passes when the bakes change the image
//! by less than [`BAKE_TOLERANCE`].

use super::{CheckInput, CheckResult, Lesson, no_plots, relative_rmse, render_with, volume_pixels};
use std::time::Instant;

/// The largest relative RMS change the bakes may make: the default 256³
/// density and 128³ light grids stay near 1 % on this cloud.
const BAKE_TOLERANCE: f64 = 0.05;

/// Light steps of the direct render, at the least.
const DIRECT_LIGHT_STEPS: u32 = 64;

/// The size of the check's renders.
const SIZE: u32 = 32;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 8,
    title: "Heterogeneous media",
    text: "Real media are not uniform: a cloud's density changes from point to point. Here it is \
           fractal Brownian motion (fBm): octaves of Perlin noise, each at twice the frequency and \
           a fraction (the gain) of the amplitude of the last, faded to 0 toward the sphere's \
           boundary. σ_a and σ_s are now σ·ρ(x), and the transmittance is the exponential of the \
           integral of the density, which the marcher sums step by step.\n\n\
           Each sample also needs the transmittance toward the light, which now has no closed \
           form: it is marched with light steps, one more loop per sample. Both costs can be \
           paid once: baking evaluates the noise into a voxel grid, and the light's optical depth \
           into another, and the marcher then reads the grids. The check measures what the bakes \
           change and what they save.",
    formula: "T(t) = exp(−σ_t ∫_t0^t ρ(x(s)) ds) ≈ Π_k e^(−σ_t ρ_k Δt)\nρ(x) = scale · max(0, Σ_o gain^o · noise(2^o·f·x) + offset) · falloff(|x|)",
    what_to_try: &[
        "Raise the octaves one by one: each adds finer detail, until it is finer than a step.",
        "Turn bake density off and watch the frame time; then the light bake, and lower the light steps.",
        "Change the frequency: fewer, larger puffs or many small ones.",
    ],
    preset: "scratchapixel_noise",
    overrides: &[],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &[
        "medium.density.frequency",
        "medium.density.octaves",
        "medium.density.scale",
        "render.light_steps",
        "render.bake_density",
        "render.bake_light",
    ],
    compare: None,
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// The scene as it is against no bakes; passes within [`BAKE_TOLERANCE`].
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let r = &i.scene.scene.render;
    if r.bake_density == 0 && r.bake_light == 0 {
        return Some(CheckResult::new(
            false,
            "nothing is baked: every sample evaluates the noise and marches the light (turn a bake on to compare)",
        ));
    }
    // The running scene's bakes are reused: the baked image costs only its render.
    let start = Instant::now();
    let flat = |s: &mut crate::render_scene::IntegratorSettings| {
        s.jitter = false;
        s.pixel_jitter = false;
    };
    let baked = (render_with(i.scene, SIZE, 1, flat), start.elapsed().as_secs_f64() * 1e3);
    // The direct render marches the light with enough steps that its own error
    // is not blamed on the bakes.
    let light_steps = format!("render.light_steps={}", r.light_steps.max(DIRECT_LIGHT_STEPS));
    let unbaked = [
        "render.jitter=false",
        "render.pixel_jitter=false",
        "render.bake_density=0",
        "render.bake_light=0",
        &light_steps,
    ];
    let changed = match crate::scene::load::apply_overrides(&i.scene.scene, &unbaked.map(String::from)) {
        Ok(s) => s,
        Err(e) => return Some(CheckResult::new(false, format!("could not change the scene: {e}"))),
    };
    let built = match crate::render_scene::RenderScene::build(&changed, &crate::AssetSource::Embedded) {
        Ok(b) => b,
        Err(e) => return Some(CheckResult::new(false, format!("could not build the direct scene: {e}"))),
    };
    let start = Instant::now();
    let direct = (
        crate::backend::cpu::render_image(std::sync::Arc::new(built), SIZE, SIZE, 1),
        start.elapsed().as_secs_f64() * 1e3,
    );
    let pixels = volume_pixels(i.scene, SIZE, SIZE);
    let Some(rel) = relative_rmse(&baked.0, &direct.0, &pixels) else {
        return Some(CheckResult::new(false, "the cloud is black"));
    };
    Some(CheckResult::new(
        rel <= BAKE_TOLERANCE,
        format!(
            "baked (density {}³, light {}³) against direct noise and marched light: relative RMS difference \
             {:.2} % (passes within {:.0} %); {SIZE}x{SIZE}, one frame: {:.0} ms baked (the bakes are made once, \
             when the scene is built) and {:.0} ms direct (renders only)",
            r.bake_density,
            r.bake_light,
            rel * 100.0,
            BAKE_TOLERANCE * 100.0,
            baked.1,
            direct.1
        ),
    ))
}
