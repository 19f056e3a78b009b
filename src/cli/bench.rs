//! `volscope bench`: frame times of presets on the CPU or the GPU, specialised
//! against general kernels, and the accuracy that baking costs; with `--volpath`
//! what volpath paths cost; with `--volpath-goals` the two volpath goals (time to
//! an error, noise after a time). Prints markdown tables for the docs.
//!
//! Each configuration goes through the one renderer interface: a warm-up frame
//! (which compiles the GPU pipeline), then `--frames` frames one at a time, each
//! waited for; the frame time is the median, of the compute pass's timestamp
//! queries where the GPU has them, else of the wall time (submit to completion).
//! volpath rows add counts from a single-threaded pass over a lattice of pixels
//! (`volscope::bench::count_paths`), made after the timed frames, never inside
//! them. A volpath row that a backend cannot render (refused, or rendered with the
//! ray marcher) is printed as "not available" and the other rows go on.

use super::{context_for, finite_f64, parse_backend};
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use volscope::backend::{self, Backend, CpuRenderer, ImageSize};
use volscope::bench::{self as vb, PathCounts, check_volpath, count_paths, measure};
use volscope::gpu::GpuContext;
use volscope::integrator::KernelPath;
use volscope::metrics::compare;
use volscope::scene::{IntegratorKind, Scene};

/// Arguments of `volscope bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Presets to measure (default: all).
    #[arg(long = "preset", value_name = "NAME")]
    pub(super) presets: Vec<String>,
    /// Image width (default 512; the GPU default measures 512x512 and 1920x1080;
    /// with --volpath-goals, replaces both goals' sizes).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub(super) width: Option<u32>,
    /// Image height (default 512).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub(super) height: Option<u32>,
    /// Also measure the goal configuration (scratchapixel_noise with 128 steps and
    /// 32 marched light steps, with the density baked and evaluated directly).
    #[arg(long)]
    goal: bool,
    /// Renderer to measure: cpu or gpu.
    #[arg(long, default_value = "cpu", value_parser = parse_backend)]
    pub(super) backend: Backend,
    /// Timed frames per configuration (after one warm-up frame).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    frames: u32,
    /// Override a scene key in every row (of the frame-time tables, of the
    /// variants, of --time-to-error), e.g. `--set render.sampler=independent`
    /// (as `volscope render --set`).
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with_all = ["volpath_goals", "vdb", "bake_accuracy"])]
    pub(super) overrides: Vec<String>,
    /// Instead of one row per preset, one row per variant, their frames
    /// alternating in one process (min and median ms/frame): each variant is
    /// `;`-separated KEY=VALUE overrides on top of the preset (and `--set`), or
    /// `preset` for the preset as it is. Repeat it to compare, e.g. `--variant
    /// preset --variant render.sampler=independent`.
    #[arg(long = "variant", value_name = "KEY=VALUE;...", conflicts_with_all = ["goal", "no_general", "bake_accuracy", "volpath", "no_marcher", "volpath_goals", "time_to_error", "vdb"])]
    variants: Vec<String>,
    /// Skip the general-kernel comparison.
    #[arg(long)]
    no_general: bool,
    /// Also measure the noise presets without baking (slow on the CPU: direct fBm
    /// evaluation), deterministically, against the baked image.
    #[arg(long)]
    bake_accuracy: bool,
    /// Also measure volpath on every preset: single scattering (max_bounces 1) and
    /// multiple scattering (max_bounces 64, or the preset's own for a volpath
    /// preset), with samples (paths) and vertices per second, bounces per path and
    /// density lookups per sample.
    #[arg(long)]
    volpath: bool,
    /// Skip the ray-marcher table (with --volpath or --bake-accuracy).
    #[arg(long)]
    no_marcher: bool,
    /// Paths traced per volpath row for its counts (single-threaded, after the
    /// timed frames): a lattice of pixels of frame 0.
    #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    count_paths: u64,
    /// Instead of frame times, the two volpath goals: time to 1% relative RMSE on
    /// homogeneous_sphere at 64x64, and the relative noise of ms_cloud at 512x512
    /// after 10 s.
    #[arg(long, conflicts_with_all = ["presets", "goal", "no_general", "bake_accuracy", "volpath", "no_marcher"])]
    volpath_goals: bool,
    /// Seconds of rendering for the second volpath goal (default 10).
    #[arg(long, value_parser = positive_secs, requires = "volpath_goals")]
    goal_secs: Option<f64>,
    /// Instead of frame times, the time until each sampler's image is within 1 %
    /// and 0.1 % relative RMSE of a converged reference, side by side (default
    /// presets homogeneous_sphere and baked_cloud, at 64x64).
    #[arg(long, conflicts_with_all = ["goal", "no_general", "bake_accuracy", "volpath", "no_marcher", "volpath_goals"])]
    time_to_error: bool,
    /// Instead of frame times, load time and memory of OpenVDB files (default:
    /// the fixtures in assets/vdb) and of a generated sparse grid over 256^3.
    #[arg(long, value_name = "FILE.vdb", num_args = 0.., conflicts_with_all = ["goal", "no_general", "bake_accuracy", "volpath", "no_marcher", "volpath_goals", "time_to_error"])]
    vdb: Option<Vec<PathBuf>>,
    /// Seconds of rendering per configuration with --time-to-error.
    #[arg(long, default_value_t = 30.0, value_parser = positive_secs, requires = "time_to_error")]
    pub(super) max_secs: f64,
    /// Frames of each half of the reference with --time-to-error.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(2..=1_000_000), requires = "time_to_error")]
    pub(super) reference_frames: u32,
}

fn positive_secs(s: &str) -> Result<f64, String> {
    let v = finite_f64(s)?;
    if v > 0.0 && v <= 86_400.0 { Ok(v) } else { Err(format!("{s} is not a number of seconds in (0, 86400]")) }
}

pub fn run(a: BenchArgs) -> Result<()> {
    if let Some(files) = &a.vdb {
        return super::bench_vdb::run(files);
    }
    if let Some(v) = a.variants.iter().find(|v| v.trim() != "preset" && variant_overrides(v).is_empty()) {
        bail!("--variant {v:?} sets nothing; give KEY=VALUE overrides separated by ';', or `preset`");
    }
    let gpu = context_for(a.backend, true)?;
    if a.volpath_goals {
        return volpath_goals(&a, gpu.as_ref());
    }
    if a.time_to_error {
        let tte = super::bench_tte::TimeToErrorArgs {
            overrides: &a.overrides,
            width: a.width,
            height: a.height,
            backend: a.backend,
            max_secs: a.max_secs,
            reference_frames: a.reference_frames,
        };
        return super::bench_tte::run(&tte, &a.presets, gpu.as_ref());
    }
    if a.no_marcher && !a.volpath && !a.bake_accuracy {
        bail!("--no-marcher leaves nothing to measure: add --volpath or --bake-accuracy");
    }
    let names: Vec<String> = if a.presets.is_empty() {
        volscope::presets::PRESETS.iter().map(|(n, _)| n.to_string()).collect()
    } else {
        a.presets.clone()
    };
    let sizes = match (a.width, a.height, a.backend) {
        (None, None, Backend::Gpu) => vec![ImageSize::new(512, 512), ImageSize::new(1920, 1080)],
        (w, h, _) => vec![ImageSize::new(w.unwrap_or(512), h.unwrap_or(512))],
    };
    match &gpu {
        Some(ctx) => println!(
            "GPU: {}, timestamps: {}, {} timed frames each (median)\n",
            ctx.describe(),
            if ctx.has_timestamps() { "yes" } else { "no (wall time only)" },
            a.frames
        ),
        None => println!("CPU: {} threads, {} timed frames each (median)\n", rayon::current_num_threads(), a.frames),
    }
    if !a.variants.is_empty() {
        return variant_table(&a, &names, &sizes, gpu.as_ref());
    }
    if !a.no_marcher {
        marcher_table(&a, &names, &sizes, gpu.as_ref())?;
    }
    if a.volpath {
        volpath_table(&a, &names, &sizes, gpu.as_ref())?;
    }
    if a.bake_accuracy {
        let size = sizes[0];
        bake_accuracy(&names, a.backend, gpu.as_ref(), size.width.min(256), size.height.min(256))?;
    }
    Ok(())
}

/// The ray marcher's frame times, specialised against general.
fn marcher_table(a: &BenchArgs, names: &[String], sizes: &[ImageSize], gpu: Option<&GpuContext>) -> Result<()> {
    println!(
        "| scene | size | prepare (ms) | first frame (ms) | ms/frame | wall ms/frame | M samples/s | fps | general ms/frame | specialised speed-up | max abs diff |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut rows: Vec<(String, Vec<String>)> =
        names.iter().map(|n| Ok((n.clone(), marcher_overrides(n)?))).collect::<Result<_>>()?;
    // The GPU issue's goal: the Scratchapixel noise scene, 128 steps, 32 marched light steps.
    let goal = ["render.steps=128", "render.light_steps=32", "render.bake_light=0"];
    if a.goal {
        rows.push(("scratchapixel_noise".into(), goal.iter().map(|s| s.to_string()).collect()));
        rows.push((
            "scratchapixel_noise".into(),
            goal.iter().map(|s| s.to_string()).chain(["render.bake_density=0".to_string()]).collect(),
        ));
    }
    for (name, overrides) in &mut rows {
        overrides.extend(a.overrides.iter().cloned());
        let start = Instant::now();
        let built = volscope::load_preset(name, overrides).with_context(|| format!("preset {name}"))?;
        let build_ms = start.elapsed().as_secs_f64() * 1e3;
        let scene = Arc::new(built);
        let label = if overrides.is_empty() { name.clone() } else { format!("{name} ({})", overrides.join(", ")) };
        for &size in sizes {
            let t = Instant::now();
            let mut r = backend::open(a.backend, gpu, scene.clone(), size)
                .with_context(|| format!("{label} at {}x{}", size.width, size.height))?;
            let prepare_ms = build_ms + t.elapsed().as_secs_f64() * 1e3;
            let fast = measure(r.as_mut(), a.frames)?;
            let general = if a.no_general {
                "- | - | -".to_string()
            } else {
                r.set_kernel_path(KernelPath::General)?;
                let g = measure(r.as_mut(), a.frames)?;
                let d = compare(&fast.image, &g.image);
                format!("{:.2} | {:.2}x | {:.1e}", g.ms_per_frame(), g.ms_per_frame() / fast.ms_per_frame(), d.max_abs)
            };
            let ms = fast.ms_per_frame();
            println!(
                "| {label} | {}x{} | {prepare_ms:.0} | {:.0} | {ms:.2} | {:.2} | {:.2} | {:.1} | {general} |",
                size.width,
                size.height,
                fast.first_frame_ms,
                fast.wall_ms_per_frame,
                fast.samples_per_sec / 1e6,
                1e3 / ms
            );
        }
    }
    Ok(())
}

/// The overrides of a `--variant` (`preset`: none).
fn variant_overrides(variant: &str) -> Vec<String> {
    if variant.trim() == "preset" {
        return Vec::new();
    }
    variant.split(';').map(str::trim).filter(|o| !o.is_empty()).map(str::to_string).collect()
}

/// `--variant`: per preset and size, every variant's frames alternating.
fn variant_table(a: &BenchArgs, names: &[String], sizes: &[ImageSize], gpu: Option<&GpuContext>) -> Result<()> {
    let set = if a.overrides.is_empty() {
        String::new()
    } else {
        format!(" Every variant also sets {}.", a.overrides.join(", "))
    };
    println!("Frames of the variants alternate, {} rounds (after a warm-up frame each).{set}\n", a.frames);
    println!("| scene | variant | size | prepare (ms) | min ms/frame | median ms/frame |");
    println!("|---|---|---|---:|---:|---:|");
    for name in names {
        let mut scenes = Vec::new();
        for variant in &a.variants {
            let overrides: Vec<String> = marcher_overrides(name)?
                .into_iter()
                .chain(a.overrides.iter().cloned())
                .chain(variant_overrides(variant))
                .collect();
            let start = Instant::now();
            let built = volscope::load_preset(name, &overrides)
                .with_context(|| format!("preset {name}, variant {variant:?}"))?;
            scenes.push((Arc::new(built), start.elapsed().as_secs_f64() * 1e3));
        }
        for &size in sizes {
            let mut renderers = Vec::new();
            let mut prepare = Vec::new();
            for ((scene, build_ms), variant) in scenes.iter().zip(&a.variants) {
                let t = Instant::now();
                renderers.push(
                    backend::open(a.backend, gpu, scene.clone(), size)
                        .with_context(|| format!("{name}, variant {variant:?}, at {}x{}", size.width, size.height))?,
                );
                prepare.push(build_ms + t.elapsed().as_secs_f64() * 1e3);
            }
            let times = vb::measure_alternating(&mut renderers, a.frames)?;
            for ((variant, t), prepare_ms) in a.variants.iter().zip(times).zip(prepare) {
                println!(
                    "| {name} | {variant} | {}x{} | {prepare_ms:.0} | {:.2} | {:.2} |",
                    size.width, size.height, t.min_ms, t.median_ms
                );
            }
        }
    }
    Ok(())
}

/// A preset's own scene description (not built: no bakes).
fn preset_scene(name: &str) -> Result<Scene> {
    volscope::SceneSource::preset(name).describe(&[]).with_context(|| format!("preset {name}"))
}

/// What makes a preset a ray-marcher row: nothing, or for a volpath preset
/// (`ms_cloud`, `white_furnace`) `render.integrator=ray_march`, shown in the label.
fn marcher_overrides(name: &str) -> Result<Vec<String>> {
    Ok(if preset_scene(name)?.render.integrator == IntegratorKind::Volpath {
        strings(&["render.integrator=ray_march"])
    } else {
        Vec::new()
    })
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
fn volpath_table(a: &BenchArgs, names: &[String], sizes: &[ImageSize], gpu: Option<&GpuContext>) -> Result<()> {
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
    a: &BenchArgs,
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

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The two volpath goals: time to an error, noise after a time.
fn volpath_goals(a: &BenchArgs, gpu: Option<&GpuContext>) -> Result<()> {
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
fn goal_time_to_error(a: &BenchArgs, gpu: Option<&GpuContext>, custom: Option<ImageSize>) -> Result<()> {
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
        let noise = vb::relative_noise(r.accumulation(), &mask);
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
fn goal_noise_after(a: &BenchArgs, gpu: Option<&GpuContext>, custom: Option<ImageSize>) -> Result<()> {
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
        let errors =
            (vb::two_run_relative_error(&first, &second, &all), vb::two_run_relative_error(&first, &second, &mask));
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

/// Baked against direct evaluation, without any jitter so that the difference is
/// the bake's alone (no sampling noise): one deterministic frame each.
fn bake_accuracy(names: &[String], backend: Backend, gpu: Option<&GpuContext>, width: u32, height: u32) -> Result<()> {
    println!("\nBaking against direct evaluation ({width}x{height}, pixel centres, no jitter):\n");
    println!("| preset | bake | ms/frame | direct ms/frame | RMSE | max abs | mean radiance |");
    println!("|---|---|---:|---:|---:|---:|---:|");
    for name in names {
        // The marcher's images (a volpath preset too): deterministic, so the
        // difference is the bake's.
        let fixed: Vec<String> = strings(&["render.jitter=false", "render.pixel_jitter=false"])
            .into_iter()
            .chain(marcher_overrides(name)?)
            .collect();
        let scene = preset_scene(name)?;
        if scene.render.bake_density == 0 && scene.render.bake_light == 0 {
            continue;
        }
        let direct_o: Vec<String> =
            fixed.iter().cloned().chain(["render.bake_density=0".into(), "render.bake_light=0".into()]).collect();
        let direct = volscope::load_preset(name, &direct_o)?;
        let baked = volscope::load_preset(name, &fixed)?;
        let time = |s: volscope::RenderScene| -> Result<_> {
            let mut r = backend::open(backend, gpu, Arc::new(s), ImageSize::new(width, height))?;
            let t = measure(r.as_mut(), 1)?;
            Ok((t.ms_per_frame(), t.image))
        };
        let (ms_b, img_b) = time(baked)?;
        let (ms_d, img_d) = time(direct)?;
        let d = compare(&img_b, &img_d);
        println!(
            "| {name} | density {}, light {} | {ms_b:.1} | {ms_d:.1} | {:.2e} | {:.2e} | {:.3} |",
            scene.render.bake_density, scene.render.bake_light, d.rmse, d.max_abs, d.reference_mean
        );
    }
    Ok(())
}
