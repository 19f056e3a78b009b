//! The GPU backend: the same progressive single-scattering renderer as the CPU
//! one, as wgpu compute shaders in WGSL (`shaders/`).
//!
//! How it works: [`GpuContext`] is a device and queue, either created headless
//! ([`GpuContext::new_headless`], for the CLI, benchmarks and tests) or handed in
//! (eframe's own device in the viewer). [`GpuRenderer`] uploads a
//! [`crate::RenderScene`] as [`gpu_types::SceneParams`] plus its grids, builds a
//! compute pipeline specialised for the scene's [`KernelFeatures`] through
//! pipeline-overridable constants, and accumulates one sample per pixel per frame
//! in a GPU buffer. [`DisplayTarget`] turns the mean into display colours in a
//! texture on the GPU, and [`GpuRenderer::read_accumulator`] copies the sums back
//! when the CPU needs them (files, statistics, tests). [`run`] is the whole path
//! behind one call, for any device.
//!
//! The random numbers (the counter-based PCG hash of `src/rng.rs`) and the noise
//! (the `noise` crate's Perlin with the same permutation and gradients) are ported
//! bit for bit, so the two backends render the same image up to float rounding;
//! `tests/gpu.rs` holds them to it. Every GPU call that can fail runs inside an
//! error scope and comes back as a [`GpuError`]; nothing here panics on a missing
//! adapter, a shader that does not build or a lost device.

mod context;
mod display;
mod features;
pub mod gpu_types;
pub mod kernels;
mod renderer;
pub mod shaders;

pub use context::{GpuContext, device_descriptor};
pub use display::{DisplaySettings, DisplayTarget};
pub use features::{DensityKind, KernelFeatures, LightKind};
pub use renderer::{FRAME_SLOTS, FrameTiming, GpuRenderer, RunInputs, create_module, run, scene_params};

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
