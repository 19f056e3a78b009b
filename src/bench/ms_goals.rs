//! The multiple-scattering goals' measurements: the error of what a progressive
//! render shows after 1, 2, 5 and 10 s against a converged reference, bias and
//! noise apart, raw and processed (denoised) side by side.
//!
//! How it works:
//! - [`Reference`] is two independent halves `a` and `b` (other seeds than the
//!   measured run), averaged. Its own noise is estimated per pixel from the
//!   halves: `((a - b) / 2)^2` has the expectation of the variance of
//!   `(a + b) / 2`. It is cached in a small binary file (see [`Reference::save`])
//!   keyed by the scene, the size and the frames, so it is computed once.
//! - [`record_states`] renders one warm-up frame (discarded), then frame after
//!   frame until a time budget, keeping a copy of the accumulation after each
//!   frame with the rendering time so far (the frames' own times). Nothing is
//!   evaluated while it renders.
//! - [`at_budget`] picks, for a budget of t seconds, the last state whose
//!   rendering time is at most t: what a viewer that renders this way shows at t.
//!   For the processed image the processing time counts too: the state chosen is
//!   the last one with rendering time + processing time at most t (a viewer
//!   shows the processed image only once it is made).
//! - [`ErrorSplit::of`] measures an image over the pixels of a mask (those whose
//!   centre ray meets the volume): the relative RMSE against the reference as
//!   measured, the reference's own relative noise, the error against the truth
//!   estimated by subtracting the reference's noise variance from the mean
//!   squared difference (the two are independent, so their variances add), the
//!   bias of the mean over the mask, and the rest of the error once that bias
//!   is taken out. All are relative to the reference's mean over the mask.

use crate::accumulator::Accumulator;
use crate::backend::{BackendError, ProgressiveRenderer};
use crate::output::RgbImage;
use glam::Vec3;
use std::path::Path;

/// A converged reference from two independent halves.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// The mean of one half.
    pub half_a: RgbImage,
    /// The mean of the other half (another seed).
    pub half_b: RgbImage,
    /// Frames (samples per pixel) of each half.
    pub frames_per_half: u32,
}

/// Magic bytes of a cached reference file ("volscope reference", version 1).
const MAGIC: &[u8; 8] = b"VSREF1\0\0";

/// A cached reference file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceFileError {
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        source: std::io::Error,
    },
    /// The file is not a reference of the expected size.
    #[error("{path}: not a {width}x{height} reference file ({why})")]
    Malformed {
        /// The file.
        path: String,
        /// Expected width.
        width: u32,
        /// Expected height.
        height: u32,
        /// What is wrong.
        why: String,
    },
}

impl Reference {
    /// The reference image: the average of the halves.
    pub fn image(&self) -> RgbImage {
        self.combine(|a, b| (a + b) * 0.5)
    }

    /// Per-pixel estimate of the reference image's noise variance, `((a - b) / 2)^2`.
    pub fn noise_variance(&self) -> RgbImage {
        self.combine(|a, b| {
            let d = (a - b) * 0.5;
            d * d
        })
    }

    fn combine(&self, f: impl Fn(Vec3, Vec3) -> Vec3) -> RgbImage {
        RgbImage {
            width: self.half_a.width,
            height: self.half_a.height,
            pixels: self.half_a.pixels.iter().zip(&self.half_b.pixels).map(|(a, b)| f(*a, *b)).collect(),
        }
    }

    /// Writes the halves to `path` (made atomically: a temporary file renamed).
    pub fn save(&self, path: &Path) -> Result<(), ReferenceFileError> {
        let io = |source| ReferenceFileError::Io { path: path.display().to_string(), source };
        let mut bytes = Vec::with_capacity(20 + self.half_a.pixels.len() * 24);
        bytes.extend_from_slice(MAGIC);
        for v in [self.half_a.width, self.half_a.height, self.frames_per_half] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        for p in self.half_a.pixels.iter().chain(&self.half_b.pixels) {
            for c in p.to_array() {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, &bytes).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    }

    /// Reads a reference written by [`Self::save`], which must be `width` x `height`.
    pub fn load(path: &Path, width: u32, height: u32) -> Result<Self, ReferenceFileError> {
        let bytes = std::fs::read(path)
            .map_err(|source| ReferenceFileError::Io { path: path.display().to_string(), source })?;
        let bad = |why: String| ReferenceFileError::Malformed { path: path.display().to_string(), width, height, why };
        if bytes.len() < 20 || &bytes[..8] != MAGIC {
            return Err(bad("no reference header".into()));
        }
        let word =
            |i: usize| u32::from_le_bytes([bytes[8 + 4 * i], bytes[9 + 4 * i], bytes[10 + 4 * i], bytes[11 + 4 * i]]);
        let (w, h, frames) = (word(0), word(1), word(2));
        let n = w as usize * h as usize;
        if (w, h) != (width, height) {
            return Err(bad(format!("it holds {w}x{h}")));
        }
        if bytes.len() != 20 + n * 24 {
            return Err(bad(format!("{} bytes, expected {}", bytes.len(), 20 + n * 24)));
        }
        let floats: Vec<f32> =
            bytes[20..].chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        let image = |part: &[f32]| RgbImage {
            width: w,
            height: h,
            pixels: part.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect(),
        };
        Ok(Self { half_a: image(&floats[..n * 3]), half_b: image(&floats[n * 3..]), frames_per_half: frames })
    }
}

/// An image measured against a [`Reference`] over a mask; every figure is
/// relative to the reference's mean over the mask.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorSplit {
    /// RMS of (image - reference), as measured (the reference's noise included).
    pub measured_rmse: f64,
    /// The reference's own noise (RMS of its per-pixel noise estimate).
    pub reference_noise: f64,
    /// The error against the truth: sqrt(max(0, measured^2 - reference noise^2)).
    pub error: f64,
    /// (mean of the image - mean of the reference) over the mask: the bias of the
    /// mean, signed.
    pub bias: f64,
    /// The error once the bias of the mean is taken out: sqrt(max(0, error^2 - bias^2)).
    pub rest: f64,
}

impl ErrorSplit {
    /// `image` against `reference` over the pixels of `mask`; `None` for an empty
    /// mask or a reference that is black there.
    pub fn of(image: &RgbImage, reference: &Reference, mask: &[bool]) -> Option<Self> {
        let (r, var) = (reference.image(), reference.noise_variance());
        let (mut sq, mut ref_var, mut sum_img, mut sum_ref, mut n) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0u64);
        for (i, _) in mask.iter().enumerate().filter(|(_, m)| **m) {
            for c in 0..3 {
                let (x, y) = (image.pixels[i][c] as f64, r.pixels[i][c] as f64);
                sq += (x - y) * (x - y);
                ref_var += var.pixels[i][c] as f64;
                sum_img += x;
                sum_ref += y;
                n += 1;
            }
        }
        if n == 0 || sum_ref <= 0.0 {
            return None;
        }
        let n = n as f64;
        let mean = sum_ref / n;
        let (mse, ref_var) = (sq / n, ref_var / n);
        let bias = (sum_img - sum_ref) / n;
        let error_sq = (mse - ref_var).max(0.0);
        Some(Self {
            measured_rmse: mse.sqrt() / mean,
            reference_noise: ref_var.sqrt() / mean,
            error: error_sq.sqrt() / mean,
            bias: bias / mean,
            rest: (error_sq - bias * bias).max(0.0).sqrt() / mean,
        })
    }
}

/// The accumulation after one frame of [`record_states`].
#[derive(Clone, Debug)]
pub struct State {
    /// Seconds of rendering so far (the frames' own times).
    pub render_secs: f64,
    /// The accumulation then.
    pub accumulator: Accumulator,
}

/// One warm-up frame (discarded), then frames until `budget_secs` of rendering,
/// keeping the accumulation after each frame (nothing is evaluated meanwhile).
pub fn record_states(r: &mut dyn ProgressiveRenderer, budget_secs: f64) -> Result<Vec<State>, BackendError> {
    r.render_batch(1, &|| false)?;
    r.clear()?;
    let mut states = Vec::new();
    let mut secs = 0.0;
    while secs <= budget_secs {
        secs += r.render_batch(1, &|| false)?.unwrap_or_default().as_secs_f64();
        if secs <= budget_secs {
            states.push(State { render_secs: secs, accumulator: r.accumulator()?.into_owned() });
        }
    }
    Ok(states)
}

/// The last of `states` shown by `budget_secs`, when a state costs
/// `extra_secs(state)` more before it can be shown (0 for the raw image, the
/// processing time for a processed one); `None` when none is ready by then.
/// `extra_secs` is called on the candidates from the last back.
pub fn at_budget(states: &[State], budget_secs: f64, mut extra_secs: impl FnMut(&State) -> f64) -> Option<&State> {
    states.iter().rev().filter(|s| s.render_secs <= budget_secs).find(|s| s.render_secs + extra_secs(s) <= budget_secs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(values: &[f32]) -> RgbImage {
        RgbImage { width: values.len() as u32, height: 1, pixels: values.iter().map(|v| Vec3::splat(*v)).collect() }
    }

    #[test]
    fn the_split_subtracts_the_references_noise_and_separates_the_bias() {
        // Halves 0.9 and 1.1: reference 1, noise variance 0.01 per channel.
        let reference = Reference { half_a: img(&[0.9, 0.9]), half_b: img(&[1.1, 1.1]), frames_per_half: 4 };
        let mask = [true, true];
        // The truth (1) has no error.
        let exact = ErrorSplit::of(&img(&[1.0, 1.0]), &reference, &mask).unwrap();
        assert!(exact.measured_rmse.abs() < 1e-6 && exact.error == 0.0, "{exact:?}");
        assert!((exact.reference_noise - 0.1).abs() < 1e-6, "{exact:?}");
        // An image 1.2 everywhere measures 0.2 against the reference; the
        // estimate of the error against the truth takes the reference's noise
        // variance (0.01) out of the squared difference: sqrt(0.04 - 0.01).
        // (Here the halves' average happens to be exact, so it underestimates;
        // in expectation over the reference's noise it is right.)
        let high = ErrorSplit::of(&img(&[1.2, 1.2]), &reference, &mask).unwrap();
        assert!((high.measured_rmse - 0.2).abs() < 1e-6, "{high:?}");
        assert!((high.error - 0.03f64.sqrt()).abs() < 1e-6, "{high:?}");
        assert!((high.bias - 0.2).abs() < 1e-6, "{high:?}");
        assert_eq!(high.rest, 0.0, "all of it is the bias of the mean");
        // Unbiased on the whole but wrong per pixel: no bias, all rest.
        let spread = ErrorSplit::of(&img(&[0.5, 1.5]), &reference, &mask).unwrap();
        assert!(spread.bias.abs() < 1e-6 && (spread.rest - (0.25f64 - 0.01).sqrt()).abs() < 1e-6, "{spread:?}");
        assert!(ErrorSplit::of(&img(&[1.0, 1.0]), &reference, &[false, false]).is_none());
    }

    #[test]
    fn a_saved_reference_reads_back_and_a_wrong_one_is_refused() {
        let dir = std::env::temp_dir().join(format!("volscope-ref-{}", std::process::id()));
        let path = dir.join("r.bin");
        let reference = Reference { half_a: img(&[0.25, 3.0]), half_b: img(&[1.5, f32::MAX]), frames_per_half: 7 };
        reference.save(&path).unwrap();
        assert_eq!(Reference::load(&path, 2, 1).unwrap(), reference);
        let err = Reference::load(&path, 4, 4).unwrap_err().to_string();
        assert!(err.contains("holds 2x1"), "{err}");
        std::fs::write(&path, b"VSREF1\0\0short").unwrap();
        assert!(Reference::load(&path, 2, 1).unwrap_err().to_string().contains("no reference header"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_state_at_a_budget_waits_for_its_processing() {
        let acc = Accumulator::new(1, 1);
        let states: Vec<State> =
            [0.4, 0.8, 1.2].iter().map(|&s| State { render_secs: s, accumulator: acc.clone() }).collect();
        assert_eq!(at_budget(&states, 1.0, |_| 0.0).unwrap().render_secs, 0.8);
        assert_eq!(at_budget(&states, 1.0, |_| 0.3).unwrap().render_secs, 0.4);
        assert!(at_budget(&states, 1.0, |_| 0.7).is_none());
        assert!(at_budget(&states, 0.3, |_| 0.0).is_none());
    }
}
