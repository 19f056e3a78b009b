//! The render worker: a background thread that owns the renderer (either backend,
//! through [`ProgressiveRenderer`]) and keeps accumulating frames, so the UI never
//! waits for one.
//!
//! How it works: data flows one way. The UI sends commands (a [`Job`]: the whole
//! scene description plus the size and the pinned pixel; new display or denoise settings; a
//! reference image; a moved pin; a read-back request) over a channel. The worker always takes the newest job,
//! builds the [`RenderScene`] (baking included) on its own thread, and renders
//! batches of frames. After each batch it publishes an immutable [`Snapshot`] (the
//! image to show, the statistics, the convergence history) by replacing the one in
//! a watch cell, and asks egui for a repaint; the UI reads the latest snapshot and
//! never mutates worker state. One-off answers (a read-back for a screenshot, a
//! fallback to the CPU) come back as [`WorkerEvent`]s on a second channel.
//!
//! A preview job (sent while a slider is being dragged) renders one
//! quarter-resolution frame with small bakes and stops there until the next job;
//! a volpath scene's preview is the ray marcher with Wrenninge's octaves
//! (`octave_preview_of`), noise-free, while volpath takes over on release.
//! That frame is never abandoned: during a drag a newer job arrives with nearly
//! every UI frame, and abandoning each preview for the next left the old image on
//! screen until the pointer was released. A full job first renders one frame at the
//! preview size on a renderer of its own (published as a preview, never added to
//! the full accumulation), then accumulates at full size; on the CPU a full-size
//! frame in flight is abandoned at its next row when a newer job arrives, and
//! renders on a scoped thread while the worker's thread answers a moved pin. The
//! worker computes the ray probe of the pinned pixel (`worker_probe.rs`), off
//! the UI thread. On the GPU the worker renders batches of frames on eframe's own
//! wgpu device and runs the display pass into a texture registered with egui's
//! renderer, so a frame reaches the screen without leaving the GPU; the snapshot
//! carries only the texture's id. The mean is copied back at most once a second
//! (and when the accumulation stops) for the convergence plot. If the GPU fails (a
//! pipeline that does not build, a buffer above the device's limits, a lost
//! device), the job falls back to the CPU renderer and a [`WorkerEvent::FellBack`]
//! says why.
//!
//! This file holds the handle and the loop; one job's render (its renderers,
//! batches, published images and fallback) is in `worker_job.rs`, the denoise
//! stage of the image shown in `worker_denoise.rs`, instant albedo edits in
//! `worker_albedo.rs`, the probe in
//! `worker_probe.rs`, the messages in `messages.rs`, the display texture in
//! `gpu_display.rs`.

use super::gpu_display::GpuDisplay;
pub use super::messages::{
    ConvergencePoint, DenoiseView, DenoisedInfo, GpuTarget, Job, PREVIEW_DIVISOR, ProbeResult, ReweightedInfo,
    ShownImage, Snapshot, WorkerEvent,
};
use crate::backend::{Backend, RendererPool};
use crate::display::DisplaySettings;
use crate::output::RgbImage;
use crate::render_scene::{BakeCache, RenderScene};

#[path = "worker_albedo.rs"]
mod albedo;
#[path = "worker_denoise.rs"]
mod denoise_stage;
#[path = "worker_frames.rs"]
mod frames;
#[path = "worker_job.rs"]
mod job;
#[path = "worker_probe.rs"]
mod probe;

use job::Active;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Bake resolution caps while previewing (a 64^3 bake takes tens of milliseconds).
const PREVIEW_BAKE_DENSITY: u32 = 64;
const PREVIEW_BAKE_LIGHT: u32 = 32;

enum Command {
    Render(Box<Job>),
    Readback,
    Redisplay(DisplaySettings),
    SetDenoise(Option<DenoiseView>),
    SetReference(Option<Arc<RgbImage>>),
    SetProbe(Option<(u32, u32)>),
}

/// Handle to the worker thread; dropping it stops the thread.
pub struct RenderWorker {
    tx: Option<Sender<Command>>,
    latest: Arc<AtomicU64>,
    snapshot: Arc<Mutex<Arc<Snapshot>>>,
    events: Receiver<WorkerEvent>,
    frames: frames::FrameFeed,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl RenderWorker {
    /// Starts the worker; `repaint` is called after each published snapshot. `gpu`
    /// is the window's wgpu device, if it has one (the GPU backend needs it).
    pub fn start(display: DisplaySettings, gpu: Option<GpuTarget>, repaint: impl Fn() + Send + 'static) -> Self {
        let (tx, rx) = channel();
        let (events_tx, events) = channel();
        let snapshot = Arc::new(Mutex::new(Arc::new(Snapshot::default())));
        let cell = snapshot.clone();
        let latest = Arc::new(AtomicU64::new(0));
        let l = latest.clone();
        let feed = frames::FrameFeed::default();
        let frames = feed.clone();
        let thread = std::thread::Builder::new()
            .name("volscope-render".into())
            .spawn(move || {
                // The worker's own rayon threads (see `Worker::threads`); without
                // them (a failed spawn), rayon's global pool.
                let threads = rayon::ThreadPoolBuilder::new()
                    .thread_name(|i| format!("volscope-render-{i}"))
                    .build()
                    .ok()
                    .map(Arc::new);
                let mut w = Worker {
                    threads,
                    cell,
                    events: events_tx,
                    snapshot: Snapshot::default(),
                    history: Vec::new(),
                    display,
                    denoise: None,
                    denoise_stage: Default::default(),
                    albedo_base: None,
                    reference: None,
                    job_start: Instant::now(),
                    gpu,
                    gpu_display: GpuDisplay::default(),
                    pool: RendererPool::default(),
                    probe: probe::ProbeTarget::default(),
                    frames: feed,
                    repaint: &repaint,
                };
                w.run(rx, &l);
            })
            .ok();
        Self { tx: Some(tx), latest, snapshot, events, frames, thread }
    }

    fn send(&self, c: Command) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(c);
        }
    }

    /// Asks for a new render (the previous one is abandoned).
    pub fn submit(&self, job: Job) {
        // Lets a CPU frame in flight notice at its next row that it is out of date.
        self.latest.fetch_max(job.generation, Ordering::Relaxed);
        self.send(Command::Render(Box::new(job)));
    }

    /// Changes how the image is shown, keeping the accumulation.
    pub fn set_display(&self, display: DisplaySettings) {
        self.send(Command::Redisplay(display));
    }

    /// Shows the image denoised as `view` says (`None`: raw), keeping the accumulation.
    pub fn set_denoise(&self, view: Option<DenoiseView>) {
        self.send(Command::SetDenoise(view));
    }

    /// Stores (or clears) the reference image that compare modes show against.
    pub fn set_reference(&self, reference: Option<Arc<RgbImage>>) {
        self.send(Command::SetReference(reference));
    }

    /// Pins the ray probe on `pixel` (full-image coordinates), or unpins it,
    /// without restarting the accumulation: the worker probes the latest full
    /// job's scene and publishes the probe in the snapshot.
    pub fn set_probe_pixel(&self, pixel: Option<(u32, u32)>) {
        self.send(Command::SetProbe(pixel));
    }

    /// Asks for the current mean; it arrives as [`WorkerEvent::ReadBack`].
    pub fn request_readback(&self) {
        self.send(Command::Readback);
    }

    /// The latest published snapshot.
    pub fn snapshot(&self) -> Arc<Snapshot> {
        self.snapshot.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// What the frame cache of a sequence holds.
    pub fn frame_cache_stats(&self) -> crate::sequence::cache::CacheStats {
        self.frames.stats()
    }

    /// The events that arrived since the last call.
    pub fn events(&self) -> Vec<WorkerEvent> {
        self.events.try_iter().collect()
    }
}

impl Drop for RenderWorker {
    fn drop(&mut self) {
        self.tx = None; // closes the channel: the loop ends after its current batch
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

struct Worker<'a> {
    /// The rayon threads the worker's CPU frames and bakes run on, its own: in
    /// rayon's global pool a preview frame queues behind whatever else runs
    /// there (a lesson's check rendering its comparison images, another
    /// viewer's frames) and the image stops following the mouse; own threads
    /// share the cores with them through the OS instead.
    threads: Option<Arc<rayon::ThreadPool>>,
    cell: Arc<Mutex<Arc<Snapshot>>>,
    events: Sender<WorkerEvent>,
    /// The state being built up; published as a copy.
    snapshot: Snapshot,
    history: Vec<ConvergencePoint>,
    display: DisplaySettings,
    /// How the image shown is denoised (`None`: raw).
    denoise: Option<DenoiseView>,
    denoise_stage: denoise_stage::DenoiseStage,
    /// The order layers of an ended volpath job, for instant albedo edits.
    albedo_base: Option<albedo::AlbedoBase>,
    reference: Option<Arc<RgbImage>>,
    job_start: Instant,
    gpu: Option<GpuTarget>,
    gpu_display: GpuDisplay,
    pool: RendererPool,
    probe: probe::ProbeTarget,
    /// The frames of a sequence scene.
    frames: frames::FrameFeed,
    repaint: &'a dyn Fn(),
}

fn build(job: &Job, cache: &mut BakeCache, frames: &frames::FrameFeed) -> Result<(RenderScene, f64), String> {
    let mut scene = job.scene.clone();
    if job.preview && scene.render.integrator == crate::scene::IntegratorKind::Volpath {
        // While a control is held, a volpath scene is previewed by the ray
        // marcher with the octave approximation of multiple scattering: one
        // noise-free frame at 27 to 40 % error against volpath's 131 to 150 %
        // at the same size (docs/benchmarks.md, "Octave preview").
        scene = crate::integrator::ray_march::octaves::octave_preview_of(&scene);
    }
    if job.preview {
        let r = &mut scene.render;
        r.bake_density = if r.bake_density == 0 { 0 } else { r.bake_density.min(PREVIEW_BAKE_DENSITY) };
        r.bake_light = if r.bake_light == 0 { 0 } else { r.bake_light.min(PREVIEW_BAKE_LIGHT) };
        if scene.auto_bakes() && scene.render.bake_light == 0 {
            // The auto bake's light depth (4 cells a voxel) is for the image
            // that converges; a preview bakes at the preview's size.
            scene.render.bake_light = PREVIEW_BAKE_LIGHT;
        }
    }
    let start = Instant::now();
    frames.prepare(job, cache)?;
    let built = RenderScene::build_cached(&scene, &job.assets, cache).map_err(|e| e.to_string())?;
    Ok((built, start.elapsed().as_secs_f64() * 1e3))
}

impl Worker<'_> {
    fn publish(&mut self) {
        self.snapshot.history = Arc::new(self.history.clone());
        if let Ok(mut cell) = self.cell.lock() {
            *cell = Arc::new(self.snapshot.clone());
        }
        (self.repaint)();
    }

    fn event(&self, e: WorkerEvent) {
        let _ = self.events.send(e);
        (self.repaint)();
    }

    /// Answers a read-back request with the mean of `a` (none when nothing is
    /// rendered, as in a job's first moments while only its preview-size frame
    /// is shown: a mean of no frames is black, not an image; or when the
    /// read-back failed and the job fell back to the CPU: the fresh CPU renderer
    /// has nothing yet).
    fn read_back(&mut self, a: Option<&mut Active>) {
        let (image, denoised, frames, backend) = match a {
            Some(a) if a.renderer.frames() == 0 => (None, None, 0, a.renderer.backend()),
            Some(a) => match a.renderer.accumulator() {
                Ok(acc) => {
                    // Denoised afresh from the same frames as the raw image.
                    let denoised = self.denoise.filter(|_| acc.frames() >= 2).map(|v| {
                        let run = || crate::denoise::denoise(&acc, &v.settings);
                        Arc::new(match &self.threads {
                            Some(t) => t.install(run),
                            None => run(),
                        })
                    });
                    (Some(Arc::new(acc.mean())), denoised, a.renderer.frames(), a.renderer.backend())
                }
                Err(e) => {
                    self.fall_back(a, e);
                    (None, None, 0, Backend::Cpu)
                }
            },
            None => (None, None, 0, Backend::Cpu),
        };
        self.event(WorkerEvent::ReadBack { image, denoised, frames, backend });
    }

    fn run(&mut self, rx: Receiver<Command>, latest: &AtomicU64) {
        let mut active: Option<Active> = None;
        // Commands that arrived while a frame rendered, in order, for the next turn.
        let mut deferred = Vec::new();
        // Full-size and preview bakes are kept apart so a drag does not evict the full one.
        let (mut cache_full, mut cache_preview) = (BakeCache::default(), BakeCache::default());
        // One smoke solver for both: playback previews and the full frame on
        // pause show the same simulation without stepping it twice.
        cache_preview.share_smoke_with(&cache_full);
        loop {
            let busy = active.as_ref().is_some_and(Active::wants_frames);
            // Newest command wins; block only when there is nothing to render.
            let mut commands = std::mem::take(&mut deferred);
            if busy || !commands.is_empty() {
                loop {
                    match rx.try_recv() {
                        Ok(c) => commands.push(c),
                        Err(TryRecvError::Empty) => break,
                        Err(TryRecvError::Disconnected) => return,
                    }
                }
            } else {
                match rx.recv() {
                    Ok(c) => commands.push(c),
                    Err(_) => return,
                }
                commands.extend(rx.try_iter());
            }
            let (mut next_job, mut redisplay, mut readback) = (None, false, false);
            for c in commands {
                match c {
                    Command::Render(j) => {
                        // In order: a pin command sent after the job overrides its pixel.
                        self.probe.pixel = j.probe_pixel;
                        next_job = Some(j);
                    }
                    Command::Readback => readback = true,
                    Command::Redisplay(d) => {
                        self.display = d;
                        redisplay = true;
                    }
                    Command::SetDenoise(v) => {
                        self.denoise = v;
                        redisplay = true;
                    }
                    Command::SetReference(r) => {
                        self.reference = r;
                        self.gpu_display.reference_changed();
                        redisplay = true;
                    }
                    Command::SetProbe(p) => self.probe.pixel = p,
                }
            }
            if let Some(job) = next_job {
                let cache = if job.preview { &mut cache_preview } else { &mut cache_full };
                let feed = &self.frames;
                let built = match self.threads.clone() {
                    Some(t) => t.install(|| build(&job, cache, feed)),
                    None => build(&job, cache, feed),
                };
                match built {
                    Ok((scene, build_ms)) => {
                        let scene = Arc::new(scene);
                        // The image, its generation and its frames stay those of
                        // the old job until the first frame of this one is shown
                        // (published then: each publish costs the UI a frame).
                        self.snapshot.scene = Some(scene.clone());
                        self.snapshot.build_ms = build_ms;
                        self.snapshot.error = None;
                        self.history.clear();
                        self.job_start = Instant::now();
                        // A preview's scene has small bakes: its probe would not be
                        // the one of the image refined on release.
                        if !job.preview {
                            self.probe.scene_built(job.generation, scene.clone(), job.size);
                        }
                        self.probe.update(&mut self.snapshot);
                        active = Some(self.start(*job, scene, active.take()));
                    }
                    Err(e) => {
                        // The image on screen stays, under its own generation.
                        self.snapshot.error = Some(e);
                        if let Some(a) = active.take() {
                            self.retire(a);
                        }
                        self.publish();
                        if readback {
                            self.read_back(None);
                        }
                        continue;
                    }
                }
            } else if redisplay
                && let Some(a) = &mut active
                && a.has_image()
                && let Err(e) = self.show(a, None)
            {
                self.fall_back(a, e);
            }
            if self.probe.update(&mut self.snapshot) {
                self.publish();
            }
            if readback {
                self.read_back(active.as_mut());
            }
            if let Some(a) = &mut active
                && a.wants_frames()
            {
                self.step(a, latest, &rx, &mut deferred);
            }
        }
    }
}
