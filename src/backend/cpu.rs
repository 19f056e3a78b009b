//! The progressive CPU renderer: one sample per pixel per frame, accumulated.
//!
//! How it works: frame f sends, for pixel (x, y), a ray through a uniformly random
//! point of the pixel (or its centre without pixel jitter), with random numbers
//! keyed by (pixel index, f, seed), so a frame's image is the same whatever thread
//! renders which row. Rows run in parallel on rayon's pool (all cores) and add
//! straight into the accumulator's f64 sums. The kernel is the one
//! [`KernelFeatures::for_scene`] picks, decided once per scene and path.
//!
//! Order layers ([`CpuRenderer::set_orders`]): for a volpath scene the same
//! samples, in the same pass, also go by scattering order into an
//! [`OrderAccumulator`], which reweights the image to another albedo at once.
//! Off (`None`, the default) the loop is the plain one: the sink is `()`.

use super::{Backend, BackendError, Cancel, FrameTiming, ImageSize, ProgressiveRenderer};
use crate::accumulator::Accumulator;
use crate::camera::Ray;
use crate::integrator::orders::OrderSink;
use crate::integrator::{IntegratorFeatures, KernelFeatures, KernelPath, trace, volpath};
use crate::order_accumulator::{OrderAccumulator, OrderError, medium_albedo};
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

/// [`render_pixel`] reporting volpath's contributions by order to `sink` (the
/// ray marcher has no orders: it reports nothing).
#[inline]
fn render_pixel_orders<S: OrderSink>(
    scene: &RenderScene,
    features: &KernelFeatures,
    (x, y): (u32, u32),
    size: ImageSize,
    frame: u32,
    sink: &mut S,
) -> Vec3 {
    let (ray, sampler) = camera_sample(scene, x, y, size, frame);
    match &features.integrator {
        IntegratorFeatures::Volpath(f) => volpath::trace(scene, &features.shared, f, &ray, &sampler, &mut (), sink),
        IntegratorFeatures::RayMarch(_) => trace(scene, features, &ray, &sampler, &mut ()),
    }
}

/// A progressive render of one scene at one resolution on the CPU.
pub struct CpuRenderer {
    scene: Arc<RenderScene>,
    accum: Accumulator,
    path: KernelPath,
    features: KernelFeatures,
    /// K of the order layers asked for ([`Self::set_orders`]).
    max_order: Option<u32>,
    /// The layers, while `max_order` is set and the scene is volpath.
    orders: Option<OrderAccumulator>,
}

impl CpuRenderer {
    /// A renderer with nothing accumulated, on the specialised kernel.
    pub fn new(scene: Arc<RenderScene>, width: u32, height: u32) -> Self {
        let features = KernelFeatures::for_scene(&scene, KernelPath::Specialized);
        Self {
            scene,
            accum: Accumulator::new(width, height),
            path: KernelPath::Specialized,
            features,
            max_order: None,
            orders: None,
        }
    }

    /// Keeps, from the next frame, order layers 0..=K (`Some(K)`, K in
    /// [`crate::limits::ORDER_MAX`]; [`crate::limits::ORDER_DEFAULT`] is the
    /// measured choice) beside the plain accumulation, or none (`None`, the
    /// default, which costs nothing). Clears the accumulation, so that both
    /// hold the same frames. The layers exist while the scene is volpath
    /// ([`Self::orders`] is `None` for a ray-marched one); K stays asked for
    /// across [`ProgressiveRenderer::set_scene`], which starts them afresh at
    /// the new scene's albedo (none, if a new scene's emission layers would
    /// take them over [`crate::limits::ORDER_MAX_BYTES`]). Refused: K out of
    /// range, or layers over that limit at this resolution.
    pub fn set_orders(&mut self, max_order: Option<u32>) -> Result<(), OrderError> {
        self.orders = None;
        self.max_order = None;
        if let Some(k) = max_order {
            // Checked even for a scene that would not use them now.
            OrderAccumulator::new(0, 0, k, false, Vec3::ONE)?;
        }
        self.max_order = max_order;
        self.orders = self.new_orders()?;
        self.accum.clear();
        Ok(())
    }

    /// The order layers, when asked for and the scene is volpath: read a layer
    /// with [`OrderAccumulator::layer`], the image at another albedo with
    /// [`OrderAccumulator::reweighted`] (from [`OrderAccumulator::albedo`]).
    pub fn orders(&self) -> Option<&OrderAccumulator> {
        self.orders.as_ref()
    }

    /// Moves the order layers out (for a viewer that keeps showing them,
    /// reweighted, while a new albedo renders) and starts fresh ones, with the
    /// plain accumulation cleared.
    pub fn take_orders(&mut self) -> Option<OrderAccumulator> {
        let fresh = self.new_orders().ok().flatten();
        self.accum.clear();
        std::mem::replace(&mut self.orders, fresh)
    }

    /// Empty layers for the current scene, if asked for and volpath.
    fn new_orders(&self) -> Result<Option<OrderAccumulator>, OrderError> {
        let (Some(k), IntegratorFeatures::Volpath(_)) = (self.max_order, &self.features.integrator) else {
            return Ok(None);
        };
        let m = &self.scene.medium;
        let (w, h) = (self.accum.width(), self.accum.height());
        OrderAccumulator::new(w, h, k, m.emission.is_some(), medium_albedo(m)).map(Some)
    }

    /// Forgets every frame of both accumulations.
    fn clear_all(&mut self) {
        self.accum.clear();
        if let Some(o) = &mut self.orders {
            o.clear(medium_albedo(&self.scene.medium));
        }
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
        // One row of order layers per image row, or none.
        let (layout, mut order_rows) = match &mut self.orders {
            Some(o) => {
                let (layout, rows) = o.rows_mut();
                (Some(layout), rows.map(Some).collect())
            }
            None => (None, (0..size.height).map(|_| None).collect::<Vec<_>>()),
        };
        self.accum.rows_mut().zip(order_rows.par_iter_mut()).enumerate().for_each(|(y, ((sum, sum_sq), layers))| {
            if cancelled.load(Ordering::Relaxed) || cancel() {
                cancelled.store(true, Ordering::Relaxed);
                return;
            }
            for x in 0..size.width {
                let v = match (layout, layers.as_deref_mut()) {
                    (Some(layout), Some(row)) => {
                        let mut sink = layout.pixel(row, x);
                        render_pixel_orders(scene, features, (x, y as u32), size, frame, &mut sink)
                    }
                    _ => render_pixel(scene, features, x, y as u32, size, frame),
                };
                let v = v.as_dvec3();
                sum[x as usize] += v;
                sum_sq[x as usize] += v * v;
            }
        });
        drop(order_rows);
        if cancelled.into_inner() {
            self.clear_all();
            return None;
        }
        self.accum.finish_frame();
        if let Some(o) = &mut self.orders {
            o.finish_frame();
        }
        Some(start.elapsed())
    }

    /// The accumulation so far.
    pub fn accumulation(&self) -> &Accumulator {
        &self.accum
    }
}

impl ProgressiveRenderer for CpuRenderer {
    fn as_cpu_mut(&mut self) -> Option<&mut CpuRenderer> {
        Some(self)
    }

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
        // Layers at the new scene's albedo; none beyond ORDER_MAX_BYTES (set_orders
        // checked the size without emission layers): set_scene cannot refuse.
        self.orders = self.new_orders().ok().flatten();
        Ok(())
    }

    fn kernel_path(&self) -> KernelPath {
        self.path
    }

    fn set_kernel_path(&mut self, path: KernelPath) -> Result<(), BackendError> {
        self.path = path;
        self.features = KernelFeatures::for_scene(&self.scene, path);
        self.clear_all();
        Ok(())
    }

    fn features(&self) -> KernelFeatures {
        self.features
    }

    fn frames(&self) -> u32 {
        self.accum.frames()
    }

    fn clear(&mut self) -> Result<(), BackendError> {
        self.clear_all();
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

    fn set_orders(&mut self, max_order: Option<u32>) -> Result<(), BackendError> {
        Ok(CpuRenderer::set_orders(self, max_order)?)
    }

    fn has_orders(&self) -> bool {
        self.orders.is_some()
    }

    fn order_layers(&self) -> Result<Option<OrderAccumulator>, BackendError> {
        Ok(self.orders.clone())
    }

    fn take_order_layers(&mut self) -> Result<Option<OrderAccumulator>, BackendError> {
        Ok(self.take_orders())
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
