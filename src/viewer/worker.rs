//! The render worker: a background thread that owns the CPU [`Renderer`] and
//! keeps accumulating frames, so the UI never waits for one.
//!
//! How it works: the UI sends [`Job`]s (the whole scene description plus the
//! resolution) over a channel whenever anything changes. The worker always takes
//! the newest job, builds the [`RenderScene`] (baking included) on its own
//! thread, and renders one frame at a time. After each frame it converts the mean
//! to display bytes with the current exposure and publishes them in [`Shared`],
//! then asks egui for a repaint. A preview job (sent while a slider is being
//! dragged) renders a quarter-resolution image with small bakes and stops there
//! until the next job.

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

/// What to render.
#[derive(Clone, Debug)]
pub struct Job {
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
    /// Starts the worker; `repaint` is called after each published frame.
    pub fn start(display: Display, repaint: impl Fn() + Send + 'static) -> Self {
        let (tx, rx) = channel();
        let shared = Arc::new(Mutex::new(Shared::default()));
        let s = shared.clone();
        let latest = Arc::new(AtomicU64::new(0));
        let l = latest.clone();
        let thread = std::thread::Builder::new()
            .name("volscope-render".into())
            .spawn(move || worker_loop(rx, s, l, display, repaint))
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

struct Active {
    renderer: Renderer,
    job: Job,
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

fn worker_loop(
    rx: Receiver<Command>,
    shared: Arc<Mutex<Shared>>,
    latest: Arc<AtomicU64>,
    mut display: Display,
    repaint: impl Fn(),
) {
    let mut active: Option<Active> = None;
    let mut reference: Option<Arc<RgbImage>> = None;
    let mut job_start = Instant::now();
    // Full-size and preview bakes are kept apart so a drag does not evict the full one.
    let (mut cache_full, mut cache_preview) = (BakeCache::default(), BakeCache::default());
    let publish = |a: &Active, display: Display, frame_ms: f64, reference: Option<&RgbImage>, job_start: Instant| {
        let img = a.renderer.image();
        let rgba = to_rgba(&img, display, reference);
        let noise_rms = a.renderer.accumulator().noise_rms();
        let reference_rmse = reference
            .filter(|r| r.width == img.width && r.height == img.height)
            .map(|r| crate::bench::compare(&img, r).rmse);
        if let Ok(mut s) = shared.lock() {
            if frame_ms > 0.0 {
                s.history.push(ConvergencePoint {
                    frames: a.renderer.frames(),
                    secs: job_start.elapsed().as_secs_f64(),
                    noise_rms,
                    reference_rmse,
                });
            }
            s.display_rgba = Some((img.width as usize, img.height as usize, rgba));
            s.linear = Some(Arc::new(img));
            s.frames = a.renderer.frames();
            if frame_ms > 0.0 {
                s.frame_ms = frame_ms;
                let px = a.renderer.accumulator().width() as f64 * a.renderer.accumulator().height() as f64;
                s.samples_per_sec = px / (frame_ms / 1e3);
            }
        }
        repaint();
    };
    loop {
        let busy = active.as_ref().is_some_and(|a| !a.job.preview || a.renderer.frames() == 0);
        let busy = busy && active.as_ref().is_some_and(|a| a.renderer.frames() < a.job.max_spp);
        // Newest command wins; block only when there is nothing to render.
        let mut next_job = None;
        let mut redisplay = false;
        let mut take = |cmd: Command| match cmd {
            Command::Render(j) => next_job = Some(j),
            Command::Redisplay(d) => {
                display = d;
                redisplay = true;
            }
            Command::SetReference(r) => {
                reference = r;
                redisplay = true;
            }
        };
        if busy {
            loop {
                match rx.try_recv() {
                    Ok(c) => take(c),
                    Err(std::sync::mpsc::TryRecvError::Empty) => break,
                    Err(std::sync::mpsc::TryRecvError::Disconnected) => return,
                }
            }
        } else {
            match rx.recv() {
                Ok(c) => take(c),
                Err(_) => return,
            }
            while let Ok(c) = rx.try_recv() {
                take(c);
            }
        }
        if let Some(job) = next_job {
            let cache = if job.preview { &mut cache_preview } else { &mut cache_full };
            match build(&job, cache) {
                Ok((scene, build_ms)) => {
                    let (w, h) = if job.preview {
                        ((job.width / PREVIEW_DIVISOR).max(1), (job.height / PREVIEW_DIVISOR).max(1))
                    } else {
                        (job.width, job.height)
                    };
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
                    job_start = Instant::now();
                    active = Some(Active { renderer: Renderer::new(scene, w, h), job: *job });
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
        } else if redisplay && let Some(a) = &active {
            publish(a, display, 0.0, reference.as_deref(), job_start);
        }
        if let Some(a) = &mut active
            && a.renderer.frames() < a.job.max_spp
            && (!a.job.preview || a.renderer.frames() == 0)
        {
            let generation = a.job.generation;
            let stale = || latest.load(Ordering::Relaxed) > generation;
            if let Some(t) = a.renderer.render_frame_unless(&stale) {
                publish(a, display, t.as_secs_f64() * 1e3, reference.as_deref(), job_start);
            }
        }
    }
}
