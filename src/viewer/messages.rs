//! What crosses between the UI and the render worker: the [`Job`] the UI sends,
//! the [`Snapshot`] the worker publishes after every batch (immutable once
//! published) with the ray probe it computed ([`ProbeResult`]) and how its
//! image was denoised ([`DenoiseView`] asked, [`DenoisedInfo`] done), the one-off
//! [`WorkerEvent`]s, and the window's [`GpuTarget`] the worker renders with.

use crate::assets::AssetSource;
use crate::backend::{Backend, ImageSize};
use crate::denoise::DenoiseSettings;
use crate::gpu::GpuContext;
use crate::output::RgbImage;
use crate::probe::Probe;
use crate::render_scene::RenderScene;
use crate::scene::Scene;
use std::sync::Arc;

/// What to render.
#[derive(Clone, Debug)]
pub struct Job {
    /// Which renderer.
    pub backend: Backend,
    /// Scene description.
    pub scene: Scene,
    /// Where its grid paths resolve.
    pub assets: AssetSource,
    /// Full image size.
    pub size: ImageSize,
    /// A fast, coarse image while the user is dragging a control.
    pub preview: bool,
    /// Stop accumulating after this many frames.
    pub max_spp: u32,
    /// Increases with every job; snapshots carry it.
    pub generation: u64,
    /// The pixel pinned for the ray probe (full-image coordinates), if any: the
    /// worker probes it once the job's scene is built.
    pub probe_pixel: Option<(u32, u32)>,
}

impl Job {
    /// The size actually rendered: the full size, or the preview's.
    pub fn render_size(&self) -> ImageSize {
        if self.preview { self.preview_size() } else { self.size }
    }

    /// The preview's size: [`PREVIEW_DIVISOR`] times smaller per axis, at least
    /// one pixel.
    pub fn preview_size(&self) -> ImageSize {
        ImageSize::new((self.size.width / PREVIEW_DIVISOR).max(1), (self.size.height / PREVIEW_DIVISOR).max(1))
    }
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

/// The ray probe the worker computed, with what it was computed for.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeResult {
    /// Generation of the job whose scene was probed.
    pub generation: u64,
    /// The pixel probed (full-image coordinates).
    pub pixel: (u32, u32),
    /// The probe, or `None` when the pixel's ray misses the volume.
    pub probe: Option<Probe>,
}

/// The image a snapshot shows.
#[derive(Clone, Debug)]
pub enum ShownImage {
    /// RGBA8 display bytes made on the CPU, to upload into an egui texture.
    Cpu {
        /// Width and height in pixels.
        size: [usize; 2],
        /// The bytes, row-major.
        rgba: Arc<Vec<u8>>,
    },
    /// A texture on the GPU, already registered with egui's renderer.
    Gpu {
        /// Width and height in pixels.
        size: [usize; 2],
        /// Its egui id.
        texture: egui::TextureId,
    },
}

/// What the worker has to show: published whole after every batch, never
/// changed once published.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// Increases with every published image: the UI uploads a CPU image once.
    pub serial: u64,
    /// Generation of the job the image belongs to.
    pub generation: u64,
    /// True when the image is a preview: a preview job's, or the first frame of
    /// a full job rendered at the preview size.
    pub preview: bool,
    /// The image to show.
    pub image: Option<ShownImage>,
    /// The current linear mean (always on the CPU backend; on the GPU at most
    /// once a second).
    pub linear: Option<Arc<RgbImage>>,
    /// Frames accumulated in [`Self::linear`] (on the GPU it can lag
    /// [`Self::frames`] by up to a second of frames).
    pub linear_frames: u32,
    /// The scene being rendered (the status bar and the lessons' plots read it).
    pub scene: Option<Arc<RenderScene>>,
    /// The ray probe of the pinned pixel in the latest full job's scene, if a
    /// pixel is pinned.
    pub probe: Option<Arc<ProbeResult>>,
    /// Frames accumulated.
    pub frames: u32,
    /// Milliseconds per frame of the last batch.
    pub frame_ms: f64,
    /// Camera samples per second of the last batch.
    pub samples_per_sec: f64,
    /// Milliseconds spent building the scene (validation and bakes).
    pub build_ms: f64,
    /// Why the job failed, if it did.
    pub error: Option<String>,
    /// The backend that rendered the image.
    pub backend: Backend,
    /// Estimated error of the accumulation against frames and seconds.
    pub history: Arc<Vec<ConvergencePoint>>,
    /// When the image shown is denoised: how (the status bar says so).
    pub denoised: Option<DenoisedInfo>,
    /// When the image shown is an earlier render's reweighted to this job's
    /// albedo (an albedo edit, shown at once): what it was made from.
    pub reweighted: Option<ReweightedInfo>,
}

/// The render an albedo edit's image was reweighted from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReweightedInfo {
    /// Its frames (samples per pixel).
    pub frames: u32,
    /// The albedo it was rendered at, per channel.
    pub from_albedo: [f32; 3],
}

/// How the denoise stage should treat the image shown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenoiseView {
    /// The denoiser's settings (checked).
    pub settings: DenoiseSettings,
    /// Raw on the left half of the image, denoised on the right.
    pub split: bool,
}

/// What the denoiser made of the image shown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenoisedInfo {
    /// Frames of the accumulation that was denoised (it may lag the raw
    /// accumulation by a few frames: denoising is redone only as often as its cost
    /// allows).
    pub frames: u32,
    /// Milliseconds the last denoise took on the CPU (`None` on the GPU, whose
    /// passes are not timed one by one).
    pub ms: Option<f64>,
    /// Shown as a raw | denoised split.
    pub split: bool,
}

/// One-off answers from the worker.
#[derive(Clone, Debug)]
pub enum WorkerEvent {
    /// The GPU backend gave way to the CPU one; the worker goes on with the same
    /// job on the CPU.
    FellBack {
        /// What the GPU said.
        reason: String,
        /// The GPU cannot be used again (no wgpu device, or the device was lost).
        gpu_gone: bool,
    },
    /// The answer to [`RenderWorker::request_readback`]: the mean now on screen
    /// (`None` before anything was rendered).
    ReadBack {
        /// The linear image (raw: the accumulator's mean).
        image: Option<Arc<RgbImage>>,
        /// The same image denoised, when the image shown is denoised.
        denoised: Option<Arc<RgbImage>>,
        /// Frames accumulated in it.
        frames: u32,
        /// The backend that rendered it.
        backend: Backend,
    },
}

/// Preview images are this many times smaller per axis.
pub const PREVIEW_DIVISOR: u32 = 4;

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
