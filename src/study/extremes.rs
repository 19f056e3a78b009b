//! Stability at the extremes as a report: a scene rendered at each extreme
//! setting (coefficients 0, 1e-8 and 1e6; g near +-1; 1 and 100000 steps;
//! thresholds 0 and 1; d 1 and 1e6; grazing rays; the camera inside), with per
//! case the count of NaN/Inf pixels, whether the energy stays below what is
//! physically possible, and the deviation from the analytic answer where one
//! exists. `volscope study --extremes` prints it; `tests/render/extremes.rs` asserts it.
//!
//! How it works: rays go through pixel centres without jitter, so each pixel is
//! one deterministic ray whose bound is known: a non-emissive medium under a light
//! of irradiance E in front of a background B returns at most
//! `B + phase(cos theta) * E` (single scattering adds at most albedo * p * E * (1 - T),
//! the background at most B * T). Roulette may exceed it on one sample (it
//! reweights), so it is exempt. Pure absorption in a homogeneous medium has the
//! closed form `B exp(-sigma_a d chord)`; an optically thin medium (sigma 1e-8)
//! returns B to 1e-6 (sigma_t <= 1e-7).
//!
//! A volpath scene (`render.integrator = "volpath"`) is reported with its own
//! integrator; one frame of it is one sample of a random walk. The bound holds
//! for each sample at `max_bounces <= 1` in a grey medium (every tracking weight
//! is then exactly 1, and no path roulette acts before bounce 3); more bounces add
//! light the single-scattering bound leaves out, and chromatic weights may exceed
//! it on one sample, so there it is not checked. Pure absorption is a binary
//! estimate of the closed form, so that check is the marcher's; NaN/Inf,
//! negative pixels and the optically thin limit (no collision happens) apply to
//! both.

use crate::assets::AssetSource;
use crate::backend::cpu::render_image;
use crate::error::SceneError;
use crate::render_scene::{BakeCache, RenderScene};
use crate::scene::{DensityDesc, IntegratorKind, Scene, Termination};
use glam::Vec3;

/// One extreme setting: a label and the `--set` overrides that make it.
#[derive(Clone, Debug)]
pub struct ExtremeCase {
    /// What the case is.
    pub label: String,
    /// Overrides applied to the scene.
    pub overrides: Vec<String>,
}

fn case(label: impl Into<String>, o: &[&str]) -> ExtremeCase {
    ExtremeCase { label: label.into(), overrides: o.iter().map(|s| s.to_string()).collect() }
}

/// Every extreme case of the core issue.
pub fn cases() -> Vec<ExtremeCase> {
    let mut v = Vec::new();
    for a in ["0", "1e-8", "1e6"] {
        for s in ["0", "1e-8", "1e6"] {
            v.push(case(
                format!("sigma_a {a}, sigma_s {s}"),
                &[&format!("medium.sigma_a={a}"), &format!("medium.sigma_s={s}")],
            ));
        }
    }
    for g in ["-0.9999", "0.9999"] {
        v.push(case(format!("g {g}"), &[&format!("medium.g={g}")]));
        v.push(case(
            format!("g {g}, light behind the volume"),
            &[&format!("medium.g={g}"), "light.dir_to_light=[0.05, 0.05, -1.0]"],
        ));
    }
    for steps in ["1", "100000"] {
        for q in ["riemann", "energy_conserving"] {
            v.push(case(
                format!("{steps} steps, {q}"),
                &[&format!("render.steps={steps}"), &format!("render.quadrature={q}")],
            ));
        }
    }
    for t in ["cutoff", "roulette"] {
        for thr in ["0", "1"] {
            for d in ["1", "1e6"] {
                if t == "cutoff" && d == "1e6" {
                    continue;
                }
                let label = if t == "cutoff" {
                    format!("{t}, threshold {thr}")
                } else {
                    format!("{t}, threshold {thr}, d {d}")
                };
                v.push(case(
                    label,
                    &[
                        &format!("render.termination={t}"),
                        &format!("render.roulette_threshold={thr}"),
                        &format!("render.roulette_d={d}"),
                    ],
                ));
            }
        }
    }
    v.push(case(
        "grazing rays",
        &["camera.eye=[0.0, 1.0, 4.0]", "camera.target=[0.0, 1.0, 0.0]", "camera.fov_y_deg=2"],
    ));
    v.push(case("camera inside the volume", &["camera.eye=[0.05, 0.1, 0.3]", "camera.fov_y_deg=100"]));
    v
}

/// What one case gave.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtremeReport {
    /// The case.
    pub label: String,
    /// Pixels with a NaN or infinite channel.
    pub non_finite: usize,
    /// Pixels with a negative channel.
    pub negative: usize,
    /// Pixels above the physical bound (`None` where no bound applies).
    pub above_bound: Option<usize>,
    /// Largest relative deviation from the analytic answer, where one exists.
    pub analytic_deviation: Option<f64>,
    /// Largest channel value in the image.
    pub max_value: f32,
}

impl ExtremeReport {
    /// True when the case shows no instability.
    pub fn passes(&self) -> bool {
        self.non_finite == 0
            && self.negative == 0
            && self.above_bound.unwrap_or(0) == 0
            && self.analytic_deviation.is_none_or(|d| d < 1e-4)
    }
}

/// One case to run: the scene, where its assets are, the case and the image size.
#[derive(Clone, Copy, Debug)]
pub struct CaseInputs<'a> {
    /// The scene the case's overrides apply to.
    pub scene: &'a Scene,
    /// Where its grid paths resolve.
    pub assets: &'a AssetSource,
    /// The extreme setting.
    pub case: &'a ExtremeCase,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

/// Renders the scene with the case applied (pixel centres, no jitter) on the CPU
/// and reports. `cache` keeps bakes across cases.
pub fn run_case(inputs: &CaseInputs, cache: &mut BakeCache) -> Result<ExtremeReport, SceneError> {
    let (w, h) = (inputs.width, inputs.height);
    run_case_with(inputs, cache, &mut |built| Ok(render_image(std::sync::Arc::new(built.clone()), w, h, 1)))
}

/// [`run_case`] with the image (one frame, pixel centres, no jitter) made by
/// `render`: the GPU backend's tests report through this.
pub fn run_case_with(
    inputs: &CaseInputs,
    cache: &mut BakeCache,
    render: &mut dyn FnMut(&RenderScene) -> Result<crate::output::RgbImage, String>,
) -> Result<ExtremeReport, SceneError> {
    let CaseInputs { scene, assets, case, width, height } = *inputs;
    let mut o = case.overrides.clone();
    o.extend(["render.jitter=false".into(), "render.pixel_jitter=false".into()]);
    let s = crate::scene::load::apply_overrides(scene, &o)?;
    let built = RenderScene::build_cached(&s, assets, cache)?;
    let image = render(&built).map_err(|e| SceneError::invalid("render", case.label.clone(), e))?;
    let m = &built.medium;
    let marcher = built.settings.integrator == IntegratorKind::RayMarch;
    let grey = |v: Vec3| v.x == v.y && v.y == v.z;
    let bounded = m.emission.is_none()
        && if marcher {
            built.settings.termination != Termination::Roulette
        } else {
            built.settings.max_bounces <= 1 && grey(m.sigma_s) && grey(m.sigma_t)
        };
    let homogeneous = matches!(s.medium.density, DensityDesc::Constant(_));
    let absorbing_only = m.sigma_s == Vec3::ZERO && m.emission.is_none();
    let thin = m.sigma_t.max_element() <= 1e-7 && m.emission.is_none();
    let (mut non_finite, mut negative, mut above, mut dev, mut max_value) = (0, 0, 0, None::<f64>, 0.0f32);
    for y in 0..height {
        for x in 0..width {
            let v = image.pixels[(y * width + x) as usize];
            if !v.is_finite() {
                non_finite += 1;
                continue;
            }
            negative += (v.min_element() < 0.0) as usize;
            max_value = max_value.max(v.max_element());
            let ray = built.camera.ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
            if bounded {
                let bound =
                    built.background + m.phase.eval(ray.dir.dot(built.light.dir_to_light)) * built.light.irradiance;
                above += (!v.cmple(bound * (1.0 + 1e-5) + 1e-6).all()) as usize;
            }
            let expected =
                if marcher && absorbing_only && homogeneous && built.settings.termination == Termination::None {
                    let DensityDesc::Constant(d) = s.medium.density else { unreachable!() };
                    let chord = built.shape.intersect(&ray).map_or(0.0, |(a, b)| b - a) as f64;
                    Some(built.background.as_dvec3() * (-(m.sigma_a.as_dvec3() * d * chord)).exp())
                } else if thin {
                    Some(built.background.as_dvec3())
                } else {
                    None
                };
            if let Some(e) = expected {
                let err = ((v.as_dvec3() - e).abs() / e.max(glam::DVec3::splat(1e-3))).max_element();
                dev = Some(dev.unwrap_or(0.0).max(err));
            }
        }
    }
    Ok(ExtremeReport {
        label: case.label.clone(),
        non_finite,
        negative,
        above_bound: bounded.then_some(above),
        analytic_deviation: dev,
        max_value,
    })
}
