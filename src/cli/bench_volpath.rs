//! `volscope bench --volpath` and `--volpath-goals`: what volpath paths cost on
//! every preset, and the two volpath goals (time to an error, noise after a
//! time). Prints markdown tables for the docs.
//!
//! How it works: each volpath row (single scattering, and multiple scattering
//! with 64 bounces or the preset's own) is timed like the other rows of
//! `volscope bench` (a warm-up frame, then `--frames` frames, the median), then
//! adds counts from a single-threaded pass over a lattice of pixels
//! (`volscope::bench::count_paths`), made after the timed frames, never inside
//! them. A volpath row that a backend cannot render (refused, or rendered with
//! the ray marcher) is printed as "not available" and the other rows go on. Goal
//! (a) renders frame after frame until the relative RMSE against a converged ray
//! marcher is reached; goal (b) renders for a time budget and reports the
//! accumulator's noise and the error of two runs with different seeds.

use super::{preset_scene, strings};
use anyhow::{Context, Result};
use std::sync::Arc;
use std::time::Instant;
use volscope::backend::{self, Backend, CpuRenderer, ImageSize};
use volscope::bench::{self as vb, PathCounts, check_volpath, count_paths, measure};
use volscope::gpu::GpuContext;
use volscope::metrics::{relative_noise, two_run_relative_error};
use volscope::scene::{IntegratorKind, Scene};

/// What the volpath rows and goals take from `volscope bench`'s command line.
pub struct VolpathArgs<'a> {
    /// `--backend`.
    pub backend: Backend,
    /// `--frames`: timed frames per row (after one warm-up frame).
    pub frames: u32,
    /// `--set` overrides, applied to every row.
    pub overrides: &'a [String],
    /// `--count-paths`: paths traced per row for its counts.
    pub count_paths: u64,
    /// `--width`: with the goals, replaces both goals' sizes.
    pub width: Option<u32>,
    /// `--height`: see `width`.
    pub height: Option<u32>,
    /// `--goal-secs`: seconds of rendering for goal (b).
    pub goal_secs: Option<f64>,
}

/// The two volpath rows of a preset: (what they measure, overrides). volpath
/// never reads a light bake, so none is made.
fn volpath_rows(scene: &Scene) -> Vec<(String, Vec<String>)> {
    let with = |o: &[&str]| -> Vec<String> {
        o.iter().map(|s| s.to_string()).chain(["render.bake_light=0".to_string()]).collect()
    };
    let multiple = if scene.render.integrator == IntegratorKind::Volpath {
        (format!("multiple ({} bounces, the preset's)", scene.render.max_bounces), with(&[]))
    } else {
        ("multiple (64 bounces)".to_string(), with(&["render.integrator=volpath", "render.max_bounces=64"]))
    };
    vec![("single (1 bounce)".to_string(), with(&["render.integrator=volpath", "render.max_bounces=1"])), multiple]
}

/// volpath's samples (paths) and vertices per second, bounces per path and
/// lookups per sample, for every preset at single and multiple scattering.
pub fn volpath_table(a: &VolpathArgs, names: &[String], sizes: &[ImageSize], gpu: Option<&GpuContext>) -> Result<()> {
    println!(
        "\nvolpath on the {} backend: a sample is one path; vertices are scattering events; lookups are \
         tentative collisions (one density lookup each), counted over at most {} paths of frame 0 on one \
         thread, apart from the timed frames. volpath reads no light bake, so these rows make none.\n",
        a.backend.label(),
        a.count_paths
    );
    println!(
        "| scene | scattering | size | prepare (ms) | first frame (ms) | ms/frame | wall ms/frame | M samples/s | M vertices/s | bounces/path | lookups/sample | shadow lookups/sample |"
    );
    println!("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for name in names {
        for (kind, mut overrides) in volpath_rows(&preset_scene(name)?) {
            overrides.extend(a.overrides.iter().cloned());
            let start = Instant::now();
            let built = volscope::load_preset(name, &overrides).with_context(|| format!("preset {name}"))?;
            let build_ms = start.elapsed().as_secs_f64() * 1e3;
            let scene = Arc::new(built);
            let available = check_volpath(a.backend, gpu, &scene);
            for &size in sizes {
                let at = format!("| {name} | {kind} | {}x{} |", size.width, size.height);
                if let Err(e) = &available {
                    println!("{at} not available: {e} | | | | | | | | |");
                    continue;
                }
                match volpath_row(a, gpu, &scene, size, build_ms) {
                    Ok(cells) => println!("{at} {cells} |"),
                    Err(e) => println!("{at} not available: {e:#} | | | | | | | | |"),
                }
            }
        }
    }
    Ok(())
}

/// The cells of one volpath row after the first three.
fn volpath_row(
    a: &VolpathArgs,
    gpu: Option<&GpuContext>,
    scene: &Arc<volscope::RenderScene>,
    size: ImageSize,
    build_ms: f64,
) -> Result<String> {
    let t = Instant::now();
    let mut r = backend::open(a.backend, gpu, scene.clone(), size)?;
    let prepare_ms = build_ms + t.elapsed().as_secs_f64() * 1e3;
    let m = measure(r.as_mut(), a.frames)?;
    drop(r);
    // Counted after the timed frames, on one thread.
    let c: PathCounts = count_paths(scene, size, a.count_paths);
    let ms = m.ms_per_frame();
    Ok(format!(
        "{prepare_ms:.0} | {:.0} | {ms:.2} | {:.2} | {:.3} | {:.3} | {:.2} | {:.1} | {:.1}",
        m.first_frame_ms,
        m.wall_ms_per_frame,
        m.samples_per_sec / 1e6,
        m.samples_per_sec * c.bounces_per_path() / 1e6,
        c.bounces_per_path(),
        c.lookups_per_path(),
        c.shadow_lookups_per_path(),
    ))
}

/// Goal (a): relative RMSE to reach, the time it should take, the size, and
/// when to give up.
const GOAL_A: (f64, f64, ImageSize, f64) = (0.01, 2.0, ImageSize { width: 64, height: 64 }, 60.0);
/// Goal (b): relative noise to stay under, the rendering time, the size.
const GOAL_B: (f64, f64, ImageSize) = (0.05, 10.0, ImageSize { width: 512, height: 512 });
/// Frames of goal (a)'s reference; doubled (up to 1024) while its own relative
/// noise is above a tenth of the target.
const REFERENCE_FRAMES: u32 = 64;

/// The two volpath goals: time to an error, noise after a time.
pub fn volpath_goals(a: &VolpathArgs, gpu: Option<&GpuContext>) -> Result<()> {
    let on = match gpu {
        Some(ctx) => format!("the GPU backend ({})", ctx.describe()),
        None => format!("the CPU backend ({} threads)", rayon::current_num_threads()),
    };
    let custom = match (a.width, a.height) {
        (None, None) => None,
        (w, h) => Some(ImageSize::new(w.unwrap_or(64), h.unwrap_or(64))),
    };
    println!("volpath goals on {on}\n");
    goal_time_to_error(a, gpu, custom)?;
    goal_noise_after(a, gpu, custom)
}

/// Goal (a): volpath single scattering on homogeneous_sphere until 1% relative
/// RMSE against the converged ray marcher.
fn goal_time_to_error(a: &VolpathArgs, gpu: Option<&GpuContext>, custom: Option<ImageSize>) -> Result<()> {
    let (target, goal_secs, goal_size, cap) = GOAL_A;
    let size = custom.unwrap_or(goal_size);
    let name = "homogeneous_sphere";
    // The converged marcher: pixel centres (both images: the goal measures the
    // integrator, not anti-aliasing), 1024 jittered energy-conserving steps, no
    // termination; the light of a homogeneous medium is a closed form.
    let reference_o = strings(&[
        "render.integrator=ray_march",
        "render.quadrature=energy_conserving",
        "render.steps=1024",
        "render.jitter=true",
        "render.pixel_jitter=false",
        "render.termination=none",
    ]);
    let loaded = volscope::load_preset(name, &reference_o).with_context(|| format!("preset {name}"))?;
    let seed = loaded.scene.render.seed;
    let reference_scene = Arc::new(loaded);
    let mask = vb::signal_mask(&reference_scene, size);
    let start = Instant::now();
    let mut r = CpuRenderer::new(reference_scene, size.width, size.height);
    let mut frames = REFERENCE_FRAMES;
    let mut rendered = 0;
    let reference_noise = loop {
        while rendered < frames {
            r.render_frame(&|| false);
            rendered += 1;
        }
        let noise = relative_noise(r.accumulation(), &mask);
        if noise <= target / 10.0 || frames >= 1024 {
            break noise;
        }
        frames *= 2;
    };
    let reference = r.accumulation().mean();
    println!(
        "Goal (a): volpath, max_bounces 1, on {name} at {}x{}{}: the time until its relative RMSE against the \
         converged ray marcher is at most {:.0}%; the goal is under {goal_secs} s.\n\
         Reference: the ray marcher, 1024 jittered energy-conserving steps, closed-form light, {rendered} frames \
         on the CPU ({:.1} s), its own relative noise {:.1e}. Both images at pixel centres. Relative RMSE = \
         RMSE over the {} pixels whose centre ray meets the volume (all three channels) / the reference's mean \
         over the same pixels. Rendering time only: one warm-up frame discarded, the check after each frame not \
         counted.\n",
        size.width,
        size.height,
        if size == goal_size { "" } else { " (the goal is defined at 64x64)" },
        target * 100.0,
        start.elapsed().as_secs_f64(),
        reference_noise,
        mask.iter().filter(|m| **m).count(),
    );
    println!("| scene | size | target | time to target (s) | spp | rel. RMSE | goal | met |");
    println!("|---|---|---:|---:|---:|---:|---|---|");
    let at = format!("| {name}, volpath max_bounces 1 | {}x{} | {:.0}% |", size.width, size.height, target * 100.0);
    let overrides = vec![
        "render.integrator=volpath".to_string(),
        "render.max_bounces=1".into(),
        "render.pixel_jitter=false".into(),
        format!("render.seed={}", seed.wrapping_add(1)),
    ];
    let scene = Arc::new(volscope::load_preset(name, &overrides).with_context(|| format!("preset {name}"))?);
    let measured = check_volpath(a.backend, gpu, &scene).map_err(anyhow::Error::from).and_then(|()| {
        let mut r = backend::open(a.backend, gpu, scene, size)?;
        Ok(vb::time_to_error(r.as_mut(), &reference, &mask, target, cap)?)
    });
    match measured {
        Ok(t) => {
            let met = match (t.reached, t.secs < goal_secs) {
                (true, true) => "yes".to_string(),
                (true, false) => "no".to_string(),
                (false, _) => format!("no (not reached in {cap} s)"),
            };
            println!("{at} {:.3} | {} | {:.3}% | < {goal_secs} s | {met} |", t.secs, t.frames, 100.0 * t.relative_rmse);
        }
        Err(e) => println!("{at} not available: {e:#} | | | < {goal_secs} s | - |"),
    }
    Ok(())
}

/// The scene of goal (b): the `ms_cloud` preset once it is registered, else a
/// noise preset set up the same way (named in the note).
fn ms_cloud() -> Result<(String, Vec<String>, Option<String>)> {
    if volscope::presets::PRESETS.iter().any(|(n, _)| *n == "ms_cloud") {
        if preset_scene("ms_cloud")?.render.integrator == IntegratorKind::Volpath {
            return Ok(("ms_cloud".into(), Vec::new(), None));
        }
        let note = "ms_cloud does not select volpath: measured with render.integrator=volpath".to_string();
        return Ok(("ms_cloud".into(), strings(&["render.integrator=volpath"]), Some(note)));
    }
    let o = strings(&["render.integrator=volpath", "render.max_bounces=64", "render.bake_light=0"]);
    let note = format!("ms_cloud is not a preset yet: measured dense_cloud with {} instead", o.join(", "));
    Ok(("dense_cloud".into(), o, Some(note)))
}

/// Goal (b): the relative noise of ms_cloud after 10 s of rendering.
fn goal_noise_after(a: &VolpathArgs, gpu: Option<&GpuContext>, custom: Option<ImageSize>) -> Result<()> {
    let (target, default_secs, goal_size) = GOAL_B;
    let budget = a.goal_secs.unwrap_or(default_secs);
    let size = custom.unwrap_or(goal_size);
    let (name, overrides, note) = ms_cloud()?;
    let label = if overrides.is_empty() { name.clone() } else { format!("{name} ({})", overrides.join(", ")) };
    println!(
        "\nGoal (b): {name} at {}x{}{}, the preset as it is (pixel jitter on): the relative noise after {budget} s \
         of rendering; the goal is under {:.0}%. Relative noise = the accumulator's per-pixel standard error, RMS \
         over all pixels and channels, / the image mean over all pixels and channels (Accumulator::noise_rms). \
         The last column is the same over the pixels whose centre ray meets the volume only (stricter: the \
         background pixels have no noise). One warm-up frame discarded; at least 2 frames.{}\n",
        size.width,
        size.height,
        if size == goal_size { "" } else { " (the goal is defined at 512x512)" },
        target * 100.0,
        if budget == default_secs { String::new() } else { format!(" (the goal is defined at {default_secs} s)") },
    );
    if let Some(n) = note {
        println!("Note: {n}.\n");
    }
    println!(
        "A second run with another seed, for the same time, gives the error itself: the RMS difference of the two \
         images over sqrt(2), relative to their mean (`bench::two_run_relative_error`). Under the default sobol \
         sampler the frames of one run are not independent, so the accumulator's standard error overstates the \
         error; two runs with different seeds are independent. \"met\" is judged by the error over all pixels.\n"
    );
    println!(
        "| scene | size | rendered (s) | spp | image mean | noise RMS | rel. noise | rel. noise (volume pixels) | rel. error, two runs | rel. error, two runs (volume pixels) | goal | met |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|");
    let at = format!("| {label} | {}x{} |", size.width, size.height);
    let loaded = volscope::load_preset(&name, &overrides).with_context(|| format!("preset {name}"))?;
    let second_seed = format!("render.seed={}", loaded.scene.render.seed.wrapping_add(1));
    let scene = Arc::new(loaded);
    let mask = vb::signal_mask(&scene, size);
    let all = vec![true; mask.len()];
    let measured = check_volpath(a.backend, gpu, &scene).map_err(anyhow::Error::from).and_then(|()| {
        let mut r = backend::open(a.backend, gpu, scene, size)?;
        let n = vb::noise_after(r.as_mut(), budget, &mask)?;
        let first = r.mean()?;
        let o: Vec<String> = overrides.iter().cloned().chain([second_seed]).collect();
        let other = Arc::new(volscope::load_preset(&name, &o).with_context(|| format!("preset {name}"))?);
        let mut r = backend::open(a.backend, gpu, other, size)?;
        vb::noise_after(r.as_mut(), budget, &mask)?;
        let second = r.mean()?;
        let errors = (two_run_relative_error(&first, &second, &all), two_run_relative_error(&first, &second, &mask));
        Ok::<_, anyhow::Error>((n, errors))
    });
    match measured {
        Ok((n, (error, masked_error))) => println!(
            "{at} {:.2} | {} | {:.4} | {:.3e} | {:.2}% | {:.2}% | {:.2}% | {:.2}% | < {:.0}% | {} |",
            n.secs,
            n.frames,
            n.mean,
            n.noise_rms,
            100.0 * n.relative_noise,
            100.0 * n.masked_relative_noise,
            100.0 * error,
            100.0 * masked_error,
            target * 100.0,
            if error < target { "yes" } else { "no" }
        ),
        Err(e) => println!("{at} not available: {e:#} | | | | | | | | < {:.0}% | - |", target * 100.0),
    }
    Ok(())
}
