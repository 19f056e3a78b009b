//! CPU numerics and images: the ray marcher and volpath against closed forms and
//! against each other, stability at the extremes, the presets and density paths,
//! the samplers, and the OpenVDB reader and its renders (with the few GPU
//! comparisons of `vdb_render`, ignored without an adapter).
//!
//! The integration tests are grouped into one test binary per concern
//! (`tests/render`, `tests/gpu`, `tests/cli`, `tests/viewer`) rather than one per
//! file: every binary links eframe and wgpu, so each one more is a slow link step.
//! Each file below is a module (test names read `numerics::...`); the helpers in
//! `tests/common` are `crate::common`.

#[path = "../common/mod.rs"]
mod common;

mod analytic;
mod blender;
mod decomposition;
mod extremes;
mod motion_blur;
mod numerics;
mod octaves;
mod orders;
mod samplers;
mod scenes;
mod sequence;
mod vdb;
mod vdb_render;
mod vdb_roles;
mod vdb_rotate;
mod vdb_vec3;
mod vdb_write;
mod volpath;
