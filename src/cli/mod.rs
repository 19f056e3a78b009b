//! Command-line interface: argument definitions and dispatch.

mod bake;
mod bench;
mod bench_ms;
mod bench_octaves;
mod bench_playback;
mod bench_tte;
mod bench_vdb;
mod bench_volpath;
mod lesson;
mod render;
mod render_frames;
mod simulate;
mod study;
mod vdb;
mod view;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use volscope::SceneSource;
use volscope::backend::Backend;

/// volscope: physically based volume rendering of participating media.
#[derive(Debug, Parser)]
#[command(version, about)]
pub struct Cli {
    /// Without a command, the viewer opens on the default preset.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Open the interactive viewer (the default without a command).
    View(view::ViewArgs),
    /// Open the viewer on a guided lesson N (without N, on the list of lessons).
    Lesson(lesson::LessonArgs),
    /// Render a scene headless to EXR (linear radiance) or PNG (display-referred).
    Render(render::RenderArgs),
    /// Run a smoke scene's solver headless and write its frames as an OpenVDB sequence.
    Simulate(simulate::SimulateArgs),
    /// Bake a scene's density (procedural noise, or any density) into a .vol grid.
    Bake(bake::BakeArgs),
    /// Measure frame time and samples per second of presets or a scene.
    Bench(bench::BenchArgs),
    /// Measure speed against accuracy (or, with --extremes, stability) of a scene.
    Study(study::StudyArgs),
    /// List the grids of an OpenVDB file: type, voxels, bounds, value range, transform.
    Info(vdb::InfoArgs),
    /// Convert a float grid of an OpenVDB file into a Mitsuba .vol grid.
    Convert(vdb::ConvertArgs),
    /// List the embedded presets, or print one as TOML.
    Presets {
        /// Print this preset's TOML instead of listing names.
        #[arg(long, value_name = "NAME")]
        show: Option<String>,
    },
}

/// Which scene a command works on: a file or an embedded preset, plus overrides.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// Scene file (TOML; grid paths in it are relative to its folder), or a grid
    /// file (.vdb, .vol) rendered by a scene of its own (the volume fitted to the grid).
    #[arg(value_name = "SCENE.toml", conflicts_with = "preset", required_unless_present = "preset")]
    pub(super) scene: Option<PathBuf>,
    /// An embedded preset instead of a file (see `volscope presets`).
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// Override any scene key, e.g. `--set medium.sigma_a=0.3 --set render.march=backward`.
    /// VALUE is TOML (numbers, [r, g, b], true, { kind = "noise" }) or a bare word.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(super) overrides: Vec<String>,
}

impl SceneArgs {
    /// The scene file, or the preset.
    pub(super) fn source(&self) -> Result<SceneSource> {
        match (&self.scene, &self.preset) {
            // A grid file renders through the scene made for it; anything else is read as TOML.
            (Some(path), _) if volscope::grid_scene::GridFormat::of(path).is_some() => {
                Ok(SceneSource::GridFile(path.clone()))
            }
            (Some(path), _) => Ok(SceneSource::File(path.clone())),
            (None, Some(name)) => Ok(SceneSource::preset(name)),
            (None, None) => anyhow::bail!("give a scene file or --preset NAME"),
        }
    }

    /// Loads, overrides and builds the scene; prints its warnings.
    fn load(&self, extra: &[String]) -> Result<volscope::RenderScene> {
        let overrides: Vec<String> = self.overrides.iter().chain(extra).cloned().collect();
        let source = self.source()?;
        let built = source.load(&overrides).with_context(|| format!("loading {}", source.label()))?;
        if let Some(r) = &built.density_report {
            eprintln!("{r}");
        }
        if let (SceneSource::GridFile(_), Some(volscope::scene::EmissionDesc::Blackbody(b))) =
            (&source, &built.scene.medium.emission)
        {
            // The grid roles guessed from the names (vdb::roles) chose this.
            eprintln!(
                "emission guessed from the grid names: blackbody from {:?}, T = (value - {}) * {} K, intensity {}",
                b.grid, b.offset, b.scale, b.intensity
            );
        }
        for w in built.scene.warnings().into_iter().chain(built.warnings()) {
            eprintln!("volscope: warning: {w}");
        }
        Ok(built)
    }
}

/// Refuses, before any work is spent, an output that would fail at the end:
/// an existing `out` without `force`, a missing folder, or (with `extension`)
/// another extension than the one the command writes.
pub fn check_output(out: &std::path::Path, force: bool, extension: Option<&str>) -> Result<()> {
    if let Some(want) = extension {
        let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !ext.eq_ignore_ascii_case(want) {
            anyhow::bail!("{}: the output must be a .{want} file", out.display());
        }
    }
    if out.exists() && !force {
        anyhow::bail!("{} already exists; choose another name or pass --force to replace it", out.display());
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty() && !d.is_dir()) {
        anyhow::bail!("output folder {} does not exist", dir.display());
    }
    Ok(())
}

/// Refuses a grid of `res` voxels that volscope's own `.vol` reader would not
/// load back ([`vol_file::check_size`](volscope::density::vol_file::check_size)).
pub fn check_vol_size(res: glam::UVec3, what: &str) -> Result<()> {
    volscope::density::vol_file::check_size(res.x, res.y, res.z).with_context(|| {
        format!(
            "{what}: {} x {} x {} voxels is more than a .vol grid may hold; pass a smaller --res",
            res.x, res.y, res.z
        )
    })?;
    Ok(())
}

/// Parses `--backend cpu|gpu` into the library's one [`Backend`].
pub fn parse_backend(s: &str) -> Result<Backend, String> {
    s.parse()
}

/// The GPU context `backend` needs: a headless one for the GPU (the adapter named
/// on stderr unless `quiet`), none for the CPU.
pub fn context_for(backend: Backend, quiet: bool) -> Result<Option<volscope::gpu::GpuContext>> {
    Ok(match backend {
        Backend::Cpu => None,
        Backend::Gpu => Some(gpu_context(quiet)?),
    })
}

/// A headless GPU context, with the adapter named on stderr.
pub fn gpu_context(quiet: bool) -> Result<volscope::gpu::GpuContext> {
    let ctx = volscope::gpu::GpuContext::new_headless().context("--backend gpu")?;
    if !quiet {
        eprintln!("volscope: GPU backend on {}", ctx.describe());
    }
    Ok(ctx)
}

/// Parses a finite f64 (clap's own parser accepts NaN and inf).
pub fn finite_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|e| format!("{s:?} is not a number: {e}"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("{s} is not a finite number")) }
}

/// A clap parser for `--exposure`: a finite number of stops in the range scene
/// validation accepts for `display.exposure`, so the flag is refused by its own
/// name before any work starts.
pub fn exposure_stops(s: &str) -> Result<f64, String> {
    let v = finite_f64(s)?;
    let range = &volscope::limits::EXPOSURE_STOPS;
    if range.contains(&v) {
        Ok(v)
    } else {
        Err(format!("must lie in [{}, {}] stops (it sets display.exposure)", range.start(), range.end()))
    }
}

/// A preset's own scene description (not built: no bakes).
pub fn preset_scene(name: &str) -> Result<volscope::scene::Scene> {
    volscope::SceneSource::preset(name).describe(&[]).with_context(|| format!("preset {name}"))
}

/// The strings of `v`, owned (override lists).
pub fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    // No command at all: the viewer on the default scene, with the welcome.
    match cli.command.unwrap_or(Command::View(view::ViewArgs { welcome: true, ..Default::default() })) {
        Command::View(a) => view::run(a),
        Command::Lesson(a) => lesson::run(a),
        Command::Render(a) => render::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Bake(a) => bake::run(a),
        Command::Info(a) => vdb::info(a),
        Command::Convert(a) => vdb::convert(a),
        Command::Bench(a) => bench::run(a),
        Command::Study(a) => study::run(a),
        Command::Presets { show: None } => {
            for (name, text) in volscope::presets::PRESETS {
                let about = text.lines().next().unwrap_or("").trim_start_matches('#').trim();
                println!("{name:28} {about}");
            }
            Ok(())
        }
        Command::Presets { show: Some(name) } => {
            print!("{}", volscope::presets::preset_text(&name)?);
            Ok(())
        }
    }
}
