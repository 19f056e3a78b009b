//! Comparing two images: the RMSE, largest difference, bias and non-finite count
//! that the study, the benchmarks, the viewer's convergence plot and the tests
//! read their errors from.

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
