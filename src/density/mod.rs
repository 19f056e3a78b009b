//! Density fields d(x) >= 0 that scale sigma_a and sigma_s at every point.
//!
//! How it works: each field is its own type implementing [`DensityField`], so the
//! integrator is compiled once per field and a constant density costs no lookup at
//! all. [`Density`] is the run-time choice a scene makes; it also implements the
//! trait (by matching), for callers that take a field chosen at run time (the ray
//! probe's fine curve); the marcher dispatches to the concrete types instead.
//! [`optical_depth`] is the one routine that integrates a field along a ray: the
//! marched light, the light bake and the ray probe all call it.

pub mod chunk;
mod grid;
#[cfg(target_arch = "x86_64")]
mod grid_avx2;
mod noise;
mod sparse;
pub mod velocity;
pub mod vol_file;

pub use grid::Grid;
pub use noise::{NoiseDensity, smoothstep};
pub use sparse::{Placement, SparseError, SparseGrid, SparseStats, rotation_xyz_deg};

use crate::camera::Ray;
use crate::limits::MAX_DENSITY;
use crate::rng::Stream;
use chunk::{CHUNK, PointChunk};
use glam::Vec3;
use std::sync::Arc;

/// A density field, evaluated at world positions inside the volume.
pub trait DensityField: Sync {
    /// True when the density is the same everywhere inside the volume, so that
    /// per-subsegment attenuation can be computed once per ray.
    const CONSTANT: bool = false;

    /// Density at `p` (world); finite and >= 0.
    fn density(&self, p: Vec3) -> f32;

    /// The point whose stored values a lookup at `p` reads: `p` itself, or
    /// under motion blur the point the medium moved from
    /// ([`crate::medium::motion::Moved`]). Emission lookups go through it so
    /// that they move with the density.
    #[inline(always)]
    fn read_point(&self, p: Vec3) -> Vec3 {
        p
    }

    /// [`Self::density`] at the first `len` points of a chunk, the same values
    /// (entries from `len` on are left unspecified: a vector path computes
    /// them for nothing, the scalar one not at all); a field with a vector path
    /// overrides it.
    #[inline]
    fn density_chunk(&self, points: &PointChunk, len: usize, out: &mut [f32; CHUNK]) {
        points.map_into(len, out, |p| self.density(p));
    }
}

/// A constant density: no lookup, the value is folded into the coefficients.
#[derive(Clone, Copy, Debug)]
pub struct ConstantDensity(pub f32);

impl DensityField for ConstantDensity {
    const CONSTANT: bool = true;

    #[inline(always)]
    fn density(&self, _p: Vec3) -> f32 {
        self.0
    }
}

impl DensityField for SparseGrid {
    #[inline]
    fn density(&self, p: Vec3) -> f32 {
        self.lookup(p)
    }
}

impl DensityField for Grid {
    #[inline]
    fn density(&self, p: Vec3) -> f32 {
        self.lookup(p)
    }

    #[inline]
    fn density_chunk(&self, points: &PointChunk, len: usize, out: &mut [f32; CHUNK]) {
        self.lookup_chunk(points, len, out);
    }
}

/// The density a scene asks for.
#[derive(Clone, Debug)]
pub enum Density {
    /// Homogeneous medium.
    Constant(f32),
    /// Procedural noise, evaluated directly.
    Noise(Arc<NoiseDensity>),
    /// A voxel grid (from a file, or baked from noise).
    Grid(Arc<Grid>),
    /// A sparse grid of bricks (an OpenVDB file).
    Sparse(Arc<SparseGrid>),
}

impl Density {
    /// True for a homogeneous medium.
    pub fn is_constant(&self) -> bool {
        matches!(self, Density::Constant(_))
    }
}

impl DensityField for Density {
    #[inline]
    fn density(&self, p: Vec3) -> f32 {
        match self {
            Density::Constant(d) => *d,
            Density::Noise(n) => n.density(p),
            Density::Grid(g) => g.lookup(p),
            Density::Sparse(g) => g.lookup(p),
        }
    }

    /// A grid's vector path through the run-time choice too (the light bake,
    /// the ray probe and the lessons integrate through it).
    #[inline]
    fn density_chunk(&self, points: &PointChunk, len: usize, out: &mut [f32; CHUNK]) {
        match self {
            Density::Grid(g) => g.lookup_chunk(points, len, out),
            _ => points.map_into(len, out, |p| self.density(p)),
        }
    }
}

/// The voxels per axis [`bake_grid`] gives the box `min`..`max` with
/// `res_longest` voxels on its longest axis (at least 2 per axis), so a caller
/// can check a size before allocating it.
pub fn bake_resolution(min: Vec3, max: Vec3, res_longest: u32) -> glam::UVec3 {
    grid::resolution_for(min, max, res_longest)
}

/// Samples `field` at the voxel centres of a grid over [`min`, `max`] with
/// `res_longest` cells along the longest axis (at least 2 on every axis), in
/// parallel. This is how a procedural density is baked.
pub fn bake_grid(field: &(impl DensityField + ?Sized), min: Vec3, max: Vec3, res_longest: u32) -> Grid {
    let res = bake_resolution(min, max, res_longest);
    Grid::from_fn(res, min, max, |p| field.density(p))
}

/// The optical depth per unit extinction, the integral of d along `ray` over
/// [t0, t1], by `steps` equal subsegments, each sampled at the `jitter`
/// stream's number j in [0, 1) of subsegment j, or at its midpoint without a
/// stream. 0 for no steps or an empty interval.
///
/// The samples are taken [`CHUNK`] at a time (their numbers, positions and
/// densities, [`DensityField::density_chunk`]) and summed in order, so a grid
/// looks them up eight at a time and the sum is the one-by-one sum.
#[inline]
pub fn optical_depth(
    density: &(impl DensityField + ?Sized),
    ray: &Ray,
    t0: f32,
    t1: f32,
    steps: u32,
    jitter: Option<&Stream>,
) -> f32 {
    // `t1 <= t0` or a NaN bound: nothing to integrate.
    if steps == 0 || t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
        return 0.0;
    }
    let dl = (t1 - t0) / steps as f32;
    let mut depth = 0.0f32;
    let mut offsets = [0.5f32; CHUNK];
    let mut points = PointChunk::default();
    let mut densities = [0.0f32; CHUNK];
    let mut j0 = 0;
    while j0 < steps {
        let len = (steps - j0).min(CHUNK as u32) as usize;
        if let Some(stream) = jitter {
            stream.get_chunk(j0, &mut offsets);
        }
        for (k, &u) in offsets.iter().enumerate().take(len) {
            points.set(k, ray.at(t0 + ((j0 + k as u32) as f32 + u) * dl));
        }
        density.density_chunk(&points, len, &mut densities);
        for d in &densities[..len] {
            depth += d.min(MAX_DENSITY);
        }
        j0 += len as u32;
    }
    // depth * dl <= 1e6 steps * 1e24 * 1e6 units: finite; times sigma <= 1e12 may
    // overflow to +inf, which exp maps to 0. Clamping first keeps 0 * inf away.
    (depth * dl).min(MAX_DENSITY)
}
