//! Denoising of the progressive image, a display and output stage: the
//! accumulator stays raw and unbiased, and the denoiser turns its mean and
//! per-pixel variance of the mean into a denoised image.
//!
//! How it works: an edge-avoiding a-trous wavelet filter ([`atrous`]) whose
//! range weight compares colours in standard errors of the mean. Each of
//! [`DenoiseSettings::iterations`] passes prefilters the variance (3x3), then
//! averages 5x5 B3-spline taps spaced 1, 2, 4, 8, 16 ... pixels apart, each
//! weighed by how far its colour lies from the pixel's in combined standard
//! errors, and carries the variance of that average to the next pass. So a
//! noisy cloud pixel averages over a wide footprint of neighbours that agree
//! with it within the noise, while exact pixels (background rays, whose
//! variance is 0) are left as they are and never take the cloud's light, and a
//! real edge (a difference of many standard errors) stops the averaging.
//! [`denoise_image`] runs the passes on the CPU with rayon, one row per task;
//! every pixel of a pass is a pure function of the last pass, so the result is
//! the same on any number of threads. `shaders/denoise.wgsl` and
//! [`crate::gpu::GpuDenoiser`] run the same passes on the GPU.
//!
//! Below two frames there is no variance estimate: [`denoise`] returns the mean
//! unchanged (so does [`denoise_image`] where every variance is 0).
//!
//! Why this filter: docs/denoise.md has the measurements on `ms_cloud`
//! (relative RMSE against a 2048-spp reference, bias of the mean over the cloud,
//! time per 512x512 denoise) that chose it and its defaults.

pub mod atrous;
mod settings;
#[cfg(test)]
mod tests;

pub use settings::{DenoiseDesc, DenoiseError, DenoiseSettings, ITERATIONS, STRENGTH, enabled_for, settings_for};

use crate::accumulator::Accumulator;
use crate::output::RgbImage;
use atrous::{PassInput, atrous_at, prefilter_variance_at};
use rayon::prelude::*;

/// The denoised mean of `acc`; with fewer than 2 frames (no variance
/// estimate) the mean unchanged.
pub fn denoise(acc: &Accumulator, settings: &DenoiseSettings) -> RgbImage {
    if acc.frames() < 2 {
        return acc.mean();
    }
    denoise_image(&acc.mean(), &acc.variance_of_mean(), settings)
}

/// `mean` denoised, weighed by `variance_of_mean` (the same size; pixels of
/// variance 0 stay exact). `settings` are used as given (validate them first:
/// a strength of 0 or NaN leaves nothing but NaN weights, which the passes skip).
pub fn denoise_image(mean: &RgbImage, variance_of_mean: &RgbImage, settings: &DenoiseSettings) -> RgbImage {
    let (width, height) = (mean.width, mean.height);
    let mut colour = mean.pixels.clone();
    let mut variance = variance_of_mean.pixels.clone();
    let inv_strength_sq = 1.0 / (settings.strength * settings.strength);
    for i in 0..settings.iterations {
        let input = PassInput { width, height, colour: &colour, variance: &variance, variance_filtered: &[] };
        let variance_filtered = per_pixel(width, height, |x, y| prefilter_variance_at(&input, x, y));
        let input = PassInput { variance_filtered: &variance_filtered, ..input };
        let out = per_pixel(width, height, |x, y| atrous_at(&input, x, y, 1 << i, inv_strength_sq));
        (colour, variance) = out.into_iter().unzip();
    }
    RgbImage { width, height, pixels: colour }
}

/// `f(x, y)` for every pixel, row-major, rows in parallel.
fn per_pixel<T: Send>(width: u32, height: u32, f: impl Fn(u32, u32) -> T + Sync) -> Vec<T> {
    (0..height).into_par_iter().flat_map_iter(|y| (0..width).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect()
}
