//! Measurements behind `volscope bench`: frame times of a scene on either
//! backend, through the one renderer interface; what a volpath sample costs; and
//! the volpath goals, which time how long an image takes to reach an error; and
//! the smoke solver's step time (`smoke`).
//!
//! How it works: [`measure`] renders one warm-up frame (on the GPU this compiles
//! the pipeline), clears, then times `frames` frames one at a time with
//! [`ProgressiveRenderer::time_frame`]; the figure is the median, of the GPU's
//! timestamp queries where there are some, else of the wall time. Image
//! comparisons render with the same seed so only the code path (or the bake)
//! differs.
//!
//! volpath (in `paths`): a camera sample is one path (one pixel of one frame),
//! so samples per second are paths per second. What a path does is counted
//! apart from the timed frames, never inside them: [`count_paths`] traces a
//! regular lattice of pixels of frame 0 (the same random numbers as the first
//! timed frame) on one thread with a
//! [`TrackObserver`](crate::integrator::tracking::TrackObserver) that counts the
//! trackers' tentative collisions (one density lookup each) and the scattering
//! vertices. [`check_volpath`] tells whether a backend really runs volpath: a
//! GPU backend that does not know it may refuse the scene, or render it with
//! the ray marcher, which gives an image bit-identical to the same scene with
//! `integrator = "ray_march"`.
//!
//! Goals (in `goals`): [`time_to_error`] renders frame after frame and, between
//! frames (the check is not timed), compares the mean with a reference by
//! [`relative_rmse`] over the pixels of a [`signal_mask`]; [`noise_after`]
//! renders for a time budget and reports the accumulator's own noise
//! ([`Accumulator::noise_rms`](crate::accumulator::Accumulator::noise_rms))
//! relative to the image mean. The image statistics themselves (relative RMSE,
//! the error of two runs, relative noise, image mean) are [`crate::metrics`]'s,
//! re-exported here.

mod goals;
pub mod ms_goals;
pub mod octave_fit;
mod paths;
pub mod playback;
pub mod smoke;

pub use crate::metrics::{image_mean, relative_noise, relative_rmse, two_run_relative_error};
pub use goals::{
    NoiseAfter, TimeToError, convergence_curve, noise_after, signal_mask, time_to_error, two_half_reference,
};
pub use paths::{CHECK_SIZE, PathCounts, VolpathUnavailable, check_volpath, count_paths, lattice};

use crate::backend::{BackendError, ProgressiveRenderer};
use crate::output::RgbImage;
use std::time::Instant;

/// What [`measure`] found.
#[derive(Clone, Debug)]
pub struct Throughput {
    /// The warm-up frame (pipeline compilation included on the GPU), milliseconds.
    pub first_frame_ms: f64,
    /// Median wall milliseconds per frame (submit to completion on the GPU).
    pub wall_ms_per_frame: f64,
    /// Median GPU milliseconds per frame from timestamp queries, when available.
    pub gpu_ms_per_frame: Option<f64>,
    /// Camera rays (one per pixel per frame) per second, from the frame time
    /// ([`Self::ms_per_frame`]).
    pub samples_per_sec: f64,
    /// Mean image of the timed frames.
    pub image: RgbImage,
}

impl Throughput {
    /// The frame time figure: GPU time where measured, else wall time.
    pub fn ms_per_frame(&self) -> f64 {
        self.gpu_ms_per_frame.unwrap_or(self.wall_ms_per_frame)
    }
}

/// Median of `v` (sorted in place); 0 for none.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// Renders one warm-up frame, clears, then times `frames` frames one by one.
pub fn measure(r: &mut dyn ProgressiveRenderer, frames: u32) -> Result<Throughput, BackendError> {
    let start = Instant::now();
    r.time_frame()?;
    let first_frame_ms = start.elapsed().as_secs_f64() * 1e3;
    r.clear()?;
    let (mut wall, mut gpu) = (Vec::new(), Vec::new());
    for _ in 0..frames.max(1) {
        let t = r.time_frame()?;
        wall.push(t.wall.as_secs_f64() * 1e3);
        if let Some(g) = t.gpu {
            gpu.push(g.as_secs_f64() * 1e3);
        }
    }
    let wall_ms_per_frame = median(&mut wall);
    let gpu_ms_per_frame = (!gpu.is_empty()).then(|| median(&mut gpu));
    let ms = gpu_ms_per_frame.unwrap_or(wall_ms_per_frame);
    Ok(Throughput {
        first_frame_ms,
        wall_ms_per_frame,
        gpu_ms_per_frame,
        samples_per_sec: r.size().pixels() as f64 / (ms / 1e3),
        image: r.mean()?,
    })
}

/// Frame times of several renderers whose frames alternate, as [`measure_alternating`] found them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlternatingTimes {
    /// The fastest frame, milliseconds (GPU time where measured, else wall time).
    pub min_ms: f64,
    /// The median frame, milliseconds.
    pub median_ms: f64,
}

/// Renders one warm-up frame of each renderer, clears them, then times `frames`
/// rounds in which every renderer renders one frame, in turn. On a machine whose
/// speed drifts (a shared host), configurations measured this way meet the same
/// drift, so their ratio means something where separate runs would not.
pub fn measure_alternating(
    renderers: &mut [Box<dyn ProgressiveRenderer>],
    frames: u32,
) -> Result<Vec<AlternatingTimes>, BackendError> {
    for r in renderers.iter_mut() {
        r.time_frame()?;
        r.clear()?;
    }
    let mut times = vec![Vec::with_capacity(frames as usize); renderers.len()];
    for _ in 0..frames.max(1) {
        for (r, t) in renderers.iter_mut().zip(&mut times) {
            let f = r.time_frame()?;
            t.push(f.gpu.unwrap_or(f.wall).as_secs_f64() * 1e3);
        }
    }
    Ok(times
        .iter_mut()
        .map(|t| AlternatingTimes { min_ms: t.iter().copied().fold(f64::INFINITY, f64::min), median_ms: median(t) })
        .collect())
}
