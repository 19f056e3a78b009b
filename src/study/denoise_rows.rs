//! The study's denoiser rows: error and bias against time of volpath's raw
//! and denoised image on a scattering scene, frame count by frame count.
//!
//! How it works: [`denoise_rows`] builds the scene as it is (volpath, its own
//! sampler and pixel jitter) and renders the bench's two-half [`Reference`]
//! (two other seeds, [`StudyOptions::reference_frames`] frames each), whose
//! noise [`ErrorSplit`] subtracts. Then one CPU render of the scene's own
//! seed runs frame after frame up to [`frames_for`] frames; at 2, 4, 8, ...
//! frames its raw mean and the denoised image ([`crate::denoise::denoise`],
//! the scene's `[denoise]` settings, timed) are measured over the pixels whose
//! centre rays meet the volume ([`crate::bench::signal_mask`]): error against
//! the truth and bias of the mean, both relative to the reference's mean. The
//! time of a denoised row is the rendering time so far plus the denoise's: what
//! a viewer showing the denoised image has spent on it. At 1 frame there is no
//! variance and the denoiser returns the mean unchanged, so rows start at 2.
//! Rendering is on the CPU whatever `--backend` says (the denoiser's CPU pass
//! is what is timed).

use super::measure::{StudyError, StudyOptions};
use crate::assets::AssetSource;
use crate::backend::ImageSize;
use crate::backend::cpu::CpuRenderer;
use crate::bench::ms_goals::{ErrorSplit, Reference};
use crate::denoise::{denoise, settings_for};
use crate::render_scene::{BakeCache, RenderScene};
use crate::scene::{IntegratorKind, Scene};
use std::sync::Arc;
use std::time::Instant;

/// How much further than the fixed-frame comparison the denoiser rows go: 4x
/// [`StudyOptions::frames`] (32 frames with `--quick`, 64 without), far enough
/// that the raw error has halved twice.
const FRAMES_FACTOR: u32 = 4;

/// Seed offsets of the reference's two halves: any two values other than 0
/// (the measured run's seed) give independent samples.
const REFERENCE_SEEDS: [u32; 2] = [1_000_003, 2_000_003];

/// One checkpoint of the render: the raw and the denoised image measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenoiseRow {
    /// Frames accumulated (samples per pixel).
    pub frames: u32,
    /// Seconds of rendering so far (the frames' own times).
    pub render_secs: f64,
    /// Seconds the denoise of this accumulation took.
    pub denoise_secs: f64,
    /// The raw mean against the reference.
    pub raw: ErrorSplit,
    /// The denoised image against the reference.
    pub denoised: ErrorSplit,
}

/// The denoiser rows of one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct DenoiseRows {
    /// Image width and height in pixels.
    pub size: (u32, u32),
    /// Frames of each half of the reference.
    pub reference_frames_per_half: u32,
    /// The denoiser's passes and strength.
    pub settings: crate::denoise::DenoiseSettings,
    /// One row per checkpoint, 2, 4, 8, ... frames.
    pub rows: Vec<DenoiseRow>,
}

/// The bench's two-half reference of `built` at `o`'s size on the CPU: two
/// other seeds ([`REFERENCE_SEEDS`]), [`StudyOptions::reference_frames`] each.
pub(super) fn two_half_reference(built: &RenderScene, o: &StudyOptions) -> Reference {
    let half = |offset: u32| {
        let mut s = built.clone();
        s.settings.seed = s.settings.seed.wrapping_add(offset);
        crate::backend::cpu::render_image(Arc::new(s), o.width, o.height, o.reference_frames)
    };
    Reference {
        half_a: half(REFERENCE_SEEDS[0]),
        half_b: half(REFERENCE_SEEDS[1]),
        frames_per_half: o.reference_frames,
    }
}

/// The frames the rows go up to for `o`: [`FRAMES_FACTOR`] x `o.frames`, at least 2.
pub fn frames_for(o: &StudyOptions) -> u32 {
    (FRAMES_FACTOR * o.frames).max(2)
}

/// The denoiser rows of `scene` at `o`'s size, or `None` when the scene does
/// not render with volpath (the denoiser is tuned for its noise; the marcher's
/// deterministic steps leave little to denoise).
pub fn denoise_rows(
    scene: &Scene,
    assets: &AssetSource,
    o: &StudyOptions,
    cache: &mut BakeCache,
) -> Result<Option<DenoiseRows>, StudyError> {
    if scene.render.integrator != IntegratorKind::Volpath {
        return Ok(None);
    }
    let settings = settings_for(scene).map_err(crate::error::SceneError::from)?;
    let built = RenderScene::build_cached(scene, assets, cache)?;
    let (w, h) = (o.width, o.height);
    let reference = two_half_reference(&built, o);
    let mask = crate::bench::signal_mask(&built, ImageSize::new(w, h));
    let mut r = CpuRenderer::new(Arc::new(built), w, h);
    let (mut render_secs, mut rows) = (0.0, Vec::new());
    for frame in 1..=frames_for(o) {
        render_secs += r.render_frame(&|| false).map_or(0.0, |d| d.as_secs_f64());
        if !frame.is_power_of_two() || frame < 2 {
            continue;
        }
        let acc = r.accumulation();
        let start = Instant::now();
        let denoised = denoise(acc, &settings);
        let denoise_secs = start.elapsed().as_secs_f64();
        // A mask that meets no lit volume pixel has nothing to measure.
        let (Some(raw), Some(den)) =
            (ErrorSplit::of(&acc.mean(), &reference, &mask), ErrorSplit::of(&denoised, &reference, &mask))
        else {
            return Ok(None);
        };
        rows.push(DenoiseRow { frames: frame, render_secs, denoise_secs, raw, denoised: den });
    }
    Ok(Some(DenoiseRows { size: (w, h), reference_frames_per_half: o.reference_frames, settings, rows }))
}

/// The rows as a Markdown section: per checkpoint, the time, the raw and the
/// denoised error and bias (per cent of the reference's mean over the cloud),
/// the denoiser's shift of the mean and how many times smaller the denoised
/// error is.
pub fn denoise_markdown(d: &DenoiseRows) -> String {
    let noise = d.rows.first().map_or(0.0, |r| r.raw.reference_noise);
    let mut md = format!(
        "### Denoiser: raw against denoised volpath\n\n{}x{} on the CPU, the scene's seed; reference: two halves of \
         {} frames at other seeds (its own noise {:.2} % of the mean, subtracted). Denoiser: {} passes, strength {}. \
         Error: relative RMSE against the truth over the cloud's pixels; bias: of the mean over them. A denoised \
         row's time adds the denoise to the rendering. The raw image is unbiased: its bias column is the noise of \
         its mean; the shift (denoised mean minus raw mean, the same samples) is what the denoiser adds.\n\n\
         | frames | render s | raw error | raw bias | denoise ms | denoised error | denoised bias | shift | error raw / denoised |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        d.size.0,
        d.size.1,
        d.reference_frames_per_half,
        100.0 * noise,
        d.settings.iterations,
        d.settings.strength
    );
    for r in &d.rows {
        let gain = if r.denoised.error > 0.0 { format!("{:.2}", r.raw.error / r.denoised.error) } else { "-".into() };
        md += &format!(
            "| {} | {:.3} | {:.2} % | {:+.2} % | {:.1} | {:.2} % | {:+.2} % | {:+.2} % | {gain} |\n",
            r.frames,
            r.render_secs,
            100.0 * r.raw.error,
            100.0 * r.raw.bias,
            1e3 * r.denoise_secs,
            100.0 * r.denoised.error,
            100.0 * r.denoised.bias,
            100.0 * (r.denoised.bias - r.raw.bias)
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_denoiser_lowers_the_error_on_the_cloud_and_the_marcher_has_no_rows() {
        let scene = crate::SceneSource::preset("ms_cloud").describe(&[]).unwrap();
        let mut o = StudyOptions::new(true);
        (o.width, o.height, o.frames, o.reference_frames) = (24, 24, 2, 32);
        let mut cache = BakeCache::default();
        let d = denoise_rows(&scene, &AssetSource::Embedded, &o, &mut cache).unwrap().unwrap();
        let frames: Vec<u32> = d.rows.iter().map(|r| r.frames).collect();
        assert_eq!(frames, [2, 4, 8]);
        let md = denoise_markdown(&d);
        eprintln!("{md}");
        // At 2 spp the raw image is mostly noise, which the filter averages
        // away: its error must be smaller (the defaults were tuned for this).
        let first = d.rows[0];
        assert!(first.denoised.error < first.raw.error, "{md}");
        assert_eq!(md.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| frames")).count(), 3, "{md}");
        let marcher = crate::SceneSource::preset("homogeneous_sphere").describe(&[]).unwrap();
        assert!(denoise_rows(&marcher, &AssetSource::Embedded, &o, &mut cache).unwrap().is_none());
    }
}
