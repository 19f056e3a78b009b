//! `volscope lesson [N] --figures DIR`: a lesson's figures as files for slides,
//! each listed with its caption and the scene that made it.
//!
//! How it works, in three passes so that bad input never leaves half a set:
//!
//! 1. **Plan** (cheap, no rendering): the lesson's scene is parsed and built; for
//!    an A/B comparison, each side's overrides are applied to it and built too
//!    (through one [`BakeCache`], so a side rebakes only grids it changes);
//!    the pinned probe is traced (a single ray) and every plot computed. From
//!    these come the names of all the files, their captions, the scene TOML of
//!    each image and the Markdown list. Anything wrong with the lesson (a scene
//!    that does not parse, a plot named so it is no file name, two figures of one
//!    name) is an error here.
//! 2. **Check**: the folder must exist and, without `overwrite`, none of the
//!    planned files may exist (every one that does is named in the error).
//!    Nothing has been written yet.
//! 3. **Write**: the scenes are rendered on the CPU
//!    ([`crate::backend::cpu::render_image`]), plots drawn with plotters into
//!    memory, and every file goes through [`write_atomically`] (a temporary file
//!    beside it, then a rename or, without `overwrite`, a hard link that never
//!    replaces a file that appeared meanwhile): no file is ever half-written.
//!
//! Files, with `NN` the lesson's number in two digits ([`lesson_stem`]):
//!
//! - `lesson_NN.png` (exposure and tone map of the scene) and `lesson_NN.exr`
//!   (linear radiance): the lesson's scene;
//! - with an A/B comparison: `lesson_NN_a.png`, `lesson_NN_b.png` and the split
//!   screen `lesson_NN_ab.png` (A on the left half, B on the right, each with
//!   its own exposure and tone map, a thin white column between);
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
//! Plots are drawn by one function generic over the plotters backend,
//! [`draw_plot`], on a [`PLOT_SIZE`] bitmap for PNG and on an SVG string, with
//! egui's default font (as the study's plots), so the two look alike.

use super::plots::probe_plot;
use super::{Lesson, LessonPlot, SeriesStyle};
use crate::display::{CompareMode, display_rgb8, shown_radiance};
use crate::error::{OutputError, SceneError};
use crate::output::{Format, RgbImage, encode, encode_png_rgb8, write_atomically};
use crate::render_scene::{BakeCache, RenderScene};
use crate::scene::Scene;
use crate::scene::load::apply_overrides;
use plotters::backend::RGBPixel;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The largest image side [`FigureOptions::size_px`] may ask for.
pub const MAX_SIZE_PX: u32 = 16384;
/// The most frames [`FigureOptions::frames`] may ask for.
pub const MAX_FRAMES: u32 = 1_000_000;
/// The size of a plot's PNG (and its SVG's canvas), in pixels.
pub const PLOT_SIZE: (u32, u32) = (900, 600);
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
    #[error("drawing {file}: {message}")]
    Plot {
        /// The figure's file.
        file: String,
        /// What failed.
        message: String,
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
    let plan = plan(lesson, options)?;
    check_free(dir, plan.outputs.iter().map(|o| o.figure.file.as_str()), options.overwrite)?;
    write_plan(&plan, dir, options)
}

/// Writes the figures of every lesson of `lessons` into `dir` (which must
/// exist), each with its list, then the index [`INDEX_FILE`]; returns every file
/// written, in order, the index last. Every lesson is planned and every file
/// checked before anything is written.
pub fn write_all_figures(lessons: &[Lesson], dir: &Path, options: &FigureOptions) -> Result<Vec<Figure>, FigureError> {
    check_options(options)?;
    let plans = lessons.iter().map(|l| plan(l, options)).collect::<Result<Vec<_>, _>>()?;
    let files = plans.iter().flat_map(|p| p.outputs.iter().map(|o| o.figure.file.as_str()));
    check_free(dir, files.chain([INDEX_FILE]), options.overwrite)?;
    let mut written = Vec::new();
    for p in &plans {
        written.extend(write_plan(p, dir, options)?);
    }
    let index = index_markdown(&plans, options);
    write_file(dir, INDEX_FILE, index.as_bytes(), options.overwrite)?;
    written.push(Figure {
        file: INDEX_FILE.into(),
        caption: "the index: a link to each lesson's list of figures".into(),
        scene_toml: None,
    });
    Ok(written)
}

/// Draws `plot` on `root` (any plotters backend): white background, the title,
/// axes with their labels, a line per [`SeriesStyle::Line`] series and circles
/// per [`SeriesStyle::Points`] one, and a legend in the first corner where it
/// covers no data (upper right, upper left, lower right, lower left), or else in
/// the upper right with the y range raised to make room above the data. With
/// `equal_aspect` one unit is as long on both axes (the shorter range is
/// widened). Non-finite points are left out; a plot without points draws empty
/// axes. Does not present the backend.
pub fn draw_plot<DB: DrawingBackend>(plot: &LessonPlot, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
    crate::study::plots::register_font();
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let area = root.titled(&plot.title, ("sans-serif", 22)).map_err(e)?;
    let mut series: Vec<(SeriesStyle, Vec<(f64, f64)>)> = plot
        .series
        .iter()
        .map(|s| {
            let pts = s.points.iter().filter(|p| p[0].is_finite() && p[1].is_finite()).map(|p| (p[0], p[1]));
            (s.style, pts.collect())
        })
        .collect();
    let finite = LessonPlot {
        series: series
            .iter()
            .map(|(style, pts)| super::PlotSeries {
                label: String::new(),
                points: pts.iter().map(|p| [p.0, p.1]).collect(),
                style: *style,
            })
            .collect(),
        ..plot.clone()
    };
    let mut bounds = pad(finite.bounds().unwrap_or((0.0, 1.0, 0.0, 1.0)), 0.04);
    if ![bounds.1 - bounds.0, bounds.3 - bounds.2].iter().all(|s| s.is_finite() && *s < 1e300) {
        // Values near f64::MAX: no range holds them, draw empty axes (points
        // outside the range would overflow plotters' pixel coordinates).
        bounds = (0.0, 1.0, 0.0, 1.0);
        series.iter_mut().for_each(|s| s.1.clear());
    }
    // The plotting area's size: a chart built without drawing anything.
    let px = chart_builder(&area).build_cartesian_2d(0.0..1.0, 0.0..1.0).map_err(e)?.plotting_area().dim_in_pixel();
    let ranges = |b: (f64, f64, f64, f64)| {
        let ((x0, x1), (y0, y1)) =
            if plot.equal_aspect { equal_aspect_ranges(b, px) } else { ((b.0, b.1), (b.2, b.3)) };
        (x0, x1, y0, y1)
    };
    let mut r = ranges(bounds);
    let legend = legend_px(plot);
    let mut corner = SeriesLabelPosition::UpperRight;
    if let Some(size) = legend {
        match free_corner(&series, r, px, size) {
            Some(c) => corner = c,
            None => {
                // Every corner is taken: room above the data for the legend.
                let need = ((size.1 + 2.0 * LEGEND_GAP_PX) / f64::from(px.1.max(1))).clamp(0.0, 0.5);
                bounds.3 += (bounds.3 - bounds.2) * need / (1.0 - need);
                r = ranges(bounds);
            }
        }
    }
    let (x0, x1, y0, y1) = r;
    let mut chart = chart_builder(&area).build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
    let (x_span, y_span) = (x1 - x0, y1 - y0);
    let x_fmt = move |v: &f64| tick_label(*v, x_span);
    let y_fmt = move |v: &f64| tick_label(*v, y_span);
    chart
        .configure_mesh()
        .x_desc(plot.x_label.clone())
        .y_desc(plot.y_label.clone())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .bold_line_style(BLACK.mix(0.15))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(e)?;
    for (i, (s, (_, pts))) in plot.series.iter().zip(series).enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        match s.style {
            SeriesStyle::Line => {
                let a = chart.draw_series(LineSeries::new(pts, c.stroke_width(2))).map_err(e)?;
                if !s.label.is_empty() {
                    a.label(s.label.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], c.stroke_width(2)));
                }
            }
            SeriesStyle::Points => {
                let a = chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled()))).map_err(e)?;
                if !s.label.is_empty() {
                    a.label(s.label.clone()).legend(move |(x, y)| Circle::new((x, y), 3, c.filled()));
                }
            }
        }
    }
    if legend.is_some() {
        chart
            .configure_series_labels()
            .position(corner)
            .margin(LEGEND_GAP_PX as u32)
            .label_font(("sans-serif", LEGEND_FONT_PX))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

/// `plot` as PNG bytes, [`PLOT_SIZE`] pixels.
pub fn plot_png(plot: &LessonPlot) -> Result<Vec<u8>, String> {
    let (w, h) = PLOT_SIZE;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut buf, (w, h)).map_err(|x| x.to_string())?;
        let root = backend.into_drawing_area();
        draw_plot(plot, &root)?;
        root.present().map_err(|x| x.to_string())?;
    }
    encode_png_rgb8(w, h, buf, Path::new("plot.png")).map_err(|e| e.to_string())
}

/// `plot` as an SVG document on a [`PLOT_SIZE`] canvas.
pub fn plot_svg(plot: &LessonPlot) -> Result<String, String> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, PLOT_SIZE).into_drawing_area();
        draw_plot(plot, &root)?;
        root.present().map_err(|x| x.to_string())?;
    }
    Ok(text)
}

/// Series colours, in order (matplotlib's tab10).
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// The chart layout of [`draw_plot`] (the title is drawn above it).
fn chart_builder<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(14).x_label_area_size(50).y_label_area_size(80);
    b
}

/// `bounds` (x0, x1, y0, y1) widened by `fraction` of each span on both sides.
fn pad((x0, x1, y0, y1): (f64, f64, f64, f64), fraction: f64) -> (f64, f64, f64, f64) {
    let (dx, dy) = ((x1 - x0) * fraction, (y1 - y0) * fraction);
    (x0 - dx, x1 + dx, y0 - dy, y1 + dy)
}

/// Axis ranges holding `bounds` (x0, x1, y0, y1) at one scale on a plotting area
/// of `px` (width, height) pixels: the range that is short for its side is
/// widened about its centre, so a unit is as many pixels on x as on y.
fn equal_aspect_ranges((x0, x1, y0, y1): (f64, f64, f64, f64), px: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (f64::from(px.0.max(1)), f64::from(px.1.max(1)));
    let per_px = ((x1 - x0) / w).max((y1 - y0) / h);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hw, hh) = (per_px * w / 2.0, per_px * h / 2.0);
    ((cx - hw, cx + hw), (cy - hh, cy + hh))
}

/// A tick value with as many decimals as an axis spanning `span` needs.
fn tick_label(v: f64, span: f64) -> String {
    let decimals =
        if span > 0.0 && span.is_finite() { (2.0 - span.log10().floor()).clamp(0.0, 6.0) as usize } else { 2 };
    let s = format!("{v:.decimals$}");
    // "-0.00" reads as 0.
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// The legend's font size.
const LEGEND_FONT_PX: u32 = 15;
/// The gap between the legend and the plotting area's edge, in pixels.
const LEGEND_GAP_PX: f64 = 10.0;

/// The legend's estimated (width, height) in pixels, `None` without labels.
fn legend_px(plot: &LessonPlot) -> Option<(f64, f64)> {
    let labels: Vec<&String> = plot.series.iter().map(|s| &s.label).filter(|l| !l.is_empty()).collect();
    let chars = labels.iter().map(|l| l.chars().count()).max()?;
    let font = f64::from(LEGEND_FONT_PX);
    Some((50.0 + 0.5 * font * chars as f64, (font + 9.0) * labels.len() as f64 + 10.0))
}

/// The first corner (upper right, upper left, lower right, lower left) where a
/// legend of `size` pixels covers no point of `series` (lines sampled between
/// their points), on a plotting area of `px` pixels showing `ranges`
/// (x0, x1, y0, y1).
fn free_corner(
    series: &[(SeriesStyle, Vec<(f64, f64)>)],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    px: (u32, u32),
    (lw, lh): (f64, f64),
) -> Option<SeriesLabelPosition> {
    let (w, h) = (f64::from(px.0), f64::from(px.1));
    // Pixel coordinates from the upper left, as the legend is placed.
    let to_px = |(x, y): (f64, f64)| ((x - x0) / (x1 - x0) * w, (y1 - y) / (y1 - y0) * h);
    let mut pixels: Vec<(f64, f64)> = Vec::new();
    for (style, pts) in series {
        pixels.extend(pts.iter().map(|p| to_px(*p)));
        if *style == SeriesStyle::Line {
            for pair in pts.windows(2) {
                let (a, b) = (to_px(pair[0]), to_px(pair[1]));
                pixels.extend((1..8).map(|k| {
                    let t = f64::from(k) / 8.0;
                    (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                }));
            }
        }
    }
    // The legend's box with a little room around it.
    let (bw, bh) = (lw + 2.0 * LEGEND_GAP_PX, lh + 2.0 * LEGEND_GAP_PX);
    let corners = [
        (SeriesLabelPosition::UpperRight, w - bw, 0.0),
        (SeriesLabelPosition::UpperLeft, 0.0, 0.0),
        (SeriesLabelPosition::LowerRight, w - bw, h - bh),
        (SeriesLabelPosition::LowerLeft, 0.0, h - bh),
    ];
    corners
        .into_iter()
        .find(|(_, cx, cy)| !pixels.iter().any(|p| p.0 >= *cx && p.0 <= cx + bw && p.1 >= *cy && p.1 <= cy + bh))
        .map(|c| c.0)
}

/// A scene to render: its description, built, and the `--set` overrides of its
/// preset that give it.
struct Shot {
    scene: Scene,
    built: Arc<RenderScene>,
    overrides: Vec<String>,
}

/// Where a file's bytes come from.
#[derive(Clone, Copy)]
enum Source {
    /// Shot `i` ([`Plan::shots`]) in a format (exposure and tone map for PNG).
    Shot(usize, Format),
    /// Shots 1 (A, left) and 2 (B, right) side by side.
    Split,
    /// Plot `i` as PNG (`false`) or SVG (`true`).
    Plot(usize, bool),
    /// The list of figures.
    Markdown,
}

/// One planned file.
struct Planned {
    figure: Figure,
    source: Source,
    /// The `volscope render` command that reproduces it, for rendered images.
    command: Option<String>,
}

/// Everything of a lesson's figures but the rendering.
struct Plan<'l> {
    lesson: &'l Lesson,
    /// The lesson's scene, then A and B when it compares.
    shots: Vec<Shot>,
    plots: Vec<LessonPlot>,
    /// Every file, the list last.
    outputs: Vec<Planned>,
    markdown: String,
}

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

/// A plot name is a file stem: letters, digits and `_`.
fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// `volscope render` reproducing `shot` at the options' size into `file`.
fn render_command(preset: &str, shot: &Shot, options: &FigureOptions, file: &str) -> String {
    let quote = |s: &str| {
        if s.chars().all(|c| c.is_ascii_alphanumeric() || "._-=/,:".contains(c)) {
            s.to_string()
        } else {
            format!("'{}'", s.replace('\'', r"'\''"))
        }
    };
    let mut c = format!("volscope render --preset {}", quote(preset));
    for o in &shot.overrides {
        c.push_str(&format!(" --set {}", quote(o)));
    }
    let s = options.size_px;
    c.push_str(&format!(" --width {s} --height {s} --spp {} --backend cpu --out {}", options.frames, quote(file)));
    c
}

fn plan<'l>(lesson: &'l Lesson, options: &FigureOptions) -> Result<Plan<'l>, FigureError> {
    let n = lesson.number;
    let size = options.size_px;
    let scene_err =
        |source: crate::LoadError| FigureError::Scene { lesson: n, preset: lesson.preset, source: Box::new(source) };
    let scene = lesson.scene().map_err(scene_err)?;
    // One cache for the lesson's builds: A and B rebake only what they change.
    let mut cache = BakeCache::default();
    let assets = crate::AssetSource::Embedded;
    let built = Arc::new(RenderScene::build_cached(&scene, &assets, &mut cache).map_err(|e| scene_err(e.into()))?);
    let base: Vec<String> = lesson.overrides.iter().map(|s| s.to_string()).collect();
    let mut shots = vec![Shot { scene: scene.clone(), built: built.clone(), overrides: base.clone() }];
    if let Some(c) = &lesson.compare {
        for (side, overrides) in [('A', c.a), ('B', c.b)] {
            let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
            let err =
                |source| FigureError::Compare { lesson: n, side, overrides: o.join(" "), source: Box::new(source) };
            let s = apply_overrides(&scene, &o).map_err(err)?;
            let b = RenderScene::build_cached(&s, &assets, &mut cache).map_err(err)?;
            shots.push(Shot { scene: s, built: Arc::new(b), overrides: base.iter().chain(&o).cloned().collect() });
        }
    }
    let mut plots = Vec::new();
    if let Some(probe) =
        lesson.probe_pixel(size, size).and_then(|(x, y)| crate::probe::probe_pixel(&built, x, y, size, size))
    {
        plots.push(probe_plot(&probe));
    }
    plots.extend((lesson.plots)(&built));
    for p in &plots {
        if !valid_name(p.name) {
            return Err(FigureError::PlotName { lesson: n, name: p.name.to_string() });
        }
    }

    let stem = lesson_stem(n);
    let toml = |s: &Scene, file: &str| {
        s.to_toml().map_err(|e| FigureError::Toml { lesson: n, file: file.to_string(), message: e.to_string() })
    };
    let render_note = format!("{size} x {size} px, {} frames on the CPU", options.frames);
    let mut outputs = Vec::new();
    let shot_file = |outputs: &mut Vec<Planned>, i: usize, file: String, format: Format, caption: String| {
        let shot: &Shot = &shots[i];
        let figure = Figure { scene_toml: Some(toml(&shot.scene, &file)?), caption, file: file.clone() };
        let command = Some(render_command(lesson.preset, shot, options, &file));
        outputs.push(Planned { figure, source: Source::Shot(i, format), command });
        Ok::<(), FigureError>(())
    };
    let overrides_note = if lesson.overrides.is_empty() {
        String::new()
    } else {
        format!(" with {}", lesson.overrides.iter().map(|o| format!("`{o}`")).collect::<Vec<_>>().join(", "))
    };
    let exposure =
        |s: &Shot| format!("exposure {} stops, tone map {:?}", s.scene.display.exposure, s.scene.display.tonemap);
    shot_file(
        &mut outputs,
        0,
        format!("{stem}.png"),
        Format::Png,
        format!(
            "Lesson {n}, {}: the lesson's scene (preset `{}`{overrides_note}), {render_note}, {}.",
            lesson.title,
            lesson.preset,
            exposure(&shots[0])
        ),
    )?;
    shot_file(
        &mut outputs,
        0,
        format!("{stem}.exr"),
        Format::Exr,
        format!("Lesson {n}: the same image as linear radiance (OpenEXR, 32-bit float), {render_note}."),
    )?;
    if let Some(c) = &lesson.compare {
        for (i, side, label, o) in [(1, 'A', c.a_label, c.a), (2, 'B', c.b_label, c.b)] {
            let set = o.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ");
            let caption = format!(
                "Lesson {n}, {side}: {label} (the lesson's scene with {set}), {render_note}, {}.",
                exposure(&shots[i])
            );
            shot_file(&mut outputs, i, format!("{stem}_{}.png", side.to_ascii_lowercase()), Format::Png, caption)?;
        }
        outputs.push(Planned {
            figure: Figure {
                file: format!("{stem}_ab.png"),
                caption: format!(
                    "Lesson {n}, split screen: A, {} (left half, `{stem}_a.png`) against B, {} (right half, \
                     `{stem}_b.png`), a white column between.",
                    c.a_label, c.b_label
                ),
                scene_toml: None,
            },
            source: Source::Split,
            command: None,
        });
    }
    let main_toml = toml(&scene, &stem)?;
    for (i, p) in plots.iter().enumerate() {
        for svg in [false, true] {
            let ext = if svg { "svg" } else { "png" };
            let caption = format!(
                "Lesson {n}: {} ({}, computed from the lesson's scene{})",
                p.title,
                if svg { "SVG" } else { "PNG" },
                if p.name == "probe" { format!(" at {size} x {size} px") } else { String::new() }
            );
            outputs.push(Planned {
                figure: Figure {
                    file: format!("{stem}_{}.{ext}", p.name),
                    caption,
                    scene_toml: Some(main_toml.clone()),
                },
                source: Source::Plot(i, svg),
                command: None,
            });
        }
    }
    let md = markdown_file(n);
    for (i, o) in outputs.iter().enumerate() {
        let f = &o.figure.file;
        if *f == md || f == INDEX_FILE || outputs[..i].iter().any(|p| p.figure.file == *f) {
            return Err(FigureError::Duplicate(f.clone()));
        }
    }
    let markdown = lesson_markdown(lesson, options, &outputs);
    outputs.push(Planned {
        figure: Figure {
            file: md,
            caption: format!("Lesson {n}: this list of figures, with the scene of each image"),
            scene_toml: None,
        },
        source: Source::Markdown,
        command: None,
    });
    Ok(Plan { lesson, shots, plots, outputs, markdown })
}

/// Text for a Markdown table cell or image description.
fn cell(s: &str) -> String {
    s.replace('|', r"\|").replace('\n', " ").replace('[', "(").replace(']', ")")
}

/// The list of a lesson's figures: a table, then a section per file.
fn lesson_markdown(lesson: &Lesson, options: &FigureOptions, outputs: &[Planned]) -> String {
    let n = lesson.number;
    let mut m = format!("# Lesson {n}: {}\n\n", lesson.title);
    m.push_str(&format!(
        "Written by `volscope lesson {n} --figures DIR --size {s} --frames {f}`: images rendered on the CPU at \
         {s} x {s} pixels, {f} frames each; plots {pw} x {ph} px as PNG and as SVG. Each image's section gives the \
         `volscope render` command and the full scene TOML that make it again (the command also resolves the \
         preset's embedded grids; a saved TOML file resolves grid paths against its own folder).\n\n",
        s = options.size_px,
        f = options.frames,
        pw = PLOT_SIZE.0,
        ph = PLOT_SIZE.1,
    ));
    m.push_str("| file | caption |\n|---|---|\n");
    for o in outputs {
        m.push_str(&format!("| [{f}]({f}) | {} |\n", cell(&o.figure.caption), f = o.figure.file));
    }
    let mut shown: Vec<(&str, &str)> = Vec::new();
    for o in outputs {
        let f = &o.figure.file;
        m.push_str(&format!("\n## {f}\n\n{}\n\n", o.figure.caption));
        if f.ends_with(".png") || f.ends_with(".svg") {
            m.push_str(&format!("![{}]({f})\n\n", cell(&o.figure.caption)));
        }
        if let Some(c) = &o.command {
            m.push_str(&format!("Reproduce:\n\n```sh\n{c}\n```\n\n"));
        }
        if let Some(t) = &o.figure.scene_toml {
            match shown.iter().find(|(_, s)| *s == t.as_str()) {
                Some((first, _)) => m.push_str(&format!("Scene: the same as `{first}`'s above.\n")),
                None => {
                    m.push_str(&format!("Scene:\n\n```toml\n{}\n```\n", t.trim_end()));
                    shown.push((f, t));
                }
            }
        }
    }
    m
}

/// The index of every lesson's list.
fn index_markdown(plans: &[Plan], options: &FigureOptions) -> String {
    let mut m = String::from("# Lesson figures\n\n");
    m.push_str(&format!(
        "Written by `volscope lesson --figures DIR --size {s} --frames {f}`: every lesson's figures ({s} x {s} px, \
         {f} frames on the CPU), each lesson with a list of its files, captions and scenes.\n\n",
        s = options.size_px,
        f = options.frames
    ));
    for p in plans {
        let md = markdown_file(p.lesson.number);
        m.push_str(&format!(
            "- [Lesson {}: {}]({md}): {} files\n",
            p.lesson.number,
            cell(p.lesson.title),
            p.outputs.len().saturating_sub(1)
        ));
    }
    m
}

/// Writes `bytes` to `dir/file` atomically.
fn write_file(dir: &Path, file: &str, bytes: &[u8], overwrite: bool) -> Result<(), FigureError> {
    write_atomically(&dir.join(file), bytes, overwrite).map_err(|e| match e {
        OutputError::Exists(_) => FigureError::Exists { dir: dir.to_owned(), files: vec![file.to_string()] },
        e => FigureError::Output(e),
    })
}

/// Renders the plan's scenes and writes its files in order.
fn write_plan(plan: &Plan, dir: &Path, options: &FigureOptions) -> Result<Vec<Figure>, FigureError> {
    let size = options.size_px;
    let images: Vec<RgbImage> = plan
        .shots
        .iter()
        .map(|s| crate::backend::cpu::render_image(s.built.clone(), size, size, options.frames))
        .collect();
    let mut written = Vec::new();
    for o in &plan.outputs {
        let file = &o.figure.file;
        let path = dir.join(file);
        let plot_err = |message: String| FigureError::Plot { file: file.clone(), message };
        let bytes = match o.source {
            Source::Shot(i, format) => {
                let d = &plan.shots[i].scene.display;
                encode(&images[i], format, d.exposure as f32, d.tonemap, &path).map_err(FigureError::Output)?
            }
            Source::Split => {
                let d = &plan.shots[2].scene.display;
                let bytes = split(&images[1], &images[2], d.exposure as f32, d.tonemap);
                encode_png_rgb8(size, size, bytes, &path).map_err(FigureError::Output)?
            }
            Source::Plot(i, false) => plot_png(&plan.plots[i]).map_err(plot_err)?,
            Source::Plot(i, true) => plot_svg(&plan.plots[i]).map_err(plot_err)?.into_bytes(),
            Source::Markdown => plan.markdown.as_bytes().to_vec(),
        };
        write_file(dir, file, &bytes, options.overwrite)?;
        written.push(o.figure.clone());
    }
    Ok(written)
}

/// Width of the split screen's white column: 1 px up to 511 px wide images.
fn divider_px(width: u32) -> u32 {
    (width / 256).max(1)
}

/// `a` (left half) and `b` (right half) of one size side by side, as the
/// viewer's split compare mode shows them ([`shown_radiance`], `a` the
/// reference), in 8-bit sRGB with `exposure` and `tonemap`, and a white column
/// [`divider_px`] wide at the middle.
fn split(a: &RgbImage, b: &RgbImage, exposure: f32, tonemap: crate::scene::Tonemap) -> Vec<u8> {
    let pixels = (0..b.pixels.len()).map(|i| shown_radiance(b, i, CompareMode::Split, 1.0, Some(a))).collect();
    let mut out = display_rgb8(&RgbImage { width: b.width, height: b.height, pixels }, exposure, tonemap);
    let d = divider_px(b.width);
    let start = (b.width / 2).saturating_sub(d / 2);
    for y in 0..b.height {
        for x in start..(start + d).min(b.width) {
            let i = ((y * b.width + x) * 3) as usize;
            out[i..i + 3].fill(255);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::viewer::lessons::PlotSeries;

    #[test]
    fn equal_aspect_widens_the_short_range_about_its_centre() {
        // A square box on a 2:1 area: x doubles, y stays.
        let ((x0, x1), (y0, y1)) = equal_aspect_ranges((-1.0, 1.0, -1.0, 1.0), (200, 100));
        assert_eq!((x0, x1, y0, y1), (-2.0, 2.0, -1.0, 1.0));
        // A wide box on a square area: y widens about 0.5.
        let ((x0, x1), (y0, y1)) = equal_aspect_ranges((0.0, 4.0, 0.0, 1.0), (100, 100));
        assert_eq!((x0, x1, y0, y1), (0.0, 4.0, -1.5, 2.5));
        // Units per pixel agree on both axes, and the box is inside.
        let b = (0.3, 0.9, -2.0, 5.0);
        let ((x0, x1), (y0, y1)) = equal_aspect_ranges(b, (731, 467));
        assert!(((x1 - x0) / 731.0 - (y1 - y0) / 467.0).abs() < 1e-12);
        assert!(x0 <= b.0 && x1 >= b.1 && y0 <= b.2 && y1 >= b.3);
        // A zero-sized area does not divide by zero.
        let ((x0, x1), _) = equal_aspect_ranges((0.0, 1.0, 0.0, 1.0), (0, 0));
        assert!(x0.is_finite() && x1.is_finite());
    }

    #[test]
    fn the_legend_goes_to_the_first_empty_corner_or_none() {
        let r = (0.0, 1.0, 0.0, 1.0);
        let size = (100.0, 50.0);
        // A point in the upper right: the upper left is free.
        let upper_right = [(SeriesStyle::Points, vec![(0.95, 0.95)])];
        assert_eq!(free_corner(&upper_right, r, (400, 300), size), Some(SeriesLabelPosition::UpperLeft));
        // A line along the top edge and one along the bottom take every corner
        // (the line is sampled between its two points).
        let edges =
            [(SeriesStyle::Line, vec![(0.0, 0.98), (1.0, 0.98)]), (SeriesStyle::Line, vec![(0.0, 0.02), (1.0, 0.02)])];
        assert_eq!(free_corner(&edges, r, (400, 300), size), None);
        assert!(
            legend_px(&LessonPlot {
                name: "t",
                title: String::new(),
                x_label: String::new(),
                y_label: String::new(),
                series: vec![PlotSeries { label: String::new(), points: Vec::new(), style: SeriesStyle::Line }],
                equal_aspect: false,
            })
            .is_none()
        );
    }

    #[test]
    fn split_has_a_left_half_a_right_half_and_a_white_column() {
        let (w, h) = (8, 2);
        let image = |v: f32| RgbImage { width: w, height: h, pixels: vec![glam::Vec3::splat(v); (w * h) as usize] };
        let (a, b) = (image(0.01), image(0.2));
        let byte = |img: &RgbImage| display_rgb8(img, 0.0, crate::scene::Tonemap::Clamp)[0];
        let (pa, pb) = (byte(&a), byte(&b));
        assert!(pa < pb && pb < 255, "{pa} {pb}");
        let s = split(&a, &b, 0.0, crate::scene::Tonemap::Clamp);
        let row: Vec<u8> = s[..(w * 3) as usize].chunks(3).map(|p| p[0]).collect();
        assert_eq!(row, [pa, pa, pa, pa, 255, pb, pb, pb]);
    }

    #[test]
    fn plots_draw_to_png_and_svg_even_without_finite_points() {
        let plot = LessonPlot {
            name: "t",
            title: "a test".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![
                PlotSeries { label: "line".into(), points: vec![[0.0, 1.0], [1.0, 0.5]], style: SeriesStyle::Line },
                PlotSeries { label: "dots".into(), points: vec![[0.5, f64::NAN]], style: SeriesStyle::Points },
            ],
            equal_aspect: true,
        };
        let png = plot_png(&plot).unwrap();
        let img = image::load_from_memory(&png).unwrap();
        assert_eq!((img.width(), img.height()), PLOT_SIZE);
        let svg = plot_svg(&plot).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("<polyline"), "{svg}");
        let huge = LessonPlot {
            series: vec![PlotSeries {
                label: "x".into(),
                points: vec![[-1e308, 0.0], [1e308, 1.0]],
                style: SeriesStyle::Line,
            }],
            ..plot.clone()
        };
        assert!(plot_png(&huge).is_ok());
        let empty = LessonPlot { series: Vec::new(), ..plot };
        assert!(plot_svg(&empty).unwrap().contains("</svg>"));
    }

    #[test]
    fn bad_options_are_refused_before_anything() {
        let dir = std::env::temp_dir().join(format!("volscope-figures-unit-{}", std::process::id()));
        let l = &crate::viewer::lessons::all()[0];
        let o = FigureOptions { size_px: 0, ..Default::default() };
        assert!(matches!(write_lesson_figures(l, &dir, &o), Err(FigureError::Size(0))));
        let o = FigureOptions { frames: 0, ..Default::default() };
        assert!(matches!(write_lesson_figures(l, &dir, &o), Err(FigureError::Frames(0))));
        let o = FigureOptions { size_px: 8, frames: 1, overwrite: false };
        let e = write_lesson_figures(l, &dir.join("missing"), &o).unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
    }
}
