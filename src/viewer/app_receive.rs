//! What arrives from the render worker, for [`ViewerApp`]: its events (a
//! fallback to the CPU, the read-back a screenshot waits for) and its latest
//! snapshot (its image uploaded as the texture; the ray probe comes computed
//! in it, by the worker), whether the image on screen belongs to the scene
//! loaded before (the stale-image mark), and the screenshots that read-back
//! completes. A child module of `app`, so it sees
//! the app's sub-states.
//!
//! How it works: [`ViewerApp::screenshot`] asks the worker for a read-back of
//! the current image; when the event arrives, the PNG, EXR and TOML are saved
//! ([`save_screenshot`]) and, in a lesson with a pinned probe, the probe plot
//! beside them (`<name>_probe.png`, through [`crate::plot`]); a notice says
//! what was saved.

use super::super::screenshot::{Capture, save_screenshot};
use super::super::state::Notice;
use super::super::worker::{ShownImage, WorkerEvent};
use super::ViewerApp;
use crate::backend::Backend;
use crate::display::DisplaySettings;
use crate::error::OutputError;
use crate::lessons::probe_plot;
use crate::output::RgbImage;
use crate::plot::PlotError;
use egui::TextureOptions;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{SystemTime, UNIX_EPOCH};

/// Why a lesson's probe plot was not saved beside a screenshot.
#[derive(Debug, thiserror::Error)]
enum ProbePlotError {
    /// It could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// It could not be written.
    #[error(transparent)]
    Write(#[from] OutputError),
}

impl ViewerApp {
    /// Takes the worker's events and latest snapshot.
    pub(super) fn receive(&mut self, ctx: &egui::Context) {
        for e in self.link.worker.events() {
            match e {
                WorkerEvent::FellBack { reason, gpu_gone } => {
                    self.output.backend = Backend::Cpu;
                    self.output.backend_why = format!("the GPU failed: {reason}");
                    self.link.fell_back_to_cpu();
                    if gpu_gone {
                        self.output.gpu_unavailable = Some(format!("is gone: {reason}"));
                    }
                    self.notice =
                        Some(Notice::error(format!("GPU backend unavailable, rendering on the CPU: {reason}")));
                }
                WorkerEvent::ReadBack { image, denoised, frames, backend } => {
                    if std::mem::take(&mut self.pending_screenshot) {
                        self.write_screenshot(image.map(|i| (i, Capture { spp: frames, backend })), denoised);
                    }
                }
            }
        }
        let snap = self.link.worker.snapshot();
        if snap.serial != self.shown.serial {
            self.shown.serial = snap.serial;
            if let Some(ShownImage::Cpu { size, rgba }) = &snap.image {
                let image = egui::ColorImage::from_rgba_unmultiplied(*size, rgba);
                match &mut self.shown.texture {
                    Some(t) => t.set(image, TextureOptions::NEAREST),
                    None => {
                        self.shown.texture = Some(ctx.load_texture("volscope-render", image, TextureOptions::NEAREST))
                    }
                }
            }
            if let Some(c) = self.link.changed_at
                && c.generation == snap.generation
            {
                self.shown.last_latency_ms = Some(c.at.elapsed().as_secs_f64() * 1e3);
                self.link.changed_at = None;
            }
            if let Some(m) = &mut self.measure {
                m.image_shown(snap.generation, snap.preview, snap.frame_ms);
            }
        }
        self.shown.snapshot = snap;
    }

    /// What the stale-image mark says while the image on screen belongs to the
    /// scene loaded before (the new one is being built or rendered), if it does.
    pub(super) fn stale_label(&self) -> Option<String> {
        let snap = &self.shown.snapshot;
        // A scene loaded this frame is synced at its end: its job is as good as sent.
        let first = if self.link.new_scene(&self.edit.initial_scene) {
            self.link.generation() + 1
        } else {
            self.link.scene_generation()
        };
        // A failed build leaves the old image, with the error said: nothing is
        // under way (an error is cleared when a later job builds).
        if snap.generation >= first || snap.error.is_some() {
            return None;
        }
        let name = self.edit.source.short_name();
        let bakes = self.edit.scene.bakes();
        let bakes = bakes.density || bakes.light;
        Some(format!("{name}: {}", if bakes { "building and baking" } else { "building" }))
    }

    /// Saves a screenshot once the worker has read the current image back.
    pub(super) fn screenshot(&mut self) {
        self.pending_screenshot = true;
        self.link.worker.request_readback();
    }

    /// Writes the screenshot of `image` (the worker's read-back, and how it was
    /// made; `denoised` beside it when the image shown is denoised) with its scene,
    /// and the probe plot in a lesson; says how it went in a notice.
    fn write_screenshot(&mut self, image: Option<(Arc<RgbImage>, Capture)>, denoised: Option<Arc<RgbImage>>) {
        let Some((img, capture)) = image else {
            self.notice = Some(Notice::error(
                "Nothing to save yet: the first full-resolution frame is still rendering; press Ctrl+S again in a moment",
            ));
            return;
        };
        let now = SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
        let settings = DisplaySettings::of(&self.edit.scene.display);
        self.notice = Some(
            match save_screenshot(
                &self.output.screenshot_dir(),
                &img,
                denoised.as_deref(),
                capture,
                &self.edit.scene,
                &self.edit.assets(),
                &settings,
                now,
            ) {
                Ok(s) => {
                    let exr = if s.denoised_exr.is_some() { ".exr (raw), .denoised.exr" } else { ".exr" };
                    match self.save_lesson_probe_plot(&s.png) {
                        Ok(None) => Notice::info(format!("Saved {}, {exr} and .toml", s.png.display())),
                        Ok(Some(plot)) => Notice::info(format!(
                            "Saved {}, {exr}, .toml and the probe plot {}",
                            s.png.display(),
                            plot.display()
                        )),
                        Err(e) => Notice::error(format!(
                            "Saved {}, {exr} and .toml; not the probe plot: {e}",
                            s.png.display()
                        )),
                    }
                }
                Err(e) => Notice::error(format!("Screenshot not saved: {e}")),
            },
        );
    }

    /// In a lesson with a pinned probe, saves the probe plot beside the
    /// screenshot `png` as `<name>_probe.png` (never over an existing file);
    /// returns its path, or `None` outside a lesson or without a probe.
    fn save_lesson_probe_plot(&self, png: &Path) -> Result<Option<PathBuf>, ProbePlotError> {
        let (Some(_), Some(probe)) = (self.lessons.lesson(), self.probe.probe(&self.shown.snapshot)) else {
            return Ok(None);
        };
        let stem = png.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let path = png.with_file_name(format!("{stem}_probe.png"));
        let bytes = crate::plot::png(&probe_plot(probe).chart)?;
        crate::output::write_atomically(&path, &bytes, false)?;
        Ok(Some(path))
    }
}
