//! The UI's end of the render worker: what was sent, and when to send again.
//!
//! How it works: each UI frame, [`WorkerLink::sync`] compares the edited scene
//! (without its display-only keys: exposure, tone map, `[denoise]`), the size, the spp cap
//! and the backend with what was last sent, and submits a new [`Job`] at once when
//! any of them changed: a preview job while the pointer is held down on a
//! control, the full job when it is released. Display and denoise settings and
//! the pinned probe pixel go over on their own, so changing them never restarts
//! accumulation (a job carries the pixel too, for its own probe). A new scene
//! (the scene as loaded differs from the last one's) is remembered with the
//! generation of its first job, so the UI can mark the old image stale until
//! an image of the new scene arrives.

use super::worker::{DenoiseView, GpuTarget, Job, RenderWorker};
use crate::assets::AssetSource;
use crate::backend::{Backend, ImageSize};
use crate::display::DisplaySettings;
use crate::scene::Scene;
use std::time::Instant;

/// What a job was made of, to tell whether the next UI frame needs a new one.
#[derive(Clone, Debug, PartialEq)]
struct SentJob {
    /// The scene without its display-only keys.
    scene: Scene,
    size: ImageSize,
    max_spp: u32,
    backend: Backend,
}

/// A job sent, and when.
#[derive(Clone, Copy, Debug)]
pub struct Change {
    /// Its generation.
    pub generation: u64,
    /// When it was sent.
    pub at: Instant,
}

/// What the UI asks of the worker.
#[derive(Clone, Debug)]
pub struct Request<'a> {
    /// The edited scene.
    pub scene: &'a Scene,
    /// Where its grid paths resolve.
    pub assets: &'a AssetSource,
    /// Full image size.
    pub size: ImageSize,
    /// Samples per pixel to stop at.
    pub max_spp: u32,
    /// Which renderer.
    pub backend: Backend,
    /// How to show the image.
    pub display: DisplaySettings,
    /// How to denoise the image shown (`None`: raw).
    pub denoise: Option<DenoiseView>,
    /// The pixel pinned for the ray probe, if any.
    pub probe_pixel: Option<(u32, u32)>,
    /// The scene as loaded, before edits: when it changes, a new scene was loaded.
    pub loaded: &'a Scene,
}

/// The worker handle and what was last sent to it.
pub struct WorkerLink {
    /// The worker.
    pub worker: RenderWorker,
    generation: u64,
    sent: Option<SentJob>,
    sent_preview: bool,
    sent_display: DisplaySettings,
    sent_denoise: Option<DenoiseView>,
    sent_probe: Option<(u32, u32)>,
    loaded: Option<Scene>,
    scene_generation: u64,
    /// The last change, until its first image is shown (for the change-to-image
    /// latency).
    pub changed_at: Option<Change>,
}

impl WorkerLink {
    /// Starts the worker with `display`; `repaint` wakes the UI.
    pub fn start(display: DisplaySettings, gpu: Option<GpuTarget>, repaint: impl Fn() + Send + 'static) -> Self {
        Self {
            worker: RenderWorker::start(display, gpu, repaint),
            generation: 0,
            sent: None,
            sent_preview: false,
            sent_display: display,
            sent_denoise: None,
            sent_probe: None,
            loaded: None,
            scene_generation: 0,
            changed_at: None,
        }
    }

    /// Generation of the latest job sent.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Generation of the first job of the scene loaded last: an image of an
    /// older generation belongs to the scene before.
    pub fn scene_generation(&self) -> u64 {
        self.scene_generation
    }

    /// True when `loaded` (the scene as loaded) is not the one the last sync
    /// saw: a scene was loaded this frame, and its first job is not sent yet.
    pub fn new_scene(&self, loaded: &Scene) -> bool {
        self.loaded.as_ref() != Some(loaded)
    }

    /// Records that the worker went on with the last job on the CPU, so that the
    /// panel switching to the CPU does not send (and restart) the same job again.
    pub fn fell_back_to_cpu(&mut self) {
        if let Some(s) = &mut self.sent {
            s.backend = Backend::Cpu;
        }
    }

    /// Sends what changed since the last call. Returns true when a job was sent.
    pub fn sync(&mut self, r: &Request, pointer_down: bool) -> bool {
        if r.display != self.sent_display {
            self.worker.set_display(r.display);
            self.sent_display = r.display;
        }
        if r.denoise != self.sent_denoise {
            self.worker.set_denoise(r.denoise);
            self.sent_denoise = r.denoise;
        }
        let new_scene = self.loaded.as_ref() != Some(r.loaded);
        if new_scene {
            self.loaded = Some(r.loaded.clone());
        }
        let key = SentJob { scene: r.scene.render_part(), size: r.size, max_spp: r.max_spp, backend: r.backend };
        let changed = self.sent.as_ref() != Some(&key);
        let preview = changed && pointer_down && self.sent.is_some();
        let release = !pointer_down && self.sent_preview;
        if !(changed || release) {
            if r.probe_pixel != self.sent_probe {
                self.worker.set_probe_pixel(r.probe_pixel);
                self.sent_probe = r.probe_pixel;
            }
            return false;
        }
        self.generation += 1;
        self.worker.submit(Job {
            backend: r.backend,
            scene: r.scene.clone(),
            assets: r.assets.clone(),
            size: r.size,
            preview,
            max_spp: r.max_spp,
            generation: self.generation,
            probe_pixel: r.probe_pixel,
        });
        self.sent_probe = r.probe_pixel;
        // A new scene that renders as the old one sent no job: nothing is stale.
        if new_scene {
            self.scene_generation = self.generation;
        }
        self.sent = Some(key);
        self.sent_preview = preview;
        self.changed_at = Some(Change { generation: self.generation, at: Instant::now() });
        true
    }
}
