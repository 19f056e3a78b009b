//! Fitting the ray marcher's octave constants (a, b, c) against volpath
//! (`volscope bench --octave-fit`), and measuring an octave image against a
//! volpath reference.
//!
//! How it works: the octave image with N octaves and constants (a, b, c) is
//! `sum_{i<N} a^i O_i(b, c)`, where the layer O_i is octave i rendered alone
//! with a = 1 (the camera ray is never scaled, so a enters only as this
//! weight). [`octave_layers`] renders the layers of one (b, c) for every N up
//! to `max_n` as differences of renders with 1, 2, ..., max_n octaves at a = 1
//! (the same seed, so the same samples: each difference is one octave's term
//! up to f32 rounding), and octave 0 (single scattering, which b and c do not
//! change) is shared by every (b, c). [`combine`] then gives the image of any a
//! and N <= max_n without rendering, so a grid over (b, c) with a fine grid of a
//! costs (max_n - 1) renders per (b, c) and target. [`grid_search`] evaluates
//! every grid point's error ([`ErrorSplit::error`]: relative RMSE against the
//! truth, the reference's noise taken out, over the pixels that see the
//! volume) for every target; the joint objective is the RMS of the targets'
//! errors (each preset weighs the same), and [`best`] picks a minimum.

use super::ms_goals::{ErrorSplit, Reference};
use crate::assets::AssetSource;
use crate::error::SceneError;
use crate::output::RgbImage;
use crate::render_scene::{BakeCache, RenderScene};
use crate::scene::Scene;
use std::sync::Arc;

/// One scene the constants are fitted on: its octave preview (any octave
/// keys are overwritten), the volpath reference at the fit's size and the
/// pixels measured.
pub struct FitTarget {
    /// The preset's name.
    pub name: String,
    /// The scene as the octave preview renders it.
    pub scene: Scene,
    /// Where its assets are.
    pub assets: AssetSource,
    /// Volpath's two-half reference at the fit's size.
    pub reference: Reference,
    /// The pixels whose centre rays meet the volume.
    pub mask: Vec<bool>,
}

/// The grid the search walks.
#[derive(Clone, Debug, PartialEq)]
pub struct FitGrid {
    /// Octave counts fitted (each at most `max_n`).
    pub counts: Vec<usize>,
    /// Values of a.
    pub a: Vec<f32>,
    /// Values of b.
    pub b: Vec<f32>,
    /// Values of c.
    pub c: Vec<f32>,
    /// Frames per render (the marcher's jitter averaged).
    pub frames: u32,
}

impl FitGrid {
    /// a from 0.05 to 1 by 0.05, b and c from 0.1 to 1 by 0.1, N = 2, 3, 4, and
    /// `frames` frames per render.
    pub fn standard(frames: u32) -> Self {
        let steps = |n: u32, step: f32| (1..=n).map(|k| k as f32 * step).collect::<Vec<_>>();
        Self { counts: vec![2, 3, 4], a: steps(20, 0.05), b: steps(10, 0.1), c: steps(10, 0.1), frames }
    }
}

/// One point of the grid: its constants and each target's error.
#[derive(Clone, Debug, PartialEq)]
pub struct FitPoint {
    /// Octaves.
    pub n: usize,
    /// sigma_s scale per octave.
    pub a: f32,
    /// Light extinction scale per octave.
    pub b: f32,
    /// g scale per octave.
    pub c: f32,
    /// Each target's [`ErrorSplit`] (in the targets' order).
    pub splits: Vec<ErrorSplit>,
}

impl FitPoint {
    /// The joint objective: RMS over the targets of their errors.
    pub fn joint_error(&self) -> f64 {
        (self.splits.iter().map(|s| s.error * s.error).sum::<f64>() / self.splits.len().max(1) as f64).sqrt()
    }
}

/// `scene` with `n` octaves of constants (a, b, c), built (bakes from `cache`).
pub fn octave_scene(
    scene: &Scene,
    assets: &AssetSource,
    (n, a, b, c): (usize, f32, f32, f32),
    cache: &mut BakeCache,
) -> Result<RenderScene, SceneError> {
    let mut s = scene.clone();
    s.render.octaves = n as i64;
    (s.render.octave_a, s.render.octave_b, s.render.octave_c) = (a as f64, b as f64, c as f64);
    RenderScene::build_cached(&s, assets, cache)
}

fn render(t: &FitTarget, n: usize, b: f32, c: f32, frames: u32, cache: &mut BakeCache) -> Result<RgbImage, SceneError> {
    let scene = octave_scene(&t.scene, &t.assets, (n, 1.0, b, c), cache)?;
    let (w, h) = (t.reference.half_a.width, t.reference.half_a.height);
    Ok(crate::backend::cpu::render_image(Arc::new(scene), w, h, frames))
}

/// a - b, pixel by pixel.
fn difference(a: &RgbImage, b: &RgbImage) -> RgbImage {
    RgbImage { pixels: a.pixels.iter().zip(&b.pixels).map(|(x, y)| *x - *y).collect(), ..a.clone() }
}

/// The layers O_0 .. O_{max_n - 1} of target `t` at (b, c): `single` is O_0
/// (one octave), the others differences of renders with 2 ..= max_n octaves.
pub fn octave_layers(
    t: &FitTarget,
    single: &RgbImage,
    (b, c): (f32, f32),
    max_n: usize,
    frames: u32,
    cache: &mut BakeCache,
) -> Result<Vec<RgbImage>, SceneError> {
    let mut layers = vec![single.clone()];
    let mut last = single.clone();
    for n in 2..=max_n {
        let img = render(t, n, b, c, frames, cache)?;
        layers.push(difference(&img, &last));
        last = img;
    }
    Ok(layers)
}

/// sum_{i<n} a^i layers[i]: the image of n octaves at a (n <= layers.len()).
pub fn combine(layers: &[RgbImage], a: f32, n: usize) -> RgbImage {
    let mut out = RgbImage { pixels: vec![glam::Vec3::ZERO; layers[0].pixels.len()], ..layers[0].clone() };
    let mut weight = 1.0;
    for layer in layers.iter().take(n) {
        for (o, p) in out.pixels.iter_mut().zip(&layer.pixels) {
            *o += weight * *p;
        }
        weight *= a;
    }
    out
}

/// Every point of `grid` on every target, reporting progress (points done,
/// points in all) to `progress`.
pub fn grid_search(
    targets: &[FitTarget],
    grid: &FitGrid,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<FitPoint>, SceneError> {
    let max_n = grid.counts.iter().copied().max().unwrap_or(1);
    let mut cache = BakeCache::default();
    let singles =
        targets.iter().map(|t| render(t, 1, 1.0, 1.0, grid.frames, &mut cache)).collect::<Result<Vec<_>, _>>()?;
    let (total, mut done) = (grid.b.len() * grid.c.len(), 0);
    let mut points = Vec::new();
    for &b in &grid.b {
        for &c in &grid.c {
            let layers = targets
                .iter()
                .zip(&singles)
                .map(|(t, s)| octave_layers(t, s, (b, c), max_n, grid.frames, &mut cache))
                .collect::<Result<Vec<_>, _>>()?;
            for &n in &grid.counts {
                for &a in &grid.a {
                    let splits = targets
                        .iter()
                        .zip(&layers)
                        .filter_map(|(t, l)| ErrorSplit::of(&combine(l, a, n), &t.reference, &t.mask))
                        .collect();
                    points.push(FitPoint { n, a, b, c, splits });
                }
            }
            done += 1;
            progress(done, total);
        }
    }
    Ok(points)
}

/// The point of `n` octaves with the least `objective`.
pub fn best(points: &[FitPoint], n: usize, objective: impl Fn(&FitPoint) -> f64) -> Option<&FitPoint> {
    points.iter().filter(|p| p.n == n).min_by(|x, y| objective(x).total_cmp(&objective(y)))
}

/// `image` averaged over `factor` x `factor` blocks: the box-filtered image
/// at 1 / `factor` of the size (a pixel's mean is the mean of its block's).
pub fn downsample(image: &RgbImage, factor: u32) -> RgbImage {
    let (w, h) = (image.width / factor, image.height / factor);
    let mut pixels = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let mut sum = glam::Vec3::ZERO;
            for dy in 0..factor {
                for dx in 0..factor {
                    sum += image.at(x * factor + dx, y * factor + dy);
                }
            }
            pixels.push(sum / (factor * factor) as f32);
        }
    }
    RgbImage { width: w, height: h, pixels }
}

/// `image` enlarged `factor` times per axis by repeating pixels (as a preview
/// frame shown at the full size).
pub fn upsample(image: &RgbImage, factor: u32) -> RgbImage {
    let (w, h) = (image.width * factor, image.height * factor);
    let pixels = (0..h).flat_map(|y| (0..w).map(move |x| (x / factor, y / factor))).map(|(x, y)| image.at(x, y));
    RgbImage { width: w, height: h, pixels: pixels.collect() }
}

/// The reference at 1 / `factor` of its size (each half downsampled).
pub fn downsample_reference(r: &Reference, factor: u32) -> Reference {
    Reference {
        half_a: downsample(&r.half_a, factor),
        half_b: downsample(&r.half_b, factor),
        frames_per_half: r.frames_per_half,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn img(values: &[f32], width: u32) -> RgbImage {
        let pixels = values.iter().map(|v| Vec3::splat(*v)).collect();
        RgbImage { width, height: values.len() as u32 / width, pixels }
    }

    #[test]
    fn combine_weighs_layer_i_by_a_to_the_i() {
        let layers = [img(&[1.0], 1), img(&[2.0], 1), img(&[4.0], 1)];
        assert_eq!(combine(&layers, 0.5, 1).pixels[0].x, 1.0);
        assert_eq!(combine(&layers, 0.5, 2).pixels[0].x, 2.0);
        assert_eq!(combine(&layers, 0.5, 3).pixels[0].x, 3.0);
    }

    #[test]
    fn downsampling_averages_blocks_and_upsampling_repeats_pixels() {
        let i = img(&[1.0, 3.0, 5.0, 7.0, 1.0, 3.0, 5.0, 7.0], 4);
        let d = downsample(&i, 2);
        assert_eq!((d.width, d.height), (2, 1));
        assert_eq!((d.pixels[0].x, d.pixels[1].x), (2.0, 6.0));
        let u = upsample(&d, 2);
        assert_eq!((u.width, u.height), (4, 2));
        assert_eq!(u.pixels.iter().map(|p| p.x).collect::<Vec<_>>(), [2.0, 2.0, 6.0, 6.0, 2.0, 2.0, 6.0, 6.0]);
    }

    #[test]
    fn the_layers_of_a_render_rebuild_it() {
        // The layers at a = 1 summed, then weighed by a, give the render at a.
        let text = crate::presets::preset_text("ms_cloud").unwrap();
        let o: Vec<String> = ["render.bake_density=16", "render.steps=12", "render.light_steps=4"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let scene = crate::scene::load::parse_scene_with_overrides(text, "ms_cloud", &o).unwrap();
        let scene = crate::integrator::ray_march::octaves::octave_preview_of(&scene);
        let mut cache = BakeCache::default();
        let built = RenderScene::build_cached(&scene, &AssetSource::Embedded, &mut cache).unwrap();
        let (w, h) = (12, 9);
        let half = crate::backend::cpu::render_image(Arc::new(built), w, h, 1);
        let t = FitTarget {
            name: "ms_cloud".into(),
            scene: scene.clone(),
            assets: AssetSource::Embedded,
            reference: Reference { half_a: half.clone(), half_b: half, frames_per_half: 1 },
            mask: vec![true; (w * h) as usize],
        };
        let single = render(&t, 1, 1.0, 1.0, 1, &mut cache).unwrap();
        let layers = octave_layers(&t, &single, (0.4, 0.7), 3, 1, &mut cache).unwrap();
        let direct = crate::backend::cpu::render_image(
            Arc::new(octave_scene(&scene, &AssetSource::Embedded, (3, 0.6, 0.4, 0.7), &mut cache).unwrap()),
            w,
            h,
            1,
        );
        for (p, q) in combine(&layers, 0.6, 3).pixels.iter().zip(&direct.pixels) {
            // f32 rounding of the differences and sums.
            assert!((*p - *q).abs().max_element() <= 1e-5 * q.max_element() + 1e-7, "{p} != {q}");
        }
    }
}
