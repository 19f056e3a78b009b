//! The worker's denoise stage: the denoised image it shows, made from the raw
//! accumulation and remade only as often as its cost allows. A child module of
//! `worker`.
//!
//! How it works: [`DenoiseStage::image`] denoises the accumulation
//! ([`crate::denoise::denoise`], on the worker's own rayon threads) when the
//! job, the settings or the frame count changed and either the accumulation is
//! finished or at least [`DUE_AFTER_COST`] times the last denoise's own time has
//! passed since it was made: so denoising takes at most about a fifth of the
//! worker's time (on a fast scene frames arrive faster than a denoise, and
//! denoising every frame would halve the frame rate), and the image shown lags
//! the accumulation by at most a few frames, which the status bar says. Below
//! two frames there is no variance to weigh by and nothing is denoised (the
//! first frame and previews are shown raw). The accumulator itself is never
//! touched: it stays raw and unbiased.

use super::DenoisedInfo;
use crate::accumulator::Accumulator;
use crate::denoise::{DenoiseSettings, denoise};
use crate::output::RgbImage;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A denoise is redone once this many times its own duration has passed since
/// the last one: denoising then costs at most 1 / (1 + 4) of the worker's time.
const DUE_AFTER_COST: u32 = 4;

/// The last denoised image and what it was made from.
struct Made {
    generation: u64,
    frames: u32,
    settings: DenoiseSettings,
    image: Arc<RgbImage>,
    cost: Duration,
    at: Instant,
}

/// The denoised image shown, kept between batches.
#[derive(Default)]
pub(super) struct DenoiseStage {
    made: Option<Made>,
}

impl DenoiseStage {
    /// Forgets the last image (a new job, or denoising turned off).
    pub fn clear(&mut self) {
        self.made = None;
    }

    /// The denoised image of `acc` (job `generation`) and what it was made
    /// from, remade when due (see the module doc); `None` below two frames.
    pub fn image(
        &mut self,
        acc: &Accumulator,
        generation: u64,
        settings: &DenoiseSettings,
        finished: bool,
        threads: Option<&rayon::ThreadPool>,
    ) -> Option<(Arc<RgbImage>, DenoisedInfo)> {
        if acc.frames() < 2 {
            return None;
        }
        let due = match &self.made {
            None => true,
            Some(m) if m.generation != generation || m.settings != *settings => true,
            Some(m) if m.frames == acc.frames() => false,
            Some(m) => finished || m.at.elapsed() >= m.cost * DUE_AFTER_COST,
        };
        if due {
            let start = Instant::now();
            let image = match threads {
                Some(t) => t.install(|| denoise(acc, settings)),
                None => denoise(acc, settings),
            };
            self.made = Some(Made {
                generation,
                frames: acc.frames(),
                settings: *settings,
                image: Arc::new(image),
                cost: start.elapsed(),
                at: Instant::now(),
            });
        }
        let m = self.made.as_ref()?;
        let info = DenoisedInfo { frames: m.frames, ms: Some(m.cost.as_secs_f64() * 1e3), split: false };
        Some((m.image.clone(), info))
    }
}
