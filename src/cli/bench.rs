//! `volscope bench`: frame times of presets on the CPU or the GPU, specialised
//! against general kernels, and the accuracy that baking costs. Prints markdown
//! tables for README.
//!
//! Each configuration goes through the one renderer interface: a warm-up frame
//! (which compiles the GPU pipeline), then `--frames` frames one at a time, each
//! waited for; the frame time is the median, of the compute pass's timestamp
//! queries where the GPU has them, else of the wall time (submit to completion).

use super::{context_for, parse_backend};
use anyhow::{Context, Result};
use clap::Args;
use std::sync::Arc;
use std::time::Instant;
use volscope::backend::{self, Backend, ImageSize};
use volscope::bench::measure;
use volscope::integrator::KernelPath;
use volscope::metrics::compare;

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
    /// Also measure the goal configuration (scratchapixel_noise with 128 steps and
    /// 32 marched light steps, with the density baked and evaluated directly).
    #[arg(long)]
    goal: bool,
    /// Renderer to measure: cpu or gpu.
    #[arg(long, default_value = "cpu", value_parser = parse_backend)]
    backend: Backend,
    /// Timed frames per configuration (after one warm-up frame).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    frames: u32,
    /// Skip the general-kernel comparison.
    #[arg(long)]
    no_general: bool,
    /// Also measure the noise presets without baking (slow on the CPU: direct fBm
    /// evaluation), deterministically, against the baked image.
    #[arg(long)]
    bake_accuracy: bool,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let names: Vec<String> = if a.presets.is_empty() {
        volscope::presets::PRESETS.iter().map(|(n, _)| n.to_string()).collect()
    } else {
        a.presets.clone()
    };
    let sizes = match (a.width, a.height, a.backend) {
        (None, None, Backend::Gpu) => vec![ImageSize::new(512, 512), ImageSize::new(1920, 1080)],
        (w, h, _) => vec![ImageSize::new(w.unwrap_or(512), h.unwrap_or(512))],
    };
    let gpu = context_for(a.backend, true)?;
    match &gpu {
        Some(ctx) => println!(
            "GPU: {}, timestamps: {}, {} timed frames each (median)\n",
            ctx.describe(),
            if ctx.has_timestamps() { "yes" } else { "no (wall time only)" },
            a.frames
        ),
        None => println!("CPU: {} threads, {} timed frames each (median)\n", rayon::current_num_threads(), a.frames),
    }
    println!(
        "| scene | size | prepare (ms) | first frame (ms) | ms/frame | wall ms/frame | M samples/s | fps | general ms/frame | specialised speed-up | max abs diff |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut rows: Vec<(String, Vec<String>)> = names.iter().map(|n| (n.clone(), Vec::new())).collect();
    // The GPU issue's goal: the Scratchapixel noise scene, 128 steps, 32 marched light steps.
    let goal = ["render.steps=128", "render.light_steps=32", "render.bake_light=0"];
    if a.goal {
        rows.push(("scratchapixel_noise".into(), goal.iter().map(|s| s.to_string()).collect()));
        rows.push((
            "scratchapixel_noise".into(),
            goal.iter().map(|s| s.to_string()).chain(["render.bake_density=0".to_string()]).collect(),
        ));
    }
    for (name, overrides) in &rows {
        let start = Instant::now();
        let built = volscope::load_preset(name, overrides).with_context(|| format!("preset {name}"))?.built;
        let build_ms = start.elapsed().as_secs_f64() * 1e3;
        let scene = Arc::new(built);
        let label = if overrides.is_empty() { name.clone() } else { format!("{name} ({})", overrides.join(", ")) };
        for &size in &sizes {
            let t = Instant::now();
            let mut r = backend::open(a.backend, gpu.as_ref(), scene.clone(), size)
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
    if a.bake_accuracy {
        let size = sizes[0];
        bake_accuracy(&names, a.backend, gpu.as_ref(), size.width.min(256), size.height.min(256))?;
    }
    Ok(())
}

/// Baked against direct evaluation, without any jitter so that the difference is
/// the bake's alone (no sampling noise): one deterministic frame each.
fn bake_accuracy(
    names: &[String],
    backend: Backend,
    gpu: Option<&volscope::gpu::GpuContext>,
    width: u32,
    height: u32,
) -> Result<()> {
    println!("\nBaking against direct evaluation ({width}x{height}, pixel centres, no jitter):\n");
    println!("| preset | bake | ms/frame | direct ms/frame | RMSE | max abs | mean radiance |");
    println!("|---|---|---:|---:|---:|---:|---:|");
    let fixed = ["render.jitter=false".to_owned(), "render.pixel_jitter=false".to_owned()];
    for name in names {
        let scene = volscope::load_preset(name, &[])?.scene;
        if scene.render.bake_density == 0 && scene.render.bake_light == 0 {
            continue;
        }
        let direct_o: Vec<String> =
            fixed.iter().cloned().chain(["render.bake_density=0".into(), "render.bake_light=0".into()]).collect();
        let direct = volscope::load_preset(name, &direct_o)?.built;
        let baked = volscope::load_preset(name, &fixed)?.built;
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
