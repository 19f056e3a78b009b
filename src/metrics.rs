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
