//! The volpath goals' measurements: how long a renderer takes to reach an
//! error, how noisy its image is after a time, the error curve against frames,
//! and a converged reference with its own error.
//!
//! How it works: every function renders one warm-up frame and discards it, then
//! renders frame after frame through [`ProgressiveRenderer`], counting only the
//! frames' own times; the checks between frames (the [`relative_rmse`] of the
//! mean against a reference over the pixels of a [`signal_mask`], or the
//! accumulator's noise at the end) are not timed. The statistics are
//! [`crate::metrics`]'s.

use crate::backend::{BackendError, ImageSize, ProgressiveRenderer};
use crate::metrics::{image_mean, relative_noise, relative_rmse};
use crate::output::RgbImage;
use crate::render_scene::RenderScene;

/// The pixels with signal: those whose ray through the pixel centre meets the
/// volume (row-major, `true` for a pixel with signal). Elsewhere every
/// estimator returns the background exactly.
pub fn signal_mask(scene: &RenderScene, size: ImageSize) -> Vec<bool> {
    let mut mask = Vec::with_capacity(size.pixels() as usize);
    for y in 0..size.height {
        for x in 0..size.width {
            let ray = scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, size.width, size.height);
            mask.push(scene.shape.intersect(&ray).is_some());
        }
    }
    mask
}

/// What [`time_to_error`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeToError {
    /// The target was reached within the time cap.
    pub reached: bool,
    /// Seconds of rendering (the frames' own times, not the checks between).
    pub secs: f64,
    /// Frames (samples per pixel) accumulated.
    pub frames: u32,
    /// Relative RMSE after the last frame.
    pub relative_rmse: f64,
}

/// One warm-up frame (discarded), then frame after frame until the mean's
/// [`relative_rmse`] against `reference` over `mask` is at most `target`, or
/// `max_secs` of rendering have passed. The check after each frame is not timed.
pub fn time_to_error(
    r: &mut dyn ProgressiveRenderer,
    reference: &RgbImage,
    mask: &[bool],
    target: f64,
    max_secs: f64,
) -> Result<TimeToError, BackendError> {
    r.render_batch(1, &|| false)?;
    r.clear()?;
    let mut secs = 0.0;
    loop {
        secs += r.render_batch(1, &|| false)?.unwrap_or_default().as_secs_f64();
        let e = relative_rmse(&r.mean()?, reference, mask);
        let reached = e <= target;
        if reached || secs >= max_secs {
            return Ok(TimeToError { reached, secs, frames: r.frames(), relative_rmse: e });
        }
    }
}

/// What [`noise_after`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseAfter {
    /// Seconds of rendering (the frames' own times).
    pub secs: f64,
    /// Frames (samples per pixel) accumulated.
    pub frames: u32,
    /// Mean of the image over all pixels and channels.
    pub mean: f64,
    /// [`Accumulator::noise_rms`](crate::accumulator::Accumulator::noise_rms):
    /// RMS over all pixels and channels of the per-pixel standard error.
    pub noise_rms: f64,
    /// `noise_rms / mean`: the relative noise of the whole image.
    pub relative_noise: f64,
    /// [`relative_noise`] over the pixels of the mask (those that see the volume).
    pub masked_relative_noise: f64,
}

/// One warm-up frame (discarded), then frames until `budget_secs` of rendering
/// have passed (the last frame finishes; at least two frames, the fewest a
/// standard error needs), then the accumulator's noise.
pub fn noise_after(
    r: &mut dyn ProgressiveRenderer,
    budget_secs: f64,
    mask: &[bool],
) -> Result<NoiseAfter, BackendError> {
    r.render_batch(1, &|| false)?;
    r.clear()?;
    let mut secs = 0.0;
    while r.frames() < 2 || secs < budget_secs {
        secs += r.render_batch(1, &|| false)?.unwrap_or_default().as_secs_f64();
    }
    let acc = r.accumulator()?;
    let mean = image_mean(&acc.mean());
    let noise_rms = acc.noise_rms();
    Ok(NoiseAfter {
        secs,
        frames: acc.frames(),
        mean,
        noise_rms,
        relative_noise: if mean > 0.0 { noise_rms / mean } else { f64::INFINITY },
        masked_relative_noise: relative_noise(&acc, mask),
    })
}

/// One warm-up frame (discarded), then frames until `max_secs` of rendering or
/// `max_frames` frames, or until the error is at most `stop_below`: the
/// [`relative_rmse`] of the mean against `reference` over `mask` after every
/// checkpoint frame count ([`crate::convergence::is_checkpoint`]), and after
/// the last frame. Only the frames' own times count, not the checks.
pub fn convergence_curve(
    r: &mut dyn ProgressiveRenderer,
    reference: &RgbImage,
    mask: &[bool],
    max_secs: f64,
    max_frames: u32,
    stop_below: f64,
) -> Result<crate::convergence::Curve, BackendError> {
    r.render_batch(1, &|| false)?;
    r.clear()?;
    let mut curve = crate::convergence::Curve::default();
    let mut secs = 0.0;
    loop {
        secs += r.render_batch(1, &|| false)?.unwrap_or_default().as_secs_f64();
        let frames = r.frames();
        let last = secs >= max_secs || frames >= max_frames;
        if crate::convergence::is_checkpoint(frames) || last {
            let e = relative_rmse(&r.mean()?, reference, mask);
            curve.push(frames, secs, e);
            if last || e <= stop_below {
                return Ok(curve);
            }
        }
    }
}

/// A converged reference from two independent halves: `render(seed)` gives the
/// mean image of one half, rendered with seeds `seed` and `seed + 1`; the
/// reference is their average, and its own relative RMSE over `mask` is
/// estimated as the RMS of (half a - half b) / 2 over the mean (the error of the
/// average of two independent estimates with that difference).
pub fn two_half_reference<E>(
    mask: &[bool],
    seed: u32,
    mut render: impl FnMut(u32) -> Result<RgbImage, E>,
) -> Result<(RgbImage, f64), E> {
    let a = render(seed)?;
    let b = render(seed.wrapping_add(1))?;
    let mean = RgbImage {
        width: a.width,
        height: a.height,
        pixels: a.pixels.iter().zip(&b.pixels).map(|(x, y)| (*x + *y) * 0.5).collect(),
    };
    let half_diff = RgbImage {
        width: a.width,
        height: a.height,
        pixels: a.pixels.iter().zip(&b.pixels).map(|(x, y)| (*x - *y) * 0.5 + *y).collect(),
    };
    // relative_rmse(half_diff, b) = RMS((a - b) / 2) / mean(b); over mean(mean)
    // instead, the denominators differ by the halves' noise only.
    let noise = relative_rmse(&half_diff, &b, mask);
    Ok((mean, noise))
}
