//! `volscope bench`: frame times of presets, specialised against general kernels,
//! and the accuracy that baking costs, on the CPU or the GPU. Prints markdown
//! tables for README.
//!
//! On the GPU each configuration renders one warm-up frame (which compiles its
//! pipeline) and then `--frames` frames, one submission each, waited for; the
//! frame time is the median of the compute pass's timestamp queries where the
//! adapter has them, and the wall time (submit to completion) is shown beside it.

use anyhow::{Context, Result};
use clap::Args;
use std::sync::Arc;
use std::time::Instant;
use volscope::bench::{compare, time_frames};
use volscope::renderer::{KernelPath, Renderer};

/// Arguments of `volscope bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Presets to measure (default: all).
    #[arg(long = "preset", value_name = "NAME")]
    presets: Vec<String>,
    /// Image width (default 512; the GPU default measures 512x512 and 1920x1080).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: Option<u32>,
    /// Image height (default 512).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: Option<u32>,
    /// GPU: also measure the goal configuration (scratchapixel_noise with 128
    /// steps and 32 marched light steps, with the density baked and evaluated
    /// directly).
    #[arg(long)]
    goal: bool,
    /// Renderer to measure.
    #[arg(long, value_enum, default_value_t = super::Backend::Cpu)]
    backend: super::Backend,
    /// Timed frames per configuration (after one warm-up frame).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    frames: u32,
    /// Skip the general-kernel comparison.
    #[arg(long)]
    no_general: bool,
    /// Also measure the noise presets without baking (slow: direct fBm evaluation).
    #[arg(long)]
    bake_accuracy: bool,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let names: Vec<String> = if a.presets.is_empty() {
        volscope::presets::PRESETS.iter().map(|(n, _)| n.to_string()).collect()
    } else {
        a.presets.clone()
    };
    if a.backend == super::Backend::Gpu {
        let sizes = match (a.width, a.height) {
            (None, None) => vec![(512, 512), (1920, 1080)],
            (w, h) => vec![(w.unwrap_or(512), h.unwrap_or(512))],
        };
        return gpu_bench(&names, &sizes, a.frames, !a.no_general, a.goal);
    }
    let (width, height) = (a.width.unwrap_or(512), a.height.unwrap_or(512));
    let a = BenchArgs { width: Some(width), height: Some(height), ..a };
    println!("CPU: {} threads, {}x{}, {} timed frames each\n", rayon::current_num_threads(), width, height, a.frames);
    println!("| preset | prepare (ms) | ms/frame | M samples/s | general ms/frame | speed-up | max abs diff |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for name in &names {
        let start = Instant::now();
        let (_, built) = volscope::load_preset(name, &[]).with_context(|| format!("preset {name}"))?;
        let prepare_ms = start.elapsed().as_secs_f64() * 1e3;
        let scene = Arc::new(built);
        let fast = time_frames(scene.clone(), width, height, a.frames, KernelPath::Specialized);
        let general = if a.no_general {
            "-".to_owned()
        } else {
            let g = time_frames(scene.clone(), width, height, a.frames, KernelPath::General);
            let d = compare(&fast.image, &g.image);
            format!("{:.1} | {:.2}x | {:.1e}", g.ms_per_frame, g.ms_per_frame / fast.ms_per_frame, d.max_abs)
        };
        println!(
            "| {name} | {prepare_ms:.0} | {:.1} | {:.2} | {general} |",
            fast.ms_per_frame,
            fast.samples_per_sec / 1e6
        );
    }
    if a.bake_accuracy {
        bake_accuracy(&names, width.min(256), height.min(256))?;
    }
    Ok(())
}

/// Baked against direct evaluation, without any jitter so that the difference is
/// the bake's alone (no sampling noise): one deterministic frame each.
fn bake_accuracy(names: &[String], width: u32, height: u32) -> Result<()> {
    println!("\nBaking against direct evaluation ({width}x{height}, pixel centres, no jitter):\n");
    println!("| preset | bake | ms/frame | direct ms/frame | RMSE | max abs | mean radiance |");
    println!("|---|---|---:|---:|---:|---:|---:|");
    let fixed = ["render.jitter=false".to_owned(), "render.pixel_jitter=false".to_owned()];
    for name in names {
        let (scene, _) = volscope::load_preset(name, &[])?;
        if scene.render.bake_density == 0 && scene.render.bake_light == 0 {
            continue;
        }
        let direct_o: Vec<String> =
            fixed.iter().cloned().chain(["render.bake_density=0".into(), "render.bake_light=0".into()]).collect();
        let (_, direct) = volscope::load_preset(name, &direct_o)?;
        let (_, baked) = volscope::load_preset(name, &fixed)?;
        let time = |s: volscope::RenderScene| {
            let mut r = Renderer::new(Arc::new(s), width, height);
            let t = Instant::now();
            r.render_frame();
            (t.elapsed().as_secs_f64() * 1e3, r.image())
        };
        let (ms_b, img_b) = time(baked);
        let (ms_d, img_d) = time(direct);
        let d = compare(&img_b, &img_d);
        println!(
            "| {name} | density {}, light {} | {ms_b:.1} | {ms_d:.1} | {:.2e} | {:.2e} | {:.3} |",
            scene.render.bake_density, scene.render.bake_light, d.rmse, d.max_abs, d.reference_mean
        );
    }
    Ok(())
}

/// Median of `v` (sorted in place); 0 for none.
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// Frame times of one configuration on the GPU: (compile + first frame ms,
/// median GPU ms or None, median wall ms).
fn gpu_time(r: &mut volscope::gpu::GpuRenderer, path: KernelPath, frames: u32) -> Result<(f64, Option<f64>, f64)> {
    let start = Instant::now();
    r.set_path(path)?;
    r.time_frame()?;
    let first_ms = start.elapsed().as_secs_f64() * 1e3;
    let (mut gpu, mut wall) = (Vec::new(), Vec::new());
    for _ in 0..frames {
        let t = r.time_frame()?;
        wall.push(t.wall.as_secs_f64() * 1e3);
        if let Some(g) = t.gpu {
            gpu.push(g.as_secs_f64() * 1e3);
        }
    }
    let gpu_ms = (!gpu.is_empty()).then(|| median(&mut gpu));
    Ok((first_ms, gpu_ms, median(&mut wall)))
}

/// The GPU table: every preset at every size, plus the goal configuration.
fn gpu_bench(names: &[String], sizes: &[(u32, u32)], frames: u32, general: bool, goal_rows: bool) -> Result<()> {
    let ctx = super::gpu_context(true)?;
    println!(
        "GPU: {}, timestamps: {}, {frames} timed frames each (median)\n",
        ctx.describe(),
        if ctx.has_timestamps() { "yes" } else { "no (wall time only)" }
    );
    println!(
        "| scene | size | set-up incl. compile (ms) | first frame (ms) | GPU ms/frame | wall ms/frame | fps | general ms/frame | specialised speed-up |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|");
    let mut rows: Vec<(String, Vec<String>)> = names.iter().map(|n| (n.clone(), Vec::new())).collect();
    // The goal: the Scratchapixel noise scene, 128 steps, 32 marched light steps.
    let goal = ["render.steps=128", "render.light_steps=32", "render.bake_light=0"];
    if goal_rows {
        rows.push(("scratchapixel_noise".into(), goal.iter().map(|s| s.to_string()).collect()));
        rows.push((
            "scratchapixel_noise".into(),
            goal.iter().map(|s| s.to_string()).chain(["render.bake_density=0".to_string()]).collect(),
        ));
    }
    for (name, overrides) in &rows {
        let (_, built) = volscope::load_preset(name, overrides).with_context(|| format!("preset {name}"))?;
        let scene = Arc::new(built);
        let label = if overrides.is_empty() { name.clone() } else { format!("{name} ({})", overrides.join(", ")) };
        for &(w, h) in sizes {
            let t = Instant::now();
            let mut r = volscope::gpu::GpuRenderer::new(&ctx, scene.clone(), w, h)
                .with_context(|| format!("{label} at {w}x{h}"))?;
            let setup = t.elapsed().as_secs_f64() * 1e3;
            let (first, gpu, wall) = gpu_time(&mut r, KernelPath::Specialized, frames)?;
            let ms = gpu.unwrap_or(wall);
            let gpu_s = gpu.map_or("-".to_string(), |g| format!("{g:.2}"));
            let general_s = if general {
                let (_, g_gpu, g_wall) = gpu_time(&mut r, KernelPath::General, frames)?;
                let g = g_gpu.unwrap_or(g_wall);
                format!("{g:.2} | {:.2}x", g / ms)
            } else {
                "- | -".to_string()
            };
            println!(
                "| {label} | {w}x{h} | {setup:.0} | {first:.0} | {gpu_s} | {wall:.2} | {:.1} | {general_s} |",
                1e3 / ms
            );
        }
    }
    Ok(())
}
