//! The viewer's sub-states, each owned by [`super::ViewerApp`] and edited by the
//! panel that shows it: the scene being edited, the output settings, the pinned
//! probe, the compare mode, a notice, and what is on screen.

use super::worker::{ProbeResult, Snapshot};
use crate::SceneSource;
use crate::assets::AssetSource;
use crate::backend::{Backend, ImageSize};
use crate::display::CompareMode;
use crate::probe::Probe;
use crate::scene::{DensityDesc, Scene};
use crate::vdb::GridInfo;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// The scene being edited and where it came from.
#[derive(Clone, Debug)]
pub struct SceneEdit {
    /// The scene with the user's edits.
    pub scene: Scene,
    /// As loaded (the camera reset goes back to it).
    pub initial_scene: Scene,
    /// Where it came from: the preset or file it was loaded from (or the
    /// OpenVDB file opened as its density): its grid paths resolve there, and
    /// the status bar names it.
    pub source: SceneSource,
    /// The path typed in the Scene panel.
    pub scene_path: String,
    /// How the Medium panel edits the coefficients.
    pub coefficients: CoefficientEdit,
    /// The grids of the vdb density's file, read once when the scene or file was
    /// loaded (empty without a vdb density or when the file cannot be read).
    pub vdb_grids: Vec<GridInfo>,
}

/// How the panel edits the coefficients: as sigma_a and sigma_s (each grey or
/// per channel) or as extinction and albedo.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CoefficientEdit {
    /// sigma_a edited per channel.
    pub rgb_a: bool,
    /// sigma_s edited per channel.
    pub rgb_s: bool,
    /// Edited as extinction and albedo.
    pub as_extinction: bool,
    /// The albedo edited per channel.
    pub rgb_albedo: bool,
}

impl SceneEdit {
    /// Editing `scene`.
    pub fn new(scene: Scene, source: SceneSource) -> Self {
        Self {
            coefficients: CoefficientEdit {
                rgb_a: !scene.medium.sigma_a.is_grey(),
                rgb_s: !scene.medium.sigma_s.is_grey(),
                as_extinction: false,
                rgb_albedo: !scene.medium.extinction().1.is_grey(),
            },
            vdb_grids: vdb_grids_of(&scene, &source.assets()),
            initial_scene: scene.clone(),
            scene,
            source,
            scene_path: String::new(),
        }
    }

    /// Where the scene's grid paths resolve.
    pub fn assets(&self) -> AssetSource {
        self.source.assets()
    }

    /// Replaces the scene with the one `source` describes (keeping the typed
    /// path).
    pub fn load(&mut self, source: SceneSource) -> Result<(), crate::LoadError> {
        let scene = source.describe(&[])?;
        let path = std::mem::take(&mut self.scene_path);
        *self = Self::new(scene, source);
        self.scene_path = path;
        Ok(())
    }
}

/// The file of a vdb density: itself, or for a sequence the frame shown (or the
/// first on disk, when that frame has no file).
fn first_file(scene: &Scene, assets: &AssetSource, path: &str) -> String {
    match crate::sequence::Timeline::of(scene, assets) {
        Ok(Some(t)) => {
            let frame = scene.animation.frame.filter(|f| t.on_disk.contains(f)).or(t.on_disk.first().copied());
            match (frame, &t.pattern) {
                (Some(f), Some(p)) => p.path_for(f),
                _ => path.to_owned(),
            }
        }
        _ => path.to_owned(),
    }
}

/// The grids of `scene`'s vdb density file (empty for other densities or an
/// unreadable file: the build reports the error).
fn vdb_grids_of(scene: &Scene, assets: &AssetSource) -> Vec<GridInfo> {
    match &scene.medium.density {
        DensityDesc::Vdb(v) => {
            crate::assets::load_vdb(assets, &first_file(scene, assets, &v.path), "medium.density.path")
                .map(|(_, f)| f.grids().to_vec())
                .unwrap_or_default()
        }
        _ => Vec::new(),
    }
}

/// Resolution, accumulation limit, backend and screenshot folder.
#[derive(Clone, Debug)]
pub struct OutputSettings {
    /// Render width in pixels.
    pub width: u32,
    /// Render height in pixels.
    pub height: u32,
    /// Scale the image to the panel.
    pub fit: bool,
    /// Stop accumulating after this many samples per pixel.
    pub max_spp: u32,
    /// The backend chosen.
    pub backend: Backend,
    /// Why it was chosen, for the status bar ("the only GPU adapter is a
    /// software renderer, llvmpipe").
    pub backend_why: String,
    /// Why the GPU backend cannot be chosen, when it cannot.
    pub gpu_unavailable: Option<String>,
    /// Folder for screenshots.
    pub screenshot_dir: String,
}

impl OutputSettings {
    /// The render size.
    pub fn size(&self) -> ImageSize {
        ImageSize::new(self.width, self.height)
    }

    /// The folder for screenshots.
    pub fn screenshot_dir(&self) -> PathBuf {
        PathBuf::from(&self.screenshot_dir)
    }
}

/// The pinned ray probe: the UI owns the pixel; the render worker computes
/// the probe and publishes it in its snapshot.
#[derive(Clone, Debug, Default)]
pub struct ProbeState {
    /// The pixel pinned (full-image coordinates).
    pub pixel: Option<(u32, u32)>,
}

impl ProbeState {
    /// Unpins the probe.
    pub fn unpin(&mut self) {
        *self = Self::default();
    }

    /// The worker's probe in `snapshot`, when it was computed for the pixel
    /// pinned now (a probe of the pixel pinned before is not shown).
    pub fn of<'a>(&self, snapshot: &'a Snapshot) -> Option<&'a ProbeResult> {
        snapshot.probe.as_deref().filter(|r| self.pixel == Some(r.pixel))
    }

    /// The probe of the pinned pixel in `snapshot`, when its ray meets the volume.
    pub fn probe<'a>(&self, snapshot: &'a Snapshot) -> Option<&'a Probe> {
        self.of(snapshot).and_then(|r| r.probe.as_ref())
    }
}

/// The compare mode against a stored reference.
#[derive(Clone, Debug)]
pub struct CompareState {
    /// What to show.
    pub mode: CompareMode,
    /// Gain of the difference view.
    pub difference_gain: f32,
    /// What the stored reference is, when one is stored.
    pub reference_label: Option<String>,
}

impl Default for CompareState {
    fn default() -> Self {
        Self { mode: CompareMode::Off, difference_gain: 10.0, reference_label: None }
    }
}

/// A message under the status bar.
#[derive(Clone, Debug)]
pub struct Notice {
    /// The text.
    pub text: String,
    /// Shown as an error.
    pub error: bool,
    /// When it was raised (it fades after 10 s).
    pub at: Instant,
}

impl Notice {
    /// An informational notice.
    pub fn info(text: impl Into<String>) -> Self {
        Self { text: text.into(), error: false, at: Instant::now() }
    }

    /// An error notice.
    pub fn error(text: impl Into<String>) -> Self {
        Self { text: text.into(), error: true, at: Instant::now() }
    }
}

/// What is on screen: the latest snapshot and the texture it was uploaded to.
#[derive(Default)]
pub struct Shown {
    /// The snapshot the image on screen comes from.
    pub snapshot: Arc<Snapshot>,
    /// The egui texture CPU images are uploaded into.
    pub texture: Option<egui::TextureHandle>,
    /// The last snapshot serial whose image was taken.
    pub serial: u64,
    /// From the last parameter change to its first image, milliseconds.
    pub last_latency_ms: Option<f64>,
}

/// The image on screen, for tests and the status bar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShownState {
    /// Job generation of the image.
    pub generation: u64,
    /// Frames accumulated in it.
    pub frames: u32,
    /// Whether it is a preview.
    pub preview: bool,
    /// The backend that rendered it.
    pub backend: Backend,
    /// Whether it is shown straight from a GPU texture.
    pub from_gpu_texture: bool,
}
