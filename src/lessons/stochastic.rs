//! Lesson 11, stochastic methods: instead of marching fixed steps, volpath
//! samples where light interacts. Delta tracking draws free flights against a
//! majorant σ_maj ≥ σ_t and accepts a collision with probability σ_t/σ_maj; the
//! shadow ray's transmittance is estimated by delta tracking (1 or 0) or ratio
//! tracking (the product of 1 − σ_t/σ_maj over the tentative collisions). Both are
//! unbiased: no step count, only noise.
//!
//! The check takes [`RAYS`] shadow rays of the running scene: from the middle
//! of the chord of every few pixels of the centre row toward the light. For
//! each it computes the exact transmittance (a [`EXACT_STEPS`]-step midpoint
//! sum of the density), the marcher's estimate with [`MARCH_LIGHT_STEPS`]
//! light steps, and [`REPEATS`] ratio- and delta-tracking estimates with the
//! renderer's own trackers and majorant. Averaged over the rays, it passes when
//! both trackers' bias is within 3 standard errors and ratio tracking's
//! variance is the smaller; the marcher's bias is reported beside them.

use super::{CheckInput, CheckResult, Lesson, no_plots};
use crate::camera::Ray;
use crate::density::optical_depth;
use crate::integrator::tracking::{RayRole, ShadowRay, transmittance};
use crate::medium::Majorant;
use crate::medium::majorant::MajorantSource;
use crate::render_scene::RenderScene;
use crate::rng::{Cursor, PixelSampler};
use crate::scene::TransmittanceEstimator;

/// Shadow rays the check estimates.
const RAYS: usize = 32;
/// Estimates per ray and tracker.
const REPEATS: u32 = 256;
/// Steps of the "exact" transmittance: the midpoint sum's error is far below
/// the trackers' standard error.
const EXACT_STEPS: u32 = 4096;
/// Light steps of the marcher's estimate shown beside them.
const MARCH_LIGHT_STEPS: u32 = 4;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 11,
    title: "Stochastic methods: delta and ratio tracking",
    text: "A marcher with N steps is biased: its answer depends on N. Monte Carlo estimators sample \
           the ray instead, so their expected value is the exact integral. Delta tracking pads the \
           medium with fictitious 'null' particles up to a majorant σ_maj that bounds σ_t everywhere, \
           so that free flights in the padded medium are simply exponential. At each tentative \
           collision a real one happens with probability σ_t(x)/σ_maj, else the flight goes on.\n\n\
           Toward the light only the transmittance is needed. Delta tracking answers 1 or 0 (got \
           through or not). Ratio tracking never stops early and multiplies the null probabilities \
           1 − σ_t/σ_maj instead: the same expected value with less noise. The check runs both on \
           shadow rays of this cloud against the exact transmittance, beside a marcher with 4 light \
           steps, which is not noisy at all and is wrong on average.",
    formula: "free flight: t ← t − ln(1 − ξ)/σ_maj,   real collision if ξ' < σ_t(x)/σ_maj\nratio tracking: T ≈ Π_i (1 − σ_t(x_i)/σ_maj)\ndelta tracking: T ≈ 1 if no real collision before the boundary, else 0",
    what_to_try: &[
        "Switch the transmittance estimator between ratio and delta tracking: same image, different noise.",
        "Raise the majorant scale: more null collisions, the same image, more time per frame.",
        "Switch the integrator to ray march and lower the light steps: its answer drifts, volpath's does not.",
    ],
    preset: "scratchapixel_noise",
    overrides: &["render.integrator=volpath", "render.max_bounces=1", "render.bake_light=0"],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &["render.integrator", "render.transmittance", "render.majorant_scale", "render.max_bounces"],
    compare: None,
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// The shadow rays of the check: from the middle of the chords of pixels spread
/// along the centre row of a 64-pixel image, toward the light, with their spans.
fn shadow_rays(s: &RenderScene) -> Vec<(Ray, (f32, f32))> {
    let size = 64;
    (0..size)
        .filter_map(|x| {
            let ray = s.camera.ray(x as f32 + 0.5, size as f32 / 2.0, size, size);
            let (t0, t1) = s.shape.intersect(&ray)?;
            let origin = ray.at(0.5 * (t0 + t1));
            let shadow = Ray { origin, dir: s.light.dir_to_light };
            let span = s.shape.intersect(&shadow)?;
            Some((shadow, span))
        })
        .step_by(2)
        .take(RAYS)
        .collect()
}

/// Per tracker: the mean over rays of (estimate − exact) and its standard error,
/// and the mean per-ray variance.
#[derive(Default)]
struct Tally {
    bias_sum: f64,
    variance_sum: f64,
}

/// Runs the trackers on the scene's shadow rays: whether the lesson's point
/// holds, and the figures.
fn estimate<M: MajorantSource>(s: &RenderScene, majorant: &M) -> Option<(bool, String)> {
    let sigma_t = s.medium.sigma_t;
    let medium = s.medium.view(&s.medium.density, s.medium.phase, false);
    let rays = shadow_rays(s);
    if rays.is_empty() {
        return None;
    }
    let (mut ratio, mut delta, mut march_bias) = (Tally::default(), Tally::default(), 0.0);
    for (k, (ray, span)) in rays.iter().enumerate() {
        let depth = |steps: u32| f64::from(optical_depth(&s.medium.density, ray, span.0, span.1, steps, None));
        let exact = (-f64::from(sigma_t.y) * depth(EXACT_STEPS)).exp();
        march_bias += (-f64::from(sigma_t.y) * depth(MARCH_LIGHT_STEPS)).exp() - exact;
        for (tally, tracker) in [(&mut ratio, 0u32), (&mut delta, 1)] {
            let mut estimates = crate::stats::RunningStats::default();
            for rep in 0..REPEATS {
                let mut rng = Cursor::new(PixelSampler::new(k as u32, rep, s.settings.seed).stream(tracker));
                let shadow = ShadowRay { ray, span: *span, role: RayRole::Shadow { bounce: 1 } };
                let estimator =
                    if tracker == 0 { TransmittanceEstimator::Ratio } else { TransmittanceEstimator::Delta };
                let t = transmittance(estimator, &medium, majorant, shadow, &mut rng, &mut ());
                estimates.push(f64::from(t.y));
            }
            tally.bias_sum += estimates.mean() - exact;
            tally.variance_sum += estimates.variance();
        }
    }
    let r = rays.len() as f64;
    // The mean of r per-ray means, each with variance var_k / n.
    let stats = |t: &Tally| (t.bias_sum / r, (t.variance_sum / f64::from(REPEATS)).sqrt() / r, t.variance_sum / r);
    let (rb, rse, rvar) = stats(&ratio);
    let (db, dse, dvar) = stats(&delta);
    let within = |b: f64, se: f64| b.abs() <= 3.0 * se;
    let pass = within(rb, rse) && within(db, dse) && rvar < dvar;
    let text = format!(
        "{} shadow rays, {REPEATS} estimates each, mean bias of T against the exact: ratio tracking \
         {rb:+.1e} ± {rse:.1e} (variance {rvar:.2e}), delta tracking {db:+.1e} ± {dse:.1e} (variance {dvar:.2e}); \
         marching {MARCH_LIGHT_STEPS} light steps {:+.1e}, no noise (passes when both trackers are within 3 \
         standard errors and ratio's variance is the smaller)",
        rays.len(),
        march_bias / r
    );
    Some((pass, text))
}

/// Both trackers unbiased on the scene's shadow rays, ratio the less noisy.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let s = i.scene;
    let result = match &s.medium.majorant {
        Majorant::Uniform(m) => estimate(s, m),
        Majorant::Grid(g) => estimate(s, &g.as_ref()),
    };
    let Some((pass, text)) = result else {
        return Some(CheckResult::new(false, "no shadow ray of the centre row crosses the volume"));
    };
    Some(CheckResult::new(pass, text))
}
