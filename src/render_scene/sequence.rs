//! A sequence density (`path = "smoke_####.vdb"`) turned into the single file of
//! the frame the scene shows, so the rest of the build reads it as any vdb.
//!
//! How it works: [`frame_desc`] finds the scene's [`Timeline`], the frame
//! (`animation.frame`, default the first) and its file, and returns a copy of the
//! density's [`VdbDesc`] naming that file. With `fit = true` the placement is not
//! fitted frame by frame (a plume that grows would shrink on screen as it rose)
//! but once for the whole range: the union of the frames' active boxes
//! ([`fit_of_frames`], every frame's tree read once, kept in the [`BakeCache`]) is
//! scaled and centred into [-1, 1]^3, and the copy carries that as its
//! `transform` with `fit = false`. Every cache keyed by the density's
//! description (the majorant grid, the light bake, the emission) then tells
//! frames apart by their file.

use super::BakeCache;
use crate::assets::AssetSource;
use crate::error::SceneError;
use crate::scene::{DensityDesc, Scene, TransformDesc, VdbDesc};
use crate::sequence::Timeline;
use glam::DVec3;
use std::sync::Arc;

/// The frame a sequence scene shows: its number, its timeline and the
/// single-file description of it.
#[derive(Clone, Debug)]
pub struct ShownFrame {
    /// The frame number.
    pub frame: i64,
    /// The sequence.
    pub timeline: Timeline,
    /// The density as one file (the frame's), with a sequence fit resolved.
    pub desc: VdbDesc,
}

/// The frame `scene` shows, `None` when its density is not a sequence.
pub fn frame_desc(
    scene: &Scene,
    assets: &AssetSource,
    cache: &mut BakeCache,
) -> Result<Option<ShownFrame>, SceneError> {
    let DensityDesc::Vdb(v) = &scene.medium.density else { return Ok(None) };
    let Some(timeline) = Timeline::of(scene, assets)? else { return Ok(None) };
    timeline.files()?;
    let frame = timeline.frame_of(&scene.animation)?;
    let mut desc = v.clone();
    desc.path = timeline.frame_path(frame)?;
    if v.fit {
        let key = format!("{v:?} {} {} {assets:?}", timeline.first, timeline.last);
        let (scale, translate) = match cache.sequence_fit(&key) {
            Some(fit) => fit,
            None => {
                let fit = fit_of_frames(v, &timeline, assets)?;
                cache.set_sequence_fit(key, fit);
                fit
            }
        };
        desc.fit = false;
        // The turn (`up`, `rotate`) stays; the fit folds into scale and translate.
        desc.transform = Some(TransformDesc {
            scale: crate::scene::Rgb(scale.to_array()),
            translate: translate.to_array(),
            ..v.transform.clone().unwrap_or_default()
        });
    }
    Ok(Some(ShownFrame { frame, timeline, desc }))
}

/// The scene's `transform` followed by the fit of the union of the active boxes
/// of every frame on disk in the range, as one (scale, translate).
pub fn fit_of_frames(v: &VdbDesc, timeline: &Timeline, assets: &AssetSource) -> Result<(DVec3, DVec3), SceneError> {
    let (scale0, translate0) = match &v.transform {
        Some(t) => (DVec3::from_array(t.scale.0), DVec3::from_array(t.translate)),
        None => (DVec3::ONE, DVec3::ZERO),
    };
    let placement = super::vdb::placement(v)?;
    let mut union: Option<(DVec3, DVec3)> = None;
    for frame in timeline.on_disk.iter().copied().filter(|f| (timeline.first..=timeline.last).contains(f)) {
        let path = timeline.frame_path(frame)?;
        let (resolved, file) = crate::assets::load_vdb(assets, &path, "medium.density.path")?;
        let (g, _) = super::vdb::read_grid(&file, &resolved, v.grid.as_deref(), "medium.density.grid")?;
        let Some((lo, hi)) = g.tree.active_index_bounds() else { continue };
        // The same box a sparse grid reports: the active voxels widened by the
        // trilinear blend's one-voxel reach, turned and placed by its corners.
        let transform = crate::density::Placement::from(g.transform).then(&placement);
        let (lo, hi) = transform.box_of(lo.as_dvec3() - 1.0, hi.as_dvec3() + 1.0);
        union = Some(match union {
            Some((ulo, uhi)) => (ulo.min(lo), uhi.max(hi)),
            None => (lo, hi),
        });
    }
    let Some((lo, hi)) = union else {
        return Err(SceneError::invalid(
            "medium.density.fit",
            true,
            format!(
                "no frame of {} from {} to {} has active voxels to fit",
                timeline.label(),
                timeline.first,
                timeline.last
            ),
        ));
    };
    let s = 2.0 / (hi - lo).max_element();
    let t = -(lo + hi) * 0.5 * s;
    Ok((scale0 * s, translate0 * s + t))
}

/// One frame of a sequence as the viewer's frame cache holds it: the density
/// read and placed, and the grid emission built from the same file.
#[derive(Clone, Debug)]
pub struct LoadedFrame {
    /// The frame's single-file description (what the build's caches are keyed by).
    pub desc: VdbDesc,
    /// The density.
    pub density: super::vdb::VdbDensity,
    /// The scene's grid emission of this frame, if it has one.
    pub emission: Option<(crate::scene::EmissionDesc, crate::emission::Emission)>,
    /// With motion blur: the frame's velocity, read (with the
    /// `render.velocity_scale` it was read at), so that playback with a
    /// shutter does not read each file again on the build's thread.
    pub velocity: Option<(f32, super::LazyVelocity)>,
}

impl LoadedFrame {
    /// Bytes of the grids held.
    pub fn bytes(&self) -> u64 {
        let grid = self.density.grid.stats().bytes;
        let emission = match self.emission.as_ref().and_then(|(_, e)| e.grid()) {
            Some(g) => g.stats().bytes,
            None => 0,
        };
        let velocity = match self.velocity.as_ref().and_then(|(_, v)| v.get()) {
            Some(v) => v.parts().0.iter().map(|g| g.stats().bytes).sum(),
            None => 0,
        };
        grid + emission + velocity
    }
}

/// What the frames of `scene`'s sequence depend on: a frame cache holds one
/// such source at a time. With the loader of a frame.
pub struct FrameSource {
    /// Tells sources apart (the sequence, its placement, its emission, where it resolves).
    pub key: String,
    /// The sequence.
    pub timeline: Timeline,
    /// Loads a frame.
    pub loader: crate::sequence::cache::Loader<LoadedFrame>,
}

/// The frame source of `scene`, `None` when its density is not a sequence (its
/// fit, if any, computed now and kept in `cache`).
pub fn frame_source(
    scene: &Scene,
    assets: &AssetSource,
    cache: &mut BakeCache,
) -> Result<Option<FrameSource>, SceneError> {
    let Some(shown) = frame_desc(scene, assets, cache)? else { return Ok(None) };
    let mut base = shown.desc.clone();
    base.path = shown.timeline.files()?.written.clone();
    let emission = scene.medium.emission.clone().filter(|e| e.grid().is_some());
    // The velocity is read with the frame only with a shutter and a unit the
    // build accepts (else the build says what is wrong with the key).
    let r = &scene.render;
    let velocity_scale = (r.has_shutter() && crate::limits::VELOCITY_SCALE.contains(&r.velocity_scale))
        .then_some(r.velocity_scale as f32);
    let key = format!("{base:?} {emission:?} {velocity_scale:?} {assets:?}");
    let (timeline, assets) = (shown.timeline.clone(), assets.clone());
    let t = timeline.clone();
    let loader: crate::sequence::cache::Loader<LoadedFrame> = Arc::new(move |frame| {
        let load = || -> Result<LoadedFrame, SceneError> {
            let mut desc = base.clone();
            desc.path = t.frame_path(frame)?;
            let density = super::vdb::load(&desc, &assets)?;
            let emission = match &emission {
                Some(e) => Some((e.clone(), super::vdb::load_emission(e, Some(&density), &assets)?)),
                None => None,
            };
            let velocity = match velocity_scale {
                Some(s) => {
                    let v = super::LazyVelocity::new(&density, &assets, s);
                    v.load()?;
                    Some((s, v))
                }
                None => None,
            };
            Ok(LoadedFrame { desc, density, emission, velocity })
        };
        load()
            .map(|f| {
                let bytes = f.bytes();
                (f, bytes)
            })
            .map_err(|e| e.to_string())
    });
    Ok(Some(FrameSource { key, timeline, loader }))
}
