//! CPU and GPU backends render the same image: every preset, and every extreme
//! case of the core issue, at the same settings and with the same random numbers.
//!
//! The metric: per channel d = |GPU - CPU|, relative to the CPU image's mean
//! radiance m. Both backends draw the same random numbers and march the same
//! samples, so they differ only by f32 rounding (different operation order,
//! fused multiply-adds, the GPU's exp and the f32 noise against the CPU's f64 one),
//! which is ~1e-6 relative per operation and ~1e-4 over a march of hundreds of
//! subsegments. A sample whose rounding moves it across a discrete decision (the
//! roulette's `u * d < 1`, the cut-off threshold, a grazing ray's hit) changes a
//! whole pixel, so the tail is tested with a percentile rather than the maximum.
//! Measured on lavapipe (2026-12-12): mean <= 1.1e-6 m and 99th percentile
//! <= 1.2e-5 m on every preset and variant. The thresholds, about ten times that:
//! mean d below 2e-5 m, and the 99th percentile below 2e-4 m.
//! On failure the actual (GPU), expected (CPU) and difference images are written.

use crate::common;
use std::sync::Arc;
use volscope::RenderScene;
use volscope::backend::{Backend, ImageSize, RunInputs};
use volscope::integrator::KernelPath;
use volscope::output::RgbImage;

/// Largest mean |GPU - CPU| relative to the mean radiance.
const MEAN_LIMIT: f64 = 2e-5;
/// Largest 99th percentile of |GPU - CPU| relative to the mean radiance.
const P99_LIMIT: f64 = 2e-4;

struct Agreement {
    mean_rel: f64,
    p99_rel: f64,
    max_rel: f64,
}

fn agreement(gpu: &RgbImage, cpu: &RgbImage) -> Agreement {
    let m = cpu.pixels.iter().map(|p| p.as_dvec3().element_sum()).sum::<f64>() / (cpu.pixels.len() * 3) as f64;
    let m = m.max(1e-6);
    let mut d: Vec<f64> = gpu
        .pixels
        .iter()
        .zip(&cpu.pixels)
        .flat_map(|(g, c)| {
            let e = (*g - *c).abs().as_dvec3();
            [e.x, e.y, e.z]
        })
        .map(|e| if e.is_finite() { e / m } else { f64::INFINITY })
        .collect();
    d.sort_by(f64::total_cmp);
    let mean_rel = d.iter().sum::<f64>() / d.len() as f64;
    Agreement { mean_rel, p99_rel: d[(d.len() * 99) / 100], max_rel: d[d.len() - 1] }
}

fn check(name: &str, scene: RenderScene, w: u32, h: u32, frames: u32) {
    let ctx = common::gpu();
    let scene = Arc::new(scene);
    // The GPU through `gpu::run(device, queue, inputs)`, the CPU through the backend interface.
    let inputs = RunInputs { scene: scene.clone(), size: ImageSize::new(w, h), frames, path: KernelPath::Specialized };
    let gpu = volscope::gpu::run(&ctx.device, &ctx.queue, &inputs).unwrap().mean();
    let cpu = common::render_on(Backend::Cpu, scene.clone(), w, h, frames);
    let features = volscope::integrator::KernelFeatures::for_scene(&scene, KernelPath::Specialized);
    assert!(gpu.pixels.iter().all(|p| p.is_finite()), "{name}: non-finite GPU pixels");
    eprintln!("{name}: {features}");
    assert_agree(name, &gpu, &cpu);
}

/// Fails, leaving actual, expected and difference images, unless `gpu` and `cpu`
/// agree within the limits.
pub(crate) fn assert_agree(name: &str, gpu: &RgbImage, cpu: &RgbImage) {
    let a = agreement(gpu, cpu);
    eprintln!("{name}: mean {:.2e}, p99 {:.2e}, max {:.2e}", a.mean_rel, a.p99_rel, a.max_rel);
    if a.mean_rel >= MEAN_LIMIT || a.p99_rel >= P99_LIMIT {
        let dir = common::write_failure_images(&format!("gpu-{}", name.replace([' ', ','], "_")), gpu, cpu);
        panic!(
            "{name}: GPU and CPU differ: mean {:.2e} p99 {:.2e} (limits {MEAN_LIMIT:e}, {P99_LIMIT:e}) of the mean radiance; images in {}",
            a.mean_rel,
            a.p99_rel,
            dir.display()
        );
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn every_preset_renders_the_same_on_both_backends() {
    for (name, _) in volscope::presets::PRESETS {
        let scene = common::preset(name, &[]);
        check(name, scene, 48, 36, 2);
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn integrator_variants_render_the_same_on_both_backends() {
    let variants: &[(&str, &[&str])] = &[
        ("backward", &["render.march=backward"]),
        ("riemann", &["render.quadrature=riemann"]),
        ("midpoints", &["render.jitter=false", "render.pixel_jitter=false"]),
        ("step length", &["render.step_length=0.05"]),
        ("cut-off", &["render.termination=cutoff", "render.roulette_threshold=0.3"]),
        ("roulette", &["render.termination=roulette", "render.roulette_threshold=0.3", "render.roulette_d=4"]),
        ("marched light", &["render.bake_light=0", "render.bake_density=0", "render.light_steps=8", "render.steps=32"]),
    ];
    for (label, o) in variants {
        for preset in ["homogeneous_sphere", "scratchapixel_noise"] {
            check(&format!("{preset}, {label}"), common::preset(preset, o), 40, 30, 2);
        }
    }
    // The samplers draw the same numbers on both backends (gpu_kernels.rs), so
    // they render the same images; and empty-space skipping, on and off, on the
    // preset with empty cells, forward and backward.
    let sampling: &[(&str, &[&str])] = &[
        ("sobol", &["render.sampler=sobol"]),
        ("blue noise", &["render.sampler=blue_noise"]),
        ("sobol, volpath", &["render.sampler=sobol", "render.integrator=volpath", "render.max_bounces=4"]),
        ("no skipping", &["render.skip_empty=false"]),
        ("skipping, backward", &["render.skip_empty=true", "render.march=backward"]),
    ];
    for (label, o) in sampling {
        for preset in ["homogeneous_sphere", "baked_cloud"] {
            check(&format!("{preset}, {label}"), common::preset(preset, o), 40, 30, 2);
        }
    }
    // Box volumes: the grid preset, and a homogeneous box (closed-form light
    // through slabs, and axis-parallel light rays).
    check("box, homogeneous", common::preset("baked_cloud", &["medium.density=1.5"]), 40, 30, 2);
    check(
        "box, homogeneous, axis-parallel light",
        common::preset("baked_cloud", &["medium.density=1.5", "light.dir_to_light=[0.0, 1.0, 0.0]"]),
        40,
        30,
        2,
    );
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn octaves_render_the_same_on_both_backends() {
    // Three octaves of multiple scattering: every light strategy (closed form,
    // marched, baked), HG and isotropic, and the environment light (ms_cloud).
    let three = ["render.integrator=ray_march", "render.octaves=3", "render.octave_a=0.7", "render.octave_b=0.4"];
    let cases: &[(&str, &[&str])] = &[
        ("homogeneous_sphere", &[]),
        ("scratchapixel_noise", &["render.steps=32", "render.light_steps=8"]),
        ("baked_cloud", &["render.octave_c=0.6"]),
        ("backlit_anisotropic", &["medium.g=0"]),
        ("ms_cloud", &["render.bake_density=32", "render.steps=32", "render.light_steps=8"]),
        ("ms_cloud", &["render.bake_density=32", "render.bake_light=16", "render.steps=32"]),
    ];
    for (preset, extra) in cases {
        let o: Vec<&str> = three.iter().chain(extra.iter()).copied().collect();
        check(&format!("{preset}, 3 octaves, {extra:?}"), common::preset(preset, &o), 40, 30, 2);
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn general_and_specialised_gpu_kernels_agree() {
    for name in ["homogeneous_sphere", "scratchapixel_noise", "emissive"] {
        let scene = Arc::new(common::preset(name, &[]));
        let mut g = common::open(Backend::Gpu, scene.clone(), 32, 24);
        g.render_batch(1, &|| false).unwrap();
        let special = g.mean().unwrap();
        g.set_kernel_path(KernelPath::General).unwrap();
        assert_ne!(g.features(), volscope::integrator::KernelFeatures::for_scene(&scene, KernelPath::Specialized));
        g.render_batch(1, &|| false).unwrap();
        let general = g.mean().unwrap();
        let a = agreement(&general, &special);
        assert!(a.mean_rel < MEAN_LIMIT && a.p99_rel < P99_LIMIT, "{name}: {:.2e} {:.2e}", a.mean_rel, a.p99_rel);
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn every_extreme_case_is_stable_on_the_gpu_and_matches_the_cpu() {
    for name in ["homogeneous_sphere", "scratchapixel_noise", "emissive", "baked_cloud"] {
        let scene = common::preset_with_small_bakes(name);
        let mut cache = volscope::render_scene::BakeCache::default();
        let (w, h) = (6, 6);
        // One renderer for all cases: its pipelines are kept per specialisation.
        let first = Arc::new(volscope::RenderScene::build(&scene, &volscope::AssetSource::Embedded).unwrap());
        let mut g = common::open(Backend::Gpu, first, w, h);
        for case in volscope::study::extremes::cases() {
            let mut images = None;
            let inputs = volscope::study::extremes::CaseInputs {
                scene: &scene,
                assets: &volscope::AssetSource::Embedded,
                case: &case,
                width: w,
                height: h,
            };
            let r = volscope::study::extremes::run_case_with(&inputs, &mut cache, &mut |built| {
                let s = Arc::new(built.clone());
                g.set_scene(s.clone()).map_err(|e| e.to_string())?;
                g.render_batch(1, &|| false).map_err(|e| e.to_string())?;
                let gpu = g.mean().map_err(|e| e.to_string())?;
                images = Some((gpu.clone(), volscope::backend::cpu::render_image(s, w, h, 1)));
                Ok(gpu)
            })
            .unwrap();
            assert!(r.passes(), "{name}, {}: GPU {r:?}", case.label);
            let (gpu, cpu) = images.unwrap();
            assert_agree(&format!("extreme {name}, {}", case.label), &gpu, &cpu);
        }
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn a_shader_that_does_not_build_is_an_error_naming_it() {
    let ctx = common::gpu();
    let e = volscope::gpu::create_module(&ctx, "broken", "fn broken( -> f32 { return 1.0; }").expect_err("must fail");
    let m = e.to_string();
    assert!(matches!(e, volscope::gpu::GpuError::Shader { module: "broken", .. }), "{m}");
    assert!(m.contains("broken") && m.contains("failed to build"), "{m}");
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn a_lost_device_is_an_error_not_a_panic() {
    // A device of its own: destroying it must not disturb the other tests.
    common::gpu();
    let ctx = volscope::gpu::GpuContext::new_headless().unwrap();
    let scene = Arc::new(common::preset("homogeneous_sphere", &[]));
    let size = ImageSize::new(16, 16);
    let mut g = volscope::backend::open(Backend::Gpu, Some(&ctx), scene.clone(), size).unwrap();
    g.render_batch(1, &|| false).unwrap();
    ctx.device.destroy();
    let r = g.render_batch(1, &|| false).and_then(|_| g.mean().map(|_| ()));
    let e = r.expect_err("rendering on a destroyed device must fail");
    eprintln!("after destroy: {e}");
    assert!(
        volscope::backend::open(Backend::Gpu, Some(&ctx), scene, size).is_err(),
        "a new renderer on it is refused too"
    );
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn gpu_accumulation_of_many_frames_keeps_a_constant_exact() {
    // Every ray misses the volume: each sample is exactly the background. (An f32
    // running sum of 20000 samples of 0.1 drifts by many ulps; the compensated
    // GPU sum must not.)
    let c = 0.1f32;
    let scene = Arc::new(common::preset(
        "homogeneous_sphere",
        &[
            "background=[0.1, 0.1, 0.1]",
            "camera.eye=[0.0, 5.0, 0.0]",
            "camera.target=[0.0, 10.0, 0.0]",
            "camera.up=[0.0, 0.0, 1.0]",
        ],
    ));
    let mut g = common::open(Backend::Gpu, scene, 4, 4);
    let frames = 20_000u32;
    volscope::backend::render_frames(g.as_mut(), frames, |_| {}).unwrap();
    let acc = g.accumulator().unwrap();
    assert_eq!(acc.frames(), frames);
    let mean = acc.mean();
    for p in &mean.pixels {
        assert_eq!(*p, glam::Vec3::splat(c), "the compensated GPU sum keeps the constant");
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn study_rows_timed_on_the_gpu_give_the_cpu_errors() {
    let ctx = common::gpu();
    use volscope::study::{self, StudyOptions};
    for name in ["homogeneous_sphere", "scratchapixel_noise"] {
        let scene = common::preset_with_small_bakes(name);
        let assets = volscope::AssetSource::Embedded;
        let mut o = StudyOptions::new(true);
        (o.width, o.height, o.frames, o.budget_secs, o.reference_frames) = (24, 24, 4, 0.05, 8);
        let mut cache = volscope::render_scene::BakeCache::default();
        let reference = study::reference(&scene, &assets, &o, &mut cache).unwrap();
        for config in study::configs(&scene, true).iter().take(6) {
            let cpu = study::measure_config(&scene, &assets, config, &o, &reference, &mut cache).unwrap();
            let gpu_o = StudyOptions { gpu: Some(ctx.clone()), ..o.clone() };
            let gpu = study::measure_config(&scene, &assets, config, &gpu_o, &reference, &mut cache).unwrap();
            // Same samples, so the same error against the reference, to rounding.
            let (c, g) = (cpu.fixed_frames.rmse, gpu.fixed_frames.rmse);
            assert!((c - g).abs() <= 1e-3 * c + 1e-7, "{name}, {}: RMSE CPU {c:.4e} GPU {g:.4e}", config.label);
            assert_eq!(gpu.fixed_frames.non_finite, 0);
            assert!(gpu.ms_per_frame > 0.0 && gpu.budget_frames >= 1);
        }
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn the_gpu_display_pass_shows_what_the_cpu_display_module_computes() {
    // shaders/display.wgsl mirrors src/display.rs line for line: for every tone
    // map and compare mode the texture holds the bytes `display_rgba8` makes of
    // the same mean. The GPU divides its f32 sums in f32 and the CPU its f64 copy
    // in f64, so a byte may differ by one where a value sits on a rounding edge.
    use volscope::display::{CompareMode, DisplaySettings, display_rgba8};
    use volscope::scene::Tonemap;
    let ctx = common::gpu();
    let scene = Arc::new(common::preset("scratchapixel_homogeneous", &[]));
    let (w, h) = (40, 30);
    let mut g = common::open(Backend::Gpu, scene.clone(), w, h);
    g.render_batch(3, &|| false).unwrap();
    let mean = g.mean().unwrap();
    let reference = common::render_on(Backend::Cpu, scene, w, h, 1);
    let mut target = volscope::gpu::DisplayTarget::new(&ctx, w, h).unwrap();
    target.set_reference(Some(&reference));
    for tonemap in [Tonemap::Clamp, Tonemap::Reinhard] {
        for compare in [CompareMode::Off, CompareMode::Difference, CompareMode::Split] {
            let s = DisplaySettings { exposure_stops: 0.5, tonemap, compare, difference_gain: 8.0 };
            target.resolve(g.as_gpu().unwrap(), &s).unwrap();
            let gpu = target.read_rgba().unwrap();
            let cpu = display_rgba8(&mean, &s, Some(&reference));
            let diffs: Vec<i32> = gpu.iter().zip(&cpu).map(|(a, b)| (*a as i32 - *b as i32).abs()).collect();
            let off = diffs.iter().filter(|d| **d > 0).count();
            assert!(diffs.iter().all(|d| *d <= 1), "{tonemap:?} {compare:?}: a byte differs by more than 1");
            assert!(off * 100 <= diffs.len(), "{tonemap:?} {compare:?}: {off} of {} bytes differ", diffs.len());
        }
    }
}
