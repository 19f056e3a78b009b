//! The progressive CPU renderer: one sample per pixel per frame, accumulated.
//!
//! How it works: frame f sends, for pixel (x, y), a ray through a uniformly random
//! point of the pixel (or its centre without pixel jitter), with random numbers
//! keyed by (pixel index, f, seed), so a frame's image is the same whatever thread
//! renders which row. Rows run in parallel on rayon's pool (all cores) and add
//! straight into the accumulator's f64 sums. The kernel is the one
//! [`KernelFeatures::for_scene`] picks, decided once per scene and path.

use super::{Backend, BackendError, Cancel, FrameTiming, ImageSize, ProgressiveRenderer};
use crate::accumulator::Accumulator;
use crate::camera::Ray;
use crate::integrator::{KernelFeatures, KernelPath, trace};
use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use crate::rng::{PixelSampler, STREAM_PIXEL};
use glam::Vec3;
use rayon::prelude::*;
use std::borrow::Cow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The camera ray and random numbers of pixel (`x`, `y`) in frame `frame`: what
/// every CPU sample starts from (the renderer, and the bench's path counts).
#[inline]
pub fn camera_sample(scene: &RenderScene, x: u32, y: u32, size: ImageSize, frame: u32) -> (Ray, PixelSampler) {
    let s = &scene.settings;
    let sampler = PixelSampler::for_pixel(s.sampler, (x, y), y * size.width + x, frame, s.seed);
    let (u, v) = if s.pixel_jitter { sampler.stream(STREAM_PIXEL).get_2d(0) } else { (0.5, 0.5) };
    (scene.camera.ray(x as f32 + u, y as f32 + v, size.width, size.height), sampler)
}

/// The sample for pixel (`x`, `y`) of frame `frame` of a `width` x `height` image.
#[inline]
pub fn render_pixel(
    scene: &RenderScene,
    features: &KernelFeatures,
    x: u32,
    y: u32,
    size: ImageSize,
    frame: u32,
) -> Vec3 {
    let (ray, sampler) = camera_sample(scene, x, y, size, frame);
    trace(scene, features, &ray, &sampler, &mut ())
}

/// A progressive render of one scene at one resolution on the CPU.
pub struct CpuRenderer {
    scene: Arc<RenderScene>,
    accum: Accumulator,
    path: KernelPath,
    features: KernelFeatures,
}

impl CpuRenderer {
    /// A renderer with nothing accumulated, on the specialised kernel.
    pub fn new(scene: Arc<RenderScene>, width: u32, height: u32) -> Self {
        let features = KernelFeatures::for_scene(&scene, KernelPath::Specialized);
        Self { scene, accum: Accumulator::new(width, height), path: KernelPath::Specialized, features }
    }

    /// Renders one frame, checking `cancel` before each row. If it returns true
    /// the frame is abandoned, the accumulation cleared (a half-added frame would
    /// bias it) and `None` returned.
    pub fn render_frame(&mut self, cancel: Cancel) -> Option<Duration> {
        let start = Instant::now();
        let size = ImageSize::new(self.accum.width(), self.accum.height());
        let frame = self.accum.frames();
        let (scene, features) = (&*self.scene, &self.features);
        let cancelled = AtomicBool::new(false);
        self.accum.rows_mut().enumerate().for_each(|(y, (sum, sum_sq))| {
            if cancelled.load(Ordering::Relaxed) || cancel() {
                cancelled.store(true, Ordering::Relaxed);
                return;
            }
            for x in 0..size.width {
                let v = render_pixel(scene, features, x, y as u32, size, frame).as_dvec3();
                sum[x as usize] += v;
                sum_sq[x as usize] += v * v;
            }
        });
        if cancelled.into_inner() {
            self.accum.clear();
            return None;
        }
        self.accum.finish_frame();
        Some(start.elapsed())
    }

    /// The accumulation so far.
    pub fn accumulation(&self) -> &Accumulator {
        &self.accum
    }
}

impl ProgressiveRenderer for CpuRenderer {
    fn backend(&self) -> Backend {
        Backend::Cpu
    }

    fn size(&self) -> ImageSize {
        ImageSize::new(self.accum.width(), self.accum.height())
    }

    fn scene(&self) -> &Arc<RenderScene> {
        &self.scene
    }

    fn set_scene(&mut self, scene: Arc<RenderScene>) -> Result<(), BackendError> {
        self.features = KernelFeatures::for_scene(&scene, self.path);
        self.scene = scene;
        self.accum.clear();
        Ok(())
    }

    fn kernel_path(&self) -> KernelPath {
        self.path
    }

    fn set_kernel_path(&mut self, path: KernelPath) -> Result<(), BackendError> {
        self.path = path;
        self.features = KernelFeatures::for_scene(&self.scene, path);
        self.accum.clear();
        Ok(())
    }

    fn features(&self) -> KernelFeatures {
        self.features
    }

    fn frames(&self) -> u32 {
        self.accum.frames()
    }

    fn clear(&mut self) -> Result<(), BackendError> {
        self.accum.clear();
        Ok(())
    }

    /// One frame at a time: a CPU frame is long enough that batching buys nothing,
    /// and the caller gets control (and a chance to cancel) after each.
    fn max_batch(&self) -> u32 {
        1
    }

    fn render_batch(&mut self, count: u32, cancel: Cancel) -> Result<Option<Duration>, BackendError> {
        let start = Instant::now();
        for _ in 0..count.max(1) {
            if self.render_frame(cancel).is_none() {
                return Ok(None);
            }
        }
        Ok(Some(start.elapsed()))
    }

    fn time_frame(&mut self) -> Result<FrameTiming, BackendError> {
        let wall = self.render_frame(&|| false).unwrap_or_default();
        Ok(FrameTiming { wall, gpu: None })
    }

    fn accumulator(&self) -> Result<Cow<'_, Accumulator>, BackendError> {
        Ok(Cow::Borrowed(&self.accum))
    }

    fn mean(&self) -> Result<RgbImage, BackendError> {
        Ok(self.accum.mean())
    }
}

/// Renders `frames` frames of `scene` at `width` x `height` on the CPU and
/// returns the mean (the reference the tests compare against).
pub fn render_image(scene: Arc<RenderScene>, width: u32, height: u32, frames: u32) -> RgbImage {
    let mut r = CpuRenderer::new(scene, width, height);
    // The one batch loop; the CPU renderer cannot fail.
    let _ = super::render_frames(&mut r, frames, |_| {});
    r.accum.mean()
}
