//! `volscope bench --octave-fit` and `--octave-preview`: the ray marcher's
//! octave constants fitted against volpath, and whether the octave preview
//! beats denoised volpath at equal time while a slider is held.
//!
//! How it works: both read the `--ms-goals` references of the three default
//! scenes at 512x512 (cached under `--reference-dir`, rendered there when
//! missing; `bench_ms`), and each scene's octave preview
//! (`octave_preview_of`). `--octave-fit` downsamples the reference 4x per axis
//! to 128x128 (each half box-filtered: its noise falls 4x) and walks
//! `FitGrid::standard` (`volscope::bench::octave_fit`), printing per N the joint
//! best constants (least RMS of the three presets' errors) with each preset's
//! error, and each preset's own best. `--octave-preview` prints at 512x512 the
//! study's rows (N = 1 and each fitted N: bias, error, ms per frame) and the
//! decision table: the error of the octave preview in the time of one frame
//! (at 512 and at the viewer's quarter size, 128, shown enlarged), of today's
//! preview (one volpath frame at 128 with the viewer's preview bakes), and of
//! denoised volpath at 512 after each budget.

use super::bench_ms::{DEFAULT_SCENES, MsGoalsArgs};
use anyhow::{Context, Result};
use std::sync::Arc;
use volscope::backend::{self, ImageSize};
use volscope::bench::ms_goals::{ErrorSplit, Reference, at_budget, record_states};
use volscope::bench::octave_fit::{self as of, FitGrid, FitTarget};
use volscope::bench::signal_mask;
use volscope::integrator::ray_march::octaves::{FITTED, FITTED_COUNT, octave_preview_of};
use volscope::render_scene::{BakeCache, RenderScene};
use volscope::scene::Scene;
use volscope::study::octave_rows::{octave_markdown, octave_row, row_settings};
use volscope::{AssetSource, SceneSource};

/// The fit's size is the reference's divided by this per axis.
const FIT_DIVISOR: u32 = 4;
/// Frames per fit render: the marcher's jitter averaged over 4 frames leaves
/// its noise far below the bias fitted (measured: the fitted error moves by
/// less than 0.1 point between 4 and 8 frames).
const FIT_FRAMES: u32 = 4;
/// The viewer's preview divisor (`viewer::messages::PREVIEW_DIVISOR`) and
/// bake caps (`viewer::worker`), as today's preview renders.
const VIEWER_DIVISOR: u32 = 4;
const VIEWER_BAKES: [&str; 2] = ["render.bake_density=64", "render.bake_light=32"];
/// Budgets of denoised volpath in the decision table, milliseconds.
const BUDGETS_MS: [f64; 6] = [50.0, 100.0, 250.0, 500.0, 1000.0, 2000.0];

/// One default scene: its description, assets, reference and built scene.
struct Loaded {
    name: String,
    scene: Scene,
    assets: AssetSource,
    reference: Reference,
    built: RenderScene,
}

fn load_all(a: &MsGoalsArgs, size: ImageSize) -> Result<Vec<Loaded>> {
    DEFAULT_SCENES
        .iter()
        .map(|(name, o)| {
            let overrides = super::strings(o);
            let reference = super::bench_ms::reference(a, name, &overrides, size, None)?;
            let source = SceneSource::preset(name);
            let scene = source.describe(&overrides).with_context(|| format!("preset {name}"))?;
            let assets = source.assets();
            let built = RenderScene::build(&scene, &assets)?;
            Ok(Loaded { name: name.to_string(), scene, assets, reference, built })
        })
        .collect()
}

/// `bench --octave-fit`.
pub fn fit(a: &MsGoalsArgs) -> Result<()> {
    let size = ImageSize::new(512, 512);
    let loaded = load_all(a, size)?;
    let fit_size = ImageSize::new(size.width / FIT_DIVISOR, size.height / FIT_DIVISOR);
    let targets: Vec<FitTarget> = loaded
        .iter()
        .map(|l| FitTarget {
            name: l.name.clone(),
            scene: octave_preview_of(&l.scene),
            assets: l.assets.clone(),
            reference: of::downsample_reference(&l.reference, FIT_DIVISOR),
            mask: signal_mask(&l.built, fit_size),
        })
        .collect();
    let grid = FitGrid::standard(FIT_FRAMES);
    let list = |v: &[f32]| v.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", ");
    println!(
        "\nOctave fit at {}x{} (the 512x512 references box-filtered {FIT_DIVISOR}x per axis), {FIT_FRAMES} frames \
         per render; a in {{{}}}, b in {{{}}}, c in {{{}}}; error: relative RMSE against volpath, its noise \
         subtracted.\n",
        fit_size.width,
        fit_size.height,
        list(&grid.a),
        list(&grid.b),
        list(&grid.c)
    );
    for t in &targets {
        let e = ErrorSplit::of(&t.reference.image(), &t.reference, &t.mask);
        println!(
            "{}: reference noise at the fit's size {:.2} %",
            t.name,
            e.map_or(f64::NAN, |e| e.reference_noise * 100.0)
        );
    }
    let start = std::time::Instant::now();
    let points = of::grid_search(&targets, &grid, |done, total| {
        eprint!("\r(b, c) {done}/{total}, {:.0} s", start.elapsed().as_secs_f64());
    })?;
    eprintln!();
    let names: Vec<&str> = targets.iter().map(|t| t.name.as_str()).collect();
    println!("\n**Joint fit** (least RMS of the three errors):\n");
    println!("| N | a | b | c | joint error | {} |", names.join(" | "));
    println!("|---:|---:|---:|---:|---:|{}", "---:|".repeat(names.len()));
    for &n in &grid.counts {
        if let Some(p) = of::best(&points, n, |p| p.joint_error()) {
            let per: Vec<String> =
                p.splits.iter().map(|s| format!("{:.2} % (bias {:+.2} %)", s.error * 100.0, s.bias * 100.0)).collect();
            println!(
                "| {n} | {:.2} | {:.2} | {:.2} | {:.2} % | {} |",
                p.a,
                p.b,
                p.c,
                p.joint_error() * 100.0,
                per.join(" | ")
            );
        }
    }
    println!("\n**Per-preset fit** (each preset's own best, and its error with the joint constants):\n");
    println!("| preset | N | a | b | c | own best error | with the joint constants |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (k, name) in names.iter().enumerate() {
        for &n in &grid.counts {
            let own = of::best(&points, n, |p| p.splits.get(k).map_or(f64::INFINITY, |s| s.error));
            let joint = of::best(&points, n, |p| p.joint_error()).and_then(|p| p.splits.get(k));
            if let (Some(p), Some(j)) = (own, joint) {
                let e = p.splits.get(k).map_or(f64::NAN, |s| s.error);
                println!(
                    "| {name} | {n} | {:.2} | {:.2} | {:.2} | {:.2} % | {:.2} % |",
                    p.a,
                    p.b,
                    p.c,
                    e * 100.0,
                    j.error * 100.0
                );
            }
        }
    }
    println!("\nfit took {:.0} s", start.elapsed().as_secs_f64());
    Ok(())
}

/// `img` against `l`'s reference, shown at 512 after enlarging by `factor`.
fn split(l: &Loaded, img: &volscope::output::RgbImage, factor: u32, mask: &[bool]) -> String {
    let img = if factor > 1 { of::upsample(img, factor) } else { img.clone() };
    ErrorSplit::of(&img, &l.reference, mask)
        .map_or("no signal".into(), |e| format!("{:.2} % | {:+.2} %", e.error * 100.0, e.bias * 100.0))
}

/// One frame of `scene` at `size` after a warm-up frame: (ms, image).
fn one_frame(scene: RenderScene, size: ImageSize) -> Result<(f64, volscope::output::RgbImage)> {
    let mut r = volscope::backend::CpuRenderer::new(Arc::new(scene), size.width, size.height);
    let t = volscope::bench::measure(&mut r, 1)?;
    Ok((t.wall_ms_per_frame, t.image))
}

/// `bench --octave-preview`.
pub fn preview(a: &MsGoalsArgs) -> Result<()> {
    let size = ImageSize::new(512, 512);
    let loaded = load_all(a, size)?;
    let mut cache = BakeCache::default();
    let quarter = ImageSize::new(size.width / VIEWER_DIVISOR, size.height / VIEWER_DIVISOR);
    let settings = volscope::denoise::DenoiseSettings::default();
    println!("\nCPU, {} threads; the machine is shared, timings are noisy.", rayon::current_num_threads());
    for l in &loaded {
        let mask = signal_mask(&l.built, size);
        let preview = octave_preview_of(&l.scene);
        println!("\n#### {}\n", l.name);
        let mut rows = Vec::new();
        for setting in row_settings() {
            if let Some(r) = octave_row(&preview, &l.assets, setting, &l.reference, &mask, size, 4, &mut cache)? {
                rows.push(r);
            }
        }
        println!("{}", octave_markdown(&rows, (size.width, size.height), 4));
        println!("| shown | ms | error | bias |\n|---|---:|---:|---:|");
        let (n, fa, fb, fc) = FITTED.iter().copied().find(|f| f.0 == FITTED_COUNT).unwrap_or(FITTED[0]);
        let fitted = (n as usize, fa as f32, fb as f32, fc as f32);
        for (label, s) in [("512x512", size), ("128x128 enlarged", quarter)] {
            let built = of::octave_scene(&preview, &l.assets, fitted, &mut cache)?;
            let (ms, img) = one_frame(built, s)?;
            let factor = size.width / s.width;
            println!("| octave preview, N = {n}, one frame at {label} | {ms:.0} | {} |", split(l, &img, factor, &mask));
        }
        let o: Vec<String> = VIEWER_BAKES.iter().map(|s| s.to_string()).collect();
        let today = RenderScene::build(&volscope::scene::load::apply_overrides(&l.scene, &o)?, &l.assets)?;
        let (ms, img) = one_frame(today, quarter)?;
        println!("| today's preview: one volpath frame at 128x128 enlarged | {ms:.0} | {} |", split(l, &img, 4, &mask));
        let mut r = backend::CpuRenderer::new(Arc::new(l.built.clone()), size.width, size.height);
        let longest = BUDGETS_MS.iter().copied().fold(0.0, f64::max) / 1e3;
        let states = record_states(&mut r, longest)?;
        for budget in BUDGETS_MS {
            let chosen = at_budget(&states, budget / 1e3, |s| {
                let t = std::time::Instant::now();
                let _ = volscope::denoise::denoise(&s.accumulator, &settings);
                t.elapsed().as_secs_f64()
            });
            let cell = match chosen {
                Some(s) => {
                    let img = volscope::denoise::denoise(&s.accumulator, &settings);
                    format!("{} ({} spp)", split(l, &img, 1, &mask), s.accumulator.frames())
                }
                None => "nothing shown yet | -".into(),
            };
            println!("| volpath denoised at 512x512 within {budget:.0} ms | {budget:.0} | {cell} |");
        }
    }
    Ok(())
}
