//! [`ProgressiveRenderer`] for the GPU renderer: batches are submitted as one
//! command buffer of up to [`FRAME_SLOTS`] frames and waited for; the sums and
//! the order layers are copied back on request.

use super::{Backend, BackendError, Cancel, FrameTiming, ImageSize, ProgressiveRenderer};
use crate::accumulator::Accumulator;
use crate::gpu::{FRAME_SLOTS, GpuRenderer};
use crate::integrator::{KernelFeatures, KernelPath};
use crate::order_accumulator::OrderAccumulator;
use crate::render_scene::RenderScene;
use std::borrow::Cow;
use std::sync::Arc;
use std::time::{Duration, Instant};

impl ProgressiveRenderer for GpuRenderer {
    fn backend(&self) -> Backend {
        Backend::Gpu
    }

    fn size(&self) -> ImageSize {
        GpuRenderer::size(self)
    }

    fn scene(&self) -> &Arc<RenderScene> {
        GpuRenderer::scene(self)
    }

    fn set_scene(&mut self, scene: Arc<RenderScene>) -> Result<(), BackendError> {
        Ok(GpuRenderer::set_scene(self, scene)?)
    }

    fn kernel_path(&self) -> KernelPath {
        self.path()
    }

    fn set_kernel_path(&mut self, path: KernelPath) -> Result<(), BackendError> {
        Ok(self.set_path(path)?)
    }

    fn features(&self) -> KernelFeatures {
        GpuRenderer::features(self)
    }

    fn frames(&self) -> u32 {
        GpuRenderer::frames(self)
    }

    fn clear(&mut self) -> Result<(), BackendError> {
        Ok(GpuRenderer::clear(self)?)
    }

    fn max_batch(&self) -> u32 {
        FRAME_SLOTS
    }

    fn render_batch(&mut self, count: u32, _cancel: Cancel) -> Result<Option<Duration>, BackendError> {
        let start = Instant::now();
        self.submit_frames(count, false)?;
        self.context().wait()?;
        Ok(Some(start.elapsed()))
    }

    fn time_frame(&mut self) -> Result<FrameTiming, BackendError> {
        Ok(self.time_one_frame()?)
    }

    fn accumulator(&self) -> Result<Cow<'_, Accumulator>, BackendError> {
        Ok(Cow::Owned(self.read_accumulator()?))
    }

    fn set_orders(&mut self, max_order: Option<u32>) -> Result<(), BackendError> {
        Ok(GpuRenderer::set_orders(self, max_order)?)
    }

    fn has_orders(&self) -> bool {
        GpuRenderer::has_orders(self)
    }

    fn order_layers(&self) -> Result<Option<OrderAccumulator>, BackendError> {
        Ok(self.orders()?)
    }

    fn take_order_layers(&mut self) -> Result<Option<OrderAccumulator>, BackendError> {
        Ok(self.take_orders()?)
    }

    fn as_gpu(&self) -> Option<&GpuRenderer> {
        Some(self)
    }
}
