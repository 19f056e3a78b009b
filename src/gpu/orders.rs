//! Order layers on the GPU: the renderer's half of
//! [`crate::order_accumulator::OrderAccumulator`], so that an albedo edit on
//! the GPU backend is reweighted at once as on the CPU.
//!
//! How it works: [`GpuRenderer::set_orders`] asks for layers 0..=K and the
//! rest (K + 2 per kind, light and, where the shader reports emission,
//! emission: the CPU's layout; the general kernel reports it, black, for every
//! medium) for volpath scenes. The renderer then keeps a storage buffer
//! (binding 9 of the render pipeline; a 16-byte placeholder without) of f32
//! RGB planes, one per layer, pixels fastest, and compiles its pipelines with
//! the constants of [`order_constants`] (`ORDERS`, `ORDER_LAYERS` in
//! `shaders/integrator/orders.wgsl`): with `ORDERS` off the shader's
//! `order_add()` calls are dead code, so the plain render computes and writes
//! nothing more. Every clear of the accumulation zeroes the layers too, so
//! both always hold the same frames. [`GpuRenderer::orders`] copies the
//! buffer back on request (not per frame) and converts it into an
//! `OrderAccumulator` (f32 planes to f64 pixel-major sums, exactly);
//! [`GpuRenderer::take_orders`] does that and clears.
//!
//! Size: 12 bytes a layer and pixel, (K + 2) (1 + emission) layers:
//! [`layer_bytes`]. A buffer over the device's
//! `max_storage_buffer_binding_size` (or `max_buffer_size`) is refused with
//! [`GpuError::TooLarge`] naming K, the image size, the bytes and the limit.
//!
//! Precision: the layers sum frames in f32 without compensation (the plain
//! accumulation is Kahan-summed in f32, `shaders/render_entry.wgsl`; a
//! compensation word per layer would double a buffer that is already the
//! largest the renderer has). Each frame's add rounds to 2^-24 of the running
//! sum, so after N frames a layer's sum is off by at most about N 2^-24 of
//! itself (1.5e-5 at 256 frames, 6e-4 at 1e4), and typically by sqrt(N) 2^-24:
//! below the relative noise of an N-frame image of a cloud (about 1 / sqrt(N))
//! for every N a session reaches. `tests/gpu/gpu_orders.rs` holds the layers'
//! sum to the plain accumulation within that bound.

use super::resources::{check_size, copy_back};
use super::{GpuError, GpuRenderer};
use crate::integrator::IntegratorFeatures;
use crate::order_accumulator::{OrderAccumulator, medium_albedo};
use glam::DVec3;

/// Bytes of one layer of one pixel: f32 RGB.
const LAYER_BYTES: u64 = 12;

/// A renderer's order layers on the GPU.
pub(super) struct GpuOrders {
    /// K.
    pub max_order: u32,
    /// Emission layers are kept (the medium emits).
    pub emission: bool,
    /// The planes (`order_layers` in the shader).
    pub buffer: wgpu::Buffer,
}

/// The values of `ORDERS` and `ORDER_LAYERS` (`shaders/integrator/orders.wgsl`)
/// for layers 0..=K (`Some(K)`) or none; the render pipeline's constants beside
/// [`super::pipeline_constants`].
pub fn order_constants(max_order: Option<u32>) -> [(&'static str, f64); 2] {
    match max_order {
        Some(k) => [("ORDERS", 1.0), ("ORDER_LAYERS", f64::from(k) + 2.0)],
        None => [("ORDERS", 0.0), ("ORDER_LAYERS", 2.0)],
    }
}

/// Bytes of the layers of `pixels` pixels at K = `max_order`, with emission
/// layers or not.
pub fn layer_bytes(pixels: u64, max_order: u32, emission: bool) -> u64 {
    pixels * (u64::from(max_order) + 2) * (1 + u64::from(emission)) * LAYER_BYTES
}

/// The buffer bound at binding 9 while no layers are kept.
pub(super) fn placeholder(device: &wgpu::Device) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("order layers (none)"),
        size: 16,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    })
}

impl GpuRenderer {
    /// Keeps, from the next frame, order layers 0..=K (`Some(K)`, K in
    /// [`crate::limits::ORDER_MAX`]) beside the accumulation, or none (`None`,
    /// the default: the plain pipeline). As [`crate::backend::CpuRenderer::set_orders`]:
    /// clears the accumulation; the layers exist while the scene is volpath, and K
    /// stays asked for across scene changes (no layers for a scene whose layers
    /// would not fit). Refused: K out of range, or layers over the device's
    /// buffer limit at this resolution (checked without emission layers for a
    /// scene that does not use them now).
    pub fn set_orders(&mut self, max_order: Option<u32>) -> Result<(), GpuError> {
        let checked = match max_order {
            // The CPU's range check, then the device's limit.
            Some(k) => OrderAccumulator::new(0, 0, k, false, glam::Vec3::ONE)
                .map_err(GpuError::from)
                .and_then(|_| self.check_layers(k, false)),
            None => Ok(()),
        };
        // Refused: none. Layers of the same K and kind are kept (zeroed below):
        // a viewer asks again for every job.
        self.max_order = max_order.filter(|_| checked.is_ok());
        self.sync_orders()?;
        self.pipeline(self.features)?;
        self.clear()?;
        checked
    }

    /// The layers are kept for the current scene (they then hold
    /// [`Self::frames`] frames).
    pub fn has_orders(&self) -> bool {
        self.orders.is_some()
    }

    /// The order layers so far, copied back (the whole buffer: see
    /// [`layer_bytes`]), when asked for and the scene is volpath; the albedo is
    /// the scene's.
    pub fn orders(&self) -> Result<Option<OrderAccumulator>, GpuError> {
        let Some(o) = &self.orders else { return Ok(None) };
        let pixels = u64::from(self.width) * u64::from(self.height);
        let bytes = layer_bytes(pixels, o.max_order, o.emission);
        let data = copy_back(&self.ctx, "copying the order layers back", bytes, |enc, staging| {
            enc.copy_buffer_to_buffer(&o.buffer, 0, staging, 0, bytes)
        })?;
        let planes: &[f32] = bytemuck::cast_slice(&data);
        let albedo = medium_albedo(&self.scene.medium);
        let mut acc = OrderAccumulator::new(self.width, self.height, o.max_order, o.emission, albedo)?;
        let n = pixels as usize;
        acc.set_sums(self.frames, |pixel, layer| {
            let i = (layer * n + pixel) * 3;
            DVec3::new(f64::from(planes[i]), f64::from(planes[i + 1]), f64::from(planes[i + 2]))
        });
        Ok(Some(acc))
    }

    /// Copies the order layers back ([`Self::orders`]) and starts afresh, with
    /// the plain accumulation cleared (the CPU's `take_orders`).
    pub fn take_orders(&mut self) -> Result<Option<OrderAccumulator>, GpuError> {
        let orders = self.orders()?;
        self.clear()?;
        Ok(orders)
    }

    /// K of the layers in use, the pipeline's [`order_constants`].
    pub(super) fn order_key(&self) -> Option<u32> {
        self.orders.as_ref().map(|o| o.max_order)
    }

    /// Refuses layers at K = `k` over the device's buffer limit.
    fn check_layers(&self, k: u32, emission: bool) -> Result<(), GpuError> {
        let (w, h) = (self.width, self.height);
        let bytes = layer_bytes(u64::from(w) * u64::from(h), k, emission);
        check_size(&self.ctx, format!("the order layers of K = {k} at {w} x {h} (lower K)"), bytes)
    }

    /// Makes (or keeps, or drops) the layer buffer for K asked for and the
    /// current scene and features, and rebinds when it changed. Layers over the
    /// limit (a scene that emits doubles them) are dropped, not refused: a
    /// scene change cannot fail for them.
    pub(super) fn sync_orders(&mut self) -> Result<(), GpuError> {
        let volpath = matches!(self.features.integrator, IntegratorFeatures::Volpath(_));
        // Emission layers wherever the shader reports emission (`EMIT`): the
        // general kernel has it on for every medium (its emission layers then
        // stay black), and a write past a buffer without them would race.
        let emission = self.features.shared.emit;
        let wanted = self.max_order.filter(|_| volpath);
        let same = match (&self.orders, wanted) {
            (Some(o), Some(k)) => o.max_order == k && o.emission == emission,
            (None, None) => true,
            _ => false,
        };
        if same {
            return Ok(());
        }
        self.orders = None;
        if let Some(k) = wanted {
            match self.check_layers(k, emission) {
                Ok(()) => {}
                Err(GpuError::TooLarge { .. }) => {
                    self.rebind();
                    return Ok(());
                }
                Err(e) => return Err(e),
            }
            let pixels = u64::from(self.width) * u64::from(self.height);
            let size = layer_bytes(pixels, k, emission);
            let buffer = self.ctx.scoped("allocating the order layers", || {
                self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("order layers"),
                    size,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?;
            self.orders = Some(GpuOrders { max_order: k, emission, buffer });
        }
        self.rebind();
        Ok(())
    }
}
