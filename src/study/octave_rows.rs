//! The study's octave-preview rows: how far the ray marcher with Wrenninge's
//! octaves (`integrator::ray_march::octaves`) lies from volpath on a
//! multiple-scattering scene, octave count by octave count.
//!
//! How it works: [`octave_rows`] renders the bench's two-half volpath
//! [`Reference`] of the scene as it is (the denoiser rows' reference, two other
//! seeds), then the scene's octave preview
//! ([`crate::integrator::ray_march::octaves::octave_preview_of`]) with 1 octave
//! (single scattering) and with each fitted count and its constants
//! ([`crate::integrator::ray_march::octaves::FITTED`]): [`octave_row`] times
//! `frames` frames on the CPU (one warm-up frame first, so the bakes are
//! outside the time) and measures their mean with [`ErrorSplit`] over the
//! pixels whose centre rays meet the volume: the bias of the mean over the
//! cloud and the relative RMSE against the truth, both relative to the
//! reference's mean. `bench --octave-preview` takes the same rows at 512x512
//! against the `--ms-goals` references.

use super::measure::{StudyError, StudyOptions};
use crate::assets::AssetSource;
use crate::backend::ImageSize;
use crate::backend::cpu::CpuRenderer;
use crate::bench::ms_goals::{ErrorSplit, Reference};
use crate::bench::octave_fit::octave_scene;
use crate::integrator::ray_march::octaves::{FITTED, octave_preview_of};
use crate::render_scene::{BakeCache, RenderScene};
use crate::scene::{IntegratorKind, Scene};
use std::sync::Arc;

/// One octave count measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctaveRow {
    /// Octaves (1: single scattering).
    pub n: usize,
    /// (a, b, c).
    pub constants: (f32, f32, f32),
    /// Against volpath's reference.
    pub split: ErrorSplit,
    /// Median milliseconds per frame on the CPU.
    pub ms_per_frame: f64,
}

/// `preview` (an octave preview scene) with `n` octaves of `constants`,
/// `frames` frames at `size` on the CPU, against `reference` over `mask`.
#[allow(clippy::too_many_arguments)]
pub fn octave_row(
    preview: &Scene,
    assets: &AssetSource,
    (n, constants): (usize, (f32, f32, f32)),
    reference: &Reference,
    mask: &[bool],
    size: ImageSize,
    frames: u32,
    cache: &mut BakeCache,
) -> Result<Option<OctaveRow>, StudyError> {
    let (a, b, c) = constants;
    let built = octave_scene(preview, assets, (n, a, b, c), cache)?;
    let mut r = CpuRenderer::new(Arc::new(built), size.width, size.height);
    let t = crate::bench::measure(&mut r, frames)?;
    Ok(ErrorSplit::of(&t.image, reference, mask).map(|split| OctaveRow {
        n,
        constants,
        split,
        ms_per_frame: t.wall_ms_per_frame,
    }))
}

/// The octave counts the rows take: 1 (single scattering, any constants)
/// and each fitted count with its constants.
pub fn row_settings() -> Vec<(usize, (f32, f32, f32))> {
    let fitted = FITTED.iter().map(|&(n, a, b, c)| (n as usize, (a as f32, b as f32, c as f32)));
    std::iter::once((1, (1.0, 1.0, 1.0))).chain(fitted).collect()
}

/// The rows of a volpath `scene` at `o`'s size, or `None` for a scene the
/// ray marcher renders (the octaves approximate what volpath computes) or one
/// whose cloud is black.
pub fn octave_rows(
    scene: &Scene,
    assets: &AssetSource,
    o: &StudyOptions,
    cache: &mut BakeCache,
) -> Result<Option<Vec<OctaveRow>>, StudyError> {
    if scene.render.integrator != IntegratorKind::Volpath {
        return Ok(None);
    }
    let built = RenderScene::build_cached(scene, assets, cache)?;
    let reference = super::denoise_rows::two_half_reference(&built, o);
    let size = ImageSize::new(o.width, o.height);
    let mask = crate::bench::signal_mask(&built, size);
    let preview = octave_preview_of(scene);
    let mut rows = Vec::new();
    for setting in row_settings() {
        match octave_row(&preview, assets, setting, &reference, &mask, size, o.frames, cache)? {
            Some(row) => rows.push(row),
            None => return Ok(None),
        }
    }
    Ok(Some(rows))
}

/// The rows as a Markdown table (per cent of the reference's mean).
pub fn octave_markdown(rows: &[OctaveRow], size: (u32, u32), frames: u32) -> String {
    let mut md = format!(
        "### Octave preview: the ray marcher's octaves against volpath\n\n{}x{} on the CPU, {frames} frames per \
         row (its median frame time); bias: of the mean over the cloud's pixels; error: relative RMSE against \
         volpath's reference (its noise subtracted). N = 1 is single scattering.\n\n\
         | N | a | b | c | bias | error | ms/frame |\n|---:|---:|---:|---:|---:|---:|---:|\n",
        size.0, size.1
    );
    for r in rows {
        let (a, b, c) = r.constants;
        md += &format!(
            "| {} | {a:.2} | {b:.2} | {c:.2} | {:+.2} % | {:.2} % | {:.1} |\n",
            r.n,
            100.0 * r.split.bias,
            100.0 * r.split.error,
            r.ms_per_frame
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octaves_bring_a_multiple_scattering_cloud_closer_to_volpath() {
        let mut o = StudyOptions::new(true);
        (o.width, o.height, o.frames, o.reference_frames) = (16, 12, 1, 8);
        let text = crate::presets::preset_text("ms_cloud").unwrap();
        let small: Vec<String> = ["render.bake_density=16", "render.max_bounces=16"].map(String::from).to_vec();
        let scene = crate::scene::load::parse_scene_with_overrides(text, "ms_cloud", &small).unwrap();
        let mut cache = BakeCache::default();
        let rows = octave_rows(&scene, &AssetSource::Embedded, &o, &mut cache).unwrap().unwrap();
        assert_eq!(rows.len(), row_settings().len());
        // Single scattering leaves the cloud far too dark (most of its light
        // has scattered more than once); every fitted count is brighter.
        let single = rows[0].split.bias;
        assert!(single < -0.3, "single scattering's bias {single}");
        for r in &rows[1..] {
            assert!(r.split.bias > single, "{} octaves: bias {} vs {single}", r.n, r.split.bias);
        }
        let marcher =
            crate::scene::load::parse_scene_with_overrides(text, "m", &["render.integrator=ray_march".into()]);
        assert!(octave_rows(&marcher.unwrap(), &AssetSource::Embedded, &o, &mut cache).unwrap().is_none());
    }
}
