//! The denoiser's tests: what it must leave alone (constants, noise-free
//! images, exact backgrounds, hard edges), what it must improve (a rendered
//! cloud), and the measurement behind docs/denoise.md (ignored: it prints).

use super::*;
use crate::backend::CpuRenderer;
use crate::bench::signal_mask;
use crate::frame::ImageSize;
use crate::rng::{pcg_hash, unit_f32};
use glam::Vec3;
use std::sync::Arc;

fn image(width: u32, height: u32, f: impl Fn(u32, u32) -> Vec3) -> RgbImage {
    RgbImage {
        width,
        height,
        pixels: (0..height).flat_map(|y| (0..width).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect(),
    }
}

/// Uniform noise in [-1, 1) keyed by pixel and channel.
fn noise(x: u32, y: u32, c: u32) -> f32 {
    unit_f32(pcg_hash(pcg_hash(x * 7919 + y * 104_729 + c))) * 2.0 - 1.0
}

#[test]
fn a_constant_image_stays_constant() {
    let c = Vec3::new(0.3, 1.7, 42.0);
    let mean = image(40, 30, |_, _| c);
    // Any variance, even one that varies from pixel to pixel.
    let var = image(40, 30, |x, y| Vec3::splat(0.01 + 0.5 * (noise(x, y, 0) + 1.0)));
    let out = denoise_image(&mean, &var, &DenoiseSettings::default());
    for p in &out.pixels {
        // A weighted mean of equal values: within a few f32 roundings.
        assert!(((*p - c).abs().cmple(c * 4.0 * f32::EPSILON)).all(), "{p} vs {c}");
    }
}

#[test]
fn a_noise_free_image_is_unchanged() {
    // Zero variance everywhere: every pixel is exact, returned bit for bit.
    let mean = image(33, 17, |x, y| Vec3::new(x as f32, y as f32, (noise(x, y, 1) + 1.0) * 5.0));
    let var = image(33, 17, |_, _| Vec3::ZERO);
    assert_eq!(denoise_image(&mean, &var, &DenoiseSettings::default()), mean);
}

#[test]
fn fewer_than_two_frames_give_the_mean() {
    let mut acc = Accumulator::new(8, 8);
    assert_eq!(denoise(&acc, &DenoiseSettings::default()), acc.mean());
    acc.add_frame(&(0..64).map(|i| Vec3::splat(noise(i, 0, 0) + 1.0)).collect::<Vec<_>>());
    assert_eq!(denoise(&acc, &DenoiseSettings::default()), acc.mean());
    acc.add_frame(&(0..64).map(|i| Vec3::splat(noise(i, 1, 0) + 1.0)).collect::<Vec<_>>());
    assert_ne!(denoise(&acc, &DenoiseSettings::default()), acc.mean(), "with two frames it filters");
}

/// A 64x64 image, black but for a bright square [16, 48)^2 of 1 with noise of
/// standard error 0.2 inside.
fn noisy_box() -> (RgbImage, RgbImage) {
    let inside = |x: u32, y: u32| (16..48).contains(&x) && (16..48).contains(&y);
    let se = 0.2;
    let mean = image(64, 64, |x, y| {
        if inside(x, y) {
            Vec3::new(
                1.0 + se * 3f32.sqrt() * noise(x, y, 0),
                1.0 + se * 3f32.sqrt() * noise(x, y, 1),
                1.0 + se * 3f32.sqrt() * noise(x, y, 2),
            )
        } else {
            Vec3::ZERO
        }
    });
    let var = image(64, 64, |x, y| if inside(x, y) { Vec3::splat(se * se) } else { Vec3::ZERO });
    (mean, var)
}

#[test]
fn a_hard_edged_box_keeps_its_edges_and_an_exact_background() {
    let (mean, var) = noisy_box();
    let out = denoise_image(&mean, &var, &DenoiseSettings::default());
    for y in 0..64 {
        for x in 0..64 {
            let inside = (16..48).contains(&x) && (16..48).contains(&y);
            if !inside {
                // Exact pixels are never changed: the pixel just outside stays
                // 0, far below 1 % of the inside.
                assert_eq!(out.at(x, y), Vec3::ZERO, "({x}, {y})");
            }
        }
    }
    // Edge contrast: the pixels just inside keep at least 95 % of the square's
    // value on average along each side: the exact black outside is no tap of
    // theirs (were it one, 5 standard errors away it would weigh ~e^-1.3 per
    // tap at strength 5 and darken the rim by 7.5 %, measured).
    let mean_of = |pixels: &mut dyn Iterator<Item = (u32, u32)>| {
        let v: Vec<f32> = pixels.map(|(x, y)| out.at(x, y).element_sum() / 3.0).collect();
        v.iter().sum::<f32>() / v.len() as f32
    };
    for (name, side) in [
        ("top", mean_of(&mut (16..48).map(|x| (x, 16)))),
        ("bottom", mean_of(&mut (16..48).map(|x| (x, 47)))),
        ("left", mean_of(&mut (16..48).map(|y| (16, y)))),
        ("right", mean_of(&mut (16..48).map(|y| (47, y)))),
    ] {
        assert!(side > 0.95, "{name} edge: {side}");
    }
    // And inside the noise fell: the RMS error of the interior (4 px from the
    // edges) is at most a third of the input's 0.2.
    let mut sq = 0.0;
    let mut n = 0;
    for y in 20..44 {
        for x in 20..44 {
            sq += (out.at(x, y) - Vec3::ONE).length_squared() / 3.0;
            n += 1;
        }
    }
    let rms = (sq / n as f32).sqrt();
    assert!(rms < 0.2 / 3.0, "interior RMS error {rms}");
}

#[test]
fn the_result_is_the_same_on_any_number_of_threads() {
    let (mean, var) = noisy_box();
    let s = DenoiseSettings::default();
    let on = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| denoise_image(&mean, &var, &s))
    };
    assert_eq!(on(1), on(3));
}

/// `frames` frames of `ms_cloud` at `size` with `seed`.
fn render_cloud(size: u32, frames: u32, seed: u32) -> (Accumulator, Vec<bool>) {
    let scene = Arc::new(crate::load_preset("ms_cloud", &[format!("render.seed={seed}")]).unwrap());
    let mask = signal_mask(&scene, ImageSize::new(size, size));
    let mut r = CpuRenderer::new(scene, size, size);
    crate::backend::render_frames(&mut r, frames, |_| {}).unwrap();
    (r.accumulation().clone(), mask)
}

/// Over the masked pixels: the relative RMSE of `image` against the
/// reference's mean with the reference's own noise taken out (E|a - r|^2 =
/// |a - truth|^2 + var_r), and the relative bias of the mean.
fn error_against(image: &RgbImage, reference: &Accumulator, mask: &[bool]) -> (f64, f64) {
    let (r, rv) = (reference.mean(), reference.variance_of_mean());
    let (mut sq, mut var, mut sum_a, mut sum_r) = (0.0, 0.0, 0.0, 0.0);
    for i in (0..mask.len()).filter(|i| mask[*i]) {
        for c in 0..3 {
            let (a, b) = (image.pixels[i][c] as f64, r.pixels[i][c] as f64);
            sq += (a - b) * (a - b);
            var += rv.pixels[i][c] as f64;
            sum_a += a;
            sum_r += b;
        }
    }
    let n = (mask.iter().filter(|m| **m).count() * 3) as f64;
    let mean_r = sum_r / n;
    (((sq - var).max(0.0) / n).sqrt() / mean_r, (sum_a - sum_r) / sum_r)
}

#[test]
fn on_a_rendered_cloud_the_error_falls_and_the_mean_stays() {
    // 64x64, 4 spp against 256 spp of another seed (the reference's own noise,
    // ~1/8 of the raw image's, is taken out of the RMSE). Measured: raw 0.73,
    // denoised 0.16 (4.7x), the mean moved by -0.3 %; asserted: 3x and 1 %.
    let (reference, mask) = render_cloud(64, 256, 1);
    let (acc, _) = render_cloud(64, 4, 2);
    let (raw, raw_bias) = error_against(&acc.mean(), &reference, &mask);
    let (den, den_bias) = error_against(&denoise(&acc, &DenoiseSettings::default()), &reference, &mask);
    eprintln!("raw {raw:.4} (bias {raw_bias:+.4}), denoised {den:.4} (bias {den_bias:+.4})");
    assert!(den * 3.0 < raw, "raw {raw}, denoised {den}");
    assert!((den_bias - raw_bias).abs() < 0.01, "the mean moved by {}", den_bias - raw_bias);
}

/// The figures of docs/denoise.md: `VOLSCOPE_DENOISE_MEASURE=1 cargo test --lib
/// denoise::tests::measure -- --ignored --nocapture` (the test profile is
/// opt-level 2) at 128x128 against 2048 spp; `VOLSCOPE_DENOISE_SIZE=256` for
/// 256x256 against 1024 spp. Minutes of rendering: without the variable (CI
/// runs ignored tests too) it measures nothing.
#[test]
#[ignore = "measurement: prints the figures of docs/denoise.md (set VOLSCOPE_DENOISE_MEASURE=1)"]
fn measure() {
    if std::env::var_os("VOLSCOPE_DENOISE_MEASURE").is_none() {
        eprintln!("set VOLSCOPE_DENOISE_MEASURE=1 to measure");
        return;
    }
    let size: u32 = std::env::var("VOLSCOPE_DENOISE_SIZE").ok().and_then(|s| s.parse().ok()).unwrap_or(128);
    let reference_spp = if size == 128 { 2048 } else { 1024 };
    let t = std::time::Instant::now();
    let (reference, mask) = render_cloud(size, reference_spp, 1);
    eprintln!("reference: {size}x{size}, {reference_spp} spp in {:.1} s", t.elapsed().as_secs_f64());
    for spp in [5, 25] {
        let (acc, _) = render_cloud(size, spp, 2);
        let (raw, raw_bias) = error_against(&acc.mean(), &reference, &mask);
        eprintln!("{spp} spp raw: rmse {raw:.4} bias {raw_bias:+.4}");
        for iterations in [3, 5, 7] {
            for strength in [3.0, 4.0, 5.0] {
                let s = DenoiseSettings { iterations, strength };
                let (e, b) = error_against(&denoise(&acc, &s), &reference, &mask);
                eprintln!(
                    "{spp} spp it {iterations} k {strength}: rmse {e:.4} bias {b:+.4} shift {:+.4}",
                    b - raw_bias
                );
            }
        }
    }
    let (acc, _) = render_cloud(size, 5, 2);
    let (mean, var) = (acc.mean(), acc.variance_of_mean());
    let big = |img: &RgbImage| image(512, 512, |x, y| img.at(x % size, y % size));
    let (mean, var) = (big(&mean), big(&var));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let t = std::time::Instant::now();
    let runs = 5;
    for _ in 0..runs {
        pool.install(|| denoise_image(&mean, &var, &DenoiseSettings::default()));
    }
    eprintln!("512x512 denoise on 2 threads: {:.1} ms", t.elapsed().as_secs_f64() * 1e3 / runs as f64);
}
