//! The render worker: a background thread that owns the renderer (either backend,
//! through [`ProgressiveRenderer`]) and keeps accumulating frames, so the UI never
//! waits for one.
//!
//! How it works: data flows one way. The UI sends commands (a [`Job`]: the whole
//! scene description plus the size; new display settings; a reference image; a
//! read-back request) over a channel. The worker always takes the newest job,
//! builds the [`RenderScene`] (baking included) on its own thread, and renders
//! batches of frames. After each batch it publishes an immutable [`Snapshot`] (the
//! image to show, the statistics, the convergence history) by replacing the one in
//! a watch cell, and asks egui for a repaint; the UI reads the latest snapshot and
//! never mutates worker state. One-off answers (a read-back for a screenshot, a
//! fallback to the CPU) come back as [`WorkerEvent`]s on a second channel.
//!
//! A preview job (sent while a slider is being dragged) renders a
//! quarter-resolution image with small bakes and stops there until the next job.
//! On the CPU a frame in flight is abandoned at its next row when a newer job
//! arrives. On the GPU the worker renders batches of frames on eframe's own wgpu
//! device and runs the display pass into a texture registered with egui's
//! renderer, so a frame reaches the screen without leaving the GPU; the snapshot
//! carries only the texture's id. The mean is copied back at most once a second
//! (and when the accumulation stops) for the convergence plot. If the GPU fails (a
//! pipeline that does not build, a buffer above the device's limits, a lost
//! device), the job falls back to the CPU renderer and a [`WorkerEvent::FellBack`]
//! says why.
//!
//! (About 460 lines: the loop, its batch scheduling and the fallback are one
//! state machine, kept in one file so the order of its steps reads top to bottom;
//! the messages are in `messages.rs`, the display texture in `gpu_display.rs`.)

use super::gpu_display::GpuDisplay;
pub use super::messages::{ConvergencePoint, GpuTarget, Job, PREVIEW_DIVISOR, ShownImage, Snapshot, WorkerEvent};
use crate::backend::{Backend, BackendError, ProgressiveRenderer, RendererPool};
use crate::display::{DisplaySettings, display_rgba8};
use crate::gpu::GpuError;
use crate::metrics::compare;
use crate::output::RgbImage;
use crate::render_scene::{BakeCache, RenderScene};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Bake resolution caps while previewing (a 64^3 bake takes tens of milliseconds).
const PREVIEW_BAKE_DENSITY: u32 = 64;
const PREVIEW_BAKE_LIGHT: u32 = 32;
/// Milliseconds one GPU batch aims at: long enough that submission overhead is
/// small, short enough that a change of parameters is picked up quickly.
const GPU_BATCH_TARGET_MS: f64 = 30.0;
/// The GPU mean is copied back for statistics at most this often.
const GPU_READBACK_EVERY: Duration = Duration::from_secs(1);

enum Command {
    Render(Box<Job>),
    Readback,
    Redisplay(DisplaySettings),
    SetReference(Option<Arc<RgbImage>>),
}

/// Handle to the worker thread; dropping it stops the thread.
pub struct RenderWorker {
    tx: Option<Sender<Command>>,
    latest: Arc<AtomicU64>,
    snapshot: Arc<Mutex<Arc<Snapshot>>>,
    events: Receiver<WorkerEvent>,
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
        let thread = std::thread::Builder::new()
            .name("volscope-render".into())
            .spawn(move || {
                let mut w = Worker {
                    cell,
                    events: events_tx,
                    snapshot: Snapshot::default(),
                    history: Vec::new(),
                    display,
                    reference: None,
                    job_start: Instant::now(),
                    gpu,
                    gpu_display: GpuDisplay::default(),
                    pool: RendererPool::default(),
                    repaint: &repaint,
                };
                w.run(rx, &l);
            })
            .ok();
        Self { tx: Some(tx), latest, snapshot, events, thread }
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

    /// Stores (or clears) the reference image that compare modes show against.
    pub fn set_reference(&self, reference: Option<Arc<RgbImage>>) {
        self.send(Command::SetReference(reference));
    }

    /// Asks for the current mean; it arrives as [`WorkerEvent::ReadBack`].
    pub fn request_readback(&self) {
        self.send(Command::Readback);
    }

    /// The latest published snapshot.
    pub fn snapshot(&self) -> Arc<Snapshot> {
        self.snapshot.lock().map(|s| s.clone()).unwrap_or_default()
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

/// The render of the current job.
struct Active {
    renderer: Box<dyn ProgressiveRenderer>,
    job: Job,
    /// Frames per GPU batch, adapted toward [`GPU_BATCH_TARGET_MS`].
    batch: u32,
    last_readback: Option<Instant>,
}

impl Active {
    fn wants_frames(&self) -> bool {
        let f = self.renderer.frames();
        f < self.job.max_spp && (!self.job.preview || f == 0)
    }
}

struct Worker<'a> {
    cell: Arc<Mutex<Arc<Snapshot>>>,
    events: Sender<WorkerEvent>,
    /// The state being built up; published as a copy.
    snapshot: Snapshot,
    history: Vec<ConvergencePoint>,
    display: DisplaySettings,
    reference: Option<Arc<RgbImage>>,
    job_start: Instant,
    gpu: Option<GpuTarget>,
    gpu_display: GpuDisplay,
    pool: RendererPool,
    repaint: &'a dyn Fn(),
}

fn build(job: &Job, cache: &mut BakeCache) -> Result<(RenderScene, f64), String> {
    let mut scene = job.scene.clone();
    if job.preview {
        let r = &mut scene.render;
        r.bake_density = if r.bake_density == 0 { 0 } else { r.bake_density.min(PREVIEW_BAKE_DENSITY) };
        r.bake_light = if r.bake_light == 0 { 0 } else { r.bake_light.min(PREVIEW_BAKE_LIGHT) };
    }
    let start = Instant::now();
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

    fn record(&mut self, frames: u32, img: &RgbImage, noise_rms: f64) {
        let reference_rmse = self
            .reference
            .as_deref()
            .filter(|r| r.width == img.width && r.height == img.height)
            .map(|r| compare(img, r).rmse);
        self.history.push(ConvergencePoint {
            frames,
            secs: self.job_start.elapsed().as_secs_f64(),
            noise_rms,
            reference_rmse,
        });
    }

    /// Puts the current image of `a` into the snapshot and publishes it;
    /// `batch` is the frames and time of the batch just rendered (none for a
    /// re-display).
    fn show(&mut self, a: &mut Active, batch: Option<(u32, Duration)>) -> Result<(), BackendError> {
        let r = a.renderer.as_ref();
        let frames = r.frames();
        let size = r.size();
        let dims = [size.width as usize, size.height as usize];
        match (r.as_gpu(), &self.gpu) {
            (Some(g), Some(target)) => {
                let texture = self.gpu_display.show(target, g, &self.display, self.reference.as_deref())?;
                self.snapshot.image = Some(ShownImage::Gpu { size: dims, texture });
                let finished = frames >= a.job.max_spp;
                let due = a.last_readback.is_none_or(|t| t.elapsed() >= GPU_READBACK_EVERY);
                if batch.is_some() && (due || finished) {
                    let acc = r.accumulator()?;
                    let img = acc.mean();
                    let noise = acc.noise_rms();
                    self.record(frames, &img, noise);
                    self.snapshot.linear = Some(Arc::new(img));
                    self.snapshot.linear_frames = frames;
                    a.last_readback = Some(Instant::now());
                }
            }
            _ => {
                let acc = r.accumulator()?;
                let img = acc.mean();
                if batch.is_some() {
                    let noise = acc.noise_rms();
                    self.record(frames, &img, noise);
                }
                let rgba = display_rgba8(&img, &self.display, self.reference.as_deref());
                self.snapshot.image = Some(ShownImage::Cpu { size: dims, rgba: Arc::new(rgba) });
                self.snapshot.linear = Some(Arc::new(img));
                self.snapshot.linear_frames = frames;
            }
        }
        self.snapshot.serial += 1;
        self.snapshot.frames = frames;
        self.snapshot.backend = r.backend();
        if let Some((count, elapsed)) = batch {
            let ms = elapsed.as_secs_f64() * 1e3 / count.max(1) as f64;
            self.snapshot.frame_ms = ms;
            self.snapshot.samples_per_sec = size.pixels() as f64 / (ms / 1e3);
        }
        self.publish();
        Ok(())
    }

    /// Replaces a failed GPU renderer by the CPU renderer for the same job.
    fn fall_back(&mut self, a: &mut Active, e: BackendError) {
        let BackendError::Gpu(g) = &e;
        let gpu_gone = matches!(g, GpuError::DeviceLost(_));
        if gpu_gone {
            self.gpu = None;
            self.pool.drop_gpu();
            self.gpu_display = GpuDisplay::default();
        }
        let scene = a.renderer.scene().clone();
        let size = a.renderer.size();
        // The failed GPU renderer is dropped, not pooled: it may be on a lost device.
        if let Ok(cpu) = self.pool.take(Backend::Cpu, None, scene, size) {
            a.renderer = cpu;
        }
        self.history.clear();
        self.snapshot.backend = Backend::Cpu;
        self.event(WorkerEvent::FellBack { reason: e.to_string(), gpu_gone });
    }

    /// Starts rendering `job` with `scene`, keeping the previous renderer for reuse.
    fn start(&mut self, job: Job, scene: Arc<RenderScene>, previous: Option<Active>) -> Active {
        if let Some(p) = previous {
            self.pool.put(p.renderer);
        }
        let size = job.render_size();
        let ctx = self.gpu.as_ref().map(|g| g.ctx.clone());
        let renderer = match (job.backend, &ctx) {
            (Backend::Gpu, None) => {
                Err(BackendError::Gpu(GpuError::NoAdapter("this window runs on OpenGL, not wgpu".into())))
            }
            (b, ctx) => self.pool.take(b, ctx.as_ref(), scene.clone(), size),
        };
        let renderer = match renderer {
            Ok(r) => r,
            Err(e) => {
                let gpu_gone = self.gpu.is_none();
                self.event(WorkerEvent::FellBack { reason: e.to_string(), gpu_gone });
                Box::new(crate::backend::CpuRenderer::new(scene, size.width, size.height))
            }
        };
        Active { renderer, job, batch: 1, last_readback: None }
    }

    /// Renders the next batch of `a`.
    fn step(&mut self, a: &mut Active, latest: &AtomicU64) {
        let generation = a.job.generation;
        let stale = || latest.load(Ordering::Relaxed) > generation;
        let left = a.job.max_spp.saturating_sub(a.renderer.frames());
        let k = a.batch.min(a.renderer.max_batch()).min(left).max(1);
        match a.renderer.render_batch(k, &stale) {
            Ok(Some(elapsed)) => {
                if a.renderer.backend() == Backend::Gpu {
                    // Grow or shrink the batch toward the target time.
                    let ms = elapsed.as_secs_f64() * 1e3;
                    if ms < GPU_BATCH_TARGET_MS * 0.5 {
                        a.batch = (a.batch * 2).min(a.renderer.max_batch());
                    } else if ms > GPU_BATCH_TARGET_MS * 2.0 {
                        a.batch = (a.batch / 2).max(1);
                    }
                }
                if let Err(e) = self.show(a, Some((k, elapsed))) {
                    self.fall_back(a, e);
                }
            }
            Ok(None) => {} // abandoned for a newer job
            Err(e) => self.fall_back(a, e),
        }
    }

    /// Answers a read-back request with the mean of `a` (none when nothing is
    /// rendered, or when the read-back failed and the job fell back to the CPU:
    /// the fresh CPU renderer has nothing yet).
    fn read_back(&mut self, a: Option<&mut Active>) {
        let (image, frames, backend) = match a {
            Some(a) => match a.renderer.mean() {
                Ok(img) => (Some(Arc::new(img)), a.renderer.frames(), a.renderer.backend()),
                Err(e) => {
                    self.fall_back(a, e);
                    (None, 0, Backend::Cpu)
                }
            },
            None => (None, 0, Backend::Cpu),
        };
        self.event(WorkerEvent::ReadBack { image, frames, backend });
    }

    fn run(&mut self, rx: Receiver<Command>, latest: &AtomicU64) {
        let mut active: Option<Active> = None;
        // Full-size and preview bakes are kept apart so a drag does not evict the full one.
        let (mut cache_full, mut cache_preview) = (BakeCache::default(), BakeCache::default());
        loop {
            let busy = active.as_ref().is_some_and(Active::wants_frames);
            // Newest command wins; block only when there is nothing to render.
            let mut commands = Vec::new();
            if busy {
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
                    Command::Render(j) => next_job = Some(j),
                    Command::Readback => readback = true,
                    Command::Redisplay(d) => {
                        self.display = d;
                        redisplay = true;
                    }
                    Command::SetReference(r) => {
                        self.reference = r;
                        self.gpu_display.reference_changed();
                        redisplay = true;
                    }
                }
            }
            if let Some(job) = next_job {
                let cache = if job.preview { &mut cache_preview } else { &mut cache_full };
                match build(&job, cache) {
                    Ok((scene, build_ms)) => {
                        let scene = Arc::new(scene);
                        self.snapshot.generation = job.generation;
                        self.snapshot.preview = job.preview;
                        self.snapshot.scene = Some(scene.clone());
                        self.snapshot.frames = 0;
                        // The old job's mean is not this job's.
                        self.snapshot.linear = None;
                        self.snapshot.linear_frames = 0;
                        self.snapshot.build_ms = build_ms;
                        self.snapshot.error = None;
                        self.history.clear();
                        self.job_start = Instant::now();
                        active = Some(self.start(*job, scene, active.take()));
                    }
                    Err(e) => {
                        // The image on screen stays, under its own generation.
                        self.snapshot.error = Some(e);
                        if let Some(a) = active.take() {
                            self.pool.put(a.renderer);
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
                && a.renderer.frames() > 0
                && let Err(e) = self.show(a, None)
            {
                self.fall_back(a, e);
            }
            if readback {
                self.read_back(active.as_mut());
            }
            if let Some(a) = &mut active
                && a.wants_frames()
            {
                self.step(a, latest);
            }
        }
    }
}
