//! Scene validation of the parts that are more than one value: the volume's
//! shape, the density field, bake sizes; each checked against the range the
//! renderer handles ([`crate::limits`]), with the key and the offending value in
//! the error (single values: [`super::checks`]).

use super::checks::{in_range, non_negative, point};
use crate::assets::AssetSource;
use crate::density::{Density, NoiseDensity};
use crate::error::SceneError;
use crate::limits::{self, MAX_COORD};
use crate::scene::{DensityDesc, Scene, ShapeKind};
use crate::shape::Shape;
use glam::Vec3;
use std::sync::Arc;

/// A bake resolution: 0 (off) or in [`limits::BAKE_RES`].
pub(super) fn bake_res(key: &str, v: u32) -> Result<u32, SceneError> {
    if v != 0 && !limits::BAKE_RES.contains(&v) {
        let (lo, hi) = (limits::BAKE_RES.start(), limits::BAKE_RES.end());
        return Err(SceneError::invalid(key, v, format!("must be 0 (off) or in [{lo}, {hi}]")));
    }
    Ok(v)
}

/// A bake of `res` voxels along the longest axis of `shape`'s bounds holds at
/// most [`vol_file::MAX_VOXELS`](crate::density::vol_file::MAX_VOXELS), the
/// largest grid volscope allocates (1 GiB of float32).
pub(super) fn bake_fits(key: &str, res: u32, shape: Shape) -> Result<(), SceneError> {
    let (lo, hi) = shape.bounds();
    let r = crate::density::bake_resolution(lo, hi, res);
    crate::density::vol_file::check_size(r.x, r.y, r.z).map_err(|e| {
        SceneError::invalid(
            key,
            res,
            format!("{} x {} x {} over the volume's bounds: {e} (645 a side for a cube)", r.x, r.y, r.z),
        )
    })?;
    Ok(())
}

/// Validates the scene-level shape. `grid_box` is a vdb density's world box:
/// the volume when the scene gives no volume key, and the default corners of a
/// box volume.
pub fn build_shape(scene: &Scene, grid_box: Option<(Vec3, Vec3)>) -> Result<Shape, SceneError> {
    let v = &scene.volume;
    let unset = v.shape.is_none() && v.center.is_none() && v.radius.is_none() && v.min.is_none() && v.max.is_none();
    if let (true, Some((min, max))) = (unset, grid_box) {
        return Ok(Shape::Box { min, max });
    }
    let kind = match (v.shape, grid_box) {
        (Some(k), _) => k,
        // Only corners given with a vdb density: a box.
        (None, Some(_)) if v.center.is_none() && v.radius.is_none() => ShapeKind::Box,
        (None, _) => ShapeKind::Sphere,
    };
    let (default_min, default_max) = grid_box.unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
    match kind {
        ShapeKind::Sphere => {
            if v.min.is_some() || v.max.is_some() {
                return Err(SceneError::Invalid {
                    key: "volume.min/max".into(),
                    value: "given".into(),
                    reason: "only a box volume has min and max; use center and radius for shape = \"sphere\"".into(),
                });
            }
            let center = point("volume.center", v.center.unwrap_or([0.0; 3]))?;
            let radius = v.radius.unwrap_or(1.0);
            let radius = in_range("volume.radius", radius, &(0.0..=MAX_COORD))?;
            if radius <= 0.0 {
                return Err(SceneError::invalid("volume.radius", radius, "must be > 0"));
            }
            Ok(Shape::Sphere { center, radius })
        }
        ShapeKind::Box => {
            if v.center.is_some() || v.radius.is_some() {
                return Err(SceneError::Invalid {
                    key: "volume.center/radius".into(),
                    value: "given".into(),
                    reason: "only a sphere volume has center and radius; use min and max for shape = \"box\"".into(),
                });
            }
            let min = match v.min {
                Some(m) => point("volume.min", m)?,
                None => default_min,
            };
            let max = match v.max {
                Some(m) => point("volume.max", m)?,
                None => default_max,
            };
            if !max.cmpgt(min).all() {
                return Err(SceneError::invalid(
                    "volume.max",
                    max.to_array(),
                    format!("must exceed volume.min = {:?} on every axis", min.to_array()),
                ));
            }
            Ok(Shape::Box { min, max })
        }
    }
}

/// Validates `medium.density` and loads or constructs the field (unbaked).
pub(super) fn build_density(scene: &Scene, shape: Shape, assets: &AssetSource) -> Result<Density, SceneError> {
    match &scene.medium.density {
        DensityDesc::Constant(d) => Ok(Density::Constant(non_negative("medium.density", *d)?)),
        DensityDesc::Noise(n) => {
            non_negative("medium.density.scale", n.scale)?;
            in_range("medium.density.frequency", n.frequency, &limits::NOISE_FREQUENCY)?;
            if !limits::NOISE_OCTAVES.contains(&n.octaves) {
                let (lo, hi) = (limits::NOISE_OCTAVES.start(), limits::NOISE_OCTAVES.end());
                return Err(SceneError::invalid(
                    "medium.density.octaves",
                    n.octaves,
                    format!("must be in [{lo}, {hi}]"),
                ));
            }
            in_range("medium.density.lacunarity", n.lacunarity, &limits::NOISE_LACUNARITY)?;
            in_range("medium.density.gain", n.gain, &limits::NOISE_GAIN)?;
            in_range("medium.density.offset", n.offset, &limits::NOISE_OFFSET)?;
            in_range("medium.density.falloff_start", n.falloff_start, &limits::NOISE_FALLOFF)?;
            in_range("medium.density.falloff_end", n.falloff_end, &limits::NOISE_FALLOFF)?;
            if n.falloff_end <= n.falloff_start {
                return Err(SceneError::invalid(
                    "medium.density.falloff_end",
                    n.falloff_end,
                    format!("must exceed falloff_start = {}", n.falloff_start),
                ));
            }
            Ok(Density::Noise(Arc::new(NoiseDensity::new(n.clone(), shape))))
        }
        DensityDesc::Grid(g) => {
            let scale = non_negative("medium.density.scale", g.scale)?;
            let Shape::Box { min, max } = shape else {
                return Err(SceneError::invalid(
                    "volume.shape",
                    "sphere",
                    "a grid density fills a box: set volume.shape = \"box\" with min and max",
                ));
            };
            let grid = crate::assets::load_grid(assets, &g.path)?;
            let grid = grid
                .placed_in(min, max)
                .ok_or_else(|| SceneError::invalid("volume.max", max, "must exceed volume.min"))?;
            let grid = grid.scaled(scale);
            if !grid.max_value().is_finite() {
                return Err(SceneError::invalid(
                    "medium.density.scale",
                    g.scale,
                    "overflows the grid's values to infinity",
                ));
            }
            Ok(Density::Grid(Arc::new(grid)))
        }
        DensityDesc::Vdb(v) => Ok(Density::Sparse(super::vdb::load(v, assets)?.grid)),
        DensityDesc::Smoke(_) => {
            Err(SceneError::invalid("medium.density", "smoke", "smoke densities are not wired to the renderer yet"))
        }
    }
}
