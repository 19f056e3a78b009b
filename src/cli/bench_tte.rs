//! `volscope bench --time-to-error`: how long each sampler takes until the image
//! is right, side by side, on the presets as a new user opens them.
//!
//! How it works: per preset, a converged reference (the preset at
//! [`REFERENCE_STEPS`] camera steps, the `sobol` sampler, two independent halves
//! of `--reference-frames` frames each; its own error is estimated from the
//! halves' difference), then, for every sampler, the preset's own settings with
//! that sampler and another seed rendered frame after frame, the relative RMSE
//! against the reference recorded at 1, 2, 4, ... frames
//! ([`volscope::bench::convergence_curve`]) until 0.1 % or `--max-secs`. The
//! times to 1 % and 0.1 % and the slope come from [`volscope::convergence`]
//! (interpolated in log-log between checkpoints; extrapolated along the tail's
//! slope beyond the last one, and said so). The reference keeps the preset's
//! bakes, so the figures measure sampling, not the bake's resolution.

use anyhow::{Context, Result};
use std::sync::Arc;
use std::time::Instant;
use volscope::backend::{self, Backend, ImageSize};
use volscope::bench as vb;
use volscope::convergence::Curve;
use volscope::gpu::GpuContext;
use volscope::rng::SamplerKind;

/// Camera steps of the reference.
pub const REFERENCE_STEPS: u32 = 1024;
/// The configurations measured by default: the two presets of the goal, as
/// shipped. (A marched light makes the reference's 1024 steps each march 16
/// light steps: too slow for a default run.)
pub const DEFAULT_PRESETS: [(&str, &[&str]); 2] = [("homogeneous_sphere", &[]), ("baked_cloud", &[])];
/// The targets, relative RMSE.
pub const TARGETS: [f64; 2] = [0.01, 0.001];

/// What `bench --time-to-error` takes from the command line.
pub struct TimeToErrorArgs<'a> {
    /// `--set` overrides, applied to every configuration.
    pub overrides: &'a [String],
    /// `--width`, `--height` (default 64 each).
    pub width: Option<u32>,
    /// See `width`.
    pub height: Option<u32>,
    /// `--backend`.
    pub backend: Backend,
    /// `--max-secs`: each configuration stops after this much rendering time.
    pub max_secs: f64,
    /// `--reference-frames`: frames of each half of the reference.
    pub reference_frames: u32,
}

/// Prints the time-to-error table.
pub fn run(a: &TimeToErrorArgs, names: &[String], gpu: Option<&GpuContext>) -> Result<()> {
    let configs: Vec<(String, Vec<String>)> = if names.is_empty() {
        DEFAULT_PRESETS.iter().map(|(n, o)| (n.to_string(), o.iter().map(|s| s.to_string()).collect())).collect()
    } else {
        names.iter().map(|n| (n.clone(), Vec::new())).collect()
    };
    // `--set` applies to every configuration (and shows in its label).
    let configs: Vec<(String, Vec<String>)> =
        configs.into_iter().map(|(n, o)| (n, o.into_iter().chain(a.overrides.iter().cloned()).collect())).collect();
    let size = ImageSize::new(a.width.unwrap_or(64), a.height.unwrap_or(64));
    let backend = a.backend;
    let on = match gpu {
        Some(ctx) => format!("the GPU backend ({})", ctx.describe()),
        None => format!("the CPU backend ({} threads)", rayon::current_num_threads()),
    };
    println!(
        "Time to error on {on} at {}x{}: each preset's own settings with each sampler, against a reference at \
         {REFERENCE_STEPS} camera steps (sobol, 2 x {} frames, the preset's bakes). Relative RMSE = RMSE over the \
         pixels whose centre ray meets the volume (three channels) / the reference's mean there, checked at 1, 2, \
         4, ... frames (untimed). Times are rendering time; \"interpolated\" is log-log between checkpoints, \
         \"extrapolated\" follows the slope of the last half of the curve; each configuration stops at 0.1 % or \
         after {} s.\n",
        size.width, size.height, a.reference_frames, a.max_secs
    );
    println!(
        "| scene | sampler | ms/frame | rel. RMSE at 16 spp | slope | time to 1 % | time to 0.1 % | 1 %: speed-up |"
    );
    println!("|---|---|---:|---:|---:|---|---|---:|");
    for (name, extra) in &configs {
        preset_rows(a, name, extra, size, backend, gpu)?;
    }
    Ok(())
}

/// The reference and the sampler rows of one preset.
fn preset_rows(
    a: &TimeToErrorArgs,
    name: &str,
    extra: &[String],
    size: ImageSize,
    backend: Backend,
    gpu: Option<&GpuContext>,
) -> Result<()> {
    let load = |o: &[String]| -> Result<Arc<volscope::RenderScene>> {
        let o: Vec<String> = extra.iter().chain(o).cloned().collect();
        Ok(Arc::new(volscope::load_preset(name, &o).with_context(|| format!("preset {name}"))?))
    };
    let label = if extra.is_empty() { name.to_string() } else { format!("{name} ({})", extra.join(", ")) };
    let base_seed = load(&[])?.settings.seed;
    let start = Instant::now();
    let reference_scene = |seed: u32| {
        vec![format!("render.steps={REFERENCE_STEPS}"), "render.sampler=sobol".into(), format!("render.seed={seed}")]
    };
    let mask = vb::signal_mask(&*load(&reference_scene(base_seed))?, size);
    let (reference, reference_error) = vb::two_half_reference(&mask, base_seed.wrapping_add(1000), |seed| {
        let mut r = backend::open(backend, gpu, load(&reference_scene(seed))?, size)?;
        backend::render_frames(r.as_mut(), a.reference_frames, |_| {})?;
        Ok::<_, anyhow::Error>(r.mean()?)
    })?;
    eprintln!(
        "{label}: reference in {:.1} s, its own relative RMSE {:.2e}",
        start.elapsed().as_secs_f64(),
        reference_error
    );
    let mut independent_1pct = None;
    for sampler in SamplerKind::ALL {
        let scene = load(&[
            format!("render.sampler={}", sampler.name()),
            format!("render.seed={}", base_seed.wrapping_add(7)),
        ])?;
        let mut r = backend::open(backend, gpu, scene, size)?;
        let curve = vb::convergence_curve(r.as_mut(), &reference, &mask, a.max_secs, 1 << 20, TARGETS[1])?;
        let at_16 = curve.points.iter().find(|p| p.frames == 16).map(|p| format!("{:.2} %", 100.0 * p.error));
        let per_frame = curve.points.last().map(|p| 1e3 * p.secs / p.frames as f64).unwrap_or(f64::NAN);
        let times = TARGETS.map(|t| time_cell(&curve, t));
        let t1 = curve.time_to(TARGETS[0]).map(|t| t.secs);
        if sampler == SamplerKind::Independent {
            independent_1pct = t1;
        }
        let speedup = match (independent_1pct, t1) {
            (Some(i), Some(s)) if s > 0.0 => format!("{:.1}x", i / s),
            _ => "-".into(),
        };
        println!(
            "| {label} | {} | {per_frame:.2} | {} | {:.2} | {} | {} | {speedup} |",
            sampler.name(),
            at_16.unwrap_or_else(|| "-".into()),
            curve.slope(),
            times[0],
            times[1],
        );
    }
    Ok(())
}

/// A table cell for the time to `target`.
fn time_cell(curve: &Curve, target: f64) -> String {
    match curve.time_to(target) {
        Some(t) => t.to_string(),
        None => {
            let last = curve.points.last().map(|p| format!(" (at {:.2} % after {} frames)", 100.0 * p.error, p.frames));
            format!("not reached{}", last.unwrap_or_default())
        }
    }
}
