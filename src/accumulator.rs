//! Progressive accumulation of frames into a per-pixel running mean.
//!
//! How it works: each pixel keeps f64 sums of its samples and of their squares.
//! f64 holds 53 bits, so adding a million f32 samples loses nothing an f32 mean can
//! show (relative rounding ~1e6 * 1e-16), whereas an f32 running sum drifts after
//! ~1e4 frames. The squares give the per-pixel variance, hence the standard error
//! of the mean: the noise level of the image so far.

use crate::output::RgbImage;
use glam::{DVec3, Vec3};

/// Sums of samples for every pixel of a `width` x `height` image.
#[derive(Clone, Debug)]
pub struct Accumulator {
    width: u32,
    height: u32,
    sum: Vec<DVec3>,
    sum_sq: Vec<DVec3>,
    frames: u32,
}

impl Accumulator {
    /// An empty accumulator.
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Self { width, height, sum: vec![DVec3::ZERO; n], sum_sq: vec![DVec3::ZERO; n], frames: 0 }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Frames added so far (samples per pixel).
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// An accumulator holding sums computed elsewhere (the GPU's), `frames` samples per pixel.
    pub(crate) fn from_sums(width: u32, height: u32, sum: Vec<DVec3>, sum_sq: Vec<DVec3>, frames: u32) -> Self {
        Self { width, height, sum, sum_sq, frames }
    }

    /// Forgets every frame.
    pub fn clear(&mut self) {
        self.sum.fill(DVec3::ZERO);
        self.sum_sq.fill(DVec3::ZERO);
        self.frames = 0;
    }

    /// Rows of (sum, sum of squares) for parallel writers; call [`Self::finish_frame`] after.
    pub fn rows_mut(&mut self) -> impl rayon::iter::IndexedParallelIterator<Item = (&mut [DVec3], &mut [DVec3])> {
        use rayon::prelude::*;
        let w = self.width as usize;
        self.sum.par_chunks_mut(w).zip(self.sum_sq.par_chunks_mut(w))
    }

    /// Counts one more frame after its samples were added through [`Self::rows_mut`].
    pub fn finish_frame(&mut self) {
        self.frames += 1;
    }

    /// Adds one whole frame of samples (row-major); the renderers add through
    /// [`Self::rows_mut`], tests through this.
    #[cfg(any(test, feature = "test-support"))]
    pub fn add_frame(&mut self, samples: &[Vec3]) {
        for ((s, q), v) in self.sum.iter_mut().zip(&mut self.sum_sq).zip(samples) {
            let v = v.as_dvec3();
            *s += v;
            *q += v * v;
        }
        self.frames += 1;
    }

    /// The running mean as an f32 image (black before the first frame).
    pub fn mean(&self) -> RgbImage {
        let inv = if self.frames == 0 { 0.0 } else { 1.0 / self.frames as f64 };
        RgbImage {
            width: self.width,
            height: self.height,
            pixels: self.sum.iter().map(|s| (*s * inv).as_vec3()).collect(),
        }
    }

    /// RMS over pixels and channels of the per-pixel standard error of the mean:
    /// one number for the noise of the image so far.
    pub fn noise_rms(&self) -> f64 {
        let se = self.std_error();
        let n = (se.pixels.len() * 3).max(1) as f64;
        (se.pixels.iter().map(|p| p.as_dvec3().length_squared()).sum::<f64>() / n).sqrt()
    }

    /// Per-pixel standard error of the mean (per channel); zero below two frames.
    pub fn std_error(&self) -> RgbImage {
        let n = self.frames as f64;
        let pixels = self
            .sum
            .iter()
            .zip(&self.sum_sq)
            .map(|(s, q)| {
                if self.frames < 2 {
                    return Vec3::ZERO;
                }
                let mean = *s / n;
                let var = ((*q / n - mean * mean) * (n / (n - 1.0))).max(DVec3::ZERO);
                (var / n).map(f64::sqrt).as_vec3()
            })
            .collect();
        RgbImage { width: self.width, height: self.height, pixels }
    }

    /// Per-pixel variance of the mean (per channel): the square of
    /// [`Self::std_error`] (within an f32 rounding), zero below two frames. The
    /// denoiser weighs pixels by it.
    pub fn variance_of_mean(&self) -> RgbImage {
        let mut img = self.std_error();
        img.pixels.iter_mut().for_each(|p| *p *= *p);
        img
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_million_frames_of_a_constant_give_that_constant() {
        let c = Vec3::new(0.1, 0.7, 3.3);
        let mut acc = Accumulator::new(2, 1);
        for _ in 0..1_000_000 {
            acc.add_frame(&[c, c]);
        }
        assert_eq!(acc.frames(), 1_000_000);
        assert_eq!(acc.mean().pixels, vec![c, c]);
        // (An f32 running sum of the same samples would drift by many ulps: that
        // is why the sums are f64.)
    }

    #[test]
    fn std_error_of_alternating_samples() {
        let mut acc = Accumulator::new(1, 1);
        for i in 0..100 {
            acc.add_frame(&[Vec3::splat(if i % 2 == 0 { 0.0 } else { 2.0 })]);
        }
        assert_eq!(acc.mean().pixels[0], Vec3::ONE);
        // sample std = sqrt(100/99), standard error = that / 10.
        let se = acc.std_error().pixels[0].x as f64;
        assert!((se - (100.0f64 / 99.0).sqrt() / 10.0).abs() < 1e-6, "{se}");
        let var = acc.variance_of_mean().pixels[0].x as f64;
        assert!((var - 100.0 / 99.0 / 100.0).abs() < 1e-7, "{var}");
        assert!((acc.noise_rms() - (100.0f64 / 99.0).sqrt() / 10.0).abs() < 1e-6);
        acc.clear();
        assert_eq!(acc.frames(), 0);
    }
}
