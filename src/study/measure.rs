//! Measuring: the reference with its noise, each configuration at a fixed frame
//! count and a fixed time budget, and the deterministic convergence order of each
//! quadrature. Every render goes through [`crate::backend`].
//!
//! How it works: the reference is always the converged ray marcher (single
//! scattering), whatever integrator the scene names; the bounce sweep's rows are
//! compared instead with [`bounce_reference`], volpath at
//! [`super::configs::BOUNCE_REFERENCE`] bounces. A volpath row also gets counts
//! of what its paths did ([`crate::bench::count_paths`], on one thread, after the
//! timed frames).
//!
//! Time to error: the fixed-time run records a convergence [`Curve`]. After
//! every frame whose count is a checkpoint ([`is_checkpoint`]: 1, 2, 4, ...) the
//! mean so far is compared with the row's reference, untimed, and the point
//! (frames, seconds, relative RMSE) is added; the seconds are the sum of the
//! frames' own render times ([`ProgressiveRenderer::render_batch`]), so the
//! comparisons do not count. Relative RMSE is the RMSE over the reference's mean
//! over pixels and channels ([`Reference::mean`]). The run goes on past the time
//! budget until at least [`MIN_CURVE_FRAMES`] frames exist, so that even a slow
//! row's curve has points to fit a slope to; the fixed-time columns are still
//! taken when the budget runs out. [`Curve::time_to`] then reads the time to a
//! target error off the curve (see [`crate::convergence`]).

use super::configs::{BOUNCE_REFERENCE, Config};
use crate::assets::AssetSource;
use crate::backend::cpu::render_image;
use crate::backend::{self, Backend, BackendError, ImageSize, ProgressiveRenderer};
use crate::bench::{PathCounts, count_paths};
use crate::convergence::{Curve, is_checkpoint};
use crate::error::SceneError;
use crate::metrics::{ImageDiff, compare};
use crate::output::RgbImage;
use crate::render_scene::{BakeCache, RenderScene};
use crate::scene::{DensityDesc, Scene};
use crate::stats::fitted_order;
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
    /// The renderer (the GPU backend) failed.
    #[error(transparent)]
    Render(#[from] BackendError),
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
    /// Standard error of [`Self::mean`] (each pixel's channels taken as fully
    /// correlated, so an upper bound).
    pub mean_std_error: f64,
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
    /// Standard error of the image mean after the fixed frames (the mean over
    /// pixels and channels; each pixel's channels taken as fully correlated, so
    /// an upper bound).
    pub mean_std_error: f64,
    /// What the paths did, for a volpath row: counted over at most
    /// [`COUNT_PATHS`] pixels of frame 0 on one thread, apart from the timing.
    pub counts: Option<PathCounts>,
    /// Relative RMSE against the reference at every checkpoint (1, 2, 4, ...
    /// frames) of the fixed-time run, with the frames' own seconds; at least
    /// up to [`MIN_CURVE_FRAMES`] frames.
    pub curve: Curve,
}

/// Paths a volpath row's counts trace.
pub const COUNT_PATHS: u64 = 4096;

/// The fixed-time run renders at least this many frames (past the budget if
/// need be), so a row's curve has checkpoints 1, 2, 4 and 8 at least.
pub const MIN_CURVE_FRAMES: u32 = 8;

/// The relative RMSE targets the report gives the time to: 1 % and 0.1 %.
pub const TIME_TO_TARGETS: [f64; 2] = [0.01, 0.001];

/// `diff`'s RMSE relative to `mean` (the reference's mean over pixels and
/// channels); NaN where that mean is not positive, which a curve reads as
/// never reached.
pub fn relative_rmse(diff: &ImageDiff, mean: f64) -> f64 {
    if mean > 0.0 { diff.rmse / mean } else { f64::NAN }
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

fn build(
    scene: &Scene,
    assets: &AssetSource,
    overrides: &[String],
    cache: &mut BakeCache,
) -> Result<Arc<RenderScene>, SceneError> {
    let s = crate::scene::load::apply_overrides(scene, overrides)?;
    Ok(Arc::new(RenderScene::build_cached(&s, assets, cache)?))
}

/// Overrides of the stochastic reference: the ray marcher, whatever the scene's
/// integrator.
pub fn reference_overrides(scene: &Scene, o: &StudyOptions) -> Vec<String> {
    let mut v = vec![
        "render.integrator=ray_march".to_string(),
        "render.quadrature=energy_conserving".to_string(),
        format!("render.steps={}", o.reference_steps),
        "render.jitter=true".into(),
        "render.pixel_jitter=false".into(),
        "render.termination=none".into(),
    ];
    if !matches!(scene.medium.density, DensityDesc::Constant(_)) {
        v.push(format!("render.light_steps={}", o.reference_light_steps));
        v.push("render.bake_light=0".into());
        // The sparse grid itself, the light marched: no bake of any kind.
        v.push("render.auto_bake=false".into());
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
    Ok(render_reference(built, o))
}

/// Overrides of the bounce sweep's reference: volpath at
/// [`BOUNCE_REFERENCE`] bounces, pixel centres.
pub fn bounce_reference_overrides() -> Vec<String> {
    vec![
        "render.integrator=volpath".to_string(),
        format!("render.max_bounces={BOUNCE_REFERENCE}"),
        "render.pixel_jitter=false".into(),
    ]
}

/// Renders the bounce sweep's reference (on the CPU, with the scene's seed, for
/// [`StudyOptions::reference_frames`]): what the rows of
/// [`super::Group::Bounces`] are compared with.
pub fn bounce_reference(
    scene: &Scene,
    assets: &AssetSource,
    o: &StudyOptions,
    cache: &mut BakeCache,
) -> Result<Reference, SceneError> {
    let built = build(scene, assets, &bounce_reference_overrides(), cache)?;
    Ok(render_reference(built, o))
}

/// Accumulates `o.reference_frames` frames of `built` on the CPU.
fn render_reference(built: Arc<RenderScene>, o: &StudyOptions) -> Reference {
    let start = Instant::now();
    let mut r = backend::CpuRenderer::new(built, o.width, o.height);
    for _ in 0..o.reference_frames {
        r.render_frame(&|| false);
    }
    let image = r.accumulation().mean();
    let noise_rms = r.accumulation().noise_rms();
    let n = (image.pixels.len() * 3).max(1) as f64;
    let mean = image.pixels.iter().map(|p| (p.x + p.y + p.z) as f64).sum::<f64>() / n;
    let mean_std_error = mean_std_error(r.accumulation());
    Reference {
        image,
        noise_rms,
        mean,
        secs: start.elapsed().as_secs_f64(),
        frames: o.reference_frames,
        mean_std_error,
    }
}

/// Standard error of the mean over pixels and channels of `acc`'s image, with
/// each pixel's three channels taken as fully correlated (an upper bound; they
/// are, for a grey medium).
fn mean_std_error(acc: &crate::accumulator::Accumulator) -> f64 {
    let se = acc.std_error();
    let n = se.pixels.len().max(1) as f64;
    (se.pixels.iter().map(|p| (p.as_dvec3().element_sum() / 3.0).powi(2)).sum::<f64>()).sqrt() / n
}

/// Measures one configuration (a different seed from the reference's), on the
/// CPU or, with [`StudyOptions::gpu`], the GPU, against `reference`: the one its
/// group names ([`super::Group::reference`]).
pub fn measure_config(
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
    let which = if o.gpu.is_some() { Backend::Gpu } else { Backend::Cpu };
    let mut r = backend::open(which, o.gpu.as_ref(), built, ImageSize::new(o.width, o.height))?;
    let frame = |r: &mut dyn ProgressiveRenderer| r.render_batch(1, &|| false).map(|_| ());
    frame(r.as_mut())?; // warm-up (and, on the GPU, pipeline compilation), discarded below
    r.clear()?;
    let start = Instant::now();
    for _ in 0..o.frames {
        frame(r.as_mut())?;
    }
    let secs = start.elapsed().as_secs_f64() / o.frames.max(1) as f64;
    let fixed_frames = compare(&r.mean()?, &reference.image);
    let mean_std_error = mean_std_error(r.accumulator()?.as_ref());
    r.clear()?;
    // The fixed-time run: frames until the budget is spent (the fixed-time
    // columns are taken then), and on to MIN_CURVE_FRAMES for the curve. Only
    // the frames are timed; the comparisons at the checkpoints are not.
    let mut secs_so_far = 0.0;
    let mut at_budget: Option<(ImageDiff, u32)> = None;
    let mut curve = Curve::default();
    while at_budget.is_none() || r.frames() < MIN_CURVE_FRAMES {
        secs_so_far += r.render_batch(1, &|| false)?.unwrap_or_default().as_secs_f64();
        let n = r.frames();
        let budget_spent = at_budget.is_none() && secs_so_far >= o.budget_secs;
        if !(budget_spent || is_checkpoint(n)) {
            continue;
        }
        let diff = compare(&r.mean()?, &reference.image);
        if is_checkpoint(n) {
            curve.push(n, secs_so_far, relative_rmse(&diff, reference.mean));
        }
        if budget_spent {
            at_budget = Some((diff, n));
        }
    }
    let (fixed_time, budget_frames) = at_budget.unwrap_or_default();
    let counts =
        config.group.is_volpath().then(|| count_paths(r.scene(), ImageSize::new(o.width, o.height), COUNT_PATHS));
    Ok(Row {
        config: config.clone(),
        ms_per_frame: secs * 1e3,
        samples_per_sec: (o.width * o.height) as f64 / secs,
        fixed_frames,
        budget_frames,
        fixed_time,
        mean_std_error,
        counts,
        curve,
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
    let fixed =
        ["render.integrator=ray_march", "render.jitter=false", "render.pixel_jitter=false", "render.termination=none"];
    let render = |overrides: Vec<String>, cache: &mut BakeCache| -> Result<RgbImage, SceneError> {
        let mut s = scene.clone();
        s.render.step_length = None;
        let built = build(&s, assets, &overrides, cache)?;
        Ok(render_image(built, o.width, o.height, 1))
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

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn a_row_records_its_convergence_curve_at_the_checkpoints() {
        let scene =
            crate::scene::load::parse_scene(crate::presets::preset_text("homogeneous_sphere").unwrap(), "t").unwrap();
        // No time budget: the fixed-time run stops at MIN_CURVE_FRAMES, so the
        // curves (and this test) are deterministic.
        let o = StudyOptions {
            width: 16,
            height: 16,
            frames: 2,
            budget_secs: 0.0,
            reference_frames: 16,
            reference_steps: 256,
            ..StudyOptions::new(true)
        };
        let (assets, mut cache) = (AssetSource::Embedded, BakeCache::default());
        let reference = reference(&scene, &assets, &o, &mut cache).unwrap();
        let configs = super::super::configs(&scene, true);
        let rows: Vec<Row> = ["sampler independent", "sampler sobol", "riemann 16 steps"]
            .iter()
            .map(|label| {
                let config = configs.iter().find(|c| c.label == *label).unwrap();
                measure_config(&scene, &assets, config, &o, &reference, &mut cache).unwrap()
            })
            .collect();
        let independent = &rows[0];
        let frames: Vec<u32> = independent.curve.points.iter().map(|p| p.frames).collect();
        assert_eq!(frames, [1, 2, 4, 8], "{:?}", independent.curve);
        assert_eq!(independent.budget_frames, 1, "the budget is spent after the first frame");
        for w in independent.curve.points.windows(2) {
            assert!(w[1].secs > w[0].secs, "{:?}", independent.curve);
            assert!(w[1].error <= 1.1 * w[0].error, "the error grows: {:?}", independent.curve);
        }
        // The first point is the fixed-time image (one frame), relative to the reference's mean.
        let first = relative_rmse(&independent.fixed_time, reference.mean);
        assert_eq!(independent.curve.points[0].error, first);
        let k = independent.curve.slope();
        assert!(k < -0.2, "independent noise converges: slope {k}, {:?}", independent.curve);
        // Stratified across frames, Sobol converges faster at the same settings.
        assert!(rows[1].curve.slope() < k - 0.2, "sobol {:?}, independent slope {k}", rows[1].curve);
        // 16 Riemann steps sit on their bias (about 12 %): 1 % is never reached.
        let riemann = &rows[2];
        assert!(riemann.curve.tail_slope().abs() < 0.1, "{:?}", riemann.curve);
        assert_eq!(riemann.curve.time_to(0.01), None, "{:?}", riemann.curve);

        let md = super::super::markdown(&rows, &reference, &o);
        assert!(md.contains("| time to 1 % | time to 0.1 % | slope |"), "{md}");
        let cells = |label: &str| -> Vec<String> {
            let line = md.lines().find(|l| l.starts_with(&format!("| {label} |"))).unwrap();
            line.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect()
        };
        let c = cells("sampler independent");
        assert_eq!(c.len(), 13, "{c:?}");
        assert!(c[10].ends_with("(1 frame, measured)"), "under 1 % from the first frame: {c:?}");
        assert!(c[11].contains("extrapolated") || c[11].contains("interpolated"), "{c:?}");
        assert_eq!(c[12], format!("{k:+.2}"));
        assert!(cells("sampler sobol")[11].contains("interpolated"), "{md}");
        let c = cells("riemann 16 steps");
        assert_eq!(&c[10..12], ["not reached", "not reached"], "{c:?}");
    }
}
