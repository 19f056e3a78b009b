//! The render worker: a background thread that owns the renderer (the CPU
//! [`Renderer`] or the [`GpuRenderer`]) and keeps accumulating frames, so the UI
//! never waits for one.
//!
//! How it works: the UI sends [`Job`]s (the whole scene description plus the
//! resolution) over a channel whenever anything changes. The worker always takes
//! the newest job, builds the [`RenderScene`] (baking included) on its own
//! thread, and renders one frame at a time. After each frame it converts the mean
//! to display bytes with the current exposure and publishes them in [`Shared`],
//! then asks egui for a repaint. A preview job (sent while a slider is being
//! dragged) renders a quarter-resolution image with small bakes and stops there
//! until the next job.
//!
//! On the GPU backend the worker renders batches of frames on eframe's own wgpu
//! device and runs the display pass into a texture registered with egui's
//! renderer, so a frame reaches the screen without leaving the GPU; it publishes
//! only the texture's id. The mean is copied back at most once a second (and when
//! the accumulation stops), for screenshots, compare modes and the convergence
//! plot. If the GPU fails (a pipeline that does not build, a buffer above the
//! device's limits, a lost device), the job falls back to the CPU renderer and
//! [`Shared::fallback`] says why.

use crate::gpu::{DisplaySettings, DisplayTarget, GpuContext, GpuError, GpuRenderer};
use crate::output::{RgbImage, display_u8};
use crate::render_scene::{AssetSource, BakeCache, RenderScene};
use crate::renderer::Renderer;
use crate::scene::{Scene, Tonemap};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Preview images are this many times smaller per axis.
pub const PREVIEW_DIVISOR: u32 = 4;
/// Bake resolution caps while previewing (a 64^3 bake takes tens of milliseconds).
const PREVIEW_BAKE_DENSITY: u32 = 64;
const PREVIEW_BAKE_LIGHT: u32 = 32;

/// Which renderer runs a job.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The rayon CPU renderer.
    #[default]
    Cpu,
    /// The wgpu compute renderer, on the window's own device.
    Gpu,
}

/// The window's wgpu state, which the GPU backend renders with.
#[derive(Clone)]
pub struct GpuTarget {
    /// eframe's device and queue, wrapped.
    pub ctx: GpuContext,
    /// egui's wgpu renderer, to register the display texture with.
    pub egui_renderer: Arc<egui::mutex::RwLock<eframe::egui_wgpu::Renderer>>,
}

impl GpuTarget {
    /// From eframe's render state.
    pub fn from_render_state(rs: &eframe::egui_wgpu::RenderState) -> Self {
        Self {
            ctx: GpuContext::from_device(rs.device.clone(), rs.queue.clone(), Some(rs.adapter.get_info())),
            egui_renderer: rs.renderer.clone(),
        }
    }
}

/// What to render.
#[derive(Clone, Debug)]
pub struct Job {
    /// Which renderer.
    pub backend: Backend,
    /// Scene description.
    pub scene: Scene,
    /// Where its grid paths resolve.
    pub assets: AssetSource,
    /// Full image width.
    pub width: u32,
    /// Full image height.
    pub height: u32,
    /// A fast, coarse image while the user is dragging a control.
    pub preview: bool,
    /// Stop accumulating after this many frames.
    pub max_spp: u32,
    /// Increases with every job; published results carry it.
    pub generation: u64,
}

/// Display settings, applied without restarting accumulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Display {
    /// Stops.
    pub exposure: f32,
    /// Tone map.
    pub tonemap: Tonemap,
    /// What to show against the stored reference.
    pub compare: CompareMode,
    /// Multiplies |image - reference| in [`CompareMode::Difference`].
    pub difference_gain: f32,
}

/// How the image is shown against a stored reference.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CompareMode {
    /// The image alone.
    #[default]
    Off,
    /// |image - reference| times the gain.
    Difference,
    /// Reference on the left half, the image on the right.
    Split,
}

/// A point of the convergence history of the current accumulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConvergencePoint {
    /// Frames accumulated.
    pub frames: u32,
    /// Seconds since the job started.
    pub secs: f64,
    /// RMS over pixels and channels of the per-pixel standard error of the mean:
    /// the estimated noise of the image.
    pub noise_rms: f64,
    /// RMSE against the stored reference, if one is stored and the sizes match.
    pub reference_rmse: Option<f64>,
}

enum Command {
    Render(Box<Job>),
    Readback,
    Redisplay(Display),
    SetReference(Option<Arc<RgbImage>>),
}

/// What the worker has to show; the UI takes `display_rgba` when it is new.
#[derive(Default)]
pub struct Shared {
    /// Generation of the job the image belongs to.
    pub generation: u64,
    /// True when the image is a preview.
    pub preview: bool,
    /// New RGBA8 display bytes (taken by the UI), with the image size.
    pub display_rgba: Option<(usize, usize, Vec<u8>)>,
    /// The current linear mean (for screenshots).
    pub linear: Option<Arc<RgbImage>>,
    /// The scene being rendered (for the probe).
    pub scene: Option<Arc<RenderScene>>,
    /// Frames accumulated.
    pub frames: u32,
    /// Milliseconds the last frame took.
    pub frame_ms: f64,
    /// Camera samples per second of the last frame.
    pub samples_per_sec: f64,
    /// Milliseconds spent building the scene (validation and bakes).
    pub build_ms: f64,
    /// Why the job failed, if it did.
    pub error: Option<String>,
    /// The backend of the image on screen.
    pub backend: Backend,
    /// On the GPU backend: the egui texture holding the display image, and its
    /// size. Valid while `backend` is [`Backend::Gpu`].
    pub gpu_texture: Option<(egui::TextureId, [usize; 2])>,
    /// Set when a new GPU frame was written to `gpu_texture` (taken by the UI).
    pub gpu_frame_ready: bool,
    /// Why the GPU backend gave way to the CPU one (taken by the UI).
    pub fallback: Option<String>,
    /// Answers to [`RenderWorker::request_readback`] so far: `linear` is the
    /// image on screen once this has grown past the count at the request.
    pub readbacks: u64,
    /// Estimated error of the accumulation against frames and seconds.
    pub history: Vec<ConvergencePoint>,
}

/// Handle to the worker thread; dropping it stops the thread.
pub struct RenderWorker {
    tx: Option<Sender<Command>>,
    latest: Arc<AtomicU64>,
    shared: Arc<Mutex<Shared>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl RenderWorker {
    /// Starts the worker; `repaint` is called after each published frame. `gpu`
    /// is the window's wgpu device, if it has one (the GPU backend needs it).
    pub fn start(display: Display, gpu: Option<GpuTarget>, repaint: impl Fn() + Send + 'static) -> Self {
        let (tx, rx) = channel();
        let shared = Arc::new(Mutex::new(Shared::default()));
        let s = shared.clone();
        let latest = Arc::new(AtomicU64::new(0));
        let l = latest.clone();
        let thread = std::thread::Builder::new()
            .name("volscope-render".into())
            .spawn(move || worker_loop(rx, s, l, display, gpu, repaint))
            .ok();
        Self { tx: Some(tx), latest, shared, thread }
    }

    /// Asks for a new render (the previous one is abandoned).
    pub fn submit(&self, job: Job) {
        // Lets a frame in flight notice at its next row that it is out of date.
        self.latest.fetch_max(job.generation, Ordering::Relaxed);
        if let Some(tx) = &self.tx {
            let _ = tx.send(Command::Render(Box::new(job)));
        }
    }

    /// Changes exposure or tone map of what is shown, keeping the accumulation.
    pub fn set_display(&self, display: Display) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(Command::Redisplay(display));
        }
    }

    /// Stores (or clears) the reference image that compare modes show against.
    pub fn set_reference(&self, reference: Option<Arc<RgbImage>>) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(Command::SetReference(reference));
        }
    }

    /// Asks for the current mean in [`Shared::linear`] now (the GPU backend
    /// otherwise copies it back at most once a second); [`Shared::readbacks`]
    /// counts the answers.
    pub fn request_readback(&self) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(Command::Readback);
        }
    }

    /// The published state.
    pub fn shared(&self) -> &Arc<Mutex<Shared>> {
        &self.shared
    }
}

impl Drop for RenderWorker {
    fn drop(&mut self) {
        self.tx = None; // closes the channel: the loop ends after its current frame
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn to_rgba(img: &RgbImage, d: Display, reference: Option<&RgbImage>) -> Vec<u8> {
    let scale = d.exposure.exp2();
    let mut out = Vec::with_capacity(img.pixels.len() * 4);
    let reference = reference.filter(|r| r.width == img.width && r.height == img.height);
    for (i, p) in img.pixels.iter().enumerate() {
        let p = match (d.compare, reference) {
            (CompareMode::Difference, Some(r)) => (*p - r.pixels[i]).abs() * d.difference_gain,
            (CompareMode::Split, Some(r)) if (i as u32 % img.width) < img.width / 2 => r.pixels[i],
            _ => *p,
        };
        out.extend_from_slice(&[
            display_u8(p.x, scale, d.tonemap),
            display_u8(p.y, scale, d.tonemap),
            display_u8(p.z, scale, d.tonemap),
            255,
        ]);
    }
    out
}

/// The renderer of the current job.
enum Engine {
    Cpu(Renderer),
    Gpu { size: (u32, u32), last_readback: Option<Instant>, batch: u32 },
}

struct Active {
    engine: Engine,
    job: Job,
    scene: Arc<RenderScene>,
}

impl Active {
    fn frames(&self, gpu: &GpuState) -> u32 {
        match &self.engine {
            Engine::Cpu(r) => r.frames(),
            Engine::Gpu { size, .. } => gpu.renderers.get(size).map_or(0, |r| r.frames()),
        }
    }
}

/// The GPU side of the worker: renderers per image size (full and preview, so a
/// drag does not recompile the full one's pipelines), the display texture and its
/// egui id.
struct GpuState {
    target: Option<GpuTarget>,
    renderers: std::collections::HashMap<(u32, u32), GpuRenderer>,
    display: Option<DisplayTarget>,
    texture_id: Option<egui::TextureId>,
    reference_sent: bool,
}

impl GpuState {
    /// The renderer for `size`, given `scene` (created or re-used).
    fn prepare(&mut self, scene: Arc<RenderScene>, size: (u32, u32)) -> Result<(), GpuError> {
        let Some(t) = &self.target else {
            return Err(GpuError::NoAdapter("this window runs on OpenGL, not wgpu".into()));
        };
        if let Some(r) = self.renderers.get_mut(&size) {
            return r.set_scene(scene);
        }
        if self.renderers.len() >= 2 {
            self.renderers.clear();
        }
        let r = GpuRenderer::new(&t.ctx, scene, size.0, size.1)?;
        self.renderers.insert(size, r);
        Ok(())
    }

    /// Runs the display pass for `size` into the registered texture.
    fn show(
        &mut self,
        size: (u32, u32),
        d: Display,
        reference: Option<&RgbImage>,
    ) -> Result<egui::TextureId, GpuError> {
        let Some(t) = &self.target else {
            return Err(GpuError::NoAdapter("no wgpu device".into()));
        };
        let resized = self.display.as_ref().is_none_or(|disp| disp.size() != size);
        if resized {
            let disp = DisplayTarget::new(&t.ctx, size.0, size.1)?;
            let mut egui_renderer = t.egui_renderer.write();
            let filter = eframe::egui_wgpu::wgpu::FilterMode::Nearest;
            let id = match self.texture_id {
                Some(id) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(&t.ctx.device, disp.view(), filter, id);
                    id
                }
                None => egui_renderer.register_native_texture(&t.ctx.device, disp.view(), filter),
            };
            self.texture_id = Some(id);
            self.display = Some(disp);
            self.reference_sent = false;
        }
        let (Some(disp), Some(r), Some(id)) = (self.display.as_mut(), self.renderers.get(&size), self.texture_id)
        else {
            return Err(GpuError::Operation { operation: "display", message: "no renderer for this size".into() });
        };
        if !self.reference_sent {
            disp.set_reference(reference);
            self.reference_sent = true;
        }
        let compare = match (d.compare, reference.is_some()) {
            (CompareMode::Difference, true) => 1,
            (CompareMode::Split, true) => 2,
            _ => 0,
        };
        disp.resolve(
            r,
            DisplaySettings { exposure: d.exposure, tonemap: d.tonemap, compare, difference_gain: d.difference_gain },
        )?;
        Ok(id)
    }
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

/// Milliseconds one GPU batch aims at: long enough that submission overhead is
/// small, short enough that a change of parameters is picked up quickly.
const GPU_BATCH_TARGET_MS: f64 = 30.0;
/// The GPU mean is copied back for statistics at most this often.
const GPU_READBACK_EVERY: std::time::Duration = std::time::Duration::from_secs(1);

struct Worker<'a> {
    shared: Arc<Mutex<Shared>>,
    display: Display,
    reference: Option<Arc<RgbImage>>,
    job_start: Instant,
    gpu: GpuState,
    repaint: &'a dyn Fn(),
}

impl Worker<'_> {
    fn record(&self, frames: u32, img: &RgbImage, noise_rms: f64, frame_ms: f64) {
        let reference = self.reference.as_deref();
        let reference_rmse = reference
            .filter(|r| r.width == img.width && r.height == img.height)
            .map(|r| crate::bench::compare(img, r).rmse);
        if frame_ms > 0.0
            && let Ok(mut s) = self.shared.lock()
        {
            s.history.push(ConvergencePoint {
                frames,
                secs: self.job_start.elapsed().as_secs_f64(),
                noise_rms,
                reference_rmse,
            });
        }
    }

    /// Publishes the current image of `a`; `frame_ms` is 0 for a re-display.
    fn publish(&mut self, a: &mut Active, frame_ms: f64, frames_rendered: u32) {
        let display = self.display;
        match &mut a.engine {
            Engine::Cpu(r) => {
                let img = r.image();
                let rgba = to_rgba(&img, display, self.reference.as_deref());
                self.record(r.frames(), &img, r.accumulator().noise_rms(), frame_ms);
                let px = r.accumulator().width() as f64 * r.accumulator().height() as f64;
                if let Ok(mut s) = self.shared.lock() {
                    s.display_rgba = Some((img.width as usize, img.height as usize, rgba));
                    s.linear = Some(Arc::new(img));
                    s.frames = r.frames();
                    s.backend = Backend::Cpu;
                    if frame_ms > 0.0 {
                        s.frame_ms = frame_ms;
                        s.samples_per_sec = px / (frame_ms / 1e3);
                    }
                }
            }
            Engine::Gpu { size, last_readback, .. } => {
                let size = *size;
                let id = match self.gpu.show(size, display, self.reference.as_deref()) {
                    Ok(id) => id,
                    Err(e) => return self.fall_back(a, e),
                };
                let Some(r) = self.gpu.renderers.get(&size) else { return };
                let frames = r.frames();
                let finished = frames >= a.job.max_spp;
                let due = last_readback.is_none_or(|t| t.elapsed() >= GPU_READBACK_EVERY);
                let mut linear = None;
                if frame_ms > 0.0 && (due || finished) {
                    match r.read_accumulator() {
                        Ok(acc) => {
                            let img = acc.mean();
                            self.record(frames, &img, acc.noise_rms(), frame_ms);
                            linear = Some(Arc::new(img));
                            *last_readback = Some(Instant::now());
                        }
                        Err(e) => return self.fall_back(a, e),
                    }
                }
                if let Ok(mut s) = self.shared.lock() {
                    s.display_rgba = None;
                    s.gpu_texture = Some((id, [size.0 as usize, size.1 as usize]));
                    s.gpu_frame_ready = true;
                    s.backend = Backend::Gpu;
                    if let Some(l) = linear {
                        s.linear = Some(l);
                    }
                    s.frames = frames;
                    if frame_ms > 0.0 {
                        s.frame_ms = frame_ms / frames_rendered.max(1) as f64;
                        s.samples_per_sec = size.0 as f64 * size.1 as f64 / (s.frame_ms / 1e3);
                    }
                }
            }
        }
        (self.repaint)();
    }

    /// Puts the current mean into `linear` and counts the answer.
    fn read_back(&mut self, a: Option<&mut Active>) {
        let mut linear = None;
        if let Some(a) = a
            && let Engine::Gpu { size, .. } = &a.engine
        {
            match self.gpu.renderers.get(size).map(|r| r.image()) {
                Some(Ok(img)) => linear = Some(Arc::new(img)),
                Some(Err(e)) => return self.fall_back(a, e),
                None => {}
            }
        }
        // The CPU engine publishes its mean with every frame: nothing to copy.
        if let Ok(mut s) = self.shared.lock() {
            if let Some(l) = linear {
                s.linear = Some(l);
            }
            s.readbacks += 1;
        }
        (self.repaint)();
    }

    /// Replaces a failed GPU engine by the CPU renderer for the same job.
    fn fall_back(&mut self, a: &mut Active, e: GpuError) {
        let (w, h) = match &a.engine {
            Engine::Gpu { size, .. } => *size,
            Engine::Cpu(r) => (r.accumulator().width(), r.accumulator().height()),
        };
        if matches!(e, GpuError::DeviceLost(_)) {
            self.gpu.target = None;
            self.gpu.renderers.clear();
        }
        a.engine = Engine::Cpu(Renderer::new(a.scene.clone(), w, h));
        if let Ok(mut s) = self.shared.lock() {
            s.fallback = Some(e.to_string());
            s.backend = Backend::Cpu;
            s.history.clear();
        }
        (self.repaint)();
    }

    fn start(&mut self, job: Job, scene: Arc<RenderScene>) -> Active {
        let size = if job.preview {
            ((job.width / PREVIEW_DIVISOR).max(1), (job.height / PREVIEW_DIVISOR).max(1))
        } else {
            (job.width, job.height)
        };
        let cpu = |scene: &Arc<RenderScene>| Engine::Cpu(Renderer::new(scene.clone(), size.0, size.1));
        let engine = match job.backend {
            Backend::Cpu => cpu(&scene),
            Backend::Gpu => match self.gpu.prepare(scene.clone(), size) {
                Ok(()) => Engine::Gpu { size, last_readback: None, batch: 1 },
                Err(e) => {
                    if let Ok(mut s) = self.shared.lock() {
                        s.fallback = Some(e.to_string());
                    }
                    cpu(&scene)
                }
            },
        };
        Active { engine, job, scene }
    }

    /// Renders the next frame (CPU) or batch of frames (GPU) of `a`.
    fn step(&mut self, a: &mut Active, latest: &AtomicU64) {
        let generation = a.job.generation;
        match &mut a.engine {
            Engine::Cpu(r) => {
                let stale = || latest.load(Ordering::Relaxed) > generation;
                if let Some(t) = r.render_frame_unless(&stale) {
                    self.publish(a, t.as_secs_f64() * 1e3, 1);
                }
            }
            Engine::Gpu { size, batch, .. } => {
                let size = *size;
                let Some(r) = self.gpu.renderers.get_mut(&size) else { return };
                let k = (*batch).min(a.job.max_spp.saturating_sub(r.frames())).max(1);
                let t = Instant::now();
                let result = r.render_frames(k).and_then(|_| r.context().wait());
                let ms = t.elapsed().as_secs_f64() * 1e3;
                match result {
                    Ok(()) => {
                        // Grow or shrink the batch toward the target time.
                        if ms < GPU_BATCH_TARGET_MS * 0.5 {
                            *batch = (*batch * 2).min(crate::gpu::FRAME_SLOTS);
                        } else if ms > GPU_BATCH_TARGET_MS * 2.0 {
                            *batch = (*batch / 2).max(1);
                        }
                        self.publish(a, ms, k);
                    }
                    Err(e) => self.fall_back(a, e),
                }
            }
        }
    }
}

fn worker_loop(
    rx: Receiver<Command>,
    shared: Arc<Mutex<Shared>>,
    latest: Arc<AtomicU64>,
    display: Display,
    gpu: Option<GpuTarget>,
    repaint: impl Fn(),
) {
    let mut w = Worker {
        shared: shared.clone(),
        display,
        reference: None,
        job_start: Instant::now(),
        gpu: GpuState {
            target: gpu,
            renderers: Default::default(),
            display: None,
            texture_id: None,
            reference_sent: false,
        },
        repaint: &repaint,
    };
    let mut active: Option<Active> = None;
    // Full-size and preview bakes are kept apart so a drag does not evict the full one.
    let (mut cache_full, mut cache_preview) = (BakeCache::default(), BakeCache::default());
    loop {
        let wants_frames = |a: &Active, g: &GpuState| {
            let f = a.frames(g);
            f < a.job.max_spp && (!a.job.preview || f == 0)
        };
        let busy = active.as_ref().is_some_and(|a| wants_frames(a, &w.gpu));
        // Newest command wins; block only when there is nothing to render.
        let mut next_job = None;
        let mut redisplay = false;
        let mut readback = false;
        let mut take = |cmd: Command, w: &mut Worker| match cmd {
            Command::Render(j) => next_job = Some(j),
            Command::Readback => readback = true,
            Command::Redisplay(d) => {
                w.display = d;
                redisplay = true;
            }
            Command::SetReference(r) => {
                w.reference = r;
                w.gpu.reference_sent = false;
                redisplay = true;
            }
        };
        if busy {
            loop {
                match rx.try_recv() {
                    Ok(c) => take(c, &mut w),
                    Err(std::sync::mpsc::TryRecvError::Empty) => break,
                    Err(std::sync::mpsc::TryRecvError::Disconnected) => return,
                }
            }
        } else {
            match rx.recv() {
                Ok(c) => take(c, &mut w),
                Err(_) => return,
            }
            while let Ok(c) = rx.try_recv() {
                take(c, &mut w);
            }
        }
        if let Some(job) = next_job {
            let cache = if job.preview { &mut cache_preview } else { &mut cache_full };
            match build(&job, cache) {
                Ok((scene, build_ms)) => {
                    let scene = Arc::new(scene);
                    if let Ok(mut s) = shared.lock() {
                        s.generation = job.generation;
                        s.preview = job.preview;
                        s.scene = Some(scene.clone());
                        s.frames = 0;
                        s.build_ms = build_ms;
                        s.error = None;
                        s.history.clear();
                    }
                    w.job_start = Instant::now();
                    active = Some(w.start(*job, scene));
                }
                Err(e) => {
                    if let Ok(mut s) = shared.lock() {
                        s.generation = job.generation;
                        s.error = Some(e);
                    }
                    active = None;
                    repaint();
                    continue;
                }
            }
        } else if redisplay && let Some(a) = &mut active {
            w.publish(a, 0.0, 0);
        }
        if readback {
            w.read_back(active.as_mut());
        }
        if let Some(a) = &mut active
            && wants_frames(a, &w.gpu)
        {
            w.step(a, &latest);
        }
    }
}
