//! The `volscope` binary end to end (through `CARGO_BIN_EXE_volscope`): render,
//! bake and the refusals, the OpenVDB commands, the lesson figures, the GPU
//! backend from the command line, and `bench` and `study` (with the study's
//! library side where those tests check it).
//!
//! The integration tests are grouped into one test binary per concern
//! (`tests/render`, `tests/gpu`, `tests/cli`, `tests/viewer`) rather than one per
//! file: every binary links eframe and wgpu, so each one more is a slow link step.
//! Each file below is a module (test names read `cli::...`); the helpers in
//! `tests/common` are `crate::common`.

#[path = "../common/mod.rs"]
mod common;

mod bench_study;
mod cli;
mod cli_frames;
mod cli_lesson_figures;
mod cli_simulate;
mod cli_vdb;
mod gpu_cli;
mod study_time_to_error;
