//! The moving blob of the motion-blur tests (`tests/render/motion_blur.rs`,
//! `tests/gpu/gpu_motion_blur.rs`), written with volscope's own writer: a 24^3
//! `density` (a Gaussian blob of radius 0.12 at the centre of [-1, 1]^3, every
//! voxel active so that the default volume is the whole box) and a `velocity`
//! over a larger 40^3 index box (8 voxels beyond the density's on every side,
//! so that the trilinear blend toward the background never reaches the
//! volume), and the scene that shows it.

use glam::{DVec3, IVec3, UVec3, Vec3};
use std::path::{Path, PathBuf};
use volscope::vdb::GridClass;
use volscope::vdb::write::{
    DenseVoxels, GridToWrite, WriteOptions, cell_centred_transform, sparse_from_dense, write_vdb,
};

/// Voxels of the density per axis.
pub const RES: u32 = 24;
/// World units per second along +x: over a 0.5-frame shutter at 24 fps the
/// blob moves 0.5 units, four times its radius.
pub const SPEED: f32 = 24.0;
/// The shutter the tests blur with, frames.
pub const SHUTTER: f32 = 0.5;
/// `animation.fps`'s default.
pub const FPS: f32 = 24.0;
/// The image's width and height, pixels.
pub const SIZE: u32 = 40;

/// The velocity at voxel centre `p` (world) of the field a file holds.
pub type VelocityFn = fn(Vec3) -> Vec3;

/// A constant velocity along +x.
pub fn constant(_: Vec3) -> Vec3 {
    Vec3::new(SPEED, 0.0, 0.0)
}

/// Linear in x (what a staggered grid must be read right for: a half-voxel
/// shift is a speed error of 4 * SPEED * h / 2).
pub fn linear(p: Vec3) -> Vec3 {
    Vec3::new(SPEED + 4.0 * SPEED * p.x, -0.5 * SPEED, 0.0)
}

/// Writes `name` in `dir`: the blob and a velocity grid of `field`, stored
/// staggered (component c at the voxel's -c face) or cell-centred.
pub fn write_file(dir: &Path, name: &str, field: VelocityFn, staggered: bool) -> PathBuf {
    write_file_active_above(dir, name, field, staggered, None)
}

/// [`write_file`] with only the density's voxels above `min_density` active
/// (so that the grid's own box, the default volume, hugs the blob); every
/// voxel when `None`.
pub fn write_file_active_above(
    dir: &Path,
    name: &str,
    field: VelocityFn,
    staggered: bool,
    min_density: Option<f32>,
) -> PathBuf {
    let xf = cell_centred_transform(DVec3::splat(-1.0), DVec3::splat(1.0), UVec3::splat(RES));
    let centre = |i: IVec3| (xf.index_to_world(i.as_dvec3())).as_vec3();
    let n = (RES * RES * RES) as usize;
    let mut d = Vec::with_capacity(n);
    for z in 0..RES as i32 {
        for y in 0..RES as i32 {
            for x in 0..RES as i32 {
                let r2 = centre(IVec3::new(x, y, z)).length_squared();
                d.push((-r2 / (2.0 * 0.12 * 0.12)).exp());
            }
        }
    }
    let density = DenseVoxels { origin: IVec3::ZERO, dims: UVec3::splat(RES), values: d };
    let all: Vec<bool> = density.values.iter().map(|&d| min_density.is_none_or(|m| d > m)).collect();
    let vres = RES + 16;
    let mut v = Vec::with_capacity((vres * vres * vres) as usize);
    let h = xf.scale.as_vec3();
    for z in -8..(RES as i32 + 8) {
        for y in -8..(RES as i32 + 8) {
            for x in -8..(RES as i32 + 8) {
                let c = centre(IVec3::new(x, y, z));
                let value = if staggered {
                    // Component c at the -c face centre.
                    let at = |axis: Vec3| field(c - 0.5 * h * axis);
                    [at(Vec3::X).x, at(Vec3::Y).y, at(Vec3::Z).z]
                } else {
                    field(c).to_array()
                };
                v.push(value);
            }
        }
    }
    let velocity = DenseVoxels { origin: IVec3::splat(-8), dims: UVec3::splat(vres), values: v };
    let vmask = vec![true; velocity.values.len()];
    let vel = GridToWrite::velocity("velocity", xf, sparse_from_dense(&velocity, [0.0; 3], Some(&vmask)).unwrap());
    let vel = if staggered { GridToWrite { class: GridClass::Staggered, ..vel } } else { vel };
    let grids =
        vec![GridToWrite::fog_volume("density", xf, sparse_from_dense(&density, 0.0, Some(&all)).unwrap()), vel];
    let path = dir.join(name);
    write_vdb(&path, &grids, WriteOptions { overwrite: true, ..Default::default() }).unwrap();
    path
}

/// An absorbing blob in front of a white background, seen by the canonical
/// camera: each pixel is exp(-tau), deterministic at every time (no jitter
/// along the ray or in the pixel), so the only randomness is the time.
pub fn scene_text(path: &Path, integrator: &str, extra: &str) -> String {
    format!(
        "background = [1, 1, 1]\n\
         [volume]\nshape = \"box\"\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n\
         [medium]\nsigma_a = 4.0\nsigma_s = 0.0\n\
         density = {{ kind = \"vdb\", path = {path:?}{extra} }}\n\
         [light]\nirradiance = [0, 0, 0]\n\
         [render]\nintegrator = \"{integrator}\"\nsteps = 96\njitter = false\npixel_jitter = false\n\
         sampler = \"independent\"\n",
        path = path.display().to_string()
    )
}
