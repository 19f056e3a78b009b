//! Empty-space skipping for the ray marcher (`render.skip_empty`): which camera
//! subsegments may contain density, from the majorant grid volpath tracks
//! against (the same grid, [`crate::medium::majorant::MajorantGrid`]).
//!
//! How it works: the ray's subsegments keep their places (subsegment i covers
//! [t0 + i dx, t0 + (i + 1) dx], dx the step of the whole ray), so the image is
//! the one the marcher computes without skipping, bit for bit. Once per ray the
//! DDA walks the grid's cells from t0 to t1; each cell whose density bound is
//! above 0 marks the subsegments it overlaps, widened by [`skip_margin`] and by
//! one subsegment on each side, so that rounding of t (the sample's, the cell
//! faces') can never push a sample into an occupied cell its subsegment was not
//! marked for; touching marks merge into runs (at most [`MAX_RUNS`]; the last
//! then reaches to the end). A subsegment outside every run has its sample in a
//! cell whose bound is 0: its density is 0 (the bound covers every value a
//! lookup can return there), so the marcher takes the empty subsegment without
//! a lookup. Asked in marching order (increasing i forward, decreasing
//! backward), each answer costs a comparison or two. The forward march over a
//! varying density asks per chunk of subsegments ([`Occupancy::any_occupied`]):
//! its lookups run eight at a time, so only a chunk wholly in empty cells saves
//! anything.
//!
//! The walk costs about one cell per subsegment at the default 32 cells, which
//! is only repaid where many cells are empty: `KernelFeatures::skip_empty` turns
//! skipping on where at least `limits::SKIP_EMPTY_MIN_FRACTION` of the cells
//! inside the volume are empty.
//!
//! The GPU does not skip: it marches every subsegment, which gives the same
//! image. A WGSL port (the cells walked lazily per thread) agreed with the CPU up
//! to 40000 subsegments per ray but drifted beyond (4 % brighter at 100000 on
//! lavapipe) even with its answers unused, so it was taken out until the cause
//! is known; docs/sampling.md has the measurements.

use crate::camera::Ray;
use crate::medium::majorant::{Dda, MajorantGrid};

/// How far (in t) an occupied cell's marks reach beyond its faces: 1e-5 of the
/// ray's parameter range. The DDA finds a face by adding one cell's t-length per
/// cell crossed, so its face positions carry the rounding of up to a few
/// hundred f32 additions (a few 1e-7 relative each); at 1e5 subsegments a
/// subsegment is shorter than that, and the one-subsegment widening alone would
/// not cover it. At the usual step counts the margin is far below a subsegment.
#[inline]
pub fn skip_margin(t0: f32, t1: f32) -> f32 {
    1e-5 * (t0.abs() + t1.abs())
}

/// The most separate occupied runs a ray keeps; past them, everything up to the
/// end counts as occupied (never wrong, only less skipped).
const MAX_RUNS: usize = 8;

/// Which subsegments of one ray may hold density, asked in marching order.
#[derive(Clone, Copy, Debug)]
pub struct Occupancy {
    /// Runs [lo, hi) of subsegments that may hold density, increasing.
    runs: [(u32, u32); MAX_RUNS],
    /// Runs in use.
    count: usize,
    /// The run the next question starts from (forward: the first run not yet
    /// passed; backward: one past the last run not yet passed).
    next: usize,
    /// Asked in decreasing order (backward marching).
    backward: bool,
}

impl Occupancy {
    /// The `n` subsegments of length `dx` of [t0, t1] of `ray` in `grid`, to be
    /// asked from t0 (`backward` false) or from t1.
    pub fn new(grid: &MajorantGrid, ray: &Ray, (t0, t1): (f32, f32), dx: f32, n: u32, backward: bool) -> Self {
        let mut o = Self { runs: [(0, 0); MAX_RUNS], count: 0, next: 0, backward };
        // The subsegments a cell covering [a, b] overlaps, widened by one.
        // Clamped to [0, n] in f32 first: a NaN or huge value cannot wrap.
        let clamp = |v: f32| v.clamp(0.0, n as f32) as u32;
        let margin = skip_margin(t0, t1);
        for seg in Dda::new(grid, ray, t0, t1) {
            if seg.max <= 0.0 {
                continue;
            }
            let (a, b) = (seg.t0 - margin, seg.t1 + margin);
            let (lo, hi) = (clamp(((a - t0) / dx).floor() - 1.0), clamp(((b - t0) / dx).ceil() + 1.0));
            match o.count {
                0 => {
                    o.runs[0] = (lo, hi);
                    o.count = 1;
                }
                c => {
                    let last = &mut o.runs[c - 1];
                    if lo <= last.1 {
                        last.1 = last.1.max(hi);
                    } else if c == MAX_RUNS {
                        // Out of runs: the last one reaches to the end.
                        last.1 = n;
                        break;
                    } else {
                        o.runs[c] = (lo, hi);
                        o.count += 1;
                    }
                }
            }
        }
        if backward {
            o.next = o.count;
        }
        o
    }

    /// Whether any of subsegments `lo..hi` may hold density (a chunk of a
    /// forward march). Calls, and [`Self::occupied`] calls between them, must
    /// come in forward marching order.
    #[inline]
    pub fn any_occupied(&mut self, lo: u32, hi: u32) -> bool {
        debug_assert!(!self.backward, "a range is asked only forward");
        while self.next < self.count && lo >= self.runs[self.next].1 {
            self.next += 1;
        }
        self.next < self.count && self.runs[self.next].0 < hi
    }

    /// Whether subsegment `i` may hold density. Calls must come in marching
    /// order: non-decreasing i forward, non-increasing i backward.
    #[inline]
    pub fn occupied(&mut self, i: u32) -> bool {
        if self.backward {
            while self.next > 0 && i < self.runs[self.next - 1].0 {
                self.next -= 1;
            }
            self.next > 0 && i < self.runs[self.next - 1].1
        } else {
            while self.next < self.count && i >= self.runs[self.next].1 {
                self.next += 1;
            }
            self.next < self.count && i >= self.runs[self.next].0
        }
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
            // 30000 subsegments: shorter than the DDA's rounding of cell faces.
            let n = [1u32, 7, 64, 300, 30000][(k % 5) as usize];
            if n == 30000 && k > 200 {
                continue;
            }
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
    fn a_range_is_occupied_exactly_when_one_of_its_subsegments_is() {
        let (grid, shape) = sparse();
        let majorant = MajorantGrid::build(&Density::Grid(grid), shape, 16).unwrap();
        let (mut empty, mut full) = (0, 0);
        for k in 0..500u32 {
            let h = |s: u32| crate::rng::unit_f32(crate::rng::pcg_hash(k * 7 + s)) * 2.0 - 1.0;
            let origin = Vec3::new(h(1), h(2), h(3)) * 3.0;
            let ray = Ray { origin, dir: (Vec3::new(h(4), h(5), h(6)) * 0.6 - origin).normalize() };
            let Some((t0, t1)) = shape.intersect(&ray) else { continue };
            let n = [16u32, 64, 100][(k % 3) as usize];
            let dx = (t1 - t0) / n as f32;
            let mut each = Occupancy::new(&majorant, &ray, (t0, t1), dx, n, false);
            let per_subsegment: Vec<bool> = (0..n).map(|i| each.occupied(i)).collect();
            let mut ranges = Occupancy::new(&majorant, &ray, (t0, t1), dx, n, false);
            for lo in (0..n).step_by(16) {
                let hi = (lo + 16).min(n);
                let any = per_subsegment[lo as usize..hi as usize].iter().any(|&o| o);
                assert_eq!(ranges.any_occupied(lo, hi), any, "ray {k} n {n} chunk {lo}..{hi}");
                if any { full += 1 } else { empty += 1 }
            }
        }
        assert!(empty > 0 && full > 0, "empty {empty} occupied {full}");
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
