//! The velocity field of a scene with motion blur (`render.shutter` > 0): the
//! density file's vector grid named `velocity`, else `vel`, placed like the
//! density, and the [`Motion`] the integrators read.
//!
//! How it works: `render.shutter` is checked (finite, in [0, 1]); at 0 there
//! is no motion and nothing is read. Above 0 the density must be a vdb (or a
//! frame of a vdb sequence): its file is opened again (the density's read
//! keeps no file), the first of [`VELOCITY_GRID_NAMES`] that is a vector grid
//! is read, and [`VelocityField::from_vdb`] places it by the density's
//! placement. A file without one is refused naming `render.shutter` and every
//! grid the file has. A smoke simulation's in-memory velocity is not used
//! (its scenes are refused the same way): a simulation written with
//! `volscope simulate` has its `velocity` in every frame file.

use super::vdb::VdbDensity;
use crate::assets::AssetSource;
use crate::density::velocity::{VELOCITY_GRID_NAMES, VelocityField};
use crate::error::SceneError;
use crate::medium::motion::Motion;
use std::sync::Arc;

/// `render.shutter` checked: finite and in [0, 1] (a fraction of a frame).
pub(super) fn shutter(value: f64) -> Result<f32, SceneError> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value as f32)
    } else {
        Err(SceneError::invalid("render.shutter", value, "must be in [0, 1] (a fraction of a frame)"))
    }
}

/// The velocity field of `density`'s file, placed like the density.
pub(super) fn load_velocity(density: &VdbDensity, assets: &AssetSource) -> Result<VelocityField, SceneError> {
    let (path, file) = crate::assets::load_vdb(assets, &density.scene_path, "medium.density.path")?;
    let is_vector = |name: &str| file.grids().iter().any(|g| g.name == name && g.vec3_kind().is_some());
    let Some(name) = VELOCITY_GRID_NAMES.into_iter().find(|n| is_vector(n)) else {
        let grids: Vec<String> = file.grids().iter().map(|g| format!("{:?} ({})", g.name, g.type_name)).collect();
        return Err(SceneError::invalid(
            "render.shutter",
            "> 0",
            format!(
                "motion blur needs a vector grid named \"velocity\" or \"vel\" in {}; it has {}",
                path.display(),
                if grids.is_empty() { "no grids".to_owned() } else { grids.join(", ") }
            ),
        ));
    };
    let grid = file.read_vec3_grid(name).map_err(|source| SceneError::Vdb {
        key: "render.shutter",
        path: path.clone(),
        source,
    })?;
    let field =
        VelocityField::from_vdb(&grid, &density.placement).map_err(|source| SceneError::Sparse { path, source })?;
    if !field.max_speed().is_finite() {
        return Err(SceneError::invalid("render.shutter", name, "the velocity grid's speed overflows f32"));
    }
    Ok(field)
}

/// The [`Motion`] of a scene: none at shutter 0 or without a vdb density
/// (refused: there is no velocity to read), else the field of `velocity`
/// over `shutter / fps` seconds.
pub(super) fn motion(
    shutter_frames: f32,
    fps: f64,
    velocity: Option<Arc<VelocityField>>,
) -> Result<Option<Motion>, SceneError> {
    if shutter_frames == 0.0 {
        return Ok(None);
    }
    let Some(velocity) = velocity else {
        return Err(SceneError::invalid(
            "render.shutter",
            shutter_frames,
            "motion blur reads the velocity grid of a vdb density; this density has none",
        ));
    };
    Ok(Some(Motion { velocity, shutter_secs: (shutter_frames as f64 / fps) as f32 }))
}
