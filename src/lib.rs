//! volscope: physically based single-scattering volume rendering of participating
//! media, after Scratchapixel's volume rendering lessons, following
//! `scene-conventions.md` so images compare pixel by pixel with other renderers.
//!
//! How it fits together: a [`scene::Scene`] is what a TOML file says;
//! [`RenderScene::build`] validates it and prepares what the renderer needs
//! (grids, baked caches); [`renderer::Renderer`] accumulates frames of one sample
//! per pixel, each traced by [`integrator::trace`] with a kernel specialised to the
//! scene's medium. Nothing here knows about a user interface.

pub mod accumulator;
pub mod assets;
pub mod bench;
pub mod camera;
pub mod density;
pub mod error;
pub mod gpu;
pub mod integrator;
pub mod output;
pub mod phase;
pub mod presets;
pub mod probe;
pub mod render_scene;
pub mod renderer;
pub mod rng;
pub mod scene;
pub mod shape;
pub mod stats;
pub mod study;
pub mod viewer;

pub use render_scene::{AssetSource, RenderScene};

use std::path::Path;

/// Loads a scene file, applies `overrides` and builds it (grids relative to the file).
pub fn load_scene_file(path: &Path, overrides: &[String]) -> Result<(scene::Scene, RenderScene), LoadError> {
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Read { path: path.to_owned(), source })?;
    let scene = scene::load::parse_scene_with_overrides(&text, &path.display().to_string(), overrides)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let built = RenderScene::build(&scene, &AssetSource::Dir(dir))?;
    Ok((scene, built))
}

/// Loads an embedded preset, applies `overrides` and builds it.
pub fn load_preset(name: &str, overrides: &[String]) -> Result<(scene::Scene, RenderScene), LoadError> {
    let text = presets::preset_text(name)?;
    let scene = scene::load::parse_scene_with_overrides(text, &format!("preset {name}"), overrides)?;
    let built = RenderScene::build(&scene, &AssetSource::Embedded)?;
    Ok((scene, built))
}

/// A scene that could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("reading {path}: {source}")]
    Read {
        /// The scene file.
        path: std::path::PathBuf,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// The scene is malformed or invalid.
    #[error(transparent)]
    Scene(#[from] error::SceneError),
}
