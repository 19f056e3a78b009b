//! Lesson 3, in-scattering and the light ray. A point of the medium receives the
//! sun's irradiance E dimmed by the medium between it and the sun, and scatters
//! σ_s times the phase function of it toward the eye. In a homogeneous sphere
//! the light's path length to the boundary has a closed form (the ray-sphere
//! exit distance), so its transmittance needs no marching.
//!
//! The check evaluates the single-scattering integral along the pinned ray
//! independently of the marcher: [`QUADRATURE_POINTS`] midpoints in f64, the
//! eye's transmittance e^(−σ_t (t − t0)), the light's e^(−σ_t ℓ(x)) with ℓ the
//! exit distance toward the light, and compares it with the probed pixel.

use super::{CheckInput, CheckResult, Lesson, no_plots};
use crate::camera::Ray;

/// Midpoints of the check's integral: its own error is far below 0.1 %.
const QUADRATURE_POINTS: usize = 4096;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 3,
    title: "In-scattering and the light ray",
    text: "A medium that scatters (σ_s > 0) also sends light toward the eye. Each point x of the \
           ray receives the sun's irradiance E, dimmed on its way in from the boundary, and scatters \
           the fraction σ_s·p(θ) of it per unit length and steradian toward the eye, where p is the \
           phase function (1/4π when isotropic) and θ the angle between the ray and the light.\n\n\
           So every sample needs a second transmittance: along the light ray from x to the \
           boundary. For a homogeneous sphere its length ℓ(x) is where that ray leaves the sphere, \
           a quadratic's root, and T_light = e^(−σ_t ℓ) in closed form: no light steps, no lookups. \
           The check integrates the sum below along the pinned ray by itself and compares it with \
           the marched pixel.",
    formula: "L = ∫_t0^t1 T(t) σ_s p(θ) E e^(−σ_t ℓ(x(t))) dt + T(t1) L_bg\nT(t) = e^(−σ_t (t − t0)),   p = 1/(4π)",
    what_to_try: &[
        "Move the light round to the camera's side: the sphere's near face lights up.",
        "Raise sigma_s with sigma_a fixed: brighter, then darker inside as the light cannot get in.",
        "Raise the irradiance: the pixel scales with E exactly, and the check still passes.",
    ],
    preset: "homogeneous_sphere",
    // The probe shows frame 0: without jitter its samples sit at the midpoints.
    overrides: &["render.jitter=false", "render.pixel_jitter=false"],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &["medium.sigma_s", "light.dir_to_light", "light.irradiance"],
    compare: None,
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// The probed pixel against the independent integral; passes within 1 %.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let p = i.probe?;
    let s = i.scene;
    if !matches!(s.scene.medium.density, crate::scene::DensityDesc::Constant(_)) || s.background_lights {
        return Some(CheckResult::new(false, "the closed form needs a homogeneous medium lit by the sun alone"));
    }
    let density = f64::from(p.curve.first()?.density);
    let sigma_t = f64::from(s.medium.sigma_t.y) * density;
    let sigma_s = f64::from(s.medium.sigma_s.y) * density;
    let phase = f64::from(s.medium.phase.eval(p.cos_theta));
    let irradiance = f64::from(s.light.irradiance.y);
    let (w, h) = i.image_size;
    let ray = s.camera.ray(p.pixel.0 as f32 + 0.5, p.pixel.1 as f32 + 0.5, w, h);
    let (t0, t1) = (f64::from(p.t0), f64::from(p.t1));
    let dt = (t1 - t0) / QUADRATURE_POINTS as f64;
    let mut sum = 0.0;
    for k in 0..QUADRATURE_POINTS {
        let t = t0 + (k as f64 + 0.5) * dt;
        let x = ray.origin + ray.dir * t as f32;
        let to_light = Ray { origin: x, dir: s.light.dir_to_light };
        let exit = s.shape.intersect(&to_light).map_or(0.0, |(_, t_exit)| f64::from(t_exit).max(0.0));
        sum += (-sigma_t * (t - t0)).exp() * sigma_s * phase * irradiance * (-sigma_t * exit).exp() * dt;
    }
    let expected = sum + (-sigma_t * (t1 - t0)).exp() * f64::from(s.background.y);
    let measured = f64::from(p.radiance.y);
    if expected <= 0.0 {
        return Some(CheckResult::new(false, "no light reaches the pinned ray"));
    }
    let rel = (measured - expected).abs() / expected;
    Some(CheckResult::new(
        rel <= 0.01,
        format!(
            "probed pixel {measured:.5}, the integral with closed-form light transmittance {expected:.5}: \
             relative difference {:.3} % (passes within 1 %)",
            rel * 100.0
        ),
    ))
}
