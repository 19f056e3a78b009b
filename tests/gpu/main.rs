//! The GPU backend: the WGSL modules validate with naga (no GPU needed), the WGSL
//! kernels reproduce the Rust functions they port, and GPU renders (ray marcher
//! and volpath) agree with the CPU's. The tests that need an adapter are
//! ignored without one; CI runs them with `--include-ignored` on lavapipe.
//!
//! The integration tests are grouped into one test binary per concern
//! (`tests/render`, `tests/gpu`, `tests/cli`, `tests/viewer`) rather than one per
//! file: every binary links eframe and wgpu, so each one more is a slow link step.
//! Each file below is a module (test names read `gpu_render::...`); the helpers in
//! `tests/common` are `crate::common`.

#[path = "../common/mod.rs"]
mod common;

mod gpu_denoise;
mod gpu_denoise_split;
mod gpu_kernels;
mod gpu_motion_blur;
mod gpu_orders;
mod gpu_render;
mod gpu_sequence;
mod gpu_vdb_rotate;
mod gpu_volpath;
mod shaders;
