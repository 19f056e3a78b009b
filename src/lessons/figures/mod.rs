//! `volscope lesson [N] --figures DIR`: a lesson's figures as files for slides,
//! each listed with its caption and the scene that made it.
//!
//! How it works, in three passes so that bad input never leaves half a set:
//!
//! 1. **Plan** (`plan.rs`; cheap, no rendering): the lesson's scene is parsed and built; for
//!    an A/B comparison, each side's overrides are applied to it and built too
//!    (through one [`crate::render_scene::BakeCache`], so a side rebakes only grids it changes);
//!    the pinned probe is traced (a single ray) and every plot computed. From
//!    these come the names of all the files, their captions, the scene TOML of
//!    each image and the Markdown list (`markdown.rs`). Anything wrong with the lesson (a scene
//!    that does not parse, a plot named so it is no file name, two figures of one
//!    name) is an error here.
//! 2. **Check**: the folder must exist and, without `overwrite`, none of the
//!    planned files may exist (every one that does is named in the error).
//!    Nothing has been written yet.
//! 3. **Write** (`write.rs`): the scenes are rendered on the CPU
//!    ([`crate::backend::cpu::render_image`]), plots drawn into memory by
//!    [`crate::plot`], and every file goes through
//!    [`crate::output::write_atomically`] (a temporary file
//!    beside it, then a rename or, without `overwrite`, a hard link that never
//!    replaces a file that appeared meanwhile): no file is ever half-written.
//!
//! Files, with `NN` the lesson's number in two digits ([`lesson_stem`]):
//!
//! - `lesson_NN.png` (exposure and tone map of the scene) and `lesson_NN.exr`
//!   (linear radiance): the lesson's scene;
//! - with an A/B comparison: `lesson_NN_a.png`, `lesson_NN_b.png` and the split
//!   screen `lesson_NN_ab.png` (A on the left half, B on the right, each with
//!   its own exposure and tone map, a thin white column between, composed as
//!   the viewer's split compare mode shows them);
//! - with a figure pair ([`super::FigurePair`], another preset with two
//!   settings: lesson 12's cloud with one bounce and with 64):
//!   `lesson_NN_<name>_a.png`, `lesson_NN_<name>_b.png` and the two whole
//!   images next to each other, `lesson_NN_<name>.png` ([`pair_width_px`]
//!   wide, a white column between);
//! - with images ([`super::LessonImages`], lesson 13's order layers and its
//!   raw | denoised split, all from one CPU render of the lesson's scene at the
//!   asked size and frames): `lesson_NN_<name>.png` each;
//! - with a pinned probe that hits the volume: `lesson_NN_probe.png` and `.svg`
//!   ([`super::plots::probe_plot`]);
//! - each of the lesson's own plots: `lesson_NN_<name>.png` and `.svg`;
//! - last, `lesson_NN_figures.md` ([`markdown_file`]): a table of the files with
//!   captions, then a section per file with, for every rendered image, the
//!   `volscope render` command and the full scene TOML that reproduce it.
//!
//! The list is per lesson, so lessons can share a folder; [`write_all_figures`]
//! (what `volscope lesson --figures DIR` without N runs) also writes the index
//! [`INDEX_FILE`] linking every lesson's list, and checks every file of every
//! lesson before writing any.
//!
//! A plot is a [`super::LessonPlot`]: its chart goes through the one chart
//! layer, [`crate::plot::png`] and [`crate::plot::svg`] ([`PLOT_SIZE`] pixels),
//! as the study's plots do.

mod markdown;
mod plan;
mod write;

pub use write::pair_width_px;

use super::Lesson;
use crate::error::{OutputError, SceneError};
use crate::plot::PlotError;
use std::path::{Path, PathBuf};

/// The largest image side [`FigureOptions::size_px`] may ask for.
pub const MAX_SIZE_PX: u32 = 16384;
/// The most frames [`FigureOptions::frames`] may ask for.
pub const MAX_FRAMES: u32 = 1_000_000;
/// The size of a plot's PNG (and its SVG's canvas), in pixels: the chart
/// layer's [`crate::plot::DEFAULT_SIZE`].
pub const PLOT_SIZE: (u32, u32) = crate::plot::DEFAULT_SIZE;
/// The index [`write_all_figures`] writes: a link to every lesson's list.
pub const INDEX_FILE: &str = "figures.md";

/// How the figures are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FigureOptions {
    /// Width and height of the rendered images, in pixels (1 to [`MAX_SIZE_PX`]).
    pub size_px: u32,
    /// Frames accumulated per rendered image (1 to [`MAX_FRAMES`]).
    pub frames: u32,
    /// Replace files that exist (otherwise an existing file is an error and
    /// nothing is written).
    pub overwrite: bool,
}

impl Default for FigureOptions {
    /// 512 x 512 pixels, 64 frames, never overwriting.
    fn default() -> Self {
        Self { size_px: 512, frames: 64, overwrite: false }
    }
}

/// One file written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Figure {
    /// Its name, relative to the folder written into.
    pub file: String,
    /// What it shows, in a sentence or two.
    pub caption: String,
    /// The full scene TOML it was rendered or computed from (`None` for the
    /// split screen, made of two scenes, and for the Markdown lists).
    pub scene_toml: Option<String>,
}

/// Why figures were not written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The image size is out of range.
    #[error("figure size {0} px is outside 1..={MAX_SIZE_PX}")]
    Size(u32),
    /// The frame count is out of range.
    #[error("{0} frames is outside 1..={MAX_FRAMES}")]
    Frames(u32),
    /// The lesson's scene does not parse or build.
    #[error("lesson {lesson}: its scene (preset {preset}) failed: {source}")]
    Scene {
        /// The lesson's number.
        lesson: u32,
        /// Its preset.
        preset: &'static str,
        /// Why.
        #[source]
        source: Box<crate::LoadError>,
    },
    /// One side of the lesson's comparison does not apply or build.
    #[error("lesson {lesson}: side {side} of its comparison ({overrides}) failed: {source}")]
    Compare {
        /// The lesson's number.
        lesson: u32,
        /// `A` or `B`.
        side: char,
        /// That side's overrides.
        overrides: String,
        /// Why.
        #[source]
        source: Box<SceneError>,
    },
    /// A scene could not be written as TOML.
    #[error("lesson {lesson}: writing the scene of {file} as TOML: {message}")]
    Toml {
        /// The lesson's number.
        lesson: u32,
        /// The figure the scene belongs to.
        file: String,
        /// The serialiser's message.
        message: String,
    },
    /// A plot's name is not a file stem.
    #[error("lesson {lesson}: plot name {name:?} must be non-empty letters, digits and _ (it names the file)")]
    PlotName {
        /// The lesson's number.
        lesson: u32,
        /// The name.
        name: String,
    },
    /// The lesson's images came back fewer than it names.
    #[error("lesson {lesson}: its image {index} was not rendered (its render gave fewer images than it names)")]
    Images {
        /// The lesson's number.
        lesson: u32,
        /// The missing image's index among its names.
        index: usize,
    },
    /// Two figures would be written to one file.
    #[error("two figures would both be written to {0}")]
    Duplicate(String),
    /// The folder is missing or not a folder.
    #[error("{} is not a folder (create it first)", .0.display())]
    NotAFolder(PathBuf),
    /// Files exist and overwriting was not asked for; nothing was written.
    #[error(
        "{} already exist{} in {}; nothing was written (pass --overwrite to replace them)",
        .files.join(", "),
        if .files.len() == 1 { "s" } else { "" },
        .dir.display()
    )]
    Exists {
        /// The folder.
        dir: PathBuf,
        /// The files in it that exist.
        files: Vec<String>,
    },
    /// A plot could not be drawn or encoded.
    #[error("drawing {file}: {source}")]
    Plot {
        /// The figure's file.
        file: String,
        /// What failed.
        #[source]
        source: PlotError,
    },
    /// Encoding or writing a file failed (the message names the path).
    #[error(transparent)]
    Output(OutputError),
}

/// `lesson_NN`: the stem of lesson `number`'s files (two digits at least).
pub fn lesson_stem(number: u32) -> String {
    format!("lesson_{number:02}")
}

/// `lesson_NN_figures.md`: the name of lesson `number`'s list of figures.
pub fn markdown_file(number: u32) -> String {
    format!("{}_figures.md", lesson_stem(number))
}

/// Renders and writes `lesson`'s figures into the folder `dir` (which must
/// exist), then its list [`markdown_file`]; returns every file written, in
/// order, the list last. Without `options.overwrite`, an existing file of the
/// set is an error before anything is written.
pub fn write_lesson_figures(lesson: &Lesson, dir: &Path, options: &FigureOptions) -> Result<Vec<Figure>, FigureError> {
    check_options(options)?;
    let plan = plan::plan(lesson, options)?;
    check_free(dir, plan.outputs.iter().map(|o| o.figure.file.as_str()), options.overwrite)?;
    write::write_plan(&plan, dir, options)
}

/// Writes the figures of every lesson of `lessons` into `dir` (which must
/// exist), each with its list, then the index [`INDEX_FILE`]; returns every file
/// written, in order, the index last. Every lesson is planned and every file
/// checked before anything is written.
pub fn write_all_figures(lessons: &[Lesson], dir: &Path, options: &FigureOptions) -> Result<Vec<Figure>, FigureError> {
    check_options(options)?;
    let plans = lessons.iter().map(|l| plan::plan(l, options)).collect::<Result<Vec<_>, _>>()?;
    let files = plans.iter().flat_map(|p| p.outputs.iter().map(|o| o.figure.file.as_str()));
    check_free(dir, files.chain([INDEX_FILE]), options.overwrite)?;
    let mut written = Vec::new();
    for p in &plans {
        written.extend(write::write_plan(p, dir, options)?);
    }
    let index = markdown::index_markdown(&plans, options);
    write::write_file(dir, INDEX_FILE, index.as_bytes(), options.overwrite)?;
    written.push(Figure {
        file: INDEX_FILE.into(),
        caption: "the index: a link to each lesson's list of figures".into(),
        scene_toml: None,
    });
    Ok(written)
}

/// The options' size and frames are in range.
fn check_options(o: &FigureOptions) -> Result<(), FigureError> {
    if !(1..=MAX_SIZE_PX).contains(&o.size_px) {
        return Err(FigureError::Size(o.size_px));
    }
    if !(1..=MAX_FRAMES).contains(&o.frames) {
        return Err(FigureError::Frames(o.frames));
    }
    Ok(())
}

/// `dir` is a folder and, unless `overwrite`, holds none of `files`.
fn check_free<'a>(dir: &Path, files: impl Iterator<Item = &'a str>, overwrite: bool) -> Result<(), FigureError> {
    if !dir.is_dir() {
        return Err(FigureError::NotAFolder(dir.to_owned()));
    }
    if overwrite {
        return Ok(());
    }
    // symlink_metadata: a dangling link is in the way too.
    let existing: Vec<String> = files.filter(|f| dir.join(f).symlink_metadata().is_ok()).map(str::to_owned).collect();
    if existing.is_empty() { Ok(()) } else { Err(FigureError::Exists { dir: dir.to_owned(), files: existing }) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_options_are_refused_before_anything() {
        let dir = std::env::temp_dir().join(format!("volscope-figures-unit-{}", std::process::id()));
        let l = &crate::lessons::all()[0];
        let o = FigureOptions { size_px: 0, ..Default::default() };
        assert!(matches!(write_lesson_figures(l, &dir, &o), Err(FigureError::Size(0))));
        let o = FigureOptions { frames: 0, ..Default::default() };
        assert!(matches!(write_lesson_figures(l, &dir, &o), Err(FigureError::Frames(0))));
        let o = FigureOptions { size_px: 8, frames: 1, overwrite: false };
        let e = write_lesson_figures(l, &dir.join("missing"), &o).unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
    }
}
