//! Comparing two images: the RMSE, largest difference, bias and non-finite count
//! that the study, the benchmarks, the viewer's convergence plot and the tests
//! read their errors from; and the statistics over the pixels of a mask that the
//! benchmarks' goals and the lessons read (relative RMSE against a reference,
//! the error of one of two independent runs, an accumulator's relative noise),
//! with the mean of an image.

use crate::accumulator::Accumulator;
use crate::output::RgbImage;

/// Differences between two images of the same size.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImageDiff {
    /// Root mean square of the per-channel differences.
    pub rmse: f64,
    /// Largest absolute per-channel difference.
    pub max_abs: f64,
    /// Mean of the reference over all channels (to read the others relative to).
    pub reference_mean: f64,
    /// Mean of (image - reference): the bias.
    pub mean_bias: f64,
    /// Count of pixels with a NaN or infinite channel in `image`.
    pub non_finite: usize,
}

/// Compares `image` against `reference`.
pub fn compare(image: &RgbImage, reference: &RgbImage) -> ImageDiff {
    let mut d = ImageDiff::default();
    let n = (image.pixels.len() * 3).max(1) as f64;
    for (a, b) in image.pixels.iter().zip(&reference.pixels) {
        if !a.is_finite() {
            d.non_finite += 1;
            continue;
        }
        for c in 0..3 {
            let e = a[c] as f64 - b[c] as f64;
            d.rmse += e * e;
            d.max_abs = d.max_abs.max(e.abs());
            d.mean_bias += e;
            d.reference_mean += b[c] as f64;
        }
    }
    d.rmse = (d.rmse / n).sqrt();
    d.mean_bias /= n;
    d.reference_mean /= n;
    d
}

/// Two noisy renders of the same scene compared through their own noise: what
/// "equal within noise" means for Monte Carlo images (CPU against GPU, volpath
/// against the converged marcher, an inflated majorant against a tight one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoisyDiff {
    /// Mean over pixels and channels of the first image.
    pub mean_a: f64,
    /// Mean over pixels and channels of the second image.
    pub mean_b: f64,
    /// (mean_a - mean_b) over the standard error of that difference (both
    /// images' per-pixel errors, pixels independent): |z| < 4 means the means agree.
    pub z: f64,
    /// Per-pixel RMS of the difference.
    pub rmse: f64,
    /// What that RMS would be from the noise alone: the RMS over pixels of the
    /// combined per-pixel standard errors.
    pub noise: f64,
}

impl NoisyDiff {
    /// rmse / noise: near 1 for two unbiased estimates of the same image.
    pub fn rmse_ratio(&self) -> f64 {
        self.rmse / self.noise.max(1e-300)
    }
}

/// Compares two accumulations (mean and per-pixel standard error) of one size.
pub fn compare_noisy(a: &crate::accumulator::Accumulator, b: &crate::accumulator::Accumulator) -> NoisyDiff {
    let (ma, mb) = (a.mean(), b.mean());
    let (sa, sb) = (a.std_error(), b.std_error());
    let n = (ma.pixels.len() * 3).max(1) as f64;
    let (mut sum_a, mut sum_b, mut var, mut sq) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..ma.pixels.len() {
        for c in 0..3 {
            let (x, y) = (ma.pixels[i][c] as f64, mb.pixels[i][c] as f64);
            let v = (sa.pixels[i][c] as f64).powi(2) + (sb.pixels[i][c] as f64).powi(2);
            sum_a += x;
            sum_b += y;
            var += v;
            sq += (x - y) * (x - y);
        }
    }
    let (mean_a, mean_b) = (sum_a / n, sum_b / n);
    // Var(mean over pixels) = sum of per-pixel variances / n^2 (channels of one
    // pixel are correlated; counting them as independent would understate the
    // error by at most sqrt(3), which the 4-sigma criteria leave room for).
    let se = (3.0 * var).sqrt() / n;
    let z = if se > 0.0 {
        (mean_a - mean_b) / se
    } else if mean_a == mean_b {
        0.0
    } else {
        f64::INFINITY
    };
    NoisyDiff { mean_a, mean_b, z, rmse: (sq / n).sqrt(), noise: (var / n).sqrt() }
}

/// Mean over the masked pixels and their three channels of `f(pixel index,
/// channel)`; `None` for an empty mask.
fn masked_mean(mask: &[bool], mut f: impl FnMut(usize, usize) -> f64) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0u64);
    for (i, _) in mask.iter().enumerate().filter(|(_, m)| **m) {
        for c in 0..3 {
            sum += f(i, c);
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Relative RMSE of `image` against `reference` over the pixels of `mask`:
/// sqrt(mean over masked pixels and channels of (image - reference)^2) divided
/// by the mean of the reference over the same pixels and channels. Infinite for
/// an empty mask or a black reference.
pub fn relative_rmse(image: &RgbImage, reference: &RgbImage, mask: &[bool]) -> f64 {
    let mse = masked_mean(mask, |i, c| (image.pixels[i][c] as f64 - reference.pixels[i][c] as f64).powi(2));
    let mean = masked_mean(mask, |i, c| reference.pixels[i][c] as f64);
    match (mse, mean) {
        (Some(e), Some(m)) if m > 0.0 => e.sqrt() / m,
        _ => f64::INFINITY,
    }
}

/// The relative RMSE of one of two independent, unbiased estimates of the same
/// image (two renders with different seeds, for the same time), over `mask`:
/// E|a - b|^2 = 2 sigma^2, so the RMS of their difference over sqrt(2), relative
/// to their mean there. Unlike the accumulator's standard error
/// ([`relative_noise`]), which assumes independent frames, this holds for the
/// stratified samplers too, whose frames are not independent but whose renders
/// with different seeds are.
pub fn two_run_relative_error(a: &RgbImage, b: &RgbImage, mask: &[bool]) -> f64 {
    let mse = masked_mean(mask, |i, c| (a.pixels[i][c] as f64 - b.pixels[i][c] as f64).powi(2));
    let mean = masked_mean(mask, |i, c| 0.5 * (a.pixels[i][c] as f64 + b.pixels[i][c] as f64));
    match (mse, mean) {
        (Some(e), Some(m)) if m > 0.0 => (e / 2.0).sqrt() / m,
        _ => f64::INFINITY,
    }
}

/// The accumulator's noise over the pixels of `mask` relative to its mean
/// there: RMS over masked pixels and channels of the per-pixel standard error,
/// over the mean of the image on those pixels (infinite for an empty mask or a
/// black image).
pub fn relative_noise(acc: &Accumulator, mask: &[bool]) -> f64 {
    let (mean, se) = (acc.mean(), acc.std_error());
    let var = masked_mean(mask, |i, c| (se.pixels[i][c] as f64).powi(2));
    let m = masked_mean(mask, |i, c| mean.pixels[i][c] as f64);
    match (var, m) {
        (Some(v), Some(m)) if m > 0.0 => v.sqrt() / m,
        _ => f64::INFINITY,
    }
}

/// Mean over all pixels and channels of `image`.
pub fn image_mean(image: &RgbImage) -> f64 {
    let n = (image.pixels.len() * 3).max(1) as f64;
    image.pixels.iter().map(|p| p.as_dvec3().element_sum()).sum::<f64>() / n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_runs_give_the_error_of_one() {
        // Two independent estimates of a flat image of 2, each with noise of
        // standard deviation 0.1 (uniform on +-0.1 sqrt 3): relative error 5 %.
        let mut state = 7u32;
        let mut noisy = || {
            let image: Vec<glam::Vec3> = (0..4096)
                .map(|_| {
                    let mut u = || {
                        state = crate::rng::pcg_hash(state);
                        (crate::rng::unit_f32(state) * 2.0 - 1.0) * 0.1 * 3f32.sqrt()
                    };
                    glam::Vec3::new(2.0 + u(), 2.0 + u(), 2.0 + u())
                })
                .collect();
            RgbImage { width: 64, height: 64, pixels: image }
        };
        let (a, b) = (noisy(), noisy());
        let all = vec![true; 4096];
        let e = two_run_relative_error(&a, &b, &all);
        // 12288 values: the estimate is within a few per cent of 0.05.
        assert!((e - 0.05).abs() < 0.05 * 0.04, "{e}");
        assert_eq!(two_run_relative_error(&a, &a, &all), 0.0);
        assert_eq!(two_run_relative_error(&a, &b, &vec![false; 4096]), f64::INFINITY);
    }

    #[test]
    fn relative_rmse_is_over_the_masked_pixels() {
        let img =
            |v: [f32; 2]| RgbImage { width: 2, height: 1, pixels: v.iter().map(|x| glam::Vec3::splat(*x)).collect() };
        let reference = img([2.0, 0.0]);
        let e = relative_rmse(&img([2.2, 0.0]), &reference, &[true, false]);
        assert!((e - 0.1).abs() < 1e-6, "{e}");
        // The unmasked pixel's error does not count.
        let e = relative_rmse(&img([2.2, 5.0]), &reference, &[true, false]);
        assert!((e - 0.1).abs() < 1e-6, "{e}");
        assert!(relative_rmse(&reference, &reference, &[false, false]).is_infinite());
    }
}
