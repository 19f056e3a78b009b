//! `volscope bench`: frame times of presets, specialised against general kernels,
//! and the accuracy that baking costs. Prints markdown tables for README.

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
    /// Image width.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: u32,
    /// Image height.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: u32,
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
    println!(
        "CPU: {} threads, {}x{}, {} timed frames each\n",
        rayon::current_num_threads(),
        a.width,
        a.height,
        a.frames
    );
    println!("| preset | prepare (ms) | ms/frame | M samples/s | general ms/frame | speed-up | max abs diff |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for name in &names {
        let start = Instant::now();
        let (_, built) = volscope::load_preset(name, &[]).with_context(|| format!("preset {name}"))?;
        let prepare_ms = start.elapsed().as_secs_f64() * 1e3;
        let scene = Arc::new(built);
        let fast = time_frames(scene.clone(), a.width, a.height, a.frames, KernelPath::Specialized);
        let general = if a.no_general {
            "-".to_owned()
        } else {
            let g = time_frames(scene.clone(), a.width, a.height, a.frames, KernelPath::General);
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
        bake_accuracy(&names, a.width.min(256), a.height.min(256))?;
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
