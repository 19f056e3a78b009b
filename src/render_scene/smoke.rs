//! A smoke density (`medium.density = { kind = "smoke", ... }`): the solver
//! stepped to the frame the scene shows, its density and temperature turned into
//! the sparse grids the renderers already draw (the density path and blackbody
//! emission of OpenVDB files, on both backends).
//!
//! How it works: frame n is the solver's state after n steps of `dt_secs`
//! (`animation.frame`, default `animation.first`, default 1). The solver lives in
//! the [`BakeCache`], shared by its clones: a build at a later frame steps it
//! on from where it is, a build at an earlier frame, or with other smoke keys or
//! another box, starts it again from rest (the solver is deterministic, so frame n
//! is the same whichever way it was reached). The density becomes a
//! [`SparseGrid`] whose voxel centres are the cells' centres; its active voxels
//! are the cells whose density is not zero. The temperature grid (kelvin) has
//! the ambient temperature as its background and the density's active voxels:
//! emission is sigma_a d Le(T), so where there is no smoke its temperature does
//! not matter. Both are rebuilt per frame, as are the majorant grid and the light
//! bake (the caches key them by frame).

use super::BakeCache;
use crate::density::SparseGrid;
use crate::emission::Emission;
use crate::error::SceneError;
use crate::scene::{EmissionDesc, Scene, SmokeDesc};
use crate::shape::Shape;
use crate::smoke::{Smoke, StepStats};
use crate::vdb::write::{DenseVoxels, cell_centred_transform, sparse_from_dense};
use glam::{IVec3, Vec3};
use std::sync::{Arc, Mutex};

/// The grid name a smoke's blackbody emission reads.
pub const TEMPERATURE_GRID: &str = "temperature";

/// The frame of a smoke simulation a build shows.
#[derive(Clone, Debug)]
pub struct SmokeFrame {
    /// The solver steps taken (the frame number).
    pub step: u64,
    /// The density, placed in the box.
    pub density: Arc<SparseGrid>,
    /// The temperature, kelvin.
    pub temperature: Arc<SparseGrid>,
    /// The last step's timings and projection result (none at frame 0).
    pub last_step: Option<StepStats>,
    /// Bytes of the solver's buffers.
    pub solver_bytes: usize,
}

/// The solver kept between builds, with the frame last made from it.
#[derive(Debug)]
pub(super) struct SmokeRun {
    key: String,
    sim: Smoke,
    last_step: Option<StepStats>,
    shown: Option<SmokeFrame>,
}

/// A handle to the cached solver, shared by the cache's clones.
pub(super) type SmokeSlot = Arc<Mutex<Option<SmokeRun>>>;

/// The frame `scene` shows of its smoke `desc`, in the box `shape`.
pub fn smoke_frame(
    scene: &Scene,
    desc: &SmokeDesc,
    shape: Shape,
    cache: &mut BakeCache,
) -> Result<SmokeFrame, SceneError> {
    let Shape::Box { min, max } = shape else {
        return Err(SceneError::invalid(
            "volume.shape",
            "sphere",
            "a smoke simulation fills a box: give volume.shape = \"box\" with volume.min and volume.max",
        ));
    };
    desc.validate(min.as_dvec3().to_array(), max.as_dvec3().to_array())?;
    let timeline = crate::sequence::Timeline::simulation(&scene.animation)?;
    let frame = timeline.frame_of(&scene.animation)?;
    let target = u64::try_from(frame).map_err(|_| SceneError::invalid("animation.frame", frame, "must be >= 0"))?;
    let key = format!("{desc:?} {min} {max}");
    let slot = cache.smoke_slot();
    let mut guard = slot.lock().unwrap_or_else(|p| p.into_inner());
    let reusable = guard.as_ref().is_some_and(|run| run.key == key && run.sim.steps() <= target);
    let run = match guard.as_mut() {
        Some(run) if reusable => run,
        _ => guard.insert(SmokeRun { key, sim: Smoke::new(desc, min, max)?, last_step: None, shown: None }),
    };
    if let Some(shown) = run.shown.as_ref().filter(|s| s.step == target) {
        return Ok(shown.clone());
    }
    while run.sim.steps() < target {
        run.last_step = Some(run.sim.step());
    }
    let shown = frame_of(&run.sim, desc, min, max, run.last_step)?;
    run.shown = Some(shown.clone());
    Ok(shown)
}

/// The sparse density and temperature of `sim`'s current state.
fn frame_of(
    sim: &Smoke,
    desc: &SmokeDesc,
    min: Vec3,
    max: Vec3,
    last_step: Option<StepStats>,
) -> Result<SmokeFrame, SceneError> {
    let res = sim.resolution();
    let transform = cell_centred_transform(min.as_dvec3(), max.as_dvec3(), res);
    let sparse = |values: &[f32], background: f32, mask: Option<&[bool]>| -> Result<SparseGrid, SceneError> {
        let dense = DenseVoxels { origin: IVec3::ZERO, dims: res, values: values.to_vec() };
        let tree = sparse_from_dense(&dense, background, mask)
            .map_err(|e| SceneError::invalid("medium.density", "smoke", e.to_string()))?;
        SparseGrid::from_tree(&tree, transform)
            .map_err(|source| SceneError::Sparse { path: "smoke simulation".into(), source })
    };
    let active: Vec<bool> = sim.density().iter().map(|&d| d != 0.0).collect();
    let density = sparse(sim.density(), 0.0, Some(&active))?;
    let ambient = desc.ambient_temperature_k as f32;
    let temperature = sparse(sim.temperature(), ambient, Some(&active))?;
    Ok(SmokeFrame {
        step: sim.steps(),
        density: Arc::new(density),
        temperature: Arc::new(temperature),
        last_step,
        solver_bytes: sim.bytes(),
    })
}

/// The emission a smoke's `desc` asks for: blackbody from its temperature
/// (kelvin, so `scale = 1`, `offset = 0` by default).
pub fn smoke_emission(desc: &EmissionDesc, frame: &SmokeFrame) -> Result<Emission, SceneError> {
    let EmissionDesc::Blackbody(b) = desc else {
        return Err(SceneError::invalid(
            "medium.emission.kind",
            "grid_scale",
            "a smoke simulation emits by blackbody from its temperature: kind = \"blackbody\"",
        ));
    };
    if b.grid != TEMPERATURE_GRID || b.path.is_some() {
        return Err(SceneError::invalid(
            "medium.emission.grid",
            &b.grid,
            "a smoke simulation has the grids \"density\" and \"temperature\" (kelvin), and no file",
        ));
    }
    let finite = |key: &str, v: f64| {
        if v.is_finite() && v.abs() <= crate::limits::MAX_VALUE {
            Ok(v as f32)
        } else {
            Err(SceneError::invalid(key, v, "must be finite"))
        }
    };
    let (scale, offset) = (finite("medium.emission.scale", b.scale)?, finite("medium.emission.offset", b.offset)?);
    let intensity = finite("medium.emission.intensity", b.intensity)?;
    if intensity < 0.0 {
        return Err(SceneError::invalid("medium.emission.intensity", b.intensity, "must be >= 0"));
    }
    let t = &frame.temperature;
    let t_max = ((t.max_value().max(t.background()) - offset) * scale).max(-offset * scale);
    let table = Arc::new(crate::blackbody::BlackbodyTable::new(t_max));
    Ok(Emission::Blackbody { temperature: t.clone(), scale, offset, intensity, table })
}
