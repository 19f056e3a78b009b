//! `volscope study`: the speed-against-accuracy sweep, or (`--extremes`) the
//! stability report.
//!
//! The sweep's rows are compared with the converged ray marcher, but for the
//! volpath bounce sweep, compared with volpath at 64 bounces (rendered only when
//! the sweep has such rows). On the GPU backend the volpath rows are left out,
//! with a note, when the GPU cannot render volpath.

use super::SceneArgs;
use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use volscope::output::write_atomically;
use volscope::render_scene::BakeCache;
use volscope::study::{self, Group, ReferenceKind, StudyOptions, extremes, plots};

/// Arguments of `volscope study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Folder for study.csv, study.md and the plots (default: study-NAME).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// A reduced sweep at lower resolution.
    #[arg(long)]
    quick: bool,
    /// Report stability at the extreme settings instead of sweeping.
    #[arg(long)]
    extremes: bool,
    /// Replace files a previous study left in DIR.
    #[arg(long)]
    force: bool,
    /// Image width (default 96, or 64 with --quick).
    #[arg(long, value_parser = clap::value_parser!(u32).range(4..=4096))]
    width: Option<u32>,
    /// Image height (default 96, or 64 with --quick).
    #[arg(long, value_parser = clap::value_parser!(u32).range(4..=4096))]
    height: Option<u32>,
    /// Frames of the reference (default 256, or 64 with --quick).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    reference_frames: Option<u32>,
    /// Backend the configurations are timed on (the reference always renders on
    /// the CPU).
    #[arg(long, default_value = "cpu", value_parser = super::parse_backend)]
    backend: volscope::backend::Backend,
}

const FILES: [&str; 7] = [
    "study.csv",
    "study.md",
    "error_vs_time.png",
    "error_vs_steps.png",
    "termination_bias.png",
    "time_to_1pct.png",
    "bounces.png",
];

/// Draws `chart` as PNG and writes it to `path` atomically.
fn write_plot(path: &Path, chart: &volscope::plot::Chart, overwrite: bool) -> Result<()> {
    let bytes = volscope::plot::png(chart).with_context(|| format!("drawing {}", path.display()))?;
    write_atomically(path, &bytes, overwrite).with_context(|| format!("writing {}", path.display()))
}

pub fn run(a: StudyArgs) -> Result<()> {
    let scene = a.scene.load(&[])?.scene;
    let source = a.scene.source()?;
    let (assets, name) = (source.assets(), source.short_name());
    if a.extremes {
        return run_extremes(&scene, &assets, &name, a.width.unwrap_or(24), a.height.unwrap_or(24));
    }
    let mut o = StudyOptions::new(a.quick);
    o.width = a.width.unwrap_or(o.width);
    o.height = a.height.unwrap_or(o.height);
    o.reference_frames = a.reference_frames.unwrap_or(o.reference_frames);
    o.gpu = super::context_for(a.backend, false)?;
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from(format!("study-{name}")));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    if !a.force
        && let Some(f) = FILES.iter().map(|f| dir.join(f)).find(|p| p.exists())
    {
        bail!("{} already exists; choose another --out or pass --force", f.display());
    }
    let mut configs = study::configs(&scene, o.quick);
    let mut cache = BakeCache::default();
    let mut notes = Vec::new();
    if let Some(ctx) = &o.gpu
        && configs.iter().any(|c| c.group.is_volpath())
    {
        let o1 = ["render.integrator=volpath".to_string(), "render.max_bounces=1".into()];
        let s = volscope::scene::load::apply_overrides(&scene, &o1)?;
        let built = std::sync::Arc::new(volscope::RenderScene::build_cached(&s, &assets, &mut cache)?);
        if let Err(e) = volscope::bench::check_volpath(volscope::backend::Backend::Gpu, Some(ctx), &built) {
            configs.retain(|c| !c.group.is_volpath());
            notes.push(format!("The volpath rows are left out: {e}."));
        }
    }
    let sweep = configs.iter().any(|c| c.group == Group::Bounces);
    let volpath_scene = scene.render.integrator == volscope::scene::IntegratorKind::Volpath;
    let bar = ProgressBar::new(configs.len() as u64 + 2 + sweep as u64 + volpath_scene as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("reference");
    let reference = study::reference(&scene, &assets, &o, &mut cache)?;
    bar.inc(1);
    let bounce_reference = if sweep {
        bar.set_message(format!("volpath reference ({} bounces)", study::BOUNCE_REFERENCE));
        let r = study::bounce_reference(&scene, &assets, &o, &mut cache)?;
        bar.inc(1);
        Some(r)
    } else {
        None
    };
    bar.set_message("convergence");
    let convergence = study::convergence(&scene, &assets, &o, &mut cache)?;
    bar.inc(1);
    let mut rows = Vec::new();
    for c in &configs {
        bar.set_message(c.label.clone());
        let against = match (c.group.reference(), &bounce_reference) {
            (ReferenceKind::Bounces, Some(b)) => b,
            _ => &reference,
        };
        rows.push(study::measure_config(&scene, &assets, c, &o, against, &mut cache)?);
        bar.inc(1);
    }
    bar.set_message("denoiser");
    let denoise = study::denoise_rows(&scene, &assets, &o, &mut cache)?;
    bar.set_message("octave preview");
    let octave_rows = study::octave_rows(&scene, &assets, &o, &mut cache)?;
    bar.inc(volpath_scene as u64);
    bar.finish_and_clear();

    let backend = match &o.gpu {
        Some(ctx) => format!("GPU backend ({})", ctx.describe()),
        None => format!("CPU backend ({} threads)", rayon::current_num_threads()),
    };
    let mut md = format!(
        "## {name}\n\n{}x{}, {} frames or {} s (at least {} frames) per configuration, timed on the {backend}.\n\n",
        o.width,
        o.height,
        o.frames,
        o.budget_secs,
        study::MIN_CURVE_FRAMES
    );
    for n in &notes {
        md += &format!("{n}\n\n");
    }
    md += &study::markdown(&rows, &reference, &o);
    let volpath = study::volpath_markdown(&rows);
    if !volpath.is_empty() {
        md += &format!("\n{volpath}");
    }
    if let Some(b) = &bounce_reference {
        md += &format!("\n{}", study::bounces_markdown(&rows, b, &o));
    }
    if let Some(d) = &denoise {
        md += &format!("\n{}", study::denoise_markdown(d));
    }
    if let Some(rows) = &octave_rows {
        md += &format!("\n{}", study::octave_markdown(rows, (o.width, o.height), o.frames));
    }
    md += "\nDeterministic convergence (pixel centres, no jitter):\n\n| quadrature | fitted order | steps: RMSE |\n|---|---:|---|\n";
    for c in &convergence {
        let pts: Vec<String> = c.points.iter().map(|(n, e)| format!("{n}: {e:.2e}")).collect();
        md += &format!("| {} | {:.2} | {} |\n", c.quadrature, c.order, pts.join(", "));
    }
    let front: Vec<String> = study::pareto_front(&rows).iter().map(|&i| rows[i].config.label.clone()).collect();
    md += &format!("\nPareto front (fastest for its error, after {} frames): {}.\n", o.frames, front.join("; "));
    let overwrite = a.force;
    write_atomically(&dir.join("study.md"), md.as_bytes(), overwrite)?;
    write_atomically(&dir.join("study.csv"), study::csv(&rows).as_bytes(), overwrite)?;
    let inputs = plots::RowsPlot { rows: &rows, reference: &reference, title: &name, frames: o.frames };
    write_plot(&dir.join("error_vs_time.png"), &plots::error_vs_time(&inputs), overwrite)?;
    write_plot(&dir.join("error_vs_steps.png"), &plots::error_vs_steps(&convergence, &name), overwrite)?;
    write_plot(&dir.join("termination_bias.png"), &plots::termination_bias(&inputs), overwrite)?;
    write_plot(&dir.join("time_to_1pct.png"), &plots::time_to(&inputs, study::TIME_TO_TARGETS[0]), overwrite)?;
    let mut written: Vec<&str> = FILES[..6].to_vec();
    if let Some(b) = &bounce_reference {
        write_plot(&dir.join("bounces.png"), &plots::bounces(&rows, b, &name), overwrite)?;
        written.push("bounces.png");
    }
    println!("{md}");
    eprintln!("wrote {} in {}", written.join(", "), dir.display());
    Ok(())
}

fn run_extremes(
    scene: &volscope::scene::Scene,
    assets: &volscope::AssetSource,
    name: &str,
    w: u32,
    h: u32,
) -> Result<()> {
    println!("## Extremes: {name} ({w}x{h}, pixel centres)\n");
    if scene.render.integrator == volscope::scene::IntegratorKind::Volpath {
        println!(
            "A volpath scene, rendered by volpath: the step and termination cases do not change its image, and \
             the bound and pure-absorption checks (single-sample marcher figures) do not apply.\n"
        );
    }
    println!("| case | NaN/Inf | negative | above bound | analytic deviation | max value | result |");
    println!("|---|---:|---:|---:|---:|---:|---|");
    let mut cache = BakeCache::default();
    let mut failed = 0;
    for c in extremes::cases() {
        let inputs = extremes::CaseInputs { scene, assets, case: &c, width: w, height: h };
        match extremes::run_case(&inputs, &mut cache) {
            Ok(r) => {
                let ok = r.passes();
                failed += !ok as u32;
                println!(
                    "| {} | {} | {} | {} | {} | {:.3e} | {} |",
                    r.label,
                    r.non_finite,
                    r.negative,
                    r.above_bound.map_or("n/a".into(), |n| n.to_string()),
                    r.analytic_deviation.map_or("n/a".into(), |d| format!("{d:.1e}")),
                    r.max_value,
                    if ok { "ok" } else { "FAIL" }
                );
            }
            Err(e) => {
                println!("| {} | refused: {e} | | | | | ok |", c.label);
            }
        }
    }
    if failed > 0 {
        bail!("{failed} extreme case(s) failed");
    }
    Ok(())
}
