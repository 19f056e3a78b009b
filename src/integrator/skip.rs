//! Empty-space skipping for the ray marcher (`render.skip_empty`): which camera
//! subsegments may contain density, from the majorant grid volpath tracks
//! against (the same grid, [`crate::majorant::MajorantGrid`]).
//!
//! How it works: the ray's subsegments keep their places (subsegment i covers
//! [t0 + i dx, t0 + (i + 1) dx], dx the step of the whole ray), so the image is
//! the one the marcher computes without skipping, bit for bit. The DDA walks the
//! grid's cells along the ray lazily, in marching order; each cell whose density
//! bound is above 0 marks the subsegments it overlaps, widened by one on each
//! side so that rounding of t (the sample's, the cell faces') can never push a
//! sample into an occupied cell its subsegment was not marked for. A subsegment
//! outside every marked range has its sample in a cell whose bound is 0: its
//! density is 0 (the bound covers every value a lookup can return there), so the
//! marcher takes the empty subsegment without a lookup. Forward marching asks for
//! increasing i and walks the cells from t0; backward marching asks for
//! decreasing i and walks them from t1 down, on the reversed ray.
//! `shaders/render.wgsl` (`Occupancy`) does the same.

use crate::camera::Ray;
use crate::majorant::{Dda, MajorantGrid};

/// Which subsegments of one ray may hold density, asked in marching order.
#[derive(Clone, Debug)]
pub struct Occupancy<'a> {
    dda: Dda<'a>,
    /// Ray parameter of subsegment 0's start.
    t0: f32,
    /// Ray parameter of the ray's end.
    t1: f32,
    /// Subsegment length.
    dx: f32,
    /// Subsegments.
    n: u32,
    /// Walking from t1 toward t0 (backward marching).
    backward: bool,
    /// The marked subsegments [lo, hi) of the cell last read.
    lo: u32,
    hi: u32,
}

impl<'a> Occupancy<'a> {
    /// The `n` subsegments of length `dx` of [t0, t1] of `ray` in `grid`,
    /// walked from t0 (`backward` false) or from t1.
    pub fn new(grid: &'a MajorantGrid, ray: &Ray, (t0, t1): (f32, f32), dx: f32, n: u32, backward: bool) -> Self {
        let dda = if backward {
            // The reversed ray from the far end: parameter s = t1 - t.
            let back = Ray { origin: ray.at(t1), dir: -ray.dir };
            Dda::new(grid, &back, 0.0, t1 - t0)
        } else {
            Dda::new(grid, ray, t0, t1)
        };
        let (lo, hi) = if backward { (n, n) } else { (0, 0) };
        Self { dda, t0, t1, dx, n, backward, lo, hi }
    }

    /// The subsegments a cell covering ray parameters [a, b] overlaps, widened by one.
    #[inline]
    fn marked(&self, a: f32, b: f32) -> (u32, u32) {
        let first = ((a - self.t0) / self.dx).floor() - 1.0;
        let end = ((b - self.t0) / self.dx).ceil() + 1.0;
        // Clamped to [0, n] in f32 first: a NaN or huge value cannot wrap.
        let clamp = |v: f32| v.clamp(0.0, self.n as f32) as u32;
        (clamp(first), clamp(end))
    }

    /// Whether subsegment `i` may hold density. Calls must come in marching
    /// order: non-decreasing i forward, non-increasing i backward.
    #[inline]
    pub fn occupied(&mut self, i: u32) -> bool {
        if self.backward {
            while i < self.lo {
                let Some(seg) = self.dda.next() else {
                    return false;
                };
                if seg.max > 0.0 {
                    (self.lo, self.hi) = self.marked(self.t1 - seg.t1, self.t1 - seg.t0);
                }
            }
        } else {
            while i >= self.hi {
                let Some(seg) = self.dda.next() else {
                    return false;
                };
                if seg.max > 0.0 {
                    (self.lo, self.hi) = self.marked(seg.t0, seg.t1);
                }
            }
        }
        self.lo <= i && i < self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::density::{Density, DensityField, Grid};
    use crate::shape::Shape;
    use glam::{UVec3, Vec3};
    use std::sync::Arc;

    /// A 32^3 grid over [-1, 1]^3 that is zero except in two small blobs.
    fn sparse() -> (Arc<Grid>, Shape) {
        let grid = Grid::from_fn(UVec3::splat(32), Vec3::splat(-1.0), Vec3::ONE, |p| {
            let a = (p - Vec3::new(0.4, 0.1, -0.2)).length() < 0.2;
            let b = (p - Vec3::new(-0.5, -0.3, 0.5)).length() < 0.15;
            if a || b { 1.0 } else { 0.0 }
        });
        (Arc::new(grid), Shape::Box { min: Vec3::splat(-1.0), max: Vec3::ONE })
    }

    #[test]
    fn a_skipped_subsegment_never_holds_density_and_some_are_skipped() {
        let (grid, shape) = sparse();
        let density = Density::Grid(grid.clone());
        let majorant = MajorantGrid::build(&density, shape, 16).unwrap();
        let (mut skipped, mut total) = (0u64, 0u64);
        for k in 0..2000u32 {
            let h = |s: u32| crate::rng::unit_f32(crate::rng::pcg_hash(k * 7 + s)) * 2.0 - 1.0;
            let origin = Vec3::new(h(1), h(2), h(3)) * 3.0;
            let target = Vec3::new(h(4), h(5), h(6)) * 0.6;
            let ray = Ray { origin, dir: (target - origin).normalize() };
            let Some((t0, t1)) = shape.intersect(&ray) else { continue };
            let n = [1u32, 7, 64, 300][(k % 4) as usize];
            let dx = (t1 - t0) / n as f32;
            for backward in [false, true] {
                let mut occ = Occupancy::new(&majorant, &ray, (t0, t1), dx, n, backward);
                let order: Vec<u32> = if backward { (0..n).rev().collect() } else { (0..n).collect() };
                for i in order {
                    let is_occupied = occ.occupied(i);
                    total += 1;
                    if !is_occupied {
                        skipped += 1;
                        // Every point of a skipped subsegment has zero density.
                        for j in 0..=8 {
                            let t = t0 + (i as f32 + j as f32 / 8.0) * dx;
                            assert_eq!(grid.density(ray.at(t)), 0.0, "ray {k} n {n} i {i} backward {backward}");
                        }
                    }
                }
            }
        }
        assert!(skipped * 2 > total, "skipped {skipped} of {total}");
    }

    #[test]
    fn a_full_grid_skips_nothing_and_a_ray_beside_the_blobs_skips_everything() {
        let (grid, shape) = sparse();
        let full = MajorantGrid::build(&Density::Grid(Arc::new(grid.as_ref().clone().scaled(0.0))), shape, 8).unwrap();
        let ray = Ray { origin: Vec3::new(0.9, 0.9, 3.0), dir: Vec3::NEG_Z };
        let (t0, t1) = shape.intersect(&ray).unwrap();
        let mut occ = Occupancy::new(&full, &ray, (t0, t1), (t1 - t0) / 10.0, 10, false);
        assert!((0..10).all(|i| !occ.occupied(i)), "an all-zero grid skips every subsegment");
        let ones = Grid::from_fn(UVec3::splat(8), Vec3::splat(-1.0), Vec3::ONE, |_| 1.0);
        let dense = MajorantGrid::build(&Density::Grid(Arc::new(ones)), shape, 8).unwrap();
        for backward in [false, true] {
            let mut occ = Occupancy::new(&dense, &ray, (t0, t1), (t1 - t0) / 10.0, 10, backward);
            let mut order: Vec<u32> = (0..10).collect();
            if backward {
                order.reverse();
            }
            assert!(order.into_iter().all(|i| occ.occupied(i)), "backward {backward}");
        }
    }
}
