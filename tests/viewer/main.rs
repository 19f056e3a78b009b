//! The viewer: the real `ViewerApp` and its render worker driven headlessly
//! through egui_kittest (CPU rendering, and the GPU backend where an adapter is
//! found), and the real window under Xvfb (`window`, through
//! `tests/window-screenshot.sh`). GPU and display tests are ignored without an
//! adapter or the X tools; CI runs them with `--include-ignored`.
//!
//! The integration tests are grouped into one test binary per concern
//! (`tests/render`, `tests/gpu`, `tests/cli`, `tests/viewer`) rather than one per
//! file: every binary links eframe and wgpu, so each one more is a slow link step.
//! Each file below is a module (test names read `viewer_lessons::...`); the
//! helpers in `tests/common` are `crate::common`.

#[path = "../common/mod.rs"]
mod common;

mod viewer;
mod viewer_albedo;
mod viewer_blender;
mod viewer_denoise;
mod viewer_files;
mod viewer_gpu;
mod viewer_lessons;
mod viewer_preview;
mod viewer_roles;
mod viewer_sampler;
mod viewer_sequence;
mod viewer_sliders;
mod viewer_smoke;
mod viewer_up_axis;
mod viewer_vdb;
mod viewer_volpath;
mod window;
