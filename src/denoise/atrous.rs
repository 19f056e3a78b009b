//! One pass of the edge-avoiding a-trous wavelet filter, pixel by pixel: the
//! 3x3 prefilter of the variance ([`prefilter_variance_at`]) and the 5x5
//! B3-spline step whose range weight is measured in standard errors
//! ([`atrous_at`]).
//!
//! How it works: pass `i` (`step_px` = 2^i) reads 25 taps spaced `step_px`
//! apart. A tap q weighs `h(dx) h(dy) exp(-d^2 / strength^2)` for the pixel p,
//! where h is the B3 spline (1, 4, 6, 4, 1) / 16 and
//! `d^2 = |c_q - c_p|^2 / (v_p + v_q)` sums the three channels of the colour
//! difference over the three channels of the prefiltered variances: the
//! difference in standard errors of the difference. Taps outside the image are
//! left out and the weights renormalised. The pass returns the weighted mean
//! and its variance, `sum w^2 v_q / (sum w)^2`, which the next, wider pass
//! weighs by (so later passes only merge what still differs by less than the
//! remaining noise). A pixel whose own variance is below [`EXACT_RELATIVE_ERROR`]
//! of its value (a background ray, a converged pixel) is exact: it is kept as
//! it is, and it is no tap of its noisy neighbours either. Leaving exact taps
//! out took the shift of the mean over `ms_cloud` from -3.6 % to -0.3 % (64x64,
//! 4 spp, strength 4, against a 256-spp reference): the blue sky around the
//! white cloud no longer bleeds into its rim.
//!
//! Every function is a pure function of its inputs, in f32, mirrored line for
//! line by `shaders/denoise.wgsl` under the same names (`prefilter_variance_at`,
//! `atrous_at`, `is_exact`, `range_weight`, `B3_TAPS`, `PREFILTER_TAPS`).

use glam::Vec3;

/// The B3-spline taps (1, 4, 6, 4, 1) / 16 of one axis.
pub const B3_TAPS: [f32; 5] = [1.0 / 16.0, 0.25, 0.375, 0.25, 1.0 / 16.0];

/// The 3x3 prefilter of the variance along one axis: (1, 2, 1) / 4.
pub const PREFILTER_TAPS: [f32; 3] = [0.25, 0.5, 0.25];

/// A pixel whose standard error is at most this share of its value (per
/// channel) is exact and left unchanged. Background rays are exact to the last
/// bit on the CPU, but the GPU's f32 sum of squares leaves them a relative
/// standard error of ~1e-4 after many frames (the sum of squares is rounded to
/// 24 bits); 1e-3 stays above that, and a pixel known to 0.1 % needs no
/// denoising anyway (the goals are 5 to 10 %).
pub const EXACT_RELATIVE_ERROR: f32 = 1e-3;

/// The planes one pass reads: colour, its variance of the mean, and that
/// variance prefiltered, each `width * height` row-major.
#[derive(Clone, Copy, Debug)]
pub struct PassInput<'a> {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Colour of every pixel.
    pub colour: &'a [Vec3],
    /// Variance of the mean of every pixel.
    pub variance: &'a [Vec3],
    /// [`prefilter_variance_at`] of every pixel (read by [`atrous_at`] only).
    pub variance_filtered: &'a [Vec3],
}

/// Whether a pixel of `colour` and `variance` is exact (see [`EXACT_RELATIVE_ERROR`]).
pub fn is_exact(colour: Vec3, variance: Vec3) -> bool {
    let limit = colour.abs() * EXACT_RELATIVE_ERROR;
    variance.cmple(limit * limit).all()
}

/// The variance at (x, y) averaged over its 3x3 neighbourhood with
/// [`PREFILTER_TAPS`] (taps outside the image left out).
pub fn prefilter_variance_at(input: &PassInput, x: u32, y: u32) -> Vec3 {
    let mut sum = Vec3::ZERO;
    let mut weight_sum = 0.0;
    for ty in 0..3 {
        let qy = y as i32 + ty - 1;
        if qy < 0 || qy >= input.height as i32 {
            continue;
        }
        for tx in 0..3 {
            let qx = x as i32 + tx - 1;
            if qx < 0 || qx >= input.width as i32 {
                continue;
            }
            let w = PREFILTER_TAPS[tx as usize] * PREFILTER_TAPS[ty as usize];
            sum += w * input.variance[(qy as u32 * input.width + qx as u32) as usize];
            weight_sum += w;
        }
    }
    sum / weight_sum
}

/// exp(-d^2 / strength^2) for colours `c_p`, `c_q` and prefiltered variances
/// `v_p`, `v_q`. Where both variances are 0, equal colours weigh 1 and any
/// difference 0 (the division by the smallest normal f32 sends d^2 to a huge
/// value or infinity, and exp to 0).
pub fn range_weight(c_p: Vec3, c_q: Vec3, v_p: Vec3, v_q: Vec3, inv_strength_sq: f32) -> f32 {
    let d = c_q - c_p;
    let variance_sum = (v_p + v_q).element_sum();
    let distance_sq = d.dot(d) / variance_sum.max(f32::MIN_POSITIVE);
    (-distance_sq * inv_strength_sq).exp()
}

/// One a-trous step at (x, y) with taps `step_px` apart: the filtered colour
/// and its variance of the mean. `inv_strength_sq` is 1 / strength^2.
pub fn atrous_at(input: &PassInput, x: u32, y: u32, step_px: u32, inv_strength_sq: f32) -> (Vec3, Vec3) {
    let index = (y * input.width + x) as usize;
    let c_p = input.colour[index];
    let v_p = input.variance[index];
    if is_exact(c_p, v_p) {
        return (c_p, v_p);
    }
    let vf_p = input.variance_filtered[index];
    let mut colour_sum = Vec3::ZERO;
    let mut variance_sum = Vec3::ZERO;
    let mut weight_sum = 0.0;
    for ty in 0..5 {
        let qy = y as i32 + (ty - 2) * step_px as i32;
        if qy < 0 || qy >= input.height as i32 {
            continue;
        }
        for tx in 0..5 {
            let qx = x as i32 + (tx - 2) * step_px as i32;
            if qx < 0 || qx >= input.width as i32 {
                continue;
            }
            let q = (qy as u32 * input.width + qx as u32) as usize;
            let c_q = input.colour[q];
            let v_q = input.variance[q];
            // Exact neighbours (the background around a cloud) are left out: a
            // noisy pixel never takes their light either.
            if is_exact(c_q, v_q) {
                continue;
            }
            let w = B3_TAPS[tx as usize]
                * B3_TAPS[ty as usize]
                * range_weight(c_p, c_q, vf_p, input.variance_filtered[q], inv_strength_sq);
            // A NaN neighbour gives a NaN weight, an infinite one 0 (and 0 * inf
            // would be NaN): leave both out.
            if w.is_nan() || w == 0.0 {
                continue;
            }
            colour_sum += w * c_q;
            variance_sum += w * w * v_q;
            weight_sum += w;
        }
    }
    // The centre tap (not exact, d = 0) weighs B3_TAPS[2]^2 > 0 unless c_p is
    // not finite.
    if weight_sum == 0.0 {
        return (c_p, v_p);
    }
    (colour_sum / weight_sum, variance_sum / (weight_sum * weight_sum))
}
