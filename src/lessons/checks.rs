//! What the lessons' checks share: small CPU renders of the running scene
//! with a setting changed, and the figures that compare them.
//!
//! How it works: [`render_variant`] applies `--set`-style overrides to the
//! scene's description and builds it again (bakes included); [`render_with`]
//! changes only the integrator settings the renderer reads per frame and
//! builds nothing. Both render on the CPU
//! ([`crate::backend::cpu::render_image`]), so a check gives the same figures
//! whichever backend the viewer shows. [`volume_pixels`] picks the pixels whose
//! centre rays hit the volume, and [`mean_over`], [`relative_rmse`] (the
//! bench's), [`mean_and_standard_error`] and [`max_relative_difference`]
//! reduce images to the numbers a check reports.

use crate::error::SceneError;
use crate::output::RgbImage;
use crate::render_scene::RenderScene;

/// The largest relative difference between two images of one size, per channel:
/// |a − b| / max(|a|, |b|), where either exceeds `floor` (pixels black in both
/// count as equal). `None` when the sizes differ.
pub fn max_relative_difference(a: &RgbImage, b: &RgbImage, floor: f32) -> Option<f32> {
    if (a.width, a.height) != (b.width, b.height) {
        return None;
    }
    let mut worst = 0.0f32;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        for c in 0..3 {
            let scale = p[c].abs().max(q[c].abs());
            if scale > floor {
                worst = worst.max((p[c] - q[c]).abs() / scale);
            }
        }
    }
    Some(worst)
}

/// Renders `scene` changed by `overrides` at `size` x `size` for `frames` frames
/// on the CPU, for checks that compare settings.
pub fn render_variant(scene: &RenderScene, overrides: &[&str], size: u32, frames: u32) -> Result<RgbImage, SceneError> {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let changed = crate::scene::load::apply_overrides(&scene.scene, &overrides)?;
    let built = RenderScene::build(&changed, &crate::AssetSource::Embedded)?;
    Ok(crate::backend::cpu::render_image(std::sync::Arc::new(built), size, size, frames))
}

/// Renders the running `scene` at `size` x `size` for `frames` frames on the
/// CPU with its integrator settings changed by `change`. Nothing is rebuilt (no
/// bake, no grid): for the settings the renderer reads per frame (steps,
/// quadrature, march, termination, jitter, seed, sampler, skip_empty,
/// integrator, bounces, transmittance estimator).
pub fn render_with(
    scene: &RenderScene,
    size: u32,
    frames: u32,
    change: impl FnOnce(&mut crate::render_scene::IntegratorSettings),
) -> RgbImage {
    let mut changed = scene.clone();
    change(&mut changed.settings);
    crate::backend::cpu::render_image(std::sync::Arc::new(changed), size, size, frames)
}

/// The pixels of a `width` x `height` image of `scene` whose centre rays hit
/// the volume ([`crate::bench::signal_mask`]), as row-major indices.
pub fn volume_pixels(scene: &RenderScene, width: u32, height: u32) -> Vec<usize> {
    let mask = crate::bench::signal_mask(scene, crate::backend::ImageSize::new(width, height));
    mask.iter().enumerate().filter(|(_, hit)| **hit).map(|(i, _)| i).collect()
}

/// The mean of the channel means of `image` over `pixels`; 0 without pixels.
pub fn mean_over(image: &RgbImage, pixels: &[usize]) -> f64 {
    let mut stats = crate::stats::RunningStats::default();
    for p in pixels.iter().filter_map(|&i| image.pixels.get(i)) {
        stats.push(f64::from(p.x + p.y + p.z) / 3.0);
    }
    stats.mean()
}

/// [`crate::bench::relative_rmse`] of `image` against `reference` over
/// `pixels` (every channel); `None` without pixels or for a black reference.
pub fn relative_rmse(image: &RgbImage, reference: &RgbImage, pixels: &[usize]) -> Option<f64> {
    let mut mask = vec![false; reference.pixels.len().min(image.pixels.len())];
    for &i in pixels {
        if let Some(m) = mask.get_mut(i) {
            *m = true;
        }
    }
    Some(crate::bench::relative_rmse(image, reference, &mask)).filter(|e| e.is_finite())
}

/// The mean of `values` and its standard error ([`crate::stats::RunningStats`]);
/// the error is 0 for fewer than two values.
pub fn mean_and_standard_error(values: &[f64]) -> (f64, f64) {
    let mut stats = crate::stats::RunningStats::default();
    values.iter().for_each(|v| stats.push(*v));
    (stats.mean(), stats.std_error())
}
