//! One progressive-renderer interface for both backends: the CPU renderer
//! (rayon) and the GPU renderer (wgpu compute). The CLI (render, bench, study),
//! the viewer and the tests all render through it, so a feature is written once
//! per backend and driven once.
//!
//! How it works: [`ProgressiveRenderer`] is what a caller needs of a progressive
//! render: a scene and a [`KernelPath`] to set, batches of frames to accumulate
//! (each batch waited for), the accumulated sums and mean to read, and one frame
//! timed. [`open`] makes the renderer of a [`Backend`]; [`render_frames`] is the
//! one batch loop, cutting a frame count into batches of at most
//! [`ProgressiveRenderer::max_batch`]; [`run`] is the whole render behind one call.
//! [`RendererPool`] keeps renderers per (backend, size) so that switching back and
//! forth (the viewer's full image and its preview) keeps compiled GPU pipelines.

pub mod cpu;
mod gpu;

use crate::accumulator::Accumulator;
pub use crate::frame::{FrameTiming, ImageSize, RunInputs};
use crate::gpu::{GpuContext, GpuError, GpuRenderer};
use crate::integrator::{KernelFeatures, KernelPath};
use crate::order_accumulator::{OrderAccumulator, OrderError};
use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use std::borrow::Cow;
use std::sync::Arc;
use std::time::Duration;

pub use cpu::CpuRenderer;

/// Which renderer accumulates the image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Backend {
    /// The rayon CPU renderer: the reference, on all cores.
    #[default]
    Cpu,
    /// The wgpu compute renderer.
    Gpu,
}

impl Backend {
    /// Both backends.
    pub const ALL: [Backend; 2] = [Backend::Cpu, Backend::Gpu];

    /// The short name used on the command line ("cpu", "gpu").
    pub fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }

    /// The name shown to a user ("CPU", "GPU").
    pub fn label(self) -> &'static str {
        match self {
            Backend::Cpu => "CPU",
            Backend::Gpu => "GPU",
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Backend::ALL
            .into_iter()
            .find(|b| b.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown backend {s:?}: expected \"cpu\" or \"gpu\""))
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A render that failed. The CPU renderer cannot fail; the GPU one reports
/// [`GpuError`]s.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// The GPU backend failed.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Order layers refused (K out of range, or too large).
    #[error(transparent)]
    Orders(#[from] OrderError),
}

/// Checked before each row of a CPU frame: true abandons the frame.
pub type Cancel<'a> = &'a (dyn Fn() -> bool + Sync);

/// A progressive render of one scene at one size: frames of one sample per pixel
/// accumulated into per-pixel sums.
pub trait ProgressiveRenderer: Send {
    /// Which backend this is.
    fn backend(&self) -> Backend;

    /// The image size.
    fn size(&self) -> ImageSize;

    /// The scene being rendered.
    fn scene(&self) -> &Arc<RenderScene>;

    /// Renders `scene` from now on (same size) and clears the accumulation.
    fn set_scene(&mut self, scene: Arc<RenderScene>) -> Result<(), BackendError>;

    /// The kernel path in use.
    fn kernel_path(&self) -> KernelPath;

    /// Uses the specialised or the general kernel from now on; clears.
    fn set_kernel_path(&mut self, path: KernelPath) -> Result<(), BackendError>;

    /// The kernel specialisation in use (decided from the scene and the path).
    fn features(&self) -> KernelFeatures {
        KernelFeatures::for_scene(self.scene(), self.kernel_path())
    }

    /// Frames accumulated so far.
    fn frames(&self) -> u32;

    /// Drops the accumulated frames.
    fn clear(&mut self) -> Result<(), BackendError>;

    /// The most frames [`Self::render_batch`] takes at once.
    fn max_batch(&self) -> u32;

    /// Renders and accumulates `count` frames (at least one; callers pass at most
    /// [`Self::max_batch`], and the GPU clamps to it) and waits for them; returns
    /// the wall time. The CPU checks `cancel` before
    /// every row: if it says true, the batch is abandoned, the accumulation
    /// cleared (a half-added frame would bias it) and `None` returned. A GPU
    /// batch, once submitted, always completes.
    fn render_batch(&mut self, count: u32, cancel: Cancel) -> Result<Option<Duration>, BackendError>;

    /// Renders one frame, waits for it and reports its timing.
    fn time_frame(&mut self) -> Result<FrameTiming, BackendError>;

    /// The accumulated sums (borrowed on the CPU, copied back from the GPU).
    fn accumulator(&self) -> Result<Cow<'_, Accumulator>, BackendError>;

    /// The mean image so far.
    fn mean(&self) -> Result<RgbImage, BackendError> {
        Ok(self.accumulator()?.mean())
    }

    /// Keeps order layers 0..=K (`Some(K)`) beside the accumulation from the
    /// next frame, or none (`None`, the default, which costs nothing); clears.
    /// The layers exist while the scene is volpath. Refused: K out of
    /// [`crate::limits::ORDER_MAX`] or layers too large for this resolution
    /// (the CPU's [`crate::limits::ORDER_MAX_BYTES`], the GPU's buffer limit).
    fn set_orders(&mut self, max_order: Option<u32>) -> Result<(), BackendError>;

    /// Order layers are kept for the current scene (holding [`Self::frames`]).
    fn has_orders(&self) -> bool;

    /// A copy of the order layers (read back from the GPU), when kept.
    fn order_layers(&self) -> Result<Option<OrderAccumulator>, BackendError>;

    /// The order layers moved out (read back from the GPU), starting afresh
    /// with the plain accumulation cleared.
    fn take_order_layers(&mut self) -> Result<Option<OrderAccumulator>, BackendError>;

    /// The GPU renderer behind this, for the display pass that keeps the image on
    /// the GPU; `None` on the CPU.
    fn as_gpu(&self) -> Option<&GpuRenderer> {
        None
    }

    /// The CPU renderer behind this, for what only it has; `None` on the GPU
    /// (order layers are on both: [`Self::set_orders`]).
    fn as_cpu_mut(&mut self) -> Option<&mut CpuRenderer> {
        None
    }
}

/// The renderer of `backend` for `scene` at `size`. The GPU backend renders on
/// `gpu` and fails with [`GpuError::NoAdapter`] without one.
pub fn open(
    backend: Backend,
    gpu: Option<&GpuContext>,
    scene: Arc<RenderScene>,
    size: ImageSize,
) -> Result<Box<dyn ProgressiveRenderer>, BackendError> {
    Ok(match backend {
        Backend::Cpu => Box::new(CpuRenderer::new(scene, size.width, size.height)),
        Backend::Gpu => {
            let ctx = gpu.ok_or_else(|| GpuError::NoAdapter("no GPU device was given to render with".into()))?;
            Box::new(GpuRenderer::new(ctx, scene, size.width, size.height)?)
        }
    })
}

/// Accumulates `frames` more frames in batches of at most
/// [`ProgressiveRenderer::max_batch`], each waited for; `progress` hears after
/// each batch how many frames it held.
pub fn render_frames(
    r: &mut dyn ProgressiveRenderer,
    frames: u32,
    mut progress: impl FnMut(u32),
) -> Result<(), BackendError> {
    let mut left = frames;
    while left > 0 {
        let k = left.min(r.max_batch());
        r.render_batch(k, &|| false)?;
        left -= k;
        progress(k);
    }
    Ok(())
}

/// Renders `inputs` on `backend` (the GPU one on `gpu`) and returns the
/// accumulation.
pub fn run(backend: Backend, gpu: Option<&GpuContext>, inputs: &RunInputs) -> Result<Accumulator, BackendError> {
    let mut r = open(backend, gpu, inputs.scene.clone(), inputs.size)?;
    r.set_kernel_path(inputs.path)?;
    render_frames(r.as_mut(), inputs.frames, |_| {})?;
    Ok(r.accumulator()?.into_owned())
}

/// Renderers kept per (backend, size): taking one for a scene re-uses the
/// renderer (and on the GPU its compiled pipelines) of an earlier scene of the
/// same backend and size. Holds at most [`RendererPool::CAPACITY`].
#[derive(Default)]
pub struct RendererPool {
    idle: Vec<Box<dyn ProgressiveRenderer>>,
}

impl RendererPool {
    /// Renderers kept: a full-size and a preview one.
    pub const CAPACITY: usize = 2;

    /// A renderer for `scene`: an idle one of the same backend and size, given
    /// the scene (it keeps its kernel path), or a new one on the specialised path.
    pub fn take(
        &mut self,
        backend: Backend,
        gpu: Option<&GpuContext>,
        scene: Arc<RenderScene>,
        size: ImageSize,
    ) -> Result<Box<dyn ProgressiveRenderer>, BackendError> {
        if let Some(i) = self.idle.iter().position(|r| r.backend() == backend && r.size() == size) {
            let mut r = self.idle.swap_remove(i);
            r.set_scene(scene)?;
            return Ok(r);
        }
        open(backend, gpu, scene, size)
    }

    /// Keeps `r` for later (dropping the oldest beyond the capacity).
    pub fn put(&mut self, r: Box<dyn ProgressiveRenderer>) {
        self.idle.retain(|o| !(o.backend() == r.backend() && o.size() == r.size()));
        self.idle.push(r);
        if self.idle.len() > Self::CAPACITY {
            self.idle.remove(0);
        }
    }

    /// Forgets every GPU renderer (after the device was lost).
    pub fn drop_gpu(&mut self) {
        self.idle.retain(|r| r.backend() != Backend::Gpu);
    }
}
