//! `volscope render`: progressive rendering to a file on the CPU or the GPU, with a
//! progress bar; `--denoise` writes the denoised image instead of, or beside,
//! the raw one (the scene's `[denoise]` settings, `volscope::denoise`).

use super::{SceneArgs, context_for, exposure_stops, parse_backend};
use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::sync::Arc;
use volscope::backend::{self, Backend, ImageSize};
use volscope::integrator::KernelPath;
use volscope::output::{Format, save_image};

/// Arguments of `volscope render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub(super) scene: SceneArgs,
    /// Output file: .exr (linear float radiance) or .png (exposure, tone map, sRGB, 8 bits).
    /// With --frames, a pattern whose #### (or %04d) is the frame number, e.g. out/frame_####.png.
    #[arg(long, short, value_name = "FILE")]
    pub(super) out: PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub(super) width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub(super) height: u32,
    /// Samples (frames) per pixel.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub(super) spp: u32,
    /// Render a range of animation frames, e.g. 1..48 (inclusive), 12 or all: one
    /// image per frame of a sequence scene, written to the --out pattern.
    #[arg(long, value_name = "A..B", value_parser = super::render_frames::parse_frames)]
    pub(super) frames: Option<super::render_frames::FrameRange>,
    /// With --frames: stop each frame after this many seconds (at least one sample
    /// per pixel), instead of after --spp samples.
    #[arg(long, value_name = "SECS", value_parser = super::render_frames::seconds_per_frame)]
    pub(super) secs_per_frame: Option<f64>,
    /// Random seed (overrides render.seed).
    #[arg(long)]
    pub(super) seed: Option<u32>,
    /// PNG exposure in stops, radiance * 2^E (overrides display.exposure).
    #[arg(long, value_parser = exposure_stops, allow_hyphen_values = true)]
    pub(super) exposure: Option<f64>,
    /// Replace FILE if it exists (otherwise an existing file is never touched).
    #[arg(long)]
    pub(super) force: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub(super) quiet: bool,
    /// Renderer: cpu (the reference) or gpu (wgpu compute; an error if no adapter).
    #[arg(long, default_value = "cpu", value_parser = parse_backend)]
    pub(super) backend: Backend,
    /// Use the general kernel (every work-saving switch off): the same image up to
    /// rounding, slower. For comparisons.
    #[arg(long)]
    pub(super) general: bool,
    /// What to write: raw (the unbiased mean, comparable pixel by pixel with other
    /// renderers), denoised (the scene's `[denoise]` settings), or both (FILE raw,
    /// and STEM.denoised.EXT beside it).
    #[arg(long, value_enum, default_value_t = Written::Raw)]
    pub(super) denoise: Written,
}

impl RenderArgs {
    /// The overrides the flags stand for (`--seed`, `--exposure`).
    pub(super) fn extra_overrides(&self) -> Vec<String> {
        let mut extra = Vec::new();
        if let Some(s) = self.seed {
            extra.push(format!("render.seed={s}"));
        }
        if let Some(e) = self.exposure {
            extra.push(format!("display.exposure={e}"));
        }
        extra
    }
}

/// What `--denoise` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum Written {
    /// The raw mean.
    Raw,
    /// The denoised image.
    Denoised,
    /// Both, the denoised one as STEM.denoised.EXT.
    Both,
}

/// Where `--denoise both` writes the denoised image: `STEM.denoised.EXT` beside `out`.
pub(super) fn denoised_path(out: &std::path::Path) -> PathBuf {
    let stem = out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = out.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
    out.with_file_name(format!("{stem}.denoised.{ext}"))
}

pub fn run(a: RenderArgs) -> Result<()> {
    if a.frames.is_some() || a.secs_per_frame.is_some() {
        return super::render_frames::run(&a);
    }
    // Refuse what would fail at the end before spending the render time.
    Format::from_path(&a.out)?;
    super::check_output(&a.out, a.force, None)?;
    if a.denoise == Written::Both {
        super::check_output(&denoised_path(&a.out), a.force, None)?;
    }
    let built = Arc::new(a.scene.load(&a.extra_overrides())?);
    let path = if a.general { KernelPath::General } else { KernelPath::Specialized };
    let bar = if a.quiet { ProgressBar::hidden() } else { ProgressBar::new(a.spp as u64) };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} spp  {per_sec}  eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = std::time::Instant::now();
    let gpu = context_for(a.backend, a.quiet)?;
    let mut renderer = backend::open(a.backend, gpu.as_ref(), built.clone(), ImageSize::new(a.width, a.height))
        .with_context(|| format!("preparing the {} render", a.backend.label()))?;
    renderer.set_kernel_path(path)?;
    // Batches (one frame on the CPU, many per submission on the GPU), each waited
    // for so the bar moves.
    backend::render_frames(renderer.as_mut(), a.spp, |k| bar.inc(k as u64))?;
    let acc = renderer.accumulator().context("reading the image back")?;
    let denoised = match a.denoise {
        Written::Raw => None,
        // The build refused settings out of range, naming the key.
        _ => Some(volscope::denoise::denoise(&acc, &volscope::denoise::settings_for(&built.scene)?)),
    };
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let display = &built.scene.display;
    let save = |image: &volscope::output::RgbImage, out: &std::path::Path| {
        save_image(image, out, display.exposure as f32, display.tonemap, a.force)
            .with_context(|| format!("saving {}", out.display()))
    };
    match (&denoised, a.denoise) {
        (Some(d), Written::Denoised) => save(d, &a.out)?,
        (Some(d), _) => {
            save(&acc.mean(), &a.out)?;
            save(d, &denoised_path(&a.out))?;
        }
        (None, _) => save(&acc.mean(), &a.out)?,
    }
    if denoised.is_some() && !a.quiet && acc.frames() < 2 {
        eprintln!("note: with 1 spp there is no noise estimate to denoise by; the denoised image is the raw one");
    }
    if a.denoise == Written::Both && !a.quiet {
        eprintln!("wrote {} (denoised)", denoised_path(&a.out).display());
    }
    if !a.quiet {
        let rays = a.width as f64 * a.height as f64 * a.spp as f64;
        eprintln!(
            "wrote {} ({}x{}, {} spp) in {:.2} s: {:.1} ms/frame, {:.2} M camera samples/s",
            a.out.display(),
            a.width,
            a.height,
            a.spp,
            secs,
            secs * 1e3 / a.spp as f64,
            rays / secs / 1e6
        );
    }
    Ok(())
}
