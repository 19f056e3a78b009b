//! The velocity field of a vdb density's file: the vector grid named
//! `velocity`, else `vel`, placed like the density; the [`Motion`] the
//! integrators read with motion blur (`render.shutter` > 0), and the
//! [`LazyVelocity`] the ray probe reads without it.
//!
//! How it works: `render.shutter` is checked (finite, in [0, 1]). Every vdb
//! density (or frame of a vdb sequence) gets a [`LazyVelocity`], which holds
//! only where the file is and how the density is placed, and reads nothing
//! until asked: at shutter 0 only the probe asks (to show the speed along the
//! ray), so a scene that never probes never reads its velocity. Above 0 the
//! build asks at once, and a read that fails is an error. A read opens the
//! file again (the density's read keeps no file), reads its velocity grid
//! ([`velocity_grid_name`]), and [`VelocityField::from_vdb`] places it by the
//! density's placement. A file without one is refused naming
//! `render.shutter` and every grid the file has. The values are multiplied
//! by `render.velocity_scale` (the file's unit: Blender's is not per second).
//! A smoke simulation's in-memory velocity is not used (its scenes are
//! refused the same way): a simulation written with `volscope simulate` has
//! its `velocity` in every frame file.

use super::vdb::VdbDensity;
use crate::assets::AssetSource;
use crate::density::Placement;
use crate::density::velocity::{VelocityField, velocity_grid_name};
use crate::error::SceneError;
use crate::medium::motion::Motion;
use std::sync::{Arc, OnceLock};

/// A vdb density's velocity field, read on first use and then shared by
/// every clone (the bake cache hands the same one to each build of the same
/// file).
#[derive(Clone, Debug)]
pub struct LazyVelocity {
    /// The density's file as the scene names it.
    scene_path: String,
    /// How the density is placed (the velocity's vectors turn with it).
    placement: Placement,
    /// `render.velocity_scale`: the file's unit in its world units per second.
    scale: f32,
    /// Where the scene's assets come from.
    assets: AssetSource,
    /// The field once read; `None` inside: the file has no readable velocity.
    field: Arc<OnceLock<Option<Arc<VelocityField>>>>,
}

impl LazyVelocity {
    /// The velocity of `density`'s file, its values times `scale`, not read yet.
    pub(super) fn new(density: &VdbDensity, assets: &AssetSource, scale: f32) -> Self {
        Self {
            scene_path: density.scene_path.clone(),
            placement: density.placement,
            scale,
            assets: assets.clone(),
            field: Arc::new(OnceLock::new()),
        }
    }

    /// The field, read now if it was not: `None` when the file has no vector
    /// grid named `velocity` or `vel`, or it cannot be read (what the probe
    /// shows as no speed; motion blur reports why through [`Self::load`]).
    pub fn get(&self) -> Option<&Arc<VelocityField>> {
        self.field.get_or_init(|| self.read().ok().map(Arc::new)).as_ref()
    }

    /// Whether the file has been read (by [`Self::get`] or the build).
    pub fn is_read(&self) -> bool {
        self.field.get().is_some()
    }

    /// The field, or the error that says why the file has none (naming
    /// `render.shutter`, which asked for it).
    pub(super) fn load(&self) -> Result<Arc<VelocityField>, SceneError> {
        if let Some(Some(field)) = self.field.get() {
            return Ok(field.clone());
        }
        let field = Arc::new(self.read()?);
        // Another thread may have read it meanwhile: keep whichever came first.
        let _ = self.field.set(Some(field.clone()));
        Ok(field)
    }

    fn read(&self) -> Result<VelocityField, SceneError> {
        load_velocity(&self.scene_path, &self.placement, self.scale, &self.assets)
    }
}

/// `render.shutter` checked: finite and in [0, 1] (a fraction of a frame).
pub(super) fn shutter(value: f64) -> Result<f32, SceneError> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value as f32)
    } else {
        Err(SceneError::invalid("render.shutter", value, "must be in [0, 1] (a fraction of a frame)"))
    }
}

/// The velocity field of the file `scene_path`, its values times `scale`,
/// placed by the density's `placement`.
fn load_velocity(
    scene_path: &str,
    placement: &Placement,
    scale: f32,
    assets: &AssetSource,
) -> Result<VelocityField, SceneError> {
    let (path, file) = crate::assets::load_vdb(assets, scene_path, "medium.density.path")?;
    let Some(name) = velocity_grid_name(file.grids()) else {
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
        VelocityField::from_vdb(&grid, placement, scale).map_err(|source| SceneError::Sparse { path, source })?;
    if !field.max_speed().is_finite() {
        return Err(SceneError::invalid(
            "render.shutter",
            name,
            "the velocity grid holds an infinite component, or its speed times render.velocity_scale overflows f32",
        ));
    }
    Ok(field)
}

/// The [`Motion`] of a scene: none at shutter 0 or without a vdb density
/// (refused: there is no velocity to read), else the field of `velocity`,
/// read now, over `shutter / fps` seconds.
pub(super) fn motion(
    shutter_frames: f32,
    fps: f64,
    velocity: Option<&LazyVelocity>,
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
    Ok(Some(Motion { velocity: velocity.load()?, shutter_secs: (shutter_frames as f64 / fps) as f32 }))
}
