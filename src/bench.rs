//! Measurements behind `volscope bench`: frame time and camera samples per second
//! of a scene, the specialised kernel against the general one, and the error that
//! baking costs against direct evaluation.
//!
//! How it works: a scene is rendered once to warm caches and the thread pool, then
//! `frames` frames are timed with a wall clock. Image comparisons render with the
//! same seed so only the code path (or the bake) differs.

use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use crate::renderer::{KernelPath, Renderer};
use std::sync::Arc;
use std::time::Instant;

/// Timing of one configuration.
#[derive(Clone, Debug)]
pub struct FrameTiming {
    /// Mean milliseconds per frame.
    pub ms_per_frame: f64,
    /// Camera rays (one per pixel per frame) per second.
    pub samples_per_sec: f64,
    /// Mean image of the timed frames.
    pub image: RgbImage,
}

/// Renders one warm-up frame, then times `frames` frames.
pub fn time_frames(scene: Arc<RenderScene>, width: u32, height: u32, frames: u32, path: KernelPath) -> FrameTiming {
    let mut r = Renderer::new(scene, width, height).with_path(path);
    r.render_frame();
    let mut timed = Renderer::new(r.scene().clone(), width, height).with_path(path);
    let start = Instant::now();
    for _ in 0..frames.max(1) {
        timed.render_frame();
    }
    let secs = start.elapsed().as_secs_f64() / frames.max(1) as f64;
    FrameTiming { ms_per_frame: secs * 1e3, samples_per_sec: (width * height) as f64 / secs, image: timed.image() }
}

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
