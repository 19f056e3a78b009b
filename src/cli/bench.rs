//! `volscope bench`: frame times of presets on the CPU or the GPU, specialised
//! against general kernels, and the accuracy that baking costs; with `--volpath`
//! what volpath paths cost; with `--volpath-goals` the two volpath goals (time to
//! an error, noise after a time). Prints markdown tables for the docs.
//!
//! Each configuration goes through the one renderer interface: a warm-up frame
//! (which compiles the GPU pipeline), then `--frames` frames one at a time, each
//! waited for; the frame time is the median, of the compute pass's timestamp
//! queries where the GPU has them, else of the wall time (submit to completion).
//!
//! This file holds the arguments, the dispatch, the ray marcher's table, the
//! `--variant` table and the bake accuracy; the volpath rows and goals are in
//! `bench_volpath`, `--time-to-error` in `bench_tte`, `--ms-goals` in `bench_ms`,
//! `--octave-fit` and `--octave-preview` in `bench_octaves`, `--vdb` in `bench_vdb`,
//! `--smoke` in `volscope::bench::smoke`, `--playback` in `bench_playback`.

use super::bench_volpath::{self, VolpathArgs};
use super::{context_for, finite_f64, parse_backend, preset_scene, strings};
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use volscope::backend::{self, Backend, ImageSize};
use volscope::bench::{self as vb, measure};
use volscope::gpu::GpuContext;
use volscope::integrator::KernelPath;
use volscope::metrics::compare;
use volscope::scene::IntegratorKind;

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
    /// Measure this scene file, or a grid file (.vdb, .vol) as `volscope view`
    /// opens it, instead of presets: one row per --variant (default: the scene
    /// as it is), their frames alternating.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["presets", "goal", "volpath", "bake_accuracy", "vdb"])]
    scene: Option<PathBuf>,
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
    /// Frames of each half of the reference with --time-to-error (default 512)
    /// and --ms-goals (default 128).
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=1_000_000))]
    pub(super) reference_frames: Option<u32>,
    /// Instead of frame times, the multiple-scattering goals: the error against a
    /// converged reference after 1, 2, 5 and 10 s, raw and denoised, bias and
    /// noise apart (default scenes ms_cloud, vdb_plume with volpath, backlit_cloud,
    /// at 512x512).
    #[arg(long, conflicts_with_all = ["goal", "no_general", "bake_accuracy", "volpath", "no_marcher", "volpath_goals", "time_to_error", "vdb"])]
    ms_goals: bool,
    /// Instead of frame times, fit the ray marcher's octave constants (a, b, c)
    /// for N = 2, 3, 4 against volpath on the --ms-goals scenes, at 128x128
    /// against their 512x512 references (`bench_octaves`).
    #[arg(long, conflicts_with_all = ["goal", "no_general", "bake_accuracy", "volpath", "no_marcher", "volpath_goals", "time_to_error", "vdb", "ms_goals"])]
    octave_fit: bool,
    /// Instead of frame times, the octave preview against volpath at 512x512:
    /// bias, error and frame time per octave count, and against denoised
    /// volpath at equal time.
    #[arg(long, conflicts_with_all = ["goal", "no_general", "bake_accuracy", "volpath", "no_marcher", "volpath_goals", "time_to_error", "vdb", "ms_goals", "octave_fit"])]
    octave_preview: bool,
    /// Where --ms-goals caches its references (default target/ms-goals).
    #[arg(long, value_name = "DIR", requires = "ms_goals")]
    reference_dir: Option<PathBuf>,
    /// Instead of frame times, the smoke solver's ms per step (median of 12 after
    /// 24 warm-up steps) at 64^3 and 128^3, part by part, and its divergence.
    #[arg(long, conflicts_with_all = ["presets", "goal", "variants", "volpath", "volpath_goals", "time_to_error", "vdb", "ms_goals"])]
    smoke: bool,
    /// Grid sizes (cells a side) for --smoke.
    #[arg(long, value_name = "N", num_args = 1.., default_values_t = [64, 128], requires = "smoke")]
    smoke_res: Vec<u32>,
    /// Instead of frame times, how fast a simulated OpenVDB sequence plays from the
    /// viewer's frame cache (fps at --width x --height, default 256x256), on the CPU
    /// and, with --backend gpu, on the GPU too (the sequence is written once under
    /// target/playback-bench).
    #[arg(long, conflicts_with_all = ["presets", "goal", "variants", "volpath", "volpath_goals", "time_to_error", "vdb", "ms_goals", "smoke"])]
    playback: bool,
    /// Cells on the sequence's short sides for --playback (the tall side is 1.5x).
    #[arg(long, default_value_t = 128, value_parser = clap::value_parser!(u32).range(8..=256), requires = "playback")]
    playback_res: u32,
    /// Frames of the sequence for --playback.
    #[arg(long, default_value_t = 48, value_parser = clap::value_parser!(u32).range(2..=1000), requires = "playback")]
    playback_frames: u32,
}

fn positive_secs(s: &str) -> Result<f64, String> {
    let v = finite_f64(s)?;
    if v > 0.0 && v <= 86_400.0 { Ok(v) } else { Err(format!("{s} is not a number of seconds in (0, 86400]")) }
}

pub fn run(a: BenchArgs) -> Result<()> {
    if let Some(files) = &a.vdb {
        return super::bench_vdb::run(files);
    }
    if a.playback {
        return super::bench_playback::run(&a, a.playback_res, a.playback_frames);
    }
    if a.smoke {
        println!("CPU: {} threads; 24 warm-up steps, 12 timed (median)\n", rayon::current_num_threads());
        let rows = a.smoke_res.iter().map(|&r| vb::smoke::bench_smoke(r, 24, 12)).collect::<Result<Vec<_>, _>>()?;
        print!("{}", vb::smoke::smoke_table(&rows));
        return Ok(());
    }
    if let Some(v) = a.variants.iter().find(|v| v.trim() != "preset" && variant_overrides(v).is_empty()) {
        bail!("--variant {v:?} sets nothing; give KEY=VALUE overrides separated by ';', or `preset`");
    }
    let gpu = context_for(a.backend, true)?;
    let volpath = VolpathArgs {
        backend: a.backend,
        frames: a.frames,
        overrides: &a.overrides,
        count_paths: a.count_paths,
        width: a.width,
        height: a.height,
        goal_secs: a.goal_secs,
    };
    if a.volpath_goals {
        return bench_volpath::volpath_goals(&volpath, gpu.as_ref());
    }
    let ms = super::bench_ms::MsGoalsArgs {
        common: &volpath,
        presets: &a.presets,
        reference_frames: a.reference_frames.unwrap_or(128),
        reference_dir: a.reference_dir.clone().unwrap_or_else(|| PathBuf::from("target/ms-goals")),
    };
    if a.octave_fit {
        return super::bench_octaves::fit(&ms);
    }
    if a.octave_preview {
        return super::bench_octaves::preview(&ms);
    }
    if a.ms_goals {
        // The denoiser at its defaults: what the viewer shows for volpath.
        let settings = volscope::denoise::DenoiseSettings::default();
        let denoised = super::bench_ms::Processor {
            name: "denoised",
            run: Box::new(move |acc| volscope::denoise::denoise(acc, &settings)),
        };
        return super::bench_ms::run(&ms, &[denoised], gpu.as_ref());
    }
    if a.time_to_error {
        let tte = super::bench_tte::TimeToErrorArgs {
            overrides: &a.overrides,
            width: a.width,
            height: a.height,
            backend: a.backend,
            max_secs: a.max_secs,
            reference_frames: a.reference_frames.unwrap_or(512),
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
    if !a.variants.is_empty() || a.scene.is_some() {
        return variant_table(&a, &names, &sizes, gpu.as_ref());
    }
    if !a.no_marcher {
        marcher_table(&a, &names, &sizes, gpu.as_ref())?;
    }
    if a.volpath {
        bench_volpath::volpath_table(&volpath, &names, &sizes, gpu.as_ref())?;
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
    // --scene: that file alone, its variants (none given: the scene as it is).
    let as_is = vec!["preset".to_string()];
    let variants = if a.variants.is_empty() { &as_is } else { &a.variants };
    let file = a.scene.as_ref().map(|p| {
        let source = match volscope::grid_scene::GridFormat::of(p) {
            Some(_) => volscope::SceneSource::GridFile(p.clone()),
            None => volscope::SceneSource::File(p.clone()),
        };
        (p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned()), source)
    });
    let names = match &file {
        Some((label, _)) => std::slice::from_ref(label),
        None => names,
    };
    for name in names {
        let mut scenes = Vec::new();
        for variant in variants {
            let start = Instant::now();
            let built = match &file {
                Some((_, source)) => {
                    let overrides: Vec<String> =
                        a.overrides.iter().cloned().chain(variant_overrides(variant)).collect();
                    source.load(&overrides).with_context(|| format!("{}, variant {variant:?}", source.label()))?
                }
                None => {
                    let overrides: Vec<String> = marcher_overrides(name)?
                        .into_iter()
                        .chain(a.overrides.iter().cloned())
                        .chain(variant_overrides(variant))
                        .collect();
                    volscope::load_preset(name, &overrides)
                        .with_context(|| format!("preset {name}, variant {variant:?}"))?
                }
            };
            scenes.push((Arc::new(built), start.elapsed().as_secs_f64() * 1e3));
        }
        for &size in sizes {
            let mut renderers = Vec::new();
            let mut prepare = Vec::new();
            for ((scene, build_ms), variant) in scenes.iter().zip(variants) {
                let t = Instant::now();
                renderers.push(
                    backend::open(a.backend, gpu, scene.clone(), size)
                        .with_context(|| format!("{name}, variant {variant:?}, at {}x{}", size.width, size.height))?,
                );
                prepare.push(build_ms + t.elapsed().as_secs_f64() * 1e3);
            }
            let times = vb::measure_alternating(&mut renderers, a.frames)?;
            for ((variant, t), prepare_ms) in variants.iter().zip(times).zip(prepare) {
                println!(
                    "| {name} | {variant} | {}x{} | {prepare_ms:.0} | {:.2} | {:.2} |",
                    size.width, size.height, t.min_ms, t.median_ms
                );
            }
        }
    }
    Ok(())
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
