//! `volscope simulate SCENE --frames N --out DIR/`: runs a smoke scene's solver
//! headless and writes an OpenVDB sequence other tools read, and a scene that
//! plays it.
//!
//! How it works: the scene's `medium.density` must be a smoke table; its volume
//! box is the simulation's. Frame n (1..=N) is the state after n steps. Each frame
//! is a file `DIR/smoke_####.vdb` (or the pattern `--out` names) holding the
//! float grids `density` and `temperature` (kelvin) and the vec3 grid `velocity`
//! (world units per second, at the cell centres), active where the density is
//! not zero, with the transform that puts voxel (i, j, k)'s centre at cell
//! (i, j, k)'s centre in the scene (scene conventions, "Simulation output").
//! With `--steps-per-frame K`, frame n is the state after n K steps.
//! Beside them goes `smoke.toml`: the same camera, light and medium, its density
//! the written sequence. Every output is checked before the first step: one that
//! exists stops the run (without `--force`), so nothing the user had is lost;
//! each file is written whole or not at all.

use super::SceneArgs;
use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use volscope::scene::{DensityDesc, ShapeKind, VdbDesc};
use volscope::sequence::pattern::FramePattern;
use volscope::sequence::write::write_smoke_frame;
use volscope::smoke::Smoke;
use volscope::vdb::write::{WriteCompression, WriteOptions};

/// The most frames one run writes (at 24 fps, almost seven minutes).
const MAX_FRAMES: u32 = 10_000;

/// Arguments of `volscope simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Frames to write: 1..=N, frame n being the state after n solver steps (times --steps-per-frame).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_FRAMES as i64))]
    frames: u32,
    /// A folder (created if missing) for smoke_####.vdb and smoke.toml, or a
    /// pattern such as out/plume_####.vdb.
    #[arg(long, short, value_name = "DIR")]
    out: PathBuf,
    /// Solver steps between written frames (frame n is then the state after n x K steps).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    steps_per_frame: u32,
    /// Voxels whose density is below this are written inactive (density 0): smaller,
    /// sparser files at the cost of the faintest wisps; default 0 (every voxel with smoke).
    #[arg(long, default_value_t = 0.0, value_parser = min_density)]
    min_density: f64,
    /// Store voxels uncompressed (larger files, faster to write and read) instead of zlib.
    #[arg(long)]
    raw: bool,
    /// Replace outputs that exist (otherwise an existing file stops the run before it starts).
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Parses `--min-density`: finite and >= 0.
fn min_density(s: &str) -> Result<f64, String> {
    let v = super::finite_f64(s)?;
    if v < 0.0 {
        return Err(format!("{v}: give a density >= 0"));
    }
    Ok(v)
}

/// Where the frames and the scene go.
struct Outputs {
    pattern: FramePattern,
    scene: PathBuf,
}

fn outputs(a: &SimulateArgs) -> Result<Outputs> {
    let out = a.out.to_string_lossy().into_owned();
    let pattern = match FramePattern::parse(&out).map_err(|e| anyhow::anyhow!("--out: {e}"))? {
        Some(p) => p,
        None => {
            if a.out.exists() && !a.out.is_dir() {
                bail!("--out {out:?} is a file: give a folder or a pattern such as out/smoke_####.vdb");
            }
            let dir = a.out.join("smoke_####.vdb");
            FramePattern::parse(&dir.to_string_lossy()).ok().flatten().context("the frame pattern in --out")?
        }
    };
    if !pattern.suffix.to_ascii_lowercase().ends_with(".vdb") {
        bail!("--out {out:?}: the frames are OpenVDB files: end the pattern in .vdb");
    }
    let folder = PathBuf::from(if pattern.folder().is_empty() { "." } else { pattern.folder() });
    std::fs::create_dir_all(&folder).with_context(|| format!("creating the folder {}", folder.display()))?;
    let stem =
        pattern.prefix[pattern.prefix.rfind(['/', '\\']).map_or(0, |i| i + 1)..].trim_end_matches(['_', '.', '-']);
    let scene = folder.join(format!("{}.toml", if stem.is_empty() { "sequence" } else { stem }));
    Ok(Outputs { pattern, scene })
}

pub fn run(a: SimulateArgs) -> Result<()> {
    let source = a.scene.source()?;
    let scene = source.describe(&a.scene.overrides).with_context(|| format!("loading {}", source.label()))?;
    let DensityDesc::Smoke(desc) = &scene.medium.density else {
        bail!("{}: medium.density is not a smoke simulation ({{ kind = \"smoke\", ... }})", source.label());
    };
    // The box as the renderer builds it, checked and validated the same way.
    let built_shape = volscope::render_scene::build_shape(&scene, None)?;
    let volscope::shape::Shape::Box { min, max } = built_shape else {
        bail!("a smoke simulation fills a box: give volume.shape = \"box\" with volume.min and volume.max");
    };
    desc.validate(min.as_dvec3().to_array(), max.as_dvec3().to_array())?;
    let out = outputs(&a)?;
    let frames: Vec<PathBuf> = (1..=a.frames as i64).map(|f| PathBuf::from(out.pattern.path_for(f))).collect();
    let existing: Vec<&Path> =
        frames.iter().map(PathBuf::as_path).chain([out.scene.as_path()]).filter(|p| p.exists()).collect();
    if !a.force && !existing.is_empty() {
        let shown: Vec<String> = existing.iter().take(3).map(|p| p.display().to_string()).collect();
        bail!(
            "{} of the outputs already exist ({}{}); choose another --out or pass --force to replace them",
            existing.len(),
            shown.join(", "),
            if existing.len() > 3 { ", ..." } else { "" }
        );
    }

    let mut sim = Smoke::new(desc, min, max)?;
    let res = sim.resolution();
    let options = WriteOptions {
        compression: if a.raw { WriteCompression::None } else { WriteCompression::Zlib },
        overwrite: a.force,
    };
    let bar = if a.quiet { ProgressBar::hidden() } else { ProgressBar::new(a.frames as u64) };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} frame {pos}/{len}  {msg}  eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = std::time::Instant::now();
    let (mut step_ms, mut worst_divergence) = (0.0, 0.0f64);
    for path in &frames {
        let mut stats = sim.step();
        step_ms += stats.total_ms();
        worst_divergence = worst_divergence.max(f64::from(stats.projection.relative_divergence));
        for _ in 1..a.steps_per_frame {
            stats = sim.step();
            step_ms += stats.total_ms();
            worst_divergence = worst_divergence.max(f64::from(stats.projection.relative_divergence));
        }
        write_smoke_frame(&sim, min, max, path, options, a.min_density as f32)
            .with_context(|| format!("writing {}", path.display()))?;
        bar.set_message(format!(
            "{:.0} ms a step, divergence {:.1e}",
            stats.total_ms(),
            stats.projection.relative_divergence
        ));
        bar.inc(1);
    }
    bar.finish_and_clear();
    write_scene(&scene, &out, a.frames, a.force)?;
    if !a.quiet {
        eprintln!(
            "wrote {} frames of {}x{}x{} to {} and {} in {:.1} s ({:.0} ms a solver step; largest relative divergence {:.1e})",
            a.frames,
            res.x,
            res.y,
            res.z,
            out.pattern,
            out.scene.display(),
            start.elapsed().as_secs_f64(),
            step_ms / (a.frames as f64 * a.steps_per_frame as f64),
            worst_divergence
        );
    }
    Ok(())
}

/// The scene that plays the written sequence: `scene` with its density the files.
fn write_scene(scene: &volscope::scene::Scene, out: &Outputs, frames: u32, force: bool) -> Result<()> {
    let mut s = scene.clone();
    let name = &out.pattern.written[out.pattern.prefix.rfind(['/', '\\']).map_or(0, |i| i + 1)..];
    s.medium.density = DensityDesc::Vdb(VdbDesc {
        path: name.to_owned(),
        grid: Some("density".into()),
        scale: 1.0,
        transform: None,
        up: Default::default(),
        fit: false,
    });
    s.volume.shape = Some(ShapeKind::Box);
    s.animation.first = Some(1);
    s.animation.last = Some(frames as i64);
    s.animation.frame = None;
    let text = format!(
        "# Written by volscope simulate: plays {} (frames 1 to {frames}).\n{}",
        out.pattern,
        s.to_toml().context("writing the sequence's scene")?
    );
    volscope::output::write_atomically(&out.scene, text.as_bytes(), force)
        .with_context(|| format!("writing {}", out.scene.display()))?;
    Ok(())
}
