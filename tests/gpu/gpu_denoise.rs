//! The WGSL denoiser (shaders/denoise.wgsl) agrees with the CPU one on the same
//! accumulation, and the display pass shows its output as the CPU display
//! module shows the CPU-denoised image.

use crate::common;
use std::sync::Arc;
use volscope::backend::Backend;
use volscope::denoise::{DenoiseSettings, denoise};
use volscope::gpu::GpuDenoiser;

/// `frames` GPU frames of `ms_cloud` at `w` x `h`, and the renderer.
fn cloud(w: u32, h: u32, frames: u32) -> Box<dyn volscope::backend::ProgressiveRenderer> {
    let scene = Arc::new(common::preset("ms_cloud", &["render.bake_density=32"]));
    let mut g = common::open(Backend::Gpu, scene, w, h);
    volscope::backend::render_frames(g.as_mut(), frames, |_| {}).unwrap();
    g
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn the_wgsl_denoiser_agrees_with_the_cpu_one() {
    // Both read the GPU's f32 sums (the CPU through read_accumulator, in f64),
    // so they differ by f32 rounding of mean and variance and of the passes'
    // sums and exp: per pixel and channel within 1e-5 of the image's mean, or
    // 1e-5 of the pixel's value, whichever is larger (measured on lavapipe: at
    // most 6e-7 of the mean, 0.06 of the tolerance). A pixel
    // whose standard error sits right at the exactness threshold (0.1 % of its
    // value) may be exact on one side only; none is at these few frames.
    let ctx = common::gpu();
    let (w, h) = (48, 40);
    let g = cloud(w, h, 4);
    let acc = g.accumulator().unwrap().into_owned();
    let denoiser = GpuDenoiser::new(&ctx, w, h).unwrap();
    for settings in [DenoiseSettings::default(), DenoiseSettings { iterations: 2, strength: 1.0 }] {
        denoiser.run(g.as_gpu().unwrap(), &settings).unwrap();
        let gpu = denoiser.read_denoised().unwrap();
        let cpu = denoise(&acc, &settings);
        assert_ne!(cpu, acc.mean(), "the test must filter something");
        let mean = volscope::metrics::image_mean(&cpu) as f32;
        let mut worst = 0.0f32;
        for (a, b) in gpu.pixels.iter().zip(&cpu.pixels) {
            for c in 0..3 {
                let tol = (1e-5 * mean).max(1e-5 * b[c].abs());
                worst = worst.max((a[c] - b[c]).abs() / tol);
            }
        }
        eprintln!("{settings:?}: worst difference {worst:.3} tolerances");
        assert!(worst <= 1.0, "{settings:?}: worst difference {worst} tolerances");
    }
    // Below two frames: the mean, as on the CPU.
    let one = cloud(w, h, 1);
    denoiser.run(one.as_gpu().unwrap(), &DenoiseSettings::default()).unwrap();
    let mean = one.mean().unwrap();
    let gpu = denoiser.read_denoised().unwrap();
    for (a, b) in gpu.pixels.iter().zip(&mean.pixels) {
        assert!((*a - *b).abs().max_element() <= 1e-6 * b.abs().max_element(), "{a} vs {b}");
    }
    // Bad settings are refused, the key named.
    let bad = DenoiseSettings { strength: 0.0, ..Default::default() };
    let e = denoiser.run(g.as_gpu().unwrap(), &bad).unwrap_err().to_string();
    assert!(e.contains("denoise.strength"), "{e}");
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn the_denoised_display_shows_what_the_cpu_shows_of_the_cpu_denoised_image() {
    use volscope::display::{CompareMode, DisplaySettings, display_rgba8};
    use volscope::scene::Tonemap;
    let ctx = common::gpu();
    let (w, h) = (40, 30);
    let g = cloud(w, h, 3);
    let acc = g.accumulator().unwrap().into_owned();
    let settings = DenoiseSettings::default();
    let denoiser = GpuDenoiser::new(&ctx, w, h).unwrap();
    denoiser.run(g.as_gpu().unwrap(), &settings).unwrap();
    let target = volscope::gpu::DisplayTarget::new(&ctx, w, h).unwrap();
    let cpu_image = denoise(&acc, &settings);
    for tonemap in [Tonemap::Clamp, Tonemap::Reinhard] {
        let s = DisplaySettings { exposure_stops: 0.5, tonemap, compare: CompareMode::Off, difference_gain: 8.0 };
        target.resolve_denoised(g.as_gpu().unwrap(), &denoiser, &s).unwrap();
        let gpu = target.read_rgba().unwrap();
        let cpu = display_rgba8(&cpu_image, &s, None);
        let worst = gpu.iter().zip(&cpu).map(|(a, b)| (*a as i32 - *b as i32).abs()).max().unwrap();
        assert!(worst <= 1, "{tonemap:?}: a byte differs by {worst}");
        // And it is the denoised image, not the mean.
        target.resolve(g.as_gpu().unwrap(), &s).unwrap();
        assert_ne!(target.read_rgba().unwrap(), gpu, "{tonemap:?}: the denoised view equals the raw one");
    }
    // A denoiser of another size is refused.
    let other = GpuDenoiser::new(&ctx, w + 1, h).unwrap();
    assert!(
        target.resolve_denoised(g.as_gpu().unwrap(), &other, &DisplaySettings::plain(0.0, Tonemap::Clamp)).is_err()
    );
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn a_512_denoise_runs_and_its_time_is_printed() {
    // The figure of docs/denoise.md (`cargo test --test gpu a_512_denoise --
    // --include-ignored --nocapture`): the default 5 passes on a 512x512
    // accumulation, the mean of 3 runs after a warm-up, waited for.
    let ctx = common::gpu();
    let g = cloud(512, 512, 2);
    let denoiser = GpuDenoiser::new(&ctx, 512, 512).unwrap();
    let settings = DenoiseSettings::default();
    denoiser.run(g.as_gpu().unwrap(), &settings).unwrap();
    ctx.wait().unwrap();
    let t = std::time::Instant::now();
    for _ in 0..3 {
        denoiser.run(g.as_gpu().unwrap(), &settings).unwrap();
        ctx.wait().unwrap();
    }
    let ms = t.elapsed().as_secs_f64() * 1e3 / 3.0;
    eprintln!("512x512 GPU denoise ({}): {ms:.1} ms", ctx.adapter_info.as_ref().map_or("?", |a| a.name.as_str()));
    let out = denoiser.read_denoised().unwrap();
    assert!(out.pixels.iter().all(|p| p.is_finite()), "a denoised pixel is not finite");
    assert_ne!(out, g.mean().unwrap(), "nothing was filtered");
}
