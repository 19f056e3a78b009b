//! The last pass of `--figures`: rendering a [`Plan`]'s scenes and writing
//! its files.
//!
//! How it works: [`write_plan`] renders every shot on the CPU at the options'
//! size and frames, then makes each planned file's bytes (an image encoded with
//! its scene's exposure and tone map, the A/B [`split`] screen, a figure
//! pair [`side_by_side`], one of the lesson's images (all of them rendered
//! by one call of its [`crate::lessons::LessonImages::render`]), a plot through
//! [`crate::plot`], the Markdown list of the other files) and writes it with [`write_file`]
//! ([`write_atomically`]: never half-written, and never over a file that
//! appeared since the check unless overwriting).

use super::plan::{Plan, Planned, Source};
use super::{Figure, FigureError, FigureOptions};
use crate::display::{CompareMode, display_rgb8, shown_radiance};
use crate::error::OutputError;
use crate::output::{Format, RgbImage, encode, encode_png_rgb8, write_atomically};
use crate::plot::PlotError;
use std::path::Path;

/// Writes `bytes` to `dir/file` atomically.
pub(super) fn write_file(dir: &Path, file: &str, bytes: &[u8], overwrite: bool) -> Result<(), FigureError> {
    write_atomically(&dir.join(file), bytes, overwrite).map_err(|e| match e {
        OutputError::Exists(_) => FigureError::Exists { dir: dir.to_owned(), files: vec![file.to_string()] },
        e => FigureError::Output(e),
    })
}

/// Renders the plan's scenes and writes its files in order.
pub(super) fn write_plan(plan: &Plan, dir: &Path, options: &FigureOptions) -> Result<Vec<Figure>, FigureError> {
    let size = options.size_px;
    let images: Vec<RgbImage> = plan
        .shots
        .iter()
        .map(|s| crate::backend::cpu::render_image(s.built.clone(), size, size, options.frames))
        .collect();
    let extra: Vec<RgbImage> = match (&plan.lesson.images, plan.shots.first()) {
        (Some(i), Some(s)) => (i.render)(&s.built, size, options.frames),
        _ => Vec::new(),
    };
    let mut written = Vec::new();
    for o in &plan.outputs {
        let file = &o.figure.file;
        let path = dir.join(file);
        let plot_err = |source: PlotError| FigureError::Plot { file: file.clone(), source };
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
            Source::Pair(i) => {
                let shown = |k: usize| {
                    let d = &plan.shots[k].scene.display;
                    display_rgb8(&images[k], d.exposure as f32, d.tonemap)
                };
                let (width, bytes) = side_by_side(&shown(i), &shown(i + 1), size, size);
                encode_png_rgb8(width, size, bytes, &path).map_err(FigureError::Output)?
            }
            Source::Image(i) => {
                let d = &plan.shots[0].scene.display;
                let image = extra.get(i).ok_or(FigureError::Images { lesson: plan.lesson.number, index: i })?;
                encode(image, Format::Png, d.exposure as f32, d.tonemap, &path).map_err(FigureError::Output)?
            }
            Source::Plot(i, false) => crate::plot::png(&plan.plots[i].chart).map_err(plot_err)?,
            Source::Plot(i, true) => crate::plot::svg(&plan.plots[i].chart).map_err(plot_err)?.into_bytes(),
            Source::Markdown => {
                let listed: Vec<&Planned> =
                    plan.outputs.iter().filter(|p| !matches!(p.source, Source::Markdown)).collect();
                super::markdown::lesson_markdown(plan.lesson, options, &listed).into_bytes()
            }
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

/// The width of a [`side_by_side`] pair of `size_px` wide images, in pixels.
pub fn pair_width_px(size_px: u32) -> u32 {
    2 * size_px + divider_px(size_px)
}

/// Two 8-bit RGB images of `width` x `height` next to each other, `left` then
/// `right`, with a white column [`divider_px`] wide between; returns the
/// width ([`pair_width_px`]) and the pixels.
fn side_by_side(left: &[u8], right: &[u8], width: u32, height: u32) -> (u32, Vec<u8>) {
    let (w, d) = (width as usize * 3, divider_px(width) as usize * 3);
    let mut out = Vec::with_capacity((2 * w + d) * height as usize);
    for (l, r) in left.chunks_exact(w).zip(right.chunks_exact(w)) {
        out.extend_from_slice(l);
        out.resize(out.len() + d, 255);
        out.extend_from_slice(r);
    }
    (pair_width_px(width), out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_by_side_puts_left_then_a_white_column_then_right_on_every_row() {
        let (left, right) = (vec![10u8; 2 * 2 * 3], vec![20u8; 2 * 2 * 3]);
        let (w, out) = side_by_side(&left, &right, 2, 2);
        assert_eq!(w, 5);
        let row: Vec<u8> = out.chunks(3).map(|p| p[0]).collect();
        assert_eq!(row, [10, 10, 255, 20, 20, 10, 10, 255, 20, 20]);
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
}
