//! Measurements behind `volscope bench`: frame times of a scene on either
//! backend, through the one renderer interface; what a volpath sample costs; and
//! the volpath goals, which time how long an image takes to reach an error.
//!
//! How it works: [`measure`] renders one warm-up frame (on the GPU this compiles
//! the pipeline), clears, then times `frames` frames one at a time with
//! [`ProgressiveRenderer::time_frame`]; the figure is the median, of the GPU's
//! timestamp queries where there are some, else of the wall time. Image
//! comparisons render with the same seed so only the code path (or the bake)
//! differs.
//!
//! volpath: a camera sample is one path (one pixel of one frame), so samples per
//! second are paths per second. What a path does is counted apart from the timed
//! frames, never inside them: [`count_paths`] traces a regular lattice of pixels
//! of frame 0 (the same random numbers as the first timed frame) on one thread
//! with a [`TrackObserver`] that counts the trackers' tentative collisions (one
//! density lookup each) and the scattering vertices. [`check_volpath`] tells
//! whether a backend really runs volpath: a GPU backend that does not know it
//! may refuse the scene, or render it with the ray marcher, which gives an image
//! bit-identical to the same scene with `integrator = "ray_march"`.
//!
//! Goals: [`time_to_error`] renders frame after frame and, between frames (the
//! check is not timed), compares the mean with a reference by [`relative_rmse`]
//! over the pixels of a [`signal_mask`]; [`noise_after`] renders for a time
//! budget and reports the accumulator's own noise ([`Accumulator::noise_rms`])
//! relative to the image mean.

use crate::accumulator::Accumulator;
use crate::backend::{self, Backend, BackendError, ImageSize, ProgressiveRenderer};
use crate::gpu::GpuContext;
use crate::integrator::tracking::{Collision, RayRole, TrackObserver};
use crate::integrator::{IntegratorFeatures, KernelFeatures, KernelPath, MarchObserver};
use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use crate::scene::IntegratorKind;
use std::sync::Arc;
use std::time::Instant;

/// What [`measure`] found.
#[derive(Clone, Debug)]
pub struct Throughput {
    /// The warm-up frame (pipeline compilation included on the GPU), milliseconds.
    pub first_frame_ms: f64,
    /// Median wall milliseconds per frame (submit to completion on the GPU).
    pub wall_ms_per_frame: f64,
    /// Median GPU milliseconds per frame from timestamp queries, when available.
    pub gpu_ms_per_frame: Option<f64>,
    /// Camera rays (one per pixel per frame) per second, from the frame time
    /// ([`Self::ms_per_frame`]).
    pub samples_per_sec: f64,
    /// Mean image of the timed frames.
    pub image: RgbImage,
}

impl Throughput {
    /// The frame time figure: GPU time where measured, else wall time.
    pub fn ms_per_frame(&self) -> f64 {
        self.gpu_ms_per_frame.unwrap_or(self.wall_ms_per_frame)
    }
}

/// Median of `v` (sorted in place); 0 for none.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// Renders one warm-up frame, clears, then times `frames` frames one by one.
pub fn measure(r: &mut dyn ProgressiveRenderer, frames: u32) -> Result<Throughput, BackendError> {
    let start = Instant::now();
    r.time_frame()?;
    let first_frame_ms = start.elapsed().as_secs_f64() * 1e3;
    r.clear()?;
    let (mut wall, mut gpu) = (Vec::new(), Vec::new());
    for _ in 0..frames.max(1) {
        let t = r.time_frame()?;
        wall.push(t.wall.as_secs_f64() * 1e3);
        if let Some(g) = t.gpu {
            gpu.push(g.as_secs_f64() * 1e3);
        }
    }
    let wall_ms_per_frame = median(&mut wall);
    let gpu_ms_per_frame = (!gpu.is_empty()).then(|| median(&mut gpu));
    let ms = gpu_ms_per_frame.unwrap_or(wall_ms_per_frame);
    Ok(Throughput {
        first_frame_ms,
        wall_ms_per_frame,
        gpu_ms_per_frame,
        samples_per_sec: r.size().pixels() as f64 / (ms / 1e3),
        image: r.mean()?,
    })
}

/// Frame times of several renderers whose frames alternate, as [`measure_alternating`] found them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlternatingTimes {
    /// The fastest frame, milliseconds (GPU time where measured, else wall time).
    pub min_ms: f64,
    /// The median frame, milliseconds.
    pub median_ms: f64,
}

/// Renders one warm-up frame of each renderer, clears them, then times `frames`
/// rounds in which every renderer renders one frame, in turn. On a machine whose
/// speed drifts (a shared host), configurations measured this way meet the same
/// drift, so their ratio means something where separate runs would not.
pub fn measure_alternating(
    renderers: &mut [Box<dyn ProgressiveRenderer>],
    frames: u32,
) -> Result<Vec<AlternatingTimes>, BackendError> {
    for r in renderers.iter_mut() {
        r.time_frame()?;
        r.clear()?;
    }
    let mut times = vec![Vec::with_capacity(frames as usize); renderers.len()];
    for _ in 0..frames.max(1) {
        for (r, t) in renderers.iter_mut().zip(&mut times) {
            let f = r.time_frame()?;
            t.push(f.gpu.unwrap_or(f.wall).as_secs_f64() * 1e3);
        }
    }
    Ok(times
        .iter_mut()
        .map(|t| AlternatingTimes { min_ms: t.iter().copied().fold(f64::INFINITY, f64::min), median_ms: median(t) })
        .collect())
}

/// What the volpath paths of a set of pixels did, counted by [`count_paths`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathCounts {
    /// Paths traced (camera samples: one pixel of one frame each).
    pub paths: u64,
    /// Scattering vertices the paths went on from (real scattering collisions
    /// within `max_bounces`; the collision that would have made one vertex too
    /// many is a lookup, not a vertex).
    pub vertices: u64,
    /// Tentative collisions of the path segments (camera ray and scattered rays):
    /// one density lookup each.
    pub path_lookups: u64,
    /// Tentative collisions of the shadow rays toward the light and the
    /// environment (zero for a homogeneous medium, whose transmittance is a
    /// closed form).
    pub shadow_lookups: u64,
}

impl PathCounts {
    fn per_path(&self, n: u64) -> f64 {
        if self.paths == 0 { 0.0 } else { n as f64 / self.paths as f64 }
    }

    /// Mean scattering vertices (bounces) per path.
    pub fn bounces_per_path(&self) -> f64 {
        self.per_path(self.vertices)
    }

    /// Mean density lookups (tentative collisions of every ray) per path.
    pub fn lookups_per_path(&self) -> f64 {
        self.per_path(self.path_lookups + self.shadow_lookups)
    }

    /// Mean density lookups of the shadow rays per path.
    pub fn shadow_lookups_per_path(&self) -> f64 {
        self.per_path(self.shadow_lookups)
    }
}

/// The observer of [`count_paths`].
struct Counter {
    counts: PathCounts,
    max_bounces: u32,
}

/// Paths have no subsegments.
impl MarchObserver for Counter {
    const OBSERVES: bool = false;
}

impl TrackObserver for Counter {
    fn collision(&mut self, role: RayRole, _t: f32, what: Collision) {
        match role {
            RayRole::Path { bounce } => {
                self.counts.path_lookups += 1;
                if what == Collision::Scatter && bounce < self.max_bounces {
                    self.counts.vertices += 1;
                }
            }
            RayRole::Shadow { .. } | RayRole::Environment { .. } => self.counts.shadow_lookups += 1,
        }
    }
}

/// The pixels [`count_paths`] traces: a lattice of every `stride`-th pixel in x
/// and y, starting half a stride in, with `stride` the smallest that keeps the
/// count at or below `max_paths` (every pixel when the image is that small).
pub fn lattice(size: ImageSize, max_paths: u64) -> Vec<(u32, u32)> {
    let (w, h) = (size.width.max(1), size.height.max(1));
    let mut stride = 1u32;
    while (w.div_ceil(stride) as u64) * (h.div_ceil(stride) as u64) > max_paths.max(1) {
        stride += 1;
    }
    let start = stride / 2;
    let xs: Vec<u32> = (start..w).step_by(stride as usize).collect();
    (start..h).step_by(stride as usize).flat_map(|y| xs.iter().map(move |&x| (x, y))).collect()
}

/// Traces the volpath estimator of `scene` (whatever its `integrator` says) for
/// the pixels of [`lattice`]`(size, max_paths)` in frame 0, on this thread,
/// with the rays and random numbers the CPU renderer gives those pixels, and
/// counts what the paths did. Never call it inside a timed loop.
pub fn count_paths(scene: &RenderScene, size: ImageSize, max_paths: u64) -> PathCounts {
    let scene_features = KernelFeatures::for_scene(scene, KernelPath::Specialized);
    let features =
        KernelFeatures { integrator: IntegratorFeatures::Volpath(scene_features.volpath()), ..scene_features };
    let mut counter = Counter { counts: PathCounts::default(), max_bounces: scene.settings.max_bounces };
    for (x, y) in lattice(size, max_paths) {
        let (ray, sampler) = crate::backend::cpu::camera_sample(scene, x, y, size, 0);
        crate::integrator::trace(scene, &features, &ray, &sampler, &mut counter);
        counter.counts.paths += 1;
    }
    counter.counts
}

/// Why a backend cannot time a volpath scene.
#[derive(Debug, thiserror::Error)]
pub enum VolpathUnavailable {
    /// The backend refused the scene.
    #[error("the {backend} backend refused the volpath scene: {source}")]
    Refused {
        /// The backend.
        backend: Backend,
        /// What it said.
        #[source]
        source: BackendError,
    },
    /// The backend rendered the scene with the ray marcher.
    #[error(
        "the {backend} backend renders this volpath scene with the ray marcher (its image is bit-identical to \
         integrator = \"ray_march\"): volpath is not ported to it"
    )]
    NotPorted {
        /// The backend.
        backend: Backend,
    },
}

/// The size [`check_volpath`] renders at.
pub const CHECK_SIZE: ImageSize = ImageSize { width: 16, height: 16 };

/// Whether `backend` really renders `scene` with volpath. The CPU does; a GPU
/// backend is asked to render one [`CHECK_SIZE`] frame of the scene and one of
/// the same scene with the ray marcher (same seed): an error, or two identical
/// images, mean volpath is not available there. A scene that is not volpath
/// passes.
pub fn check_volpath(
    backend: Backend,
    gpu: Option<&GpuContext>,
    scene: &Arc<RenderScene>,
) -> Result<(), VolpathUnavailable> {
    if backend == Backend::Cpu || scene.settings.integrator != IntegratorKind::Volpath {
        return Ok(());
    }
    let refused = |source| VolpathUnavailable::Refused { backend, source };
    let frame = |s: Arc<RenderScene>| -> Result<RgbImage, BackendError> {
        let mut r = backend::open(backend, gpu, s, CHECK_SIZE)?;
        r.render_batch(1, &|| false)?;
        r.mean()
    };
    let volpath = frame(scene.clone()).map_err(refused)?;
    let mut marcher = (**scene).clone();
    marcher.settings.integrator = IntegratorKind::RayMarch;
    let marched = frame(Arc::new(marcher)).map_err(refused)?;
    if volpath.pixels == marched.pixels { Err(VolpathUnavailable::NotPorted { backend }) } else { Ok(()) }
}

/// The pixels with signal: those whose ray through the pixel centre meets the
/// volume (row-major, `true` for a pixel with signal). Elsewhere every
/// estimator returns the background exactly.
pub fn signal_mask(scene: &RenderScene, size: ImageSize) -> Vec<bool> {
    let mut mask = Vec::with_capacity(size.pixels() as usize);
    for y in 0..size.height {
        for x in 0..size.width {
            let ray = scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, size.width, size.height);
            mask.push(scene.shape.intersect(&ray).is_some());
        }
    }
    mask
}

/// Mean over the masked pixels and their three channels of `f(pixel index,
/// channel)`; `None` for an empty mask.
fn masked_mean(mask: &[bool], mut f: impl FnMut(usize, usize) -> f64) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0u64);
    for (i, _) in mask.iter().enumerate().filter(|(_, m)| **m) {
        for c in 0..3 {
            sum += f(i, c);
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Relative RMSE of `image` against `reference` over the pixels of `mask`:
/// sqrt(mean over masked pixels and channels of (image - reference)^2) divided
/// by the mean of the reference over the same pixels and channels. Infinite for
/// an empty mask or a black reference.
pub fn relative_rmse(image: &RgbImage, reference: &RgbImage, mask: &[bool]) -> f64 {
    let mse = masked_mean(mask, |i, c| (image.pixels[i][c] as f64 - reference.pixels[i][c] as f64).powi(2));
    let mean = masked_mean(mask, |i, c| reference.pixels[i][c] as f64);
    match (mse, mean) {
        (Some(e), Some(m)) if m > 0.0 => e.sqrt() / m,
        _ => f64::INFINITY,
    }
}

/// The relative RMSE of one of two independent, unbiased estimates of the same
/// image (two renders with different seeds, for the same time), over `mask`:
/// E|a - b|^2 = 2 sigma^2, so the RMS of their difference over sqrt(2), relative
/// to their mean there. Unlike the accumulator's standard error
/// ([`relative_noise`]), which assumes independent frames, this holds for the
/// stratified samplers too, whose frames are not independent but whose renders
/// with different seeds are.
pub fn two_run_relative_error(a: &RgbImage, b: &RgbImage, mask: &[bool]) -> f64 {
    let mse = masked_mean(mask, |i, c| (a.pixels[i][c] as f64 - b.pixels[i][c] as f64).powi(2));
    let mean = masked_mean(mask, |i, c| 0.5 * (a.pixels[i][c] as f64 + b.pixels[i][c] as f64));
    match (mse, mean) {
        (Some(e), Some(m)) if m > 0.0 => (e / 2.0).sqrt() / m,
        _ => f64::INFINITY,
    }
}

/// The accumulator's noise over the pixels of `mask` relative to its mean
/// there: RMS over masked pixels and channels of the per-pixel standard error,
/// over the mean of the image on those pixels (infinite for an empty mask or a
/// black image).
pub fn relative_noise(acc: &Accumulator, mask: &[bool]) -> f64 {
    let (mean, se) = (acc.mean(), acc.std_error());
    let var = masked_mean(mask, |i, c| (se.pixels[i][c] as f64).powi(2));
    let m = masked_mean(mask, |i, c| mean.pixels[i][c] as f64);
    match (var, m) {
        (Some(v), Some(m)) if m > 0.0 => v.sqrt() / m,
        _ => f64::INFINITY,
    }
}

/// Mean over all pixels and channels of `image`.
pub fn image_mean(image: &RgbImage) -> f64 {
    let n = (image.pixels.len() * 3).max(1) as f64;
    image.pixels.iter().map(|p| p.as_dvec3().element_sum()).sum::<f64>() / n
}

/// What [`time_to_error`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeToError {
    /// The target was reached within the time cap.
    pub reached: bool,
    /// Seconds of rendering (the frames' own times, not the checks between).
    pub secs: f64,
    /// Frames (samples per pixel) accumulated.
    pub frames: u32,
    /// Relative RMSE after the last frame.
    pub relative_rmse: f64,
}

/// One warm-up frame (discarded), then frame after frame until the mean's
/// [`relative_rmse`] against `reference` over `mask` is at most `target`, or
/// `max_secs` of rendering have passed. The check after each frame is not timed.
pub fn time_to_error(
    r: &mut dyn ProgressiveRenderer,
    reference: &RgbImage,
    mask: &[bool],
    target: f64,
    max_secs: f64,
) -> Result<TimeToError, BackendError> {
    r.render_batch(1, &|| false)?;
    r.clear()?;
    let mut secs = 0.0;
    loop {
        secs += r.render_batch(1, &|| false)?.unwrap_or_default().as_secs_f64();
        let e = relative_rmse(&r.mean()?, reference, mask);
        let reached = e <= target;
        if reached || secs >= max_secs {
            return Ok(TimeToError { reached, secs, frames: r.frames(), relative_rmse: e });
        }
    }
}

/// What [`noise_after`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseAfter {
    /// Seconds of rendering (the frames' own times).
    pub secs: f64,
    /// Frames (samples per pixel) accumulated.
    pub frames: u32,
    /// Mean of the image over all pixels and channels.
    pub mean: f64,
    /// [`Accumulator::noise_rms`]: RMS over all pixels and channels of the
    /// per-pixel standard error.
    pub noise_rms: f64,
    /// `noise_rms / mean`: the relative noise of the whole image.
    pub relative_noise: f64,
    /// [`relative_noise`] over the pixels of the mask (those that see the volume).
    pub masked_relative_noise: f64,
}

/// One warm-up frame (discarded), then frames until `budget_secs` of rendering
/// have passed (the last frame finishes; at least two frames, the fewest a
/// standard error needs), then the accumulator's noise.
pub fn noise_after(
    r: &mut dyn ProgressiveRenderer,
    budget_secs: f64,
    mask: &[bool],
) -> Result<NoiseAfter, BackendError> {
    r.render_batch(1, &|| false)?;
    r.clear()?;
    let mut secs = 0.0;
    while r.frames() < 2 || secs < budget_secs {
        secs += r.render_batch(1, &|| false)?.unwrap_or_default().as_secs_f64();
    }
    let acc = r.accumulator()?;
    let mean = image_mean(&acc.mean());
    let noise_rms = acc.noise_rms();
    Ok(NoiseAfter {
        secs,
        frames: acc.frames(),
        mean,
        noise_rms,
        relative_noise: if mean > 0.0 { noise_rms / mean } else { f64::INFINITY },
        masked_relative_noise: relative_noise(&acc, mask),
    })
}

/// One warm-up frame (discarded), then frames until `max_secs` of rendering or
/// `max_frames` frames, or until the error is at most `stop_below`: the
/// [`relative_rmse`] of the mean against `reference` over `mask` after every
/// checkpoint frame count ([`crate::convergence::is_checkpoint`]), and after
/// the last frame. Only the frames' own times count, not the checks.
pub fn convergence_curve(
    r: &mut dyn ProgressiveRenderer,
    reference: &RgbImage,
    mask: &[bool],
    max_secs: f64,
    max_frames: u32,
    stop_below: f64,
) -> Result<crate::convergence::Curve, BackendError> {
    r.render_batch(1, &|| false)?;
    r.clear()?;
    let mut curve = crate::convergence::Curve::default();
    let mut secs = 0.0;
    loop {
        secs += r.render_batch(1, &|| false)?.unwrap_or_default().as_secs_f64();
        let frames = r.frames();
        let last = secs >= max_secs || frames >= max_frames;
        if crate::convergence::is_checkpoint(frames) || last {
            let e = relative_rmse(&r.mean()?, reference, mask);
            curve.push(frames, secs, e);
            if last || e <= stop_below {
                return Ok(curve);
            }
        }
    }
}

/// A converged reference from two independent halves: `render(seed)` gives the
/// mean image of one half, rendered with seeds `seed` and `seed + 1`; the
/// reference is their average, and its own relative RMSE over `mask` is
/// estimated as the RMS of (half a - half b) / 2 over the mean (the error of the
/// average of two independent estimates with that difference).
pub fn two_half_reference<E>(
    mask: &[bool],
    seed: u32,
    mut render: impl FnMut(u32) -> Result<RgbImage, E>,
) -> Result<(RgbImage, f64), E> {
    let a = render(seed)?;
    let b = render(seed.wrapping_add(1))?;
    let mean = RgbImage {
        width: a.width,
        height: a.height,
        pixels: a.pixels.iter().zip(&b.pixels).map(|(x, y)| (*x + *y) * 0.5).collect(),
    };
    let half_diff = RgbImage {
        width: a.width,
        height: a.height,
        pixels: a.pixels.iter().zip(&b.pixels).map(|(x, y)| (*x - *y) * 0.5 + *y).collect(),
    };
    // relative_rmse(half_diff, b) = RMS((a - b) / 2) / mean(b); over mean(mean)
    // instead, the denominators differ by the halves' noise only.
    let noise = relative_rmse(&half_diff, &b, mask);
    Ok((mean, noise))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_runs_give_the_error_of_one() {
        // Two independent estimates of a flat image of 2, each with noise of
        // standard deviation 0.1 (uniform on +-0.1 sqrt 3): relative error 5 %.
        let mut state = 7u32;
        let mut noisy = || {
            let image: Vec<glam::Vec3> = (0..4096)
                .map(|_| {
                    let mut u = || {
                        state = crate::rng::pcg_hash(state);
                        (crate::rng::unit_f32(state) * 2.0 - 1.0) * 0.1 * 3f32.sqrt()
                    };
                    glam::Vec3::new(2.0 + u(), 2.0 + u(), 2.0 + u())
                })
                .collect();
            RgbImage { width: 64, height: 64, pixels: image }
        };
        let (a, b) = (noisy(), noisy());
        let all = vec![true; 4096];
        let e = two_run_relative_error(&a, &b, &all);
        // 12288 values: the estimate is within a few per cent of 0.05.
        assert!((e - 0.05).abs() < 0.05 * 0.04, "{e}");
        assert_eq!(two_run_relative_error(&a, &a, &all), 0.0);
        assert_eq!(two_run_relative_error(&a, &b, &vec![false; 4096]), f64::INFINITY);
    }

    #[test]
    fn the_lattice_covers_the_image_evenly_within_the_budget() {
        let all = lattice(ImageSize::new(8, 6), 4096);
        assert_eq!(all.len(), 48);
        let some = lattice(ImageSize::new(512, 512), 4096);
        assert!(some.len() <= 4096 && some.len() > 1000, "{}", some.len());
        // Half a stride in from each side, and spread over the whole image.
        let (min_x, max_x) = (some.iter().map(|p| p.0).min().unwrap(), some.iter().map(|p| p.0).max().unwrap());
        assert!(min_x <= 8 && max_x >= 500, "{min_x} {max_x}");
    }

    #[test]
    fn counts_are_zero_off_the_volume_and_vertices_stay_within_max_bounces() {
        let build = |o: &[&str]| {
            let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
            crate::load_preset("homogeneous_sphere", &o).unwrap()
        };
        let size = ImageSize::new(16, 16);
        let one = count_paths(&build(&["render.integrator=volpath", "render.max_bounces=1"]), size, 4096);
        assert_eq!(one.paths, 256);
        assert!(one.vertices > 0 && one.vertices <= one.paths, "{one:?}");
        // Homogeneous: the shadow rays are a closed form, no lookups.
        assert_eq!(one.shadow_lookups, 0);
        let many = count_paths(&build(&["render.integrator=volpath", "render.max_bounces=64"]), size, 4096);
        assert!(many.bounces_per_path() > one.bounces_per_path(), "{one:?} {many:?}");
        assert!(many.lookups_per_path() >= many.bounces_per_path());
        // A camera outside a volume it cannot see: no collisions at all.
        let away = count_paths(
            &build(&["render.integrator=volpath", "camera.target=[0.0, 0.0, 8.0]", "camera.fov_y_deg=5"]),
            size,
            4096,
        );
        assert_eq!((away.vertices, away.path_lookups), (0, 0));
    }

    #[test]
    fn relative_rmse_is_over_the_masked_pixels() {
        let img =
            |v: [f32; 2]| RgbImage { width: 2, height: 1, pixels: v.iter().map(|x| glam::Vec3::splat(*x)).collect() };
        let reference = img([2.0, 0.0]);
        let e = relative_rmse(&img([2.2, 0.0]), &reference, &[true, false]);
        assert!((e - 0.1).abs() < 1e-6, "{e}");
        // The unmasked pixel's error does not count.
        let e = relative_rmse(&img([2.2, 5.0]), &reference, &[true, false]);
        assert!((e - 0.1).abs() < 1e-6, "{e}");
        assert!(relative_rmse(&reference, &reference, &[false, false]).is_infinite());
    }
}
