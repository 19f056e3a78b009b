//! A chunk of sample points, structure-of-arrays, and whether this CPU has the
//! vector instructions that look their densities up together.
//!
//! How it works: the forward ray march takes its samples [`CHUNK`] at a time
//! (`integrator::march`): first every position of the chunk, then every
//! density ([`crate::density::DensityField::density_chunk`]), then the light
//! toward each, then the rest of each subsegment in order. The positions are
//! stored one array per axis so that a field with a vector path (the voxel
//! grid, [`crate::density::Grid::lookup_chunk`]) loads eight coordinates with
//! one instruction. Every vector path computes exactly the scalar path's
//! arithmetic, operation for operation, so the images do not depend on which
//! one ran; tests hold them to that.
//!
//! [`avx2`] is checked at run time, once, so one binary runs on every x86-64
//! CPU and uses AVX2 where the CPU has it (every x86-64 CPU since 2015); other
//! architectures take the scalar path.

use glam::Vec3;

/// Samples per chunk: two eight-lane vectors. Large enough that a chunk's
/// lookups, which depend neither on one another nor on the march's running
/// sums, overlap in the CPU; small enough that a chunk cut short by
/// termination wastes little.
pub const CHUNK: usize = 16;

/// [`CHUNK`] points, one array per axis; entries past a short chunk's length
/// are finite (they are looked up and ignored).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointChunk {
    /// x of each point (world).
    pub x: [f32; CHUNK],
    /// y of each point (world).
    pub y: [f32; CHUNK],
    /// z of each point (world).
    pub z: [f32; CHUNK],
}

impl Default for PointChunk {
    fn default() -> Self {
        Self { x: [0.0; CHUNK], y: [0.0; CHUNK], z: [0.0; CHUNK] }
    }
}

impl PointChunk {
    /// Point `k`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> Vec3 {
        Vec3::new(self.x[k], self.y[k], self.z[k])
    }

    /// Sets point `k`.
    #[inline(always)]
    pub fn set(&mut self, k: usize, p: Vec3) {
        self.x[k] = p.x;
        self.y[k] = p.y;
        self.z[k] = p.z;
    }

    /// `f` of each of the first `len` points, into `out` (the rest untouched):
    /// the one-point-at-a-time path of a chunk.
    #[inline(always)]
    pub fn map_into(&self, len: usize, out: &mut [f32; CHUNK], f: impl Fn(Vec3) -> f32) {
        for (k, v) in out.iter_mut().enumerate().take(len) {
            *v = f(self.get(k));
        }
    }
}

/// Whether this CPU runs AVX2 (detected once, then a cached load); false off
/// x86-64.
#[inline]
pub fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
