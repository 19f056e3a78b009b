//! `volscope lesson [N]`: the viewer with the Lessons window open, on lesson N
//! (without N, on the list). It goes through `view`'s own code path (its
//! options, then its window) and only adds the lesson to open.
//!
//! With `--figures DIR` no window opens: lesson N's figures (or, without N,
//! every lesson's and the index `figures.md`) are rendered on the CPU and
//! written into DIR ([`lessons::figures`]), which is created if missing.

use anyhow::{Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};
use volscope::lessons;
use volscope::lessons::figures::{self, FigureOptions};

/// Arguments of `volscope lesson`.
#[derive(Debug, Args)]
pub struct LessonArgs {
    /// The lesson to open (default: show the list).
    #[arg(value_name = "N")]
    number: Option<u32>,
    /// Render width in pixels.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(super::view::MIN_PX..=super::view::MAX_PX))]
    width: u32,
    /// Render height in pixels.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(super::view::MIN_PX..=super::view::MAX_PX))]
    height: u32,
    /// Folder for screenshots (default: the current folder); created if missing.
    #[arg(long, value_name = "DIR")]
    screenshot_dir: Option<PathBuf>,
    /// Backend to start on: auto (the default: a hardware GPU, else the CPU),
    /// gpu or cpu, as for `volscope view`.
    #[arg(long, default_value = "auto")]
    backend: volscope::viewer::BackendChoice,
    /// Write the figures for slides into DIR instead of opening the window: lesson
    /// N's images (PNG, EXR, A/B and split screen), plots (PNG, SVG) and a Markdown
    /// list with each image's scene; without N, every lesson's, with an index
    /// figures.md. DIR is created if missing.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["width", "height", "screenshot_dir", "backend"])]
    figures: Option<PathBuf>,
    /// With --figures: width and height of the rendered images in pixels.
    #[arg(long, value_name = "PX", default_value_t = 512, requires = "figures",
          value_parser = clap::value_parser!(u32).range(1..=i64::from(figures::MAX_SIZE_PX)))]
    size: u32,
    /// With --figures: frames (samples per pixel) per rendered image.
    #[arg(long, value_name = "N", default_value_t = 64, requires = "figures",
          value_parser = clap::value_parser!(u32).range(1..=i64::from(figures::MAX_FRAMES)))]
    frames: u32,
    /// With --figures: replace files that exist (otherwise an existing file is an
    /// error and nothing is written).
    #[arg(long, requires = "figures")]
    overwrite: bool,
}

pub fn run(a: LessonArgs) -> Result<()> {
    if let Some(n) = a.number
        && lessons::by_number(n).is_none()
    {
        let known: Vec<String> = lessons::all().iter().map(|l| l.number.to_string()).collect();
        anyhow::bail!("there is no lesson {n}; the lessons are {}", known.join(", "));
    }
    if let Some(dir) = &a.figures {
        let options = FigureOptions { size_px: a.size, frames: a.frames, overwrite: a.overwrite };
        return write_figures(a.number, dir, &options);
    }
    let view = super::view::ViewArgs {
        width: a.width,
        height: a.height,
        screenshot_dir: a.screenshot_dir,
        backend: a.backend,
        ..Default::default()
    };
    let mut o = super::view::options(view)?;
    o.show_lessons = true;
    o.lesson = a.number;
    super::view::open(o)
}

/// Writes lesson `number`'s figures (every lesson's and the index without one)
/// into `dir`, creating it, and prints each file written.
fn write_figures(number: Option<u32>, dir: &Path, options: &FigureOptions) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating the figures folder {}", dir.display()))?;
    let written = match number {
        Some(n) => {
            let l = lessons::by_number(n).with_context(|| format!("there is no lesson {n}"))?;
            figures::write_lesson_figures(l, dir, options)
                .with_context(|| format!("writing lesson {n}'s figures into {}", dir.display()))?
        }
        None => figures::write_all_figures(lessons::all(), dir, options)
            .with_context(|| format!("writing the lessons' figures into {}", dir.display()))?,
    };
    for f in &written {
        println!("wrote {}", dir.join(&f.file).display());
    }
    Ok(())
}
