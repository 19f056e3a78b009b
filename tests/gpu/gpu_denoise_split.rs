//! The raw | denoised split of the GPU display pass (`resolve_denoised_split`)
//! shows what the CPU shows: the raw mean on the left half, the denoised image
//! on the right (`display_rgba8` of the denoised image in the split compare
//! mode against the mean).

use crate::common;
use std::sync::Arc;
use volscope::backend::Backend;
use volscope::denoise::{DenoiseSettings, denoise};
use volscope::display::{CompareMode, DisplaySettings, display_rgba8};
use volscope::gpu::{DisplayTarget, GpuDenoiser};

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn the_split_shows_the_raw_mean_left_and_the_denoised_image_right() {
    // Within one level of 255 per byte: the GPU sums in f32, the CPU reads the
    // same sums into f64 (gpu_denoise states the denoisers' agreement).
    let ctx = common::gpu();
    let (w, h) = (40, 30);
    let scene = Arc::new(common::preset("ms_cloud", &["render.bake_density=32"]));
    let mut g = common::open(Backend::Gpu, scene, w, h);
    volscope::backend::render_frames(g.as_mut(), 3, |_| {}).unwrap();
    let acc = g.accumulator().unwrap().into_owned();
    let settings = DenoiseSettings::default();
    let denoiser = GpuDenoiser::new(&ctx, w, h).unwrap();
    denoiser.run(g.as_gpu().unwrap(), &settings).unwrap();
    let target = DisplayTarget::new(&ctx, w, h).unwrap();
    let s = DisplaySettings::plain(0.5, volscope::scene::Tonemap::Reinhard);
    target.resolve_denoised_split(g.as_gpu().unwrap(), &denoiser, &s).unwrap();
    let gpu = target.read_rgba().unwrap();
    let (mean, denoised) = (acc.mean(), denoise(&acc, &settings));
    let split = DisplaySettings { compare: CompareMode::Split, ..s };
    let cpu = display_rgba8(&denoised, &split, Some(&mean));
    let worst = gpu.iter().zip(&cpu).map(|(a, b)| (*a as i32 - *b as i32).abs()).max().unwrap();
    assert!(worst <= 1, "a byte differs by {worst}");
    // Both halves are what they say: the left is not the denoised image.
    let row = (w * 4) as usize;
    let left_differs = (0..h as usize).any(|y| {
        let r = y * row..y * row + (w / 2 * 4) as usize;
        gpu[r.clone()] != display_rgba8(&denoised, &s, None)[r]
    });
    assert!(left_differs, "the left half shows the denoised image, not the raw mean");
}
