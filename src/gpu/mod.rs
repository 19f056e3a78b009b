//! The GPU backend: the same progressive single-scattering renderer as the CPU
//! one, as wgpu compute shaders in WGSL (`shaders/`).
//!
//! How it works: [`GpuContext`] is a device and queue, either created headless
//! ([`GpuContext::new_headless`], for the CLI, benchmarks and tests) or handed in
//! (eframe's own device in the viewer). [`GpuRenderer`] uploads a
//! [`crate::RenderScene`] as [`gpu_types::SceneParams`] plus its grids, builds a
//! compute pipeline specialised for the scene's
//! [`crate::integrator::KernelFeatures`] through pipeline-overridable constants
//! ([`pipeline_constants`]), and accumulates one sample per pixel per frame in a
//! GPU buffer. It is driven through [`crate::backend::ProgressiveRenderer`], like
//! the CPU renderer. [`DisplayTarget`] turns the mean into display colours in a
//! texture on the GPU ([`GpuDenoiser`] denoises it there first, for the display
//! to show), and [`GpuRenderer::read_accumulator`] copies the sums back
//! when the CPU needs them (files, statistics, tests). [`run`] is the whole path
//! behind one call, for any device.
//!
//! The random numbers (the counter-based PCG hash of `src/rng.rs`) and the noise
//! (the `noise` crate's Perlin with the same permutation and gradients) are ported
//! bit for bit, so the two backends render the same image up to float rounding;
//! `tests/gpu/gpu_render.rs` holds them to it. Every GPU call that can fail runs inside an
//! error scope and comes back as a [`GpuError`]; nothing here panics on a missing
//! adapter, a shader that does not build or a lost device.

mod bindings;
mod context;
mod denoise;
mod density_data;
mod display;
pub mod gpu_types;
#[cfg(any(test, feature = "test-support"))]
pub mod kernels;
mod motion;
mod orders;
mod pipeline;
mod prelude;
mod renderer;
mod resources;
mod scene_params;
pub mod shaders;
mod timestamps;
pub mod wgsl_code;

pub use context::{GpuContext, device_descriptor};
pub use denoise::GpuDenoiser;
pub use display::DisplayTarget;
pub use orders::{layer_bytes, order_constants};
#[cfg(any(test, feature = "test-support"))]
pub use pipeline::covering_set;
pub use pipeline::pipeline_constants;
pub use renderer::{FRAME_SLOTS, GpuRenderer};
#[cfg(any(test, feature = "test-support"))]
pub use resources::create_module;
#[cfg(any(test, feature = "test-support"))]
pub use scene_params::scene_params;

use crate::accumulator::Accumulator;
use crate::frame::RunInputs;

/// Renders `inputs` on `device` and returns the accumulation: the GPU renderer
/// behind one call, for any device a caller (a test, an application) hands in.
/// Frames go in batches of [`FRAME_SLOTS`], each waited for, as the backend's
/// progressive loop submits them.
pub fn run(device: &wgpu::Device, queue: &wgpu::Queue, inputs: &RunInputs) -> Result<Accumulator, GpuError> {
    let ctx = GpuContext::borrowed(device.clone(), queue.clone());
    let mut r = GpuRenderer::new(&ctx, inputs.scene.clone(), inputs.size.width, inputs.size.height)?;
    r.set_path(inputs.path)?;
    let mut left = inputs.frames;
    while left > 0 {
        let k = left.min(FRAME_SLOTS);
        r.submit_frames(k, false)?;
        ctx.wait()?;
        left -= k;
    }
    r.read_accumulator()
}

/// What can go wrong on the GPU.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter (no GPU, no Vulkan/GL driver).
    #[error(
        "no GPU adapter found ({0}); install a Vulkan driver (on Debian: mesa-vulkan-drivers) or use --backend cpu"
    )]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("the GPU adapter {adapter:?} could not create a device: {message}")]
    RequestDevice {
        /// Adapter name.
        adapter: String,
        /// What wgpu said.
        message: String,
    },
    /// A shader module or pipeline failed to build.
    #[error("shader {module:?} failed to build for {features}: {message}")]
    Shader {
        /// Which module.
        module: &'static str,
        /// The specialisation.
        features: String,
        /// What the compiler said.
        message: String,
    },
    /// A buffer would exceed what the device allows.
    #[error(
        "{what} needs {bytes} bytes, above this GPU's limit of {limit} bytes per storage buffer; lower the resolution or use --backend cpu"
    )]
    TooLarge {
        /// The resource.
        what: String,
        /// Bytes needed.
        bytes: u64,
        /// The device limit.
        limit: u64,
    },
    /// The image needs more workgroups along an axis than the device dispatches.
    #[error(
        "a {width} x {height} image needs {workgroups} workgroups along an axis, above this GPU's limit of {max_workgroups}; lower the resolution or use --backend cpu"
    )]
    ImageSize {
        /// Image width in pixels.
        width: u32,
        /// Image height in pixels.
        height: u32,
        /// Workgroups needed along the longer axis.
        workgroups: u32,
        /// The device's `max_compute_workgroups_per_dimension`.
        max_workgroups: u32,
    },
    /// Order layers refused (K out of range: [`GpuRenderer::set_orders`]).
    #[error(transparent)]
    Orders(#[from] crate::order_accumulator::OrderError),
    /// The device was lost (driver reset, GPU removed, timeout).
    #[error("the GPU device was lost: {0}")]
    DeviceLost(String),
    /// A GPU operation was refused.
    #[error("GPU operation {operation} failed: {message}")]
    Operation {
        /// What was being done.
        operation: &'static str,
        /// What wgpu said.
        message: String,
    },
}
