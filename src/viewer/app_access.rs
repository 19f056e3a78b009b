//! What tests (and scripts) read of [`ViewerApp`]: behind the `test-support`
//! feature, not part of the library's API. A child module of `app`, so it sees the
//! app's private sub-states.

use super::super::state::{Notice, ShownState};
use super::super::worker::{ConvergencePoint, ShownImage, Snapshot};
use super::ViewerApp;
use crate::backend::Backend;
use crate::probe::Probe;
use crate::scene::Scene;
use std::sync::Arc;

impl ViewerApp {
    /// The scene being edited.
    pub fn scene(&self) -> &Scene {
        &self.edit.scene
    }

    /// Mutable access to the scene (tests and scripts).
    pub fn scene_mut(&mut self) -> &mut Scene {
        &mut self.edit.scene
    }

    /// Generation of the latest job sent to the worker.
    pub fn generation(&self) -> u64 {
        self.link.generation()
    }

    /// The image on screen.
    pub fn shown(&self) -> ShownState {
        let s = &self.shown.snapshot;
        ShownState {
            generation: s.generation,
            frames: s.frames,
            preview: s.preview,
            backend: s.backend,
            from_gpu_texture: matches!(s.image, Some(ShownImage::Gpu { .. })),
        }
    }

    /// The worker's snapshot on screen (read-only: the UI never changes it).
    pub fn snapshot(&self) -> &Arc<Snapshot> {
        &self.shown.snapshot
    }

    /// The backend chosen in the panel.
    pub fn backend(&self) -> Backend {
        self.output.backend
    }

    /// The convergence history of the accumulation on screen.
    pub fn history(&self) -> &[ConvergencePoint] {
        &self.shown.snapshot.history
    }

    /// The probe of the pinned pixel, as the worker computed it (none while
    /// unpinned, before the worker has probed the pixel, or when its ray misses).
    pub fn probe(&self) -> Option<&Probe> {
        self.probe.probe(&self.shown.snapshot)
    }

    /// The pixel pinned for the probe.
    pub fn probe_pixel(&self) -> Option<(u32, u32)> {
        self.probe.pixel
    }

    /// What the stale-image mark says (the image belongs to the scene loaded
    /// before), if it is shown.
    pub fn stale_image(&self) -> Option<String> {
        self.stale_label()
    }

    /// The last notice.
    pub fn notice(&self) -> Option<&Notice> {
        self.notice.as_ref()
    }

    /// Sets the samples per pixel at which the accumulation stops.
    pub fn set_max_spp(&mut self, spp: u32) {
        self.output.max_spp = spp;
    }

    /// Sets the screenshot folder.
    pub fn set_screenshot_dir(&mut self, dir: &std::path::Path) {
        self.output.screenshot_dir = dir.display().to_string();
    }

    /// Sets the path typed in the Scene panel (what its Open button opens).
    pub fn set_scene_path(&mut self, path: &std::path::Path) {
        self.edit.scene_path = path.display().to_string();
    }

    /// The grids listed by the vdb density's grid chooser.
    pub fn vdb_grids(&self) -> &[crate::vdb::GridInfo] {
        &self.edit.vdb_grids
    }

    /// The number of the open lesson, if any.
    pub fn lesson(&self) -> Option<u32> {
        self.lessons.lesson().map(|l| l.number)
    }

    /// Whether the Lessons panel is shown.
    pub fn lessons_shown(&self) -> bool {
        self.lessons_view.shown
    }

    /// The open lesson's controls that the last frame drew framed, in the order drawn.
    pub fn highlighted_controls(&self) -> &[&'static str] {
        &self.highlighted
    }

    /// Shows every section of the controls panel during a lesson (the "show all
    /// controls" switch).
    pub fn set_show_all_controls(&mut self, on: bool) {
        self.lessons_view.show_all = on;
    }

    /// The compare mode in use (a lesson's split screen sets it).
    pub fn compare_mode(&self) -> crate::display::CompareMode {
        self.compare.mode
    }

    /// The open lesson's last check result.
    pub fn lesson_check(&self) -> Option<&crate::lessons::CheckResult> {
        self.lessons.result()
    }

    /// Where the image was drawn in the last frame (`None` while the
    /// placeholder shows).
    pub fn image_rect(&self) -> Option<egui::Rect> {
        self.image_rect
    }

    /// Where the Lessons panel was drawn in the last frame (`None` while hidden).
    pub fn lessons_panel_rect(&self) -> Option<egui::Rect> {
        self.lessons_view.panel_rect
    }

    /// The open lesson's framed controls that `ctx`'s last frame drew, each
    /// with the screen rectangle of its frame (`ctx`: the app's context, the
    /// harness' in tests).
    pub fn framed_control_rects(ctx: &egui::Context) -> Vec<(&'static str, egui::Rect)> {
        super::super::highlight::drawn_highlight_rects(ctx)
    }
}
