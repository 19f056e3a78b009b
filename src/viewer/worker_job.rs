//! One job's render in the worker: its renderers (the first frame at the
//! preview size, then the full-size accumulation), its batches, the image each
//! batch publishes, and the fallback to the CPU. A child module of `worker`.
//!
//! How it works: [`Worker::start`] takes a full-size renderer for the job from
//! the pool and, for a full job, a second one at the preview size.
//! [`Worker::step`] renders that one's single frame first and shows it as a
//! preview (so a new scene shows something after one small frame), then
//! batches of the full-size accumulation, which starts from zero: the preview
//! frame is never added to it, so the image at N spp is the one it always was.
//! CPU frames are cancellable at each row; the preview job's frame runs to its
//! end, a full job's frames (its first one included) stop when a newer job
//! makes them stale. A CPU frame renders on a scoped thread while the worker's
//! own thread answers a moved pin at once (the probe never waits for a frame),
//! on the worker's own rayon threads. GPU batches grow or shrink toward
//! [`GPU_BATCH_TARGET_MS`].

use super::{
    Command, ConvergencePoint, DenoiseView, DenoisedInfo, GpuDisplay, Job, ReweightedInfo, ShownImage, Worker,
    WorkerEvent,
};
use crate::backend::{Backend, BackendError, Cancel, ProgressiveRenderer};
use crate::display::{CompareMode, DisplaySettings, display_rgba8};
use crate::gpu::GpuError;
use crate::metrics::compare;
use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// Milliseconds one GPU batch aims at: long enough that submission overhead is
/// small, short enough that a change of parameters is picked up quickly.
const GPU_BATCH_TARGET_MS: f64 = 30.0;
/// The GPU mean is copied back for statistics at most this often.
const GPU_READBACK_EVERY: Duration = Duration::from_secs(1);
/// How often the worker looks for a pin command and for the end of a CPU
/// frame: a millisecond is nothing against a frame, and wakes nobody else.
const PIN_POLL: Duration = Duration::from_millis(1);
/// A reweighted image denoised: the settings it was made with, the image and
/// the milliseconds the denoise took.
type DenoisedReweight = (DenoiseView, Arc<RgbImage>, f64);

/// The render of the current job.
pub(super) struct Active {
    /// The full-size renderer.
    pub renderer: Box<dyn ProgressiveRenderer>,
    /// A full job's first frame at the preview size, until its first full-size
    /// frame is shown (its own accumulation: never added to `renderer`'s).
    first: Option<Box<dyn ProgressiveRenderer>>,
    /// The job rendered.
    pub job: Job,
    /// Frames per GPU batch, adapted toward [`GPU_BATCH_TARGET_MS`].
    batch: u32,
    last_readback: Option<Instant>,
    /// An albedo edit's image, reweighted from an earlier render, shown until
    /// this job's own accumulation holds as many frames (and its denoised
    /// image, once made, with the settings it was made with).
    reweighted: Option<(super::albedo::Reweighted, Option<DenoisedReweight>)>,
}

impl Active {
    /// True while the job has frames left to render.
    pub fn wants_frames(&self) -> bool {
        let f = self.renderer.frames();
        // A drag of the albedo shows the reweighted image: no preview frame.
        f < self.job.max_spp && (!self.job.preview || (f == 0 && self.reweighted.is_none()))
    }

    /// True once the job has an image to show (its first frame at the preview
    /// size counts).
    pub fn has_image(&self) -> bool {
        self.renderer.frames() > 0 || self.first.as_ref().is_some_and(|f| f.frames() > 0)
    }
}

impl Worker<'_> {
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

    /// Puts the current image of `a` into the snapshot and publishes it:
    /// its full-size accumulation, or before that its first frame at the
    /// preview size; `batch` is the frames and time of the batch just rendered
    /// (none for a re-display).
    pub(super) fn show(&mut self, a: &mut Active, batch: Option<(u32, Duration)>) -> Result<(), BackendError> {
        if a.reweighted.as_ref().is_some_and(|(r, _)| a.renderer.frames() < r.frames) {
            self.show_reweighted(a);
            return Ok(());
        }
        a.reweighted = None;
        self.snapshot.reweighted = None;
        let first = a.first.as_deref().filter(|_| a.renderer.frames() == 0);
        let mut own_readback = None;
        let (r, last_readback) = match first {
            // The first frame's read-back does not delay the full image's.
            Some(f) => (f, &mut own_readback),
            None => (a.renderer.as_ref(), &mut a.last_readback),
        };
        // The first frame's mean is not a point of the full accumulation's history.
        let record = batch.is_some() && first.is_none();
        self.snapshot.generation = a.job.generation;
        self.snapshot.preview = a.job.preview || first.is_some();
        let frames = r.frames();
        let size = r.size();
        let dims = [size.width as usize, size.height as usize];
        match (r.as_gpu(), &self.gpu) {
            (Some(g), Some(target)) => {
                let denoise = self.denoise.filter(|_| !self.snapshot.preview);
                let (texture, denoised) =
                    self.gpu_display.show(target, g, &self.display, self.reference.as_deref(), denoise.as_ref())?;
                self.snapshot.image = Some(ShownImage::Gpu { size: dims, texture });
                // On the GPU the denoiser runs with every image shown (its time
                // is the GPU's, not measured here).
                self.snapshot.denoised =
                    denoise.filter(|_| denoised).map(|v| DenoisedInfo { frames, ms: None, split: v.split });
                let finished = frames >= a.job.max_spp;
                let due = last_readback.is_none_or(|t| t.elapsed() >= GPU_READBACK_EVERY);
                if batch.is_some() && (due || finished) {
                    let acc = r.accumulator()?;
                    let img = acc.mean();
                    if record {
                        self.record(frames, &img, acc.noise_rms());
                    }
                    self.snapshot.linear = Some(Arc::new(img));
                    self.snapshot.linear_frames = frames;
                    *last_readback = Some(Instant::now());
                }
            }
            _ => {
                let acc = r.accumulator()?;
                let img = Arc::new(acc.mean());
                if record {
                    self.record(frames, &img, acc.noise_rms());
                }
                // Previews (a first frame, a drag) are one frame: shown raw.
                let denoised = match self.denoise.filter(|_| !self.snapshot.preview) {
                    Some(v) => {
                        let finished = frames >= a.job.max_spp;
                        let made = self.denoise_stage.image(
                            &acc,
                            a.job.generation,
                            &v.settings,
                            finished,
                            self.threads.as_deref(),
                        );
                        made.map(|(image, info)| (image, DenoisedInfo { split: v.split, ..info }))
                    }
                    None => {
                        self.denoise_stage.clear();
                        None
                    }
                };
                let rgba = match &denoised {
                    // The split shows the raw mean as the left half's "reference".
                    Some((d, info)) if info.split => {
                        let split = DisplaySettings { compare: CompareMode::Split, ..self.display };
                        display_rgba8(d, &split, Some(&img))
                    }
                    Some((d, _)) => display_rgba8(d, &self.display, self.reference.as_deref()),
                    None => display_rgba8(&img, &self.display, self.reference.as_deref()),
                };
                self.snapshot.denoised = denoised.map(|(_, info)| info);
                self.snapshot.image = Some(ShownImage::Cpu { size: dims, rgba: Arc::new(rgba) });
                self.snapshot.linear = Some(img);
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
    pub(super) fn fall_back(&mut self, a: &mut Active, e: BackendError) {
        let gpu_gone = matches!(&e, BackendError::Gpu(GpuError::DeviceLost(_)));
        if gpu_gone {
            self.gpu = None;
            self.pool.drop_gpu();
            self.gpu_display = GpuDisplay::default();
        }
        let scene = a.renderer.scene().clone();
        let size = a.renderer.size();
        // The failed GPU renderers are dropped, not pooled: they may be on a lost
        // device. The first frame at the preview size is skipped.
        a.first = None;
        if let Ok(cpu) = self.pool.take(Backend::Cpu, None, scene, size) {
            a.renderer = cpu;
        }
        self.history.clear();
        self.snapshot.backend = Backend::Cpu;
        self.event(WorkerEvent::FellBack { reason: e.to_string(), gpu_gone });
    }

    /// Keeps the renderers of a job that is over, for the next.
    pub(super) fn retire(&mut self, a: Active) {
        self.pool.put(a.renderer);
        if let Some(f) = a.first {
            self.pool.put(f);
        }
    }

    /// Shows `a`'s reweighted image (denoised as a raw one would be, from the
    /// base's noise, once the drag is released) in place of its own accumulation.
    fn show_reweighted(&mut self, a: &mut Active) {
        let Some((rw, made)) = &mut a.reweighted else { return };
        // While the albedo is dragged (a preview job) the reweighted image is
        // shown raw: a 512x512 denoise takes about 100 ms, the reweighting a
        // few, and the drag must follow the mouse; on release it is denoised.
        let denoise = self.denoise.filter(|_| !a.job.preview);
        let denoised = match denoise {
            Some(v) if rw.frames >= 2 => match made {
                Some((view, image, ms)) if *view == v => Some((v, image.clone(), *ms)),
                _ => {
                    let start = Instant::now();
                    let variance = rw.accumulation.variance_of_mean();
                    let run = || crate::denoise::denoise_image(&rw.image, &variance, &v.settings);
                    let image = Arc::new(match &self.threads {
                        Some(t) => t.install(run),
                        None => run(),
                    });
                    let ms = start.elapsed().as_secs_f64() * 1e3;
                    *made = Some((v, image.clone(), ms));
                    Some((v, image, ms))
                }
            },
            _ => None,
        };
        let rgba = match &denoised {
            Some((v, d, _)) if v.split => {
                display_rgba8(d, &DisplaySettings { compare: CompareMode::Split, ..self.display }, Some(&rw.image))
            }
            Some((_, d, _)) => display_rgba8(d, &self.display, self.reference.as_deref()),
            None => display_rgba8(&rw.image, &self.display, self.reference.as_deref()),
        };
        let (w, h) = (rw.image.width as usize, rw.image.height as usize);
        self.snapshot.denoised =
            denoised.map(|(v, _, ms)| DenoisedInfo { frames: rw.frames, ms: Some(ms), split: v.split });
        self.snapshot.reweighted = Some(ReweightedInfo { frames: rw.frames, from_albedo: rw.from.to_array() });
        self.snapshot.image = Some(ShownImage::Cpu { size: [w, h], rgba: Arc::new(rgba) });
        self.snapshot.linear = Some(rw.image.clone());
        self.snapshot.linear_frames = rw.frames;
        self.snapshot.generation = a.job.generation;
        self.snapshot.preview = false;
        self.snapshot.frames = rw.frames;
        self.snapshot.serial += 1;
        self.publish();
    }

    /// Starts rendering `job` with `scene`, keeping the previous renderer for
    /// reuse (and a full job's order layers as the base of albedo edits).
    pub(super) fn start(&mut self, job: Job, scene: Arc<RenderScene>, previous: Option<Active>) -> Active {
        if let Some(mut p) = previous {
            if !p.job.preview {
                self.keep_albedo_base(p.renderer.as_mut(), &p.job.scene);
            }
            self.retire(p);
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
                Box::new(crate::backend::CpuRenderer::new(scene.clone(), size.width, size.height))
            }
        };
        // The first frame at the preview size, on the backend that renders; a
        // failure here only skips it (the full renderer reports its own).
        let mut renderer = renderer;
        // Order layers for a full volpath job (none costs nothing); a failure
        // (a GPU whose buffers are too small for them) only leaves albedo
        // edits without their instant image.
        let orders = if job.preview { None } else { super::albedo::viewer_orders(&job.scene, size) };
        let _ = renderer.set_orders(orders);
        let reweighted = self.reweighted_for(&job.scene, &scene, job.size).map(|r| (r, None));
        let small = job.preview_size();
        // No first preview-size frame under a reweighted image: it is better.
        let first = (!job.preview && small != size && reweighted.is_none())
            .then(|| self.pool.take(renderer.backend(), ctx.as_ref(), scene, small).ok())
            .flatten();
        let mut a = Active { renderer, first, job, batch: 1, last_readback: None, reweighted };
        if a.reweighted.is_some() {
            self.show_reweighted(&mut a);
        }
        a
    }

    /// Renders `count` frames on `r`. A CPU frame (up to seconds) renders on a
    /// scoped thread while this one answers pin commands from `rx` at once (the
    /// probe of the new pixel is published mid-frame); every other command, and
    /// a pin sent after a job that waits, is kept in `deferred`, in order, for
    /// the loop. A GPU batch (about 30 ms) renders here.
    fn render_answering_pins(
        &mut self,
        r: &mut dyn ProgressiveRenderer,
        count: u32,
        stale: Cancel,
        rx: &Receiver<Command>,
        deferred: &mut Vec<Command>,
    ) -> Result<Option<Duration>, BackendError> {
        if r.backend() != Backend::Cpu {
            return r.render_batch(count, stale);
        }
        let threads = self.threads.clone();
        std::thread::scope(|s| {
            let batch = s.spawn(|| match &threads {
                Some(t) => t.install(|| r.render_batch(count, stale)),
                None => r.render_batch(count, stale),
            });
            while !batch.is_finished() {
                match rx.recv_timeout(PIN_POLL) {
                    Ok(Command::SetProbe(p)) if !deferred.iter().any(|c| matches!(c, Command::Render(_))) => {
                        self.probe.pixel = p;
                        if self.probe.update(&mut self.snapshot) {
                            self.publish();
                        }
                    }
                    Ok(c) => deferred.push(c),
                    Err(RecvTimeoutError::Timeout) => {}
                    // The handle is gone: the loop ends after this batch.
                    Err(RecvTimeoutError::Disconnected) => break,
                }
            }
            batch.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        })
    }

    /// Renders the next batch of `a`: the first frame at the preview size, or
    /// a batch of the full-size accumulation; commands that arrive meanwhile
    /// are answered or kept as [`Self::render_answering_pins`] says.
    pub(super) fn step(
        &mut self,
        a: &mut Active,
        latest: &AtomicU64,
        rx: &Receiver<Command>,
        deferred: &mut Vec<Command>,
    ) {
        let generation = a.job.generation;
        // A preview frame is short (a sixteenth of the pixels) and runs to its
        // end: abandoning it for each newer drag position starved the preview.
        let abandons = !a.job.preview;
        let stale = || abandons && latest.load(Ordering::Relaxed) > generation;
        if let Some(f) = a.first.as_mut().filter(|f| f.frames() == 0) {
            match self.render_answering_pins(f.as_mut(), 1, &stale, rx, deferred) {
                Ok(Some(elapsed)) => {
                    if let Err(e) = self.show(a, Some((1, elapsed))) {
                        self.fall_back(a, e);
                    }
                }
                Ok(None) => {}            // abandoned for a newer job
                Err(_) => a.first = None, // the full-size renderer reports its own failure
            }
            return;
        }
        let left = a.job.max_spp.saturating_sub(a.renderer.frames());
        let k = a.batch.min(a.renderer.max_batch()).min(left).max(1);
        match self.render_answering_pins(a.renderer.as_mut(), k, &stale, rx, deferred) {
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
                if !a.job.preview {
                    self.refresh_albedo_base(a.renderer.as_mut(), &a.job.scene);
                }
                if let Some(f) = a.first.take() {
                    self.pool.put(f);
                }
            }
            Ok(None) => {} // abandoned for a newer job
            Err(e) => self.fall_back(a, e),
        }
    }
}
