//! Lesson 1, light through a medium: Beer-Lambert absorption. The scene is the
//! homogeneous sphere with no scattering in front of a white background, so a
//! pixel is the background times the transmittance of its ray; the check divides
//! the probed pixel by the background and compares it with e^(−σ_t d) for the
//! chord d = t1 − t0 the probe reports.

use super::{CheckInput, CheckResult, Lesson, no_plots};

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 1,
    title: "Light through a medium",
    text: "A medium that only absorbs takes away a fixed fraction of the light per unit \
           of length: over a short step dt the radiance loses σ_a·dt of itself. Chaining \
           such steps, the fraction that survives a path of length d through a constant \
           medium is an exponential, the transmittance.\n\n\
           Here the sphere absorbs (σ_a = 0.8) and scatters nothing (σ_s = 0), so σ_t = σ_a and \
           the white background seen through it is simply dimmed by T. The probe is pinned \
           at the centre, where the chord is the diameter: d = 2, T = e^(−1.6) ≈ 0.20.",
    formula: "T(d) = e^(−σ_t d),   σ_t = (σ_a + σ_s)·ρ,   L = T(d)·L_background",
    what_to_try: &[
        "Double sigma_a: the transmittance is squared, not halved.",
        "Click the probe near the rim: the chord is shorter and more light gets through.",
        "Raise sigma_s: scattered sunlight is added, the pixel is no longer T times the background and the check fails.",
    ],
    preset: "homogeneous_sphere",
    overrides: &["medium.sigma_a=0.8", "medium.sigma_s=0.0", "background=[1.0, 1.0, 1.0]"],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &["medium.sigma_a", "medium.sigma_s"],
    compare: None,
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// The probed pixel over the background against e^(−σ_t d); passes within 1 %.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let p = i.probe?;
    let Some(mid) = p.curve.get(p.curve.len() / 2) else {
        return Some(CheckResult::new(false, "the probe has no density curve"));
    };
    let background = i.scene.background.y;
    if background <= 0.0 {
        return Some(CheckResult::new(false, "needs a lit background to measure T against"));
    }
    let d = f64::from(p.t1 - p.t0);
    let sigma_t = f64::from(i.scene.medium.sigma_t.y * mid.density);
    let expected = (-sigma_t * d).exp();
    let measured = f64::from(p.radiance.y) / f64::from(background);
    // Below f32's smallest normal the renderer's transmittance is 0 or
    // denormal: nothing to compare but that both are that dark.
    let tiny = f64::from(f32::MIN_POSITIVE);
    if expected < tiny {
        return Some(CheckResult::new(
            measured < tiny,
            format!(
                "e^(−σ_t d) = e^(−{:.1}) is below f32's smallest normal: the pixel over the background is \
                 {measured:.1e} (passes when it is that dark too)",
                sigma_t * d
            ),
        ));
    }
    let rel = (measured - expected).abs() / expected;
    Some(CheckResult::new(
        rel <= 0.01,
        format!(
            "pixel / background = {measured:.4}, e^(−σ_t d) = e^(−{sigma_t:.3} × {d:.3}) = {expected:.4}: \
             relative difference {:.3} % (passes within 1 %)",
            rel * 100.0
        ),
    ))
}
