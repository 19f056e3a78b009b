//! Measurements behind `volscope bench`: frame times of a scene on either
//! backend, through the one renderer interface.
//!
//! How it works: [`measure`] renders one warm-up frame (on the GPU this compiles
//! the pipeline), clears, then times `frames` frames one at a time with
//! [`ProgressiveRenderer::time_frame`]; the figure is the median, of the GPU's
//! timestamp queries where there are some, else of the wall time. Image
//! comparisons render with the same seed so only the code path (or the bake)
//! differs.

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
