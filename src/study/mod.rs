//! `volscope study`: measuring what each speed-for-accuracy setting costs and buys.
//!
//! Rays go through pixel centres (`pixel_jitter = false`) in the reference and in
//! every configuration: the study measures the ray integrator, not anti-aliasing,
//! whose sampling noise at the silhouette would otherwise hide every other error.
//!
//! How it works: a reference image is rendered with the most accurate settings
//! volscope affords for the scene (energy-conserving quadrature, many jittered
//! steps, many frames, marched light, no termination); its per-pixel standard
//! error gives the reference's own noise level, below which no error is claimed.
//! For noise densities the reference keeps the scene's density bake (the bench's
//! `--bake-accuracy` table measures that bake against direct noise). Then each
//! configuration of the sweep is rendered twice, for a fixed number of frames and
//! for a fixed time budget, and compared with the reference. Separately, a
//! deterministic sweep (pixel centres, no jitter) against a deterministic
//! reference measures the convergence order of each quadrature.
//!
//! With [`StudyOptions::gpu`] set, the configurations are timed on the GPU
//! backend (the reference and the order fit stay on the CPU, the reference
//! renderer): the rows then give the GPU's frame times and, since both backends
//! draw the same samples, the same errors.

pub mod extremes;
pub mod plots;

use crate::bench::{ImageDiff, compare};
use crate::error::SceneError;
use crate::output::RgbImage;
use crate::render_scene::{AssetSource, BakeCache, RenderScene};
use crate::renderer::Renderer;
use crate::scene::{DensityDesc, Scene};
use std::sync::Arc;
use std::time::Instant;

/// How thorough the study is.
#[derive(Clone, Debug)]
pub struct StudyOptions {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Frames for the fixed-frame comparison.
    pub frames: u32,
    /// Seconds for the fixed-time comparison.
    pub budget_secs: f64,
    /// Frames of the reference.
    pub reference_frames: u32,
    /// Camera steps of the reference.
    pub reference_steps: u32,
    /// Light steps of the reference (heterogeneous media).
    pub reference_light_steps: u32,
    /// A reduced sweep.
    pub quick: bool,
    /// Time the configurations on this GPU instead of the CPU.
    pub gpu: Option<crate::gpu::GpuContext>,
}

/// Why a study could not run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A configuration is not a valid scene.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The GPU backend failed.
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
}

/// The renderer a configuration is timed on.
enum Engine {
    Cpu(Renderer),
    Gpu(Box<crate::gpu::GpuRenderer>),
}

impl Engine {
    fn new(o: &StudyOptions, scene: Arc<RenderScene>) -> Result<Self, StudyError> {
        Ok(match &o.gpu {
            None => Engine::Cpu(Renderer::new(scene, o.width, o.height)),
            Some(ctx) => Engine::Gpu(Box::new(crate::gpu::GpuRenderer::new(ctx, scene, o.width, o.height)?)),
        })
    }

    /// Renders one frame and waits for it.
    fn frame(&mut self) -> Result<(), StudyError> {
        match self {
            Engine::Cpu(r) => {
                r.render_frame();
            }
            Engine::Gpu(r) => {
                r.render_frame()?;
            }
        }
        Ok(())
    }

    fn clear(&mut self) -> Result<(), StudyError> {
        match self {
            Engine::Cpu(r) => r.clear(),
            Engine::Gpu(r) => r.clear()?,
        }
        Ok(())
    }

    fn frames(&self) -> u32 {
        match self {
            Engine::Cpu(r) => r.frames(),
            Engine::Gpu(r) => r.frames(),
        }
    }

    fn image(&self) -> Result<RgbImage, StudyError> {
        Ok(match self {
            Engine::Cpu(r) => r.image(),
            Engine::Gpu(r) => r.image()?,
        })
    }
}

impl StudyOptions {
    /// Defaults for a full or a quick study.
    pub fn new(quick: bool) -> Self {
        if quick {
            Self {
                width: 64,
                height: 64,
                frames: 8,
                budget_secs: 0.25,
                reference_frames: 64,
                reference_steps: 1024,
                reference_light_steps: 64,
                quick,
                gpu: None,
            }
        } else {
            Self {
                width: 96,
                height: 96,
                frames: 16,
                budget_secs: 0.5,
                reference_frames: 256,
                reference_steps: 1024,
                reference_light_steps: 64,
                quick,
                gpu: None,
            }
        }
    }
}

/// The reference image and its noise.
#[derive(Clone, Debug)]
pub struct Reference {
    /// Mean image.
    pub image: RgbImage,
    /// RMS over pixels and channels of the per-pixel standard error of the mean.
    pub noise_rms: f64,
    /// Mean of the image over pixels and channels.
    pub mean: f64,
    /// Seconds it took.
    pub secs: f64,
    /// Frames averaged.
    pub frames: u32,
}

/// Which family of settings a configuration belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// Step count and quadrature, jittered.
    Steps,
    /// Jitter off.
    NoJitter,
    /// Light steps.
    LightSteps,
    /// Cut-off and roulette.
    Termination,
    /// Baked density or light.
    Bake,
}

impl Group {
    /// Short name.
    pub fn name(&self) -> &'static str {
        match self {
            Group::Steps => "steps",
            Group::NoJitter => "no jitter",
            Group::LightSteps => "light steps",
            Group::Termination => "termination",
            Group::Bake => "bake",
        }
    }
}

/// One configuration of the sweep.
#[derive(Clone, Debug)]
pub struct Config {
    /// Label for tables.
    pub label: String,
    /// Family.
    pub group: Group,
    /// Overrides on top of the scene.
    pub overrides: Vec<String>,
}

/// One measured configuration.
#[derive(Clone, Debug)]
pub struct Row {
    /// The configuration.
    pub config: Config,
    /// Mean milliseconds per frame.
    pub ms_per_frame: f64,
    /// Camera samples per second.
    pub samples_per_sec: f64,
    /// Against the reference after the fixed frame count.
    pub fixed_frames: ImageDiff,
    /// Frames rendered within the time budget.
    pub budget_frames: u32,
    /// Against the reference after the time budget.
    pub fixed_time: ImageDiff,
}

/// A deterministic convergence series of one quadrature.
#[derive(Clone, Debug)]
pub struct Convergence {
    /// "riemann" or "energy_conserving".
    pub quadrature: String,
    /// (steps, RMSE against the deterministic reference).
    pub points: Vec<(u32, f64)>,
    /// Least-squares slope of log(error) against log(1/steps).
    pub order: f64,
}

/// Least-squares slope of log(error) against log(1/steps); zero errors are skipped.
pub fn fitted_order(points: &[(u32, f64)]) -> f64 {
    let p: Vec<(f64, f64)> =
        points.iter().filter(|(_, e)| *e > 0.0).map(|(n, e)| (-(*n as f64).ln(), e.ln())).collect();
    let n = p.len() as f64;
    if p.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = (p.iter().map(|a| a.0).sum::<f64>() / n, p.iter().map(|a| a.1).sum::<f64>() / n);
    let num: f64 = p.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = p.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    num / den
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The sweep for a scene.
pub fn configs(scene: &Scene, quick: bool) -> Vec<Config> {
    let heterogeneous = !matches!(scene.medium.density, DensityDesc::Constant(_));
    let noise = matches!(scene.medium.density, DensityDesc::Noise(_));
    let steps: Vec<u32> = if quick { vec![1, 4, 16, 64, 256] } else { (0..=10).map(|k| 1 << k).collect() };
    let mut v = Vec::new();
    for q in ["riemann", "energy_conserving"] {
        for &n in &steps {
            v.push(Config {
                label: format!("{q} {n} steps"),
                group: Group::Steps,
                overrides: vec![
                    format!("render.quadrature={q}"),
                    format!("render.steps={n}"),
                    "render.termination=none".into(),
                ],
            });
        }
        v.push(Config {
            label: format!("{q} 64 steps, no jitter"),
            group: Group::NoJitter,
            overrides: vec![
                format!("render.quadrature={q}"),
                "render.steps=64".into(),
                "render.jitter=false".into(),
                "render.termination=none".into(),
            ],
        });
    }
    if heterogeneous {
        let ls: &[u32] = if quick { &[2, 8, 32] } else { &[1, 2, 4, 8, 16, 32, 64] };
        for &n in ls {
            v.push(Config {
                label: format!("{n} light steps (marched)"),
                group: Group::LightSteps,
                overrides: vec![
                    format!("render.light_steps={n}"),
                    "render.bake_light=0".into(),
                    "render.termination=none".into(),
                ],
            });
        }
        for res in [32, 64, 128] {
            v.push(Config {
                label: format!("light baked at {res}"),
                group: Group::Bake,
                overrides: vec![
                    format!("render.bake_light={res}"),
                    "render.light_steps=64".into(),
                    "render.termination=none".into(),
                ],
            });
        }
        if noise {
            for res in [32, 64, 128] {
                v.push(Config {
                    label: format!("density baked at {res}"),
                    group: Group::Bake,
                    overrides: vec![format!("render.bake_density={res}"), "render.termination=none".into()],
                });
            }
        }
    }
    let thresholds: &[&str] = if quick { &["0.3", "0.05"] } else { &["0.5", "0.2", "0.05", "0.01"] };
    for thr in thresholds {
        v.push(Config {
            label: format!("cut-off below {thr}"),
            group: Group::Termination,
            overrides: strings(&["render.termination=cutoff", &format!("render.roulette_threshold={thr}")]),
        });
        for d in ["2", "10"] {
            v.push(Config {
                label: format!("roulette below {thr}, d {d}"),
                group: Group::Termination,
                overrides: strings(&[
                    "render.termination=roulette",
                    &format!("render.roulette_threshold={thr}"),
                    &format!("render.roulette_d={d}"),
                ]),
            });
        }
    }
    v
}

fn build(
    scene: &Scene,
    assets: &AssetSource,
    overrides: &[String],
    cache: &mut BakeCache,
) -> Result<Arc<RenderScene>, SceneError> {
    let s = crate::scene::load::apply_overrides(scene, overrides)?;
    Ok(Arc::new(RenderScene::build_cached(&s, assets, cache)?))
}

/// Overrides of the stochastic reference.
pub fn reference_overrides(scene: &Scene, o: &StudyOptions) -> Vec<String> {
    let mut v = vec![
        "render.quadrature=energy_conserving".to_string(),
        format!("render.steps={}", o.reference_steps),
        "render.jitter=true".into(),
        "render.pixel_jitter=false".into(),
        "render.termination=none".into(),
    ];
    if !matches!(scene.medium.density, DensityDesc::Constant(_)) {
        v.push(format!("render.light_steps={}", o.reference_light_steps));
        v.push("render.bake_light=0".into());
    }
    v
}

/// Renders the reference.
pub fn reference(
    scene: &Scene,
    assets: &AssetSource,
    o: &StudyOptions,
    cache: &mut BakeCache,
) -> Result<Reference, SceneError> {
    let mut scene = scene.clone();
    scene.render.step_length = None;
    let built = build(&scene, assets, &reference_overrides(&scene, o), cache)?;
    let start = Instant::now();
    let mut r = Renderer::new(built, o.width, o.height);
    for _ in 0..o.reference_frames {
        r.render_frame();
    }
    let image = r.image();
    let noise_rms = r.accumulator().noise_rms();
    let n = (image.pixels.len() * 3).max(1) as f64;
    let mean = image.pixels.iter().map(|p| (p.x + p.y + p.z) as f64).sum::<f64>() / n;
    Ok(Reference { image, noise_rms, mean, secs: start.elapsed().as_secs_f64(), frames: o.reference_frames })
}

/// Measures one configuration (a different seed from the reference's), on the
/// CPU or, with [`StudyOptions::gpu`], the GPU.
pub fn run(
    scene: &Scene,
    assets: &AssetSource,
    config: &Config,
    o: &StudyOptions,
    reference: &Reference,
    cache: &mut BakeCache,
) -> Result<Row, StudyError> {
    let mut scene = scene.clone();
    scene.render.step_length = None;
    scene.render.seed = scene.render.seed.wrapping_add(1);
    scene.render.pixel_jitter = false;
    let built = build(&scene, assets, &config.overrides, cache)?;
    let mut r = Engine::new(o, built)?;
    r.frame()?; // warm-up (and, on the GPU, pipeline compilation), discarded below
    r.clear()?;
    let start = Instant::now();
    for _ in 0..o.frames {
        r.frame()?;
    }
    let secs = start.elapsed().as_secs_f64() / o.frames.max(1) as f64;
    let fixed_frames = compare(&r.image()?, &reference.image);
    r.clear()?;
    let start = Instant::now();
    while r.frames() == 0 || start.elapsed().as_secs_f64() < o.budget_secs {
        r.frame()?;
    }
    Ok(Row {
        config: config.clone(),
        ms_per_frame: secs * 1e3,
        samples_per_sec: (o.width * o.height) as f64 / secs,
        fixed_frames,
        budget_frames: r.frames(),
        fixed_time: compare(&r.image()?, &reference.image),
    })
}

/// Deterministic convergence of both quadratures: pixel centres, no jitter,
/// against the same at `reference_steps * 2` steps (so sampling noise is absent).
pub fn convergence(
    scene: &Scene,
    assets: &AssetSource,
    o: &StudyOptions,
    cache: &mut BakeCache,
) -> Result<Vec<Convergence>, SceneError> {
    let fixed = ["render.jitter=false", "render.pixel_jitter=false", "render.termination=none"];
    let render = |overrides: Vec<String>, cache: &mut BakeCache| -> Result<RgbImage, SceneError> {
        let mut s = scene.clone();
        s.render.step_length = None;
        let built = build(&s, assets, &overrides, cache)?;
        let mut r = Renderer::new(built, o.width, o.height);
        r.render_frame();
        Ok(r.image())
    };
    let with = |extra: &[String]| -> Vec<String> {
        fixed.iter().map(|s| s.to_string()).chain(extra.iter().cloned()).collect()
    };
    let reference = render(
        with(&[format!("render.steps={}", o.reference_steps * 2), "render.quadrature=energy_conserving".into()]),
        cache,
    )?;
    // From 8 steps (past the optically thick first subsegments) to 128 (before f32
    // rounding, ~1e-6 of the mean, flattens the energy-conserving curve).
    let steps: Vec<u32> = if o.quick { vec![8, 16, 32, 64] } else { (3..=7).map(|k| 1 << k).collect() };
    let mut out = Vec::new();
    for q in ["riemann", "energy_conserving"] {
        let mut points = Vec::new();
        for &n in &steps {
            let img = render(with(&[format!("render.steps={n}"), format!("render.quadrature={q}")]), cache)?;
            points.push((n, compare(&img, &reference).rmse));
        }
        out.push(Convergence { quadrature: q.into(), order: fitted_order(&points), points });
    }
    Ok(out)
}

/// Markdown table of the rows.
pub fn markdown(rows: &[Row], reference: &Reference, o: &StudyOptions) -> String {
    let mut s = format!(
        "Reference: {:.1} s; mean radiance {:.4}; noise (RMS standard error) {:.2e}. Errors below twice that are marked `≤ noise`.\n\n",
        reference.secs, reference.mean, reference.noise_rms
    );
    s += &format!(
        "| configuration | ms/frame | M samples/s | RMSE @{f} frames | bias @{f} | rel. error @{f} | max error @{f} | NaN/Inf | frames in {b} s | RMSE @{b} s |\n",
        f = o.frames,
        b = o.budget_secs
    );
    s += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    let floor = 2.0 * reference.noise_rms;
    let e = |v: f64| if v <= floor { format!("≤ noise ({v:.1e})") } else { format!("{v:.2e}") };
    for r in rows {
        s += &format!(
            "| {} | {:.2} | {:.2} | {} | {:+.2e} | {:.2}% | {:.2e} | {} | {} | {} |\n",
            r.config.label,
            r.ms_per_frame,
            r.samples_per_sec / 1e6,
            e(r.fixed_frames.rmse),
            r.fixed_frames.mean_bias,
            100.0 * r.fixed_frames.rmse / reference.mean.max(1e-12),
            r.fixed_frames.max_abs,
            r.fixed_frames.non_finite,
            r.budget_frames,
            e(r.fixed_time.rmse),
        );
    }
    s
}

/// CSV of the rows.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "configuration,group,ms_per_frame,samples_per_sec,rmse_frames,bias_frames,max_frames,nonfinite_frames,budget_frames,rmse_time,bias_time,max_time,nonfinite_time\n",
    );
    for r in rows {
        let (a, b) = (&r.fixed_frames, &r.fixed_time);
        s += &format!(
            "\"{}\",{},{:.4},{:.1},{:.6e},{:.6e},{:.6e},{},{},{:.6e},{:.6e},{:.6e},{}\n",
            r.config.label,
            r.config.group.name(),
            r.ms_per_frame,
            r.samples_per_sec,
            a.rmse,
            a.mean_bias,
            a.max_abs,
            a.non_finite,
            r.budget_frames,
            b.rmse,
            b.mean_bias,
            b.max_abs,
            b.non_finite
        );
    }
    s
}

/// Indices of the rows on the Pareto front of (time per frame, error after the
/// fixed frames): no other row is both faster and more accurate.
pub fn pareto_front(rows: &[Row]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].fixed_frames.non_finite == 0).collect();
    idx.sort_by(|&a, &b| rows[a].ms_per_frame.total_cmp(&rows[b].ms_per_frame));
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for i in idx {
        if rows[i].fixed_frames.rmse < best {
            best = rows[i].fixed_frames.rmse;
            front.push(i);
        }
    }
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_fit_recovers_slopes() {
        let p: Vec<(u32, f64)> = [4u32, 8, 16, 32].iter().map(|&n| (n, 3.0 / (n as f64).powi(2))).collect();
        assert!((fitted_order(&p) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn quadrature_orders_on_the_smooth_homogeneous_scene() {
        // The acceptance figure of the study: first order for Riemann, second for
        // the energy-conserving quadrature, measured by the study's own sweep.
        let scene =
            crate::scene::load::parse_scene(crate::presets::preset_text("homogeneous_sphere").unwrap(), "t").unwrap();
        let o = StudyOptions { width: 24, height: 24, reference_steps: 2048, quick: false, ..StudyOptions::new(true) };
        let c = convergence(&scene, &AssetSource::Embedded, &o, &mut BakeCache::default()).unwrap();
        let order = |q: &str| c.iter().find(|c| c.quadrature == q).unwrap().order;
        assert!((0.9..=1.1).contains(&order("riemann")), "{c:?}");
        assert!((1.8..=2.2).contains(&order("energy_conserving")), "{c:?}");
    }
}
