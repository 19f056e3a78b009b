//! `volscope bench --playback`: the sequence playback table of
//! `volscope::bench::playback`, on the CPU and (with `--backend gpu`) the GPU.

use super::bench::BenchArgs;
use anyhow::{Context, Result};
use std::path::PathBuf;
use volscope::backend::{Backend, ImageSize};
use volscope::bench::playback;

pub fn run(a: &BenchArgs, res: u32, frames: u32) -> Result<()> {
    let size = ImageSize::new(a.width.unwrap_or(256), a.height.unwrap_or(256));
    let dir = PathBuf::from("target/playback-bench");
    eprintln!("simulating {frames} frames at {res} cells a side into {} (once)...", dir.display());
    let scene = playback::sequence_scene(&dir, res, frames).context("writing the benchmark's sequence")?;
    let budget = scene.animation.cache_mb * 1_000_000;
    let (cache, cost, mut bake) = playback::fill_cache(&scene, res, budget).context("loading the frames")?;
    let mut rows = Vec::new();
    let cpu =
        playback::play(&scene, &cache, &mut bake, Backend::Cpu, None, size).map_err(|e| anyhow::anyhow!("{e}"))?;
    rows.push(cpu);
    if a.backend == Backend::Gpu {
        let gpu = super::gpu_context(false)?;
        let row = playback::play(&scene, &cache, &mut bake, Backend::Gpu, Some(&gpu), size)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        rows.push(row);
    }
    println!("CPU: {} threads", rayon::current_num_threads());
    print!("{}", playback::playback_table(&cost, &rows, size));
    Ok(())
}
