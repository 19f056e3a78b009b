//! One frame of a smoke simulation written as OpenVDB (`volscope simulate`, the
//! playback benchmark's sequence): the scene conventions' simulation output.
//!
//! How it works: the float grids `density` and `temperature` (kelvin, the
//! ambient temperature as background) and the vec3 grid `velocity` (world units
//! per second at the cell centres), all active where the density is at least
//! `min_density` and not zero (below it the density is written as 0), placed by
//! the transform that puts voxel (i, j, k)'s centre at cell (i, j, k)'s centre.

use crate::smoke::Smoke;
use crate::vdb::write::{
    DenseVoxels, GridToWrite, VdbWriteError, WriteOptions, cell_centred_transform, sparse_from_dense, write_vdb,
};
use glam::{IVec3, Vec3};
use std::path::Path;

/// Writes `sim`'s current state, in the box `min`..`max`, to `path`.
pub fn write_smoke_frame(
    sim: &Smoke,
    min: Vec3,
    max: Vec3,
    path: &Path,
    options: WriteOptions,
    min_density: f32,
) -> Result<(), VdbWriteError> {
    let res = sim.resolution();
    let transform = cell_centred_transform(min.as_dvec3(), max.as_dvec3(), res);
    let active: Vec<bool> = sim.density().iter().map(|&d| d != 0.0 && d >= min_density).collect();
    let kept: Vec<f32> = sim.density().iter().zip(&active).map(|(&d, &on)| if on { d } else { 0.0 }).collect();
    let dense = |values: Vec<f32>| DenseVoxels { origin: IVec3::ZERO, dims: res, values };
    let density = sparse_from_dense(&dense(kept), 0.0, Some(&active))?;
    let ambient = sim.desc().ambient_temperature_k as f32;
    let temperature = sparse_from_dense(&dense(sim.temperature().to_vec()), ambient, Some(&active))?;
    let v = DenseVoxels { origin: IVec3::ZERO, dims: res, values: sim.velocity_at_centres() };
    let velocity = sparse_from_dense(&v, [0.0; 3], Some(&active))?;
    let grids = [
        GridToWrite::fog_volume("density", transform, density),
        GridToWrite::fog_volume("temperature", transform, temperature),
        GridToWrite::velocity("velocity", transform, velocity),
    ];
    write_vdb(path, &grids, options)
}
