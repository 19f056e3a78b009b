//! `volscope bench --ms-goals`: how soon a multiple-scattering cloud looks
//! right and is right, against a converged reference, raw and denoised side by
//! side (issue 24's goals).
//!
//! How it works: per scene (by default `ms_cloud`, `vdb_plume` with volpath and
//! 64 bounces, and `backlit_cloud`, at 512x512), a reference of two halves of
//! `--reference-frames` frames each, with seeds other than the measured run's,
//! read from `--reference-dir` when a file for the same scene, size and frames
//! is there (keyed by the preset's text and the overrides), else rendered and
//! written there (`volscope::bench::ms_goals`).
//! Then the scene as it is, frame after frame for the longest budget, the
//! accumulation kept after every frame; afterwards, for each budget (1, 2, 5
//! and 10 s), what is shown by then: the raw mean, and the denoised image made
//! from the last accumulation that, with the denoiser's own time, is ready by
//! then. Each is measured with `ErrorSplit` (error against the truth with the
//! reference's noise taken out, the bias of the mean, the rest).

use super::bench_volpath::VolpathArgs;
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use volscope::accumulator::Accumulator;
use volscope::backend::{self, ImageSize};
use volscope::bench::ms_goals::{ErrorSplit, Reference, State, at_budget, record_states};
use volscope::bench::signal_mask;
use volscope::gpu::GpuContext;
use volscope::limits::ORDER_DEFAULT;
use volscope::order_accumulator::{OrderAccumulator, medium_albedo};
use volscope::output::RgbImage;

/// The scenes measured by default: (preset, overrides).
pub const DEFAULT_SCENES: [(&str, &[&str]); 3] = [
    ("ms_cloud", &[]),
    ("vdb_plume", &["render.integrator=volpath", "render.max_bounces=64", "render.bake_light=0"]),
    ("backlit_cloud", &[]),
];
/// The budgets, seconds of rendering.
pub const BUDGETS_SECS: [f64; 4] = [1.0, 2.0, 5.0, 10.0];
/// The goals: (budget in seconds, largest error), and the largest bias of the
/// denoised mean.
pub const GOALS: [(f64, f64); 2] = [(2.0, 0.10), (10.0, 0.05)];
/// The largest |bias| of the denoised image's mean over the cloud.
pub const BIAS_GOAL: f64 = 0.01;
/// Seeds of the reference's halves: far from any preset's seed.
const REFERENCE_SEED: u32 = 0x5eed_0000;

/// What `bench --ms-goals` takes from the command line.
pub struct MsGoalsArgs<'a> {
    /// The common volpath arguments (backend, size, overrides).
    pub common: &'a VolpathArgs<'a>,
    /// `--preset`: the scenes instead of the default ones.
    pub presets: &'a [String],
    /// `--reference-frames`: frames of each half of the reference.
    pub reference_frames: u32,
    /// `--reference-dir`: where references are cached.
    pub reference_dir: PathBuf,
}

/// An image processed from an accumulation, with its name in the table.
pub struct Processor<'a> {
    /// Its name ("denoised").
    pub name: &'static str,
    /// Makes the image.
    pub run: Box<dyn Fn(&Accumulator) -> RgbImage + 'a>,
}

/// 64-bit FNV-1a of `text`: a stable key for the reference cache.
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// Prints the tables of every scene.
pub fn run(a: &MsGoalsArgs, processors: &[Processor], gpu: Option<&GpuContext>) -> Result<()> {
    let scenes: Vec<(String, Vec<String>)> = if a.presets.is_empty() {
        DEFAULT_SCENES.iter().map(|(n, o)| (n.to_string(), super::strings(o))).collect()
    } else {
        a.presets.iter().map(|n| (n.clone(), Vec::new())).collect()
    };
    let c = a.common;
    let size = ImageSize::new(c.width.unwrap_or(512), c.height.unwrap_or(512));
    println!(
        "{} backend, {}x{}; budgets {:?} s of rendering (the frames' own times); errors relative to the \
         reference's mean over the pixels that see the volume.\n",
        c.backend.label(),
        size.width,
        size.height,
        BUDGETS_SECS
    );
    let mut albedo_rows = Vec::new();
    for (name, mut overrides) in scenes {
        overrides.extend(c.overrides.iter().cloned());
        scene_rows(a, &name, &overrides, size, processors, gpu)?;
        albedo_rows.push(albedo_edit_row(&name, &overrides, size)?);
    }
    println!(
        "\nAlbedo edits (CPU): order layers 0..={ORDER_DEFAULT} and the rest kept beside {ALBEDO_FRAMES} frames; the \
         time to reweight them to the albedo times 0.98 (the image a drag shows at once; median of 5), and the \
         share of the light in the rest layer (orders above K, only approximately reweighted).\n"
    );
    println!("| scene | layers MB | reweight (ms) | light above order K |");
    println!("|---|---:|---:|---:|");
    for row in albedo_rows {
        println!("{row}");
    }
    Ok(())
}

/// Frames rendered with order layers for the albedo-edit row.
const ALBEDO_FRAMES: u32 = 4;

/// `name`'s albedo-edit row: layers' size, reweighting time, rest share.
fn albedo_edit_row(name: &str, overrides: &[String], size: ImageSize) -> Result<String> {
    let scene = Arc::new(volscope::load_preset(name, overrides).with_context(|| format!("preset {name}"))?);
    let mut r = volscope::backend::CpuRenderer::new(scene.clone(), size.width, size.height);
    r.set_orders(Some(ORDER_DEFAULT))?;
    backend::render_frames(&mut r, ALBEDO_FRAMES, |_| {})?;
    let Some(orders) = r.orders() else {
        return Ok(format!("| {name} | - | not volpath | - |"));
    };
    let from = medium_albedo(&scene.medium);
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            let _ = orders.reweighted(from, from * 0.98);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let bytes = size.pixels() as f64 * OrderAccumulator::bytes_per_pixel(ORDER_DEFAULT, orders.has_emission()) as f64;
    Ok(format!(
        "| {name} | {:.0} | {:.1} | {:.3} % |",
        bytes / 1e6,
        volscope::bench::median(&mut times),
        orders.rest_share() * 100.0
    ))
}

/// The reference of `name` with `overrides`: cached, or rendered and cached.
pub(super) fn reference(
    a: &MsGoalsArgs,
    name: &str,
    overrides: &[String],
    size: ImageSize,
    gpu: Option<&GpuContext>,
) -> Result<Reference> {
    // Keyed by the preset's text, not by the parsed scene, so that a new scene
    // key with a default (which changes no image) keeps the cache.
    let text = volscope::presets::preset_text(name)?;
    let key = fnv1a(&format!("{text}|{overrides:?}|{}|{:?}", a.reference_frames, a.common.backend));
    let path =
        a.reference_dir.join(format!("{name}-{}x{}-{}spp-{key:016x}.bin", size.width, size.height, a.reference_frames));
    if path.exists() {
        let r = Reference::load(&path, size.width, size.height)?;
        println!("\nreference: {} (cached)", path.display());
        return Ok(r);
    }
    let start = Instant::now();
    let mut halves = Vec::new();
    for half in 0..2u32 {
        let seeded: Vec<String> =
            overrides.iter().cloned().chain([format!("render.seed={}", REFERENCE_SEED + half)]).collect();
        let scene = Arc::new(volscope::load_preset(name, &seeded).with_context(|| format!("preset {name}"))?);
        let mut r = backend::open(a.common.backend, gpu, scene, size)?;
        backend::render_frames(r.as_mut(), a.reference_frames, |_| {})?;
        halves.push(r.mean()?);
    }
    let [half_a, half_b]: [RgbImage; 2] = halves.try_into().map_err(|_| anyhow::anyhow!("two halves"))?;
    let r = Reference { half_a, half_b, frames_per_half: a.reference_frames };
    r.save(&path)?;
    println!("\nreference: {} (rendered in {:.0} s)", path.display(), start.elapsed().as_secs_f64());
    Ok(r)
}

fn scene_rows(
    a: &MsGoalsArgs,
    name: &str,
    overrides: &[String],
    size: ImageSize,
    processors: &[Processor],
    gpu: Option<&GpuContext>,
) -> Result<()> {
    let label = if overrides.is_empty() { name.to_string() } else { format!("{name} ({})", overrides.join(", ")) };
    let reference = reference(a, name, overrides, size, gpu)?;
    let scene = Arc::new(volscope::load_preset(name, overrides).with_context(|| format!("preset {name}"))?);
    let mask = signal_mask(&scene, size);
    let noise = ErrorSplit::of(&reference.image(), &reference, &mask).map_or(f64::NAN, |e| e.reference_noise);
    println!(
        "\n**{label}**: reference {} spp ({} per half), its own relative noise {:.2} %.\n",
        2 * reference.frames_per_half,
        reference.frames_per_half,
        noise * 100.0
    );
    let mut r = backend::open(a.common.backend, gpu, scene, size)?;
    let longest = BUDGETS_SECS.iter().copied().fold(0.0, f64::max);
    let states = record_states(r.as_mut(), longest)?;
    println!(
        "| budget | shown | spp | rendered (s) | made in (ms) | error | bias of the mean | rest | measured RMSE | goal |"
    );
    println!("|---:|---|---:|---:|---:|---:|---:|---:|---:|---|");
    for budget in BUDGETS_SECS {
        row(budget, "raw", at_budget(&states, budget, |_| 0.0), 0.0, &reference, &mask, false, |s| {
            s.accumulator.mean()
        });
        for p in processors {
            // The processing time of each candidate, measured on it (the last
            // measured one is the chosen one).
            let mut made_secs = 0.0;
            let chosen = at_budget(&states, budget, |s| {
                let t = Instant::now();
                let _ = (p.run)(&s.accumulator);
                made_secs = t.elapsed().as_secs_f64();
                made_secs
            });
            row(budget, p.name, chosen, made_secs, &reference, &mask, true, |s| (p.run)(&s.accumulator));
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn row(
    budget: f64,
    shown: &str,
    state: Option<&State>,
    made_secs: f64,
    reference: &Reference,
    mask: &[bool],
    bias_goal: bool,
    image: impl Fn(&State) -> RgbImage,
) {
    let Some(s) = state else {
        println!("| {budget} s | {shown} | 0 | - | - | nothing shown yet | - | - | - | - |");
        return;
    };
    let Some(e) = ErrorSplit::of(&image(s), reference, mask) else {
        println!(
            "| {budget} s | {shown} | {} | {:.2} | - | no signal | - | - | - | - |",
            s.accumulator.frames(),
            s.render_secs
        );
        return;
    };
    let goal = GOALS.iter().find(|(b, _)| *b == budget).map(|(_, max)| {
        let met = e.error <= *max && (!bias_goal || e.bias.abs() <= BIAS_GOAL);
        let bias = if bias_goal { format!(", bias within ±{:.0} %", BIAS_GOAL * 100.0) } else { String::new() };
        format!("<= {:.0} %{bias}: {}", max * 100.0, if met { "met" } else { "**not met**" })
    });
    println!(
        "| {budget} s | {shown} | {} | {:.2} | {:.0} | {:.2} % | {:+.2} % | {:.2} % | {:.2} % | {} |",
        s.accumulator.frames(),
        s.render_secs,
        made_secs * 1e3,
        e.error * 100.0,
        e.bias * 100.0,
        e.rest * 100.0,
        e.measured_rmse * 100.0,
        goal.unwrap_or_else(|| "-".into())
    );
}
