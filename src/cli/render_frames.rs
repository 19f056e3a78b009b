//! `volscope render --frames A..B --out DIR/frame_####.png`: one image per frame
//! of a sequence scene, each after `--spp` samples or `--secs-per-frame` seconds.
//!
//! How it works: the scene is read once; each frame sets `animation.frame` and is
//! built through one [`BakeCache`] (so a sequence's fit is computed once, not
//! per frame). Everything that would fail later is refused first: a scene that
//! is not a sequence, a range outside its frames, frames without a file (listed),
//! an output name without a frame-number run, and any output that exists
//! (without `--force`): a run never stops half-way over files the user had.

use super::render::{RenderArgs, Written, denoised_path};
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use volscope::RenderScene;
use volscope::backend::{self, ImageSize};
use volscope::integrator::KernelPath;
use volscope::output::{Format, save_image};
use volscope::render_scene::BakeCache;
use volscope::sequence::pattern::{FramePattern, MAX_FRAME};
use volscope::sequence::{Timeline, runs};

/// `--frames`: an inclusive range; an end left out is the sequence's own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame, or the sequence's first.
    pub first: Option<i64>,
    /// Last frame, or the sequence's last.
    pub last: Option<i64>,
}

/// Parses `A..B`, `A..`, `..B`, `A` or `all`.
pub fn parse_frames(s: &str) -> Result<FrameRange, String> {
    let s = s.trim();
    let frame = |t: &str| -> Result<Option<i64>, String> {
        if t.is_empty() {
            return Ok(None);
        }
        let f: i64 = t.parse().map_err(|_| format!("{t:?} is not a frame number (in --frames {s:?})"))?;
        if f.abs() > MAX_FRAME {
            return Err(format!("frame {f} is beyond +-{MAX_FRAME}"));
        }
        Ok(Some(f))
    };
    let range = match s.split_once("..") {
        _ if s == "all" => FrameRange { first: None, last: None },
        Some((a, b)) => FrameRange { first: frame(a)?, last: frame(b.strip_prefix('=').unwrap_or(b))? },
        None => {
            let f = frame(s)?.ok_or("give a range such as 1..48, a frame, or all")?;
            FrameRange { first: Some(f), last: Some(f) }
        }
    };
    if let (Some(a), Some(b)) = (range.first, range.last)
        && a > b
    {
        return Err(format!("{s}: the last frame {b} is before the first {a}"));
    }
    Ok(range)
}

/// Parses `--secs-per-frame`: finite, above zero, at most a day.
pub fn seconds_per_frame(s: &str) -> Result<f64, String> {
    let v = super::finite_f64(s)?;
    if v <= 0.0 || v > 86_400.0 {
        return Err(format!("{v} s: give a time per frame in (0, 86400] seconds"));
    }
    Ok(v)
}

/// The frames to render and the files they go to, every check made.
struct Plan {
    frames: Vec<i64>,
    outputs: Vec<PathBuf>,
    pattern: Option<FramePattern>,
}

fn plan(a: &RenderArgs, timeline: &Timeline) -> Result<Plan> {
    let range = a.frames.unwrap_or(FrameRange { first: None, last: None });
    let (first, last) = (range.first.unwrap_or(timeline.first), range.last.unwrap_or(timeline.last));
    if first < timeline.first || last > timeline.last || first > last {
        bail!(
            "--frames {first}..{last} is outside the sequence's frames {} to {} ({})",
            timeline.first,
            timeline.last,
            timeline.label()
        );
    }
    let missing: Vec<i64> = timeline.missing.iter().copied().filter(|f| (first..=last).contains(f)).collect();
    if !missing.is_empty() {
        bail!(
            "frames {} of {} have no file (e.g. {:?}); render a range without them",
            runs(&missing),
            timeline.label(),
            timeline.files().map(|p| p.path_for(missing[0])).unwrap_or_default()
        );
    }
    let out = a.out.to_string_lossy();
    let pattern = FramePattern::parse(&out).map_err(|e| anyhow::anyhow!("--out: {e}"))?;
    if pattern.is_none() && first != last {
        bail!(
            "--out {out:?} names one file for {} frames: put #### (or %04d) where the frame number goes",
            last - first + 1
        );
    }
    let frames: Vec<i64> = (first..=last).collect();
    let outputs: Vec<PathBuf> = match &pattern {
        Some(p) => frames.iter().map(|&f| PathBuf::from(p.path_for(f))).collect(),
        None => vec![a.out.clone()],
    };
    Format::from_path(&outputs[0])?;
    let mut existing = Vec::new();
    for out in &outputs {
        let mut check = vec![out.clone()];
        if a.denoise == Written::Both {
            check.push(denoised_path(out));
        }
        for c in check {
            if !a.force && c.exists() {
                existing.push(c.display().to_string());
            } else {
                super::check_output(&c, true, None)?;
            }
        }
    }
    if !existing.is_empty() {
        let shown: Vec<&str> = existing.iter().take(3).map(String::as_str).collect();
        bail!(
            "{} of the outputs already exist ({}{}); choose another name or pass --force to replace them",
            existing.len(),
            shown.join(", "),
            if existing.len() > 3 { ", ..." } else { "" }
        );
    }
    Ok(Plan { frames, outputs, pattern })
}

/// Renders the frames of `a`'s sequence scene.
pub fn run(a: &RenderArgs) -> Result<()> {
    let source = a.scene.source()?;
    let overrides: Vec<String> = a.scene.overrides.iter().cloned().chain(a.extra_overrides()).collect();
    let mut scene = source.describe(&overrides).with_context(|| format!("loading {}", source.label()))?;
    let assets = source.assets();
    let Some(timeline) = Timeline::of(&scene, &assets)? else {
        bail!(
            "{} is not a sequence: --frames renders a density whose path has a frame number (smoke_####.vdb)",
            source.label()
        );
    };
    let plan = plan(a, &timeline)?;
    let gpu = super::context_for(a.backend, a.quiet)?;
    let size = ImageSize::new(a.width, a.height);
    let bar = if a.quiet { ProgressBar::hidden() } else { ProgressBar::new(plan.frames.len() as u64) };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} frame {pos}/{len}  {msg}  eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut cache = BakeCache::default();
    let start = Instant::now();
    let mut samples = 0u64;
    for (&frame, out) in plan.frames.iter().zip(&plan.outputs) {
        scene.animation.frame = Some(frame);
        let built =
            Arc::new(RenderScene::build_cached(&scene, &assets, &mut cache).with_context(|| format!("frame {frame}"))?);
        let mut renderer = backend::open(a.backend, gpu.as_ref(), built.clone(), size)
            .with_context(|| format!("preparing the {} render of frame {frame}", a.backend.label()))?;
        let path = if a.general { KernelPath::General } else { KernelPath::Specialized };
        renderer.set_kernel_path(path)?;
        let frame_start = Instant::now();
        match a.secs_per_frame {
            Some(secs) => {
                // At least one sample, then whole samples until the time is spent.
                while renderer.frames() == 0 || frame_start.elapsed().as_secs_f64() < secs {
                    backend::render_frames(renderer.as_mut(), 1, |_| {})?;
                }
            }
            None => backend::render_frames(renderer.as_mut(), a.spp, |_| {})?,
        }
        samples += renderer.frames() as u64;
        let acc = renderer.accumulator().with_context(|| format!("reading frame {frame} back"))?;
        save_frame(a, &built, &acc, out)?;
        bar.set_message(format!("{} spp in {:.2} s", renderer.frames(), frame_start.elapsed().as_secs_f64()));
        bar.inc(1);
    }
    bar.finish_and_clear();
    if !a.quiet {
        let n = plan.frames.len();
        let secs = start.elapsed().as_secs_f64();
        let to = plan.pattern.as_ref().map_or_else(|| a.out.display().to_string(), |p| p.to_string());
        eprintln!(
            "wrote {n} frame(s) {}..{} to {to} ({}x{}, {:.1} spp per frame) in {secs:.2} s: {:.0} ms per frame",
            plan.frames[0],
            plan.frames[n - 1],
            a.width,
            a.height,
            samples as f64 / n as f64,
            secs * 1e3 / n as f64
        );
    }
    Ok(())
}

/// Writes one frame's raw and/or denoised image, as `--denoise` says.
fn save_frame(a: &RenderArgs, built: &RenderScene, acc: &volscope::accumulator::Accumulator, out: &Path) -> Result<()> {
    let display = &built.scene.display;
    let save = |image: &volscope::output::RgbImage, path: &Path| {
        save_image(image, path, display.exposure as f32, display.tonemap, a.force)
            .with_context(|| format!("saving {}", path.display()))
    };
    let denoised = match a.denoise {
        Written::Raw => None,
        _ => Some(volscope::denoise::denoise(acc, &volscope::denoise::settings_for(&built.scene)?)),
    };
    match (&denoised, a.denoise) {
        (Some(d), Written::Denoised) => save(d, out),
        (Some(d), _) => {
            save(&acc.mean(), out)?;
            save(d, &denoised_path(out))
        }
        (None, _) => save(&acc.mean(), out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges_parse_and_bad_ones_are_refused() {
        let r = |s| parse_frames(s).unwrap();
        assert_eq!(r("1..48"), FrameRange { first: Some(1), last: Some(48) });
        assert_eq!(r("1..=48"), FrameRange { first: Some(1), last: Some(48) });
        assert_eq!(r("12"), FrameRange { first: Some(12), last: Some(12) });
        assert_eq!(r("5.."), FrameRange { first: Some(5), last: None });
        assert_eq!(r("all"), FrameRange { first: None, last: None });
        assert!(parse_frames("9..3").unwrap_err().contains("before"));
        assert!(parse_frames("a..3").is_err());
        assert!(parse_frames("1..99999999999").is_err());
        assert!(seconds_per_frame("nan").is_err() && seconds_per_frame("0").is_err());
        assert_eq!(seconds_per_frame("0.5"), Ok(0.5));
    }
}
