//! How the viewer starts: [`ViewerOptions`], which `volscope view`, `volscope
//! lesson` and a bare `volscope` fill in, and tests build with
//! [`ViewerOptions::preset`].
//!
//! How it works: the options carry the scene as described (overrides applied)
//! and where it came from, the render size, the screenshot folder, the backend
//! to start on, and what to show at start (the Lessons panel, a lesson, the
//! welcome); `ViewerApp::new` reads them once.

use super::backend_choice::BackendChoice;
use crate::SceneSource;
use crate::scene::Scene;
use std::path::PathBuf;

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    /// The scene as described (overrides applied).
    pub scene: Scene,
    /// Where it came from (its grid paths resolve there; the status bar names it).
    pub source: SceneSource,
    /// Render resolution.
    pub width: u32,
    /// Render resolution.
    pub height: u32,
    /// Folder for screenshots.
    pub screenshot_dir: PathBuf,
    /// Run the built-in timing measurement with this many changes, print it, exit.
    pub measure_changes: Option<u32>,
    /// The backend to start on ([`BackendChoice::Auto`] unless set: a hardware
    /// GPU when the window has one, else the CPU); the GPU falls back to the CPU
    /// when the window has no wgpu device.
    pub backend: BackendChoice,
    /// Show the Lessons panel at start.
    pub show_lessons: bool,
    /// Open the lesson of this number at start (its scene replaces [`Self::scene`]).
    pub lesson: Option<u32>,
    /// Show the welcome window (volscope started with no arguments).
    pub welcome: bool,
}

impl ViewerOptions {
    /// Options for an embedded preset at 512x512, screenshots in the current folder.
    pub fn preset(name: &str) -> Result<Self, crate::LoadError> {
        Self::new(SceneSource::preset(name))
    }

    /// Options for the scene `source` describes at 512x512, screenshots in the
    /// current folder, on the backend `auto` picks.
    pub fn new(source: SceneSource) -> Result<Self, crate::LoadError> {
        Ok(Self {
            scene: source.describe(&[])?,
            source,
            width: 512,
            height: 512,
            screenshot_dir: PathBuf::from("."),
            measure_changes: None,
            backend: BackendChoice::Auto,
            show_lessons: false,
            lesson: None,
            welcome: false,
        })
    }
}
