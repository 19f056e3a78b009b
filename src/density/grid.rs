//! A voxel grid of densities filling an axis-aligned box, with the conventions'
//! lookup: values at cell centres, trilinear between them, clamped to the edge
//! voxel out to the box faces, zero outside the box.
//!
//! How it works: a world point maps to continuous voxel coordinates
//! `g = (p - min) / cell - 0.5`, where integer g are cell centres. g is clamped to
//! [0, res - 1] per axis (the clamp-to-edge rule), split into a base index and a
//! fraction, and the eight neighbours are blended. Data are x fastest, then y, then z.

use glam::{UVec3, Vec3};
use rayon::prelude::*;

/// A density grid in a world-space box.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    res: UVec3,
    data: Vec<f32>,
    min: Vec3,
    max: Vec3,
    /// res / (max - min): voxels per unit length on each axis.
    voxels_per_unit: Vec3,
}

/// Per-axis resolution with `res_longest` cells on the longest axis.
pub(crate) fn resolution_for(min: Vec3, max: Vec3, res_longest: u32) -> UVec3 {
    let extent = max - min;
    let longest = extent.max_element();
    let r = |e: f32| ((res_longest as f32 * e / longest).round() as u32).max(2);
    UVec3::new(r(extent.x), r(extent.y), r(extent.z))
}

impl Grid {
    /// A grid from data laid out x fastest; `data.len()` must be the voxel count.
    pub fn new(res: UVec3, data: Vec<f32>, min: Vec3, max: Vec3) -> Option<Self> {
        let count = res.x as usize * res.y as usize * res.z as usize;
        if count == 0 || data.len() != count || !(max.cmpgt(min).all()) {
            return None;
        }
        Some(Self { res, data, min, max, voxels_per_unit: res.as_vec3() / (max - min) })
    }

    /// A grid whose voxel values are `f(voxel centre)`, computed in parallel over z slices.
    pub fn from_fn(res: UVec3, min: Vec3, max: Vec3, f: impl Fn(Vec3) -> f32 + Sync) -> Self {
        let cell = (max - min) / res.as_vec3();
        let slice = res.x as usize * res.y as usize;
        let mut data = vec![0.0f32; slice * res.z as usize];
        data.par_chunks_mut(slice).enumerate().for_each(|(z, out)| {
            for y in 0..res.y as usize {
                for x in 0..res.x as usize {
                    let p = min + (Vec3::new(x as f32, y as f32, z as f32) + 0.5) * cell;
                    out[y * res.x as usize + x] = f(p);
                }
            }
        });
        Self { res, data, min, max, voxels_per_unit: res.as_vec3() / (max - min) }
    }

    /// Voxels per axis.
    pub fn resolution(&self) -> UVec3 {
        self.res
    }

    /// The box the grid fills.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (self.min, self.max)
    }

    /// Voxels per unit length on each axis, res / (max - min): what the lookup
    /// scales by (the GPU backend uploads this same value).
    pub fn voxels_per_unit(&self) -> Vec3 {
        self.voxels_per_unit
    }

    /// The voxel values, x fastest.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// The same values placed in another box.
    pub fn placed_in(mut self, min: Vec3, max: Vec3) -> Option<Self> {
        if !max.cmpgt(min).all() {
            return None;
        }
        self.min = min;
        self.max = max;
        self.voxels_per_unit = self.res.as_vec3() / (max - min);
        Some(self)
    }

    /// Multiplies every value by `s`.
    pub fn scaled(mut self, s: f32) -> Self {
        if s != 1.0 {
            self.data.iter_mut().for_each(|v| *v *= s);
        }
        self
    }

    /// Largest value.
    pub fn max_value(&self) -> f32 {
        self.data.iter().copied().fold(0.0, f32::max)
    }

    /// The value of voxel (x, y, z).
    #[inline]
    pub fn voxel(&self, x: u32, y: u32, z: u32) -> f32 {
        self.data[((z * self.res.y + y) * self.res.x + x) as usize]
    }

    /// Trilinear, cell-centred lookup at world point `p`; 0 outside the box.
    #[inline]
    pub fn lookup(&self, p: Vec3) -> f32 {
        if p.cmplt(self.min).any() || p.cmpgt(self.max).any() {
            return 0.0;
        }
        let hi = (self.res - 1).as_vec3();
        let g = ((p - self.min) * self.voxels_per_unit - 0.5).clamp(Vec3::ZERO, hi);
        // g >= 0 after the clamp, so truncation is the floor (and compiles to a
        // conversion, where `floor` is a libm call without SSE4.1).
        let base = g.as_uvec3().min(self.res - 1);
        let f = g - base.as_vec3();
        let next = (base + 1).min(self.res - 1);
        let (rx, rxy) = (self.res.x as usize, self.res.x as usize * self.res.y as usize);
        let idx = |x: u32, y: u32, z: u32| z as usize * rxy + y as usize * rx + x as usize;
        let d = &self.data;
        let c00 = lerp(d[idx(base.x, base.y, base.z)], d[idx(next.x, base.y, base.z)], f.x);
        let c10 = lerp(d[idx(base.x, next.y, base.z)], d[idx(next.x, next.y, base.z)], f.x);
        let c01 = lerp(d[idx(base.x, base.y, next.z)], d[idx(next.x, base.y, next.z)], f.x);
        let c11 = lerp(d[idx(base.x, next.y, next.z)], d[idx(next.x, next.y, next.z)], f.x);
        lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z)
    }
}

#[inline(always)]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 4 x 3 x 2 grid over [0,4] x [0,3] x [0,2] (unit cells) with value x + 10 y + 100 z.
    fn ramp() -> Grid {
        let res = UVec3::new(4, 3, 2);
        let mut data = Vec::new();
        for z in 0..2 {
            for y in 0..3 {
                for x in 0..4 {
                    data.push((x + 10 * y + 100 * z) as f32);
                }
            }
        }
        Grid::new(res, data, Vec3::ZERO, Vec3::new(4.0, 3.0, 2.0)).unwrap()
    }

    #[test]
    fn exact_at_cell_centres() {
        let g = ramp();
        for (x, y, z) in [(0, 0, 0), (3, 2, 1), (1, 2, 0), (2, 1, 1)] {
            let p = Vec3::new(x as f32 + 0.5, y as f32 + 0.5, z as f32 + 0.5);
            assert_eq!(g.lookup(p), g.voxel(x, y, z), "{p}");
        }
    }

    #[test]
    fn linear_between_centres() {
        let g = ramp();
        // Halfway between centres x=1 and x=2, y between 0 and 1 at a quarter.
        let v = g.lookup(Vec3::new(2.0, 0.75, 0.5));
        assert!((v - (1.5 + 2.5)).abs() < 1e-5, "{v}");
        let v = g.lookup(Vec3::new(1.25, 0.5, 1.0));
        assert!((v - (0.75 + 50.0)).abs() < 1e-4, "{v}");
    }

    #[test]
    fn clamped_to_edge_voxel_out_to_the_faces_and_zero_outside() {
        let g = ramp();
        // Between the face x = 0 and the first centre x = 0.5: the edge value.
        assert_eq!(g.lookup(Vec3::new(0.0, 0.5, 0.5)), 0.0);
        assert_eq!(g.lookup(Vec3::new(0.2, 1.5, 0.5)), 10.0);
        assert_eq!(g.lookup(Vec3::new(4.0, 2.5, 1.5)), 123.0);
        assert_eq!(g.lookup(Vec3::new(3.9, 2.9, 1.9)), 123.0);
        assert_eq!(g.lookup(Vec3::new(4.01, 2.5, 1.5)), 0.0);
        assert_eq!(g.lookup(Vec3::new(1.0, -0.01, 1.0)), 0.0);
    }

    #[test]
    fn single_voxel_axis() {
        let g = Grid::new(UVec3::new(1, 1, 1), vec![3.0], Vec3::ZERO, Vec3::ONE).unwrap();
        assert_eq!(g.lookup(Vec3::splat(0.9)), 3.0);
    }

    #[test]
    fn from_fn_samples_centres() {
        let g = Grid::from_fn(UVec3::new(4, 4, 4), Vec3::ZERO, Vec3::ONE, |p| p.x);
        assert_eq!(g.voxel(0, 0, 0), 0.125);
        assert_eq!(g.voxel(3, 1, 2), 0.875);
        assert!((g.lookup(Vec3::new(0.5, 0.3, 0.3)) - 0.5).abs() < 1e-6);
    }
}
