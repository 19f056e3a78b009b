//! volscope: physically based single-scattering volume rendering of participating
//! media, after Scratchapixel's volume rendering lessons, following
//! `scene-conventions.md` so images compare pixel by pixel with other renderers.
//!
//! How it fits together: a [`scene::Scene`] is what a TOML file says;
//! [`RenderScene::build`] validates it against [`limits`] and prepares what the
//! renderers need (grids, bakes). [`integrator::KernelFeatures`] decides once
//! which kernel the scene needs; a [`backend::ProgressiveRenderer`] (the CPU
//! one, or the GPU one in [`gpu`]) accumulates frames of one sample per pixel
//! with that kernel, and [`display`] turns the mean into display colours. The
//! CLI, the study ([`study`]), the course ([`lessons`]) and the viewer
//! ([`viewer`]) drive renders only through [`backend`]; the study's and the
//! lessons' charts go through one chart layer, [`plot`]. Nothing below the
//! viewer knows about a user interface: the viewer draws a lesson session
//! ([`lessons::LessonSession`]) and forwards the user's actions to it.

#![warn(missing_docs)]

pub mod accumulator;
pub mod assets;
pub mod backend;
pub mod bench;
pub mod blackbody;
pub mod camera;
pub mod convergence;
pub mod denoise;
pub mod density;
pub mod display;
pub mod emission;
pub mod error;
pub mod frame;
pub mod gpu;
pub mod grid_scene;
pub mod integrator;
pub mod lessons;
pub mod limits;
pub mod medium;
pub mod metrics;
pub mod order_accumulator;
pub mod output;
pub mod plot;
pub mod presets;
pub mod probe;
pub mod render_scene;
pub mod rgb_image;
pub mod rng;
pub mod scene;
pub mod scene_source;
pub mod sequence;
pub mod shape;
pub mod smoke;
pub mod stats;
pub mod study;
pub mod vdb;
pub mod viewer;

pub use assets::AssetSource;
pub use render_scene::RenderScene;
pub use scene_source::{LoadError, SceneSource};

/// Loads an embedded preset, applies `overrides` and builds it: shorthand for
/// [`SceneSource::load`] of [`SceneSource::Preset`].
pub fn load_preset(name: &str, overrides: &[String]) -> Result<RenderScene, LoadError> {
    SceneSource::preset(name).load(overrides)
}
