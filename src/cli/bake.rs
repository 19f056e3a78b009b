//! `volscope bake`: write a scene's density into a Mitsuba `.vol` grid.

use super::SceneArgs;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use volscope::density::{bake_grid, bake_resolution, vol_file};

/// Arguments of `volscope bake`.
#[derive(Debug, Args)]
pub struct BakeArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output `.vol` file.
    #[arg(long, short, value_name = "FILE.vol")]
    out: PathBuf,
    /// Voxels along the longest axis of the volume's bounds.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(2..=1024))]
    res: u32,
    /// Replace FILE if it exists.
    #[arg(long)]
    force: bool,
}

pub fn run(a: BakeArgs) -> Result<()> {
    super::check_output(&a.out, a.force, Some("vol"))?;
    // Bake the procedural density itself, not a grid the scene may already bake to.
    // Nor a light bake, which only rendering uses.
    let built = a.scene.load(&[
        "render.bake_density=0".into(),
        "render.bake_light=0".into(),
        "render.auto_bake=false".into(),
    ])?;
    let (lo, hi) = built.shape.bounds();
    super::check_vol_size(bake_resolution(lo, hi, a.res), &format!("--res {}", a.res))?;
    let start = std::time::Instant::now();
    let grid = bake_grid(&built.medium.density, lo, hi, a.res);
    // The error names the file.
    vol_file::write_vol(&a.out, &grid, a.force)?;
    let r = grid.resolution();
    eprintln!(
        "wrote {} ({} x {} x {} voxels over {lo} .. {hi}, max density {:.3}) in {:.2} s",
        a.out.display(),
        r.x,
        r.y,
        r.z,
        grid.max_value(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
