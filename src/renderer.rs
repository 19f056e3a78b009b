//! The progressive CPU renderer: one sample per pixel per frame, accumulated.
//!
//! How it works: frame f sends, for pixel (x, y), a ray through a uniformly random
//! point of the pixel (or its centre without pixel jitter), with random numbers
//! keyed by (pixel index, f, seed), so a frame's image is the same whatever thread
//! renders which row. Rows run in parallel on rayon's pool (all cores) and add
//! straight into the accumulator's f64 sums.

use crate::accumulator::Accumulator;
use crate::integrator::{trace, trace_general};
use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use crate::rng::{PixelSampler, STREAM_PIXEL};
use glam::Vec3;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Which integrator code runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KernelPath {
    /// The kernel specialised for the scene (the default).
    #[default]
    Specialized,
    /// The general kernel that does every feature's work (for comparison).
    General,
}

/// The sample for pixel (`x`, `y`) of frame `frame`.
#[inline]
pub fn render_pixel(
    scene: &RenderScene,
    x: u32,
    y: u32,
    width: u32,
    height: u32,
    frame: u32,
    path: KernelPath,
) -> Vec3 {
    let sampler = PixelSampler::new(y * width + x, frame, scene.settings.seed);
    let (u, v) = if scene.settings.pixel_jitter {
        let s = sampler.stream(STREAM_PIXEL);
        (s.get(0), s.get(1))
    } else {
        (0.5, 0.5)
    };
    let ray = scene.camera.ray(x as f32 + u, y as f32 + v, width, height);
    match path {
        KernelPath::Specialized => trace(scene, &ray, &sampler),
        KernelPath::General => trace_general(scene, &ray, &sampler),
    }
}

/// A progressive render of one scene at one resolution.
pub struct Renderer {
    scene: Arc<RenderScene>,
    accum: Accumulator,
    path: KernelPath,
}

impl Renderer {
    /// A renderer with nothing accumulated.
    pub fn new(scene: Arc<RenderScene>, width: u32, height: u32) -> Self {
        Self { scene, accum: Accumulator::new(width, height), path: KernelPath::Specialized }
    }

    /// Chooses the kernel (and restarts accumulation).
    pub fn with_path(mut self, path: KernelPath) -> Self {
        self.path = path;
        self.accum.clear();
        self
    }

    /// The scene being rendered.
    pub fn scene(&self) -> &Arc<RenderScene> {
        &self.scene
    }

    /// Replaces the scene and restarts accumulation.
    /// Drops the accumulated frames.
    pub fn clear(&mut self) {
        self.accum.clear();
    }

    pub fn set_scene(&mut self, scene: Arc<RenderScene>) {
        self.scene = scene;
        self.accum.clear();
    }

    /// Renders and accumulates one frame; returns how long it took.
    pub fn render_frame(&mut self) -> Duration {
        self.render_frame_unless(&|| false).unwrap_or_default()
    }

    /// Renders one frame, checking `cancel` before each row. If it returns true
    /// the frame is abandoned, the accumulation cleared (a half-added frame would
    /// bias it) and `None` returned. The viewer uses this to drop a frame as soon
    /// as the parameters change.
    pub fn render_frame_unless(&mut self, cancel: &(dyn Fn() -> bool + Sync)) -> Option<Duration> {
        let start = Instant::now();
        let (w, h) = (self.accum.width(), self.accum.height());
        let frame = self.accum.frames();
        let (scene, path) = (&*self.scene, self.path);
        let cancelled = std::sync::atomic::AtomicBool::new(false);
        self.accum.rows_mut().enumerate().for_each(|(y, (sum, sum_sq))| {
            if cancelled.load(std::sync::atomic::Ordering::Relaxed) || cancel() {
                cancelled.store(true, std::sync::atomic::Ordering::Relaxed);
                return;
            }
            for x in 0..w {
                let v = render_pixel(scene, x, y as u32, w, h, frame, path).as_dvec3();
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
    pub fn accumulator(&self) -> &Accumulator {
        &self.accum
    }

    /// Frames accumulated.
    pub fn frames(&self) -> u32 {
        self.accum.frames()
    }

    /// The current mean image.
    pub fn image(&self) -> RgbImage {
        self.accum.mean()
    }
}

/// Renders `frames` frames of `scene` at `width` x `height` and returns the mean.
pub fn render_image(scene: Arc<RenderScene>, width: u32, height: u32, frames: u32) -> RgbImage {
    let mut r = Renderer::new(scene, width, height);
    for _ in 0..frames {
        r.render_frame();
    }
    r.image()
}
