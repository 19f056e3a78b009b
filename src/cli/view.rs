//! `volscope view` (and `volscope` with no arguments): the interactive viewer.

use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use volscope::SceneSource;
use volscope::viewer::{self, BackendChoice, ViewerOptions};

/// The viewer's resolution range (the panel's, from `limits::panel`).
pub(super) const MIN_PX: i64 = *volscope::limits::panel::RESOLUTION_PX.start() as i64;
pub(super) const MAX_PX: i64 = *volscope::limits::panel::RESOLUTION_PX.end() as i64;

/// Arguments of `volscope view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Scene file (.toml) to open, or a grid file (OpenVDB .vdb, Mitsuba .vol)
    /// to open as a scene of its own (the volume fitted to the grid).
    #[arg(value_name = "FILE", conflicts_with = "preset")]
    pub(super) scene: Option<PathBuf>,
    /// An embedded preset instead of a file (default: homogeneous_sphere).
    #[arg(long, value_name = "NAME")]
    pub(super) preset: Option<String>,
    /// Render width in pixels.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(MIN_PX..=MAX_PX))]
    pub(super) width: u32,
    /// Render height in pixels.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(MIN_PX..=MAX_PX))]
    pub(super) height: u32,
    /// Folder for screenshots (default: the current folder); created if missing.
    #[arg(long, value_name = "DIR")]
    pub(super) screenshot_dir: Option<PathBuf>,
    /// Measure UI frame time and change-to-image latency over N parameter changes,
    /// print the figures and exit.
    #[arg(long, value_name = "N")]
    pub(super) measure: Option<u32>,
    /// Backend to start on: auto (the default: a hardware GPU when the window
    /// has one, else the CPU, also when the only adapter is a software renderer
    /// such as lavapipe), gpu (the window's wgpu device, whatever it is) or cpu.
    /// Switchable live in the panel.
    #[arg(long, default_value = "auto")]
    pub(super) backend: BackendChoice,
    /// Show the welcome window (volscope run with no command at all).
    #[arg(skip)]
    pub(super) welcome: bool,
}

impl Default for ViewArgs {
    /// The same values as the flags' defaults.
    fn default() -> Self {
        Self {
            scene: None,
            preset: None,
            width: 512,
            height: 512,
            screenshot_dir: None,
            measure: None,
            backend: BackendChoice::Auto,
            welcome: false,
        }
    }
}

pub fn run(a: ViewArgs) -> Result<()> {
    open(options(a)?)
}

/// Opens the viewer window with `o`.
pub fn open(o: ViewerOptions) -> Result<()> {
    viewer::open_window(o).map_err(|e| anyhow::anyhow!("the viewer window could not be opened: {e}"))
}

/// The viewer's options from the arguments (the scene loaded and checked).
pub fn options(a: ViewArgs) -> Result<ViewerOptions> {
    let source = match (&a.scene, &a.preset) {
        (Some(path), _) => SceneSource::from_path(path)?,
        (None, name) => SceneSource::preset(name.as_deref().unwrap_or(volscope::presets::DEFAULT_PRESET)),
    };
    let mut o = ViewerOptions::new(source.clone()).with_context(|| format!("loading {}", source.label()))?;
    if let SceneSource::File(_) | SceneSource::GridFile(_) = source {
        // Refuse a scene that cannot render before opening a window for it
        // (without its bakes: the worker does those in the background).
        let mut check = o.scene.clone();
        (check.render.bake_density, check.render.bake_light) = (0, 0);
        volscope::RenderScene::build(&check, &source.assets())?;
    }
    o.width = a.width;
    o.height = a.height;
    o.measure_changes = a.measure;
    o.backend = a.backend;
    o.welcome = a.welcome;
    if let Some(d) = a.screenshot_dir {
        // Made now, not at the first press of Ctrl+S: a folder that cannot be
        // made is said before the window opens.
        std::fs::create_dir_all(&d).with_context(|| format!("--screenshot-dir {}: cannot create it", d.display()))?;
        o.screenshot_dir = d;
    }
    Ok(o)
}
