//! Where a scene comes from: an embedded preset, a scene file, or a grid file
//! opened alone (see [`crate::grid_scene`]). The one place that
//! reads a scene's text, parses it with overrides, resolves the files it names
//! and names the scene in messages; the library, the CLI, the viewer, the
//! lessons and the bench all load through it.
//!
//! How it works: [`SceneSource::describe`] reads the text (embedded, or from
//! disk) and parses it with `--set` overrides into a [`Scene`]; its
//! [`SceneSource::assets`] is where the relative paths of that scene resolve (the
//! file's folder, or the embedded assets); [`SceneSource::load`] does both and
//! builds the [`RenderScene`], which carries its description.

use crate::assets::AssetSource;
use crate::error::SceneError;
use crate::grid_scene::{GridFormat, grid_file_scene};
use crate::render_scene::RenderScene;
use crate::scene::Scene;
use crate::scene::load::parse_scene_with_overrides;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// An embedded preset, by name, or a scene file, by path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneSource {
    /// A preset embedded in the binary ([`crate::presets::PRESETS`]).
    Preset(String),
    /// A TOML scene file; relative grid paths resolve against its folder.
    File(PathBuf),
    /// An OpenVDB (`.vdb`) or Mitsuba (`.vol`) grid file, shown by a scene of
    /// its own ([`crate::grid_scene::grid_file_scene`]).
    GridFile(PathBuf),
}

impl SceneSource {
    /// The preset `name`.
    pub fn preset(name: &str) -> Self {
        Self::Preset(name.to_owned())
    }

    /// The source of a file the user named: a scene file (`.toml`) or a grid
    /// file (`.vdb`, `.vol`); any other extension is refused, naming what opens.
    pub fn from_path(path: &Path) -> Result<Self, LoadError> {
        if GridFormat::of(path).is_some() {
            return Ok(Self::GridFile(path.to_owned()));
        }
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("toml") => Ok(Self::File(path.to_owned())),
            _ => Err(LoadError::NotAScene { path: path.to_owned() }),
        }
    }

    /// The scene in messages and the viewer's title: "preset NAME" or the path.
    pub fn label(&self) -> String {
        match self {
            Self::Preset(name) => format!("preset {name}"),
            Self::File(path) | Self::GridFile(path) => path.display().to_string(),
        }
    }

    /// A short name for output files: the preset's, or the file's stem.
    pub fn short_name(&self) -> String {
        match self {
            Self::Preset(name) => name.clone(),
            Self::File(path) | Self::GridFile(path) => {
                path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into())
            }
        }
    }

    /// Where the scene's relative paths resolve.
    pub fn assets(&self) -> AssetSource {
        match self {
            Self::Preset(_) => AssetSource::Embedded,
            Self::File(path) | Self::GridFile(path) => {
                AssetSource::Dir(path.parent().map(Path::to_path_buf).unwrap_or_default())
            }
        }
    }

    /// The scene's TOML text (a grid file's: the scene made for it).
    pub fn text(&self) -> Result<Cow<'static, str>, LoadError> {
        match self {
            Self::GridFile(path) => {
                let scene = self.describe(&[])?;
                let text =
                    scene.to_toml().map_err(|e| LoadError::GridFile { path: path.clone(), message: e.to_string() })?;
                Ok(Cow::Owned(text))
            }
            Self::Preset(name) => Ok(Cow::Borrowed(crate::presets::preset_text(name)?)),
            Self::File(path) => std::fs::read_to_string(path)
                .map(Cow::Owned)
                .map_err(|source| LoadError::Read { path: path.clone(), source }),
        }
    }

    /// The description: the text parsed, `overrides` applied.
    pub fn describe(&self, overrides: &[String]) -> Result<Scene, LoadError> {
        if let Self::GridFile(path) = self {
            let format = GridFormat::of(path).ok_or_else(|| LoadError::NotAScene { path: path.clone() })?;
            let scene = grid_file_scene(path, format)?;
            return Ok(crate::scene::load::apply_overrides(&scene, overrides)?);
        }
        Ok(parse_scene_with_overrides(&self.text()?, &self.label(), overrides)?)
    }

    /// The description, validated and built (grids resolved, bakes made).
    pub fn load(&self, overrides: &[String]) -> Result<RenderScene, LoadError> {
        let scene = self.describe(overrides)?;
        Ok(RenderScene::build(&scene, &self.assets())?)
    }
}

/// A scene that could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("reading {path}: {source}")]
    Read {
        /// The scene file.
        path: PathBuf,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// The scene is malformed or invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A grid file opened alone could not be read.
    #[error("{path}: {message}")]
    GridFile {
        /// The grid file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The file is neither a scene file nor a grid file.
    #[error(
        "{path}: volscope opens scene files (.toml), OpenVDB files (.vdb) and Mitsuba grid files (.vol), \
         not this file"
    )]
    NotAScene {
        /// The file.
        path: PathBuf,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_preset_and_a_file_name_themselves_and_resolve_their_assets() {
        let p = SceneSource::preset("baked_cloud");
        assert_eq!((p.label(), p.short_name()), ("preset baked_cloud".to_owned(), "baked_cloud".to_owned()));
        assert!(matches!(p.assets(), AssetSource::Embedded));
        let f = SceneSource::File(PathBuf::from("scenes/cloud.toml"));
        assert_eq!((f.label(), f.short_name()), ("scenes/cloud.toml".to_owned(), "cloud".to_owned()));
        assert!(matches!(f.assets(), AssetSource::Dir(d) if d == Path::new("scenes")));
    }

    #[test]
    fn loading_applies_overrides_and_names_what_failed() {
        let built = SceneSource::preset("homogeneous_sphere").load(&["medium.g=0.5".into()]).unwrap();
        assert_eq!(built.scene.medium.g, 0.5);
        let e = SceneSource::preset("no_such").load(&[]).unwrap_err().to_string();
        assert!(e.contains("no_such"), "{e}");
        let e = SceneSource::File(PathBuf::from("/nonexistent/x.toml")).describe(&[]).unwrap_err().to_string();
        assert!(e.contains("/nonexistent/x.toml"), "{e}");
        let e = SceneSource::preset("homogeneous_sphere").describe(&["medium.g=7".into()]).map(|s| s.medium.g);
        // Parsing takes any number; the range is checked when built.
        assert_eq!(e.unwrap(), 7.0);
        let e = SceneSource::preset("homogeneous_sphere").load(&["medium.g=7".into()]).unwrap_err().to_string();
        assert!(e.contains("medium.g"), "{e}");
    }
}
