//! The 3D DDA of Amanatides and Woo: the cells of a [`MajorantGrid`] that a ray
//! crosses, in order, each as a [`MajorantSegment`].
//!
//! How it works: at the start point the ray's cell is found; per axis, `t_next`
//! is the ray parameter of the next cell face it crosses and `t_delta` the
//! parameter length of one cell (infinite for a zero direction component). Each
//! step yields [t, min(t_next, t1)] with the cell's bounds, then moves one cell
//! along the axis whose face comes first. When the next cell would leave the grid
//! (rounding at the exit), the current cell's segment is extended to t1, as the
//! clamp-to-edge lookup extends the edge voxels.

use super::MajorantGrid;
use crate::camera::Ray;
use glam::{IVec3, Vec3};

/// A piece of a ray with constant density bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MajorantSegment {
    /// Start (ray parameter).
    pub t0: f32,
    /// End (ray parameter), >= t0.
    pub t1: f32,
    /// Upper bound of the density on the segment.
    pub max: f32,
    /// Lower bound of the density on the segment.
    pub min: f32,
}

/// The iterator over a ray's segments through a majorant grid.
#[derive(Clone, Debug)]
pub struct Dda<'a> {
    grid: &'a MajorantGrid,
    cell: IVec3,
    step: IVec3,
    t_next: Vec3,
    t_delta: Vec3,
    t: f32,
    t_end: f32,
    done: bool,
}

impl<'a> Dda<'a> {
    /// The segments of [t0, t1] of `ray` (t0 <= t1, both inside the grid's box
    /// up to rounding).
    pub fn new(grid: &'a MajorantGrid, ray: &Ray, t0: f32, t1: f32) -> Self {
        let (min, _) = grid.bounds_box();
        let cpu = grid.cells_per_unit();
        let p = ray.at(t0);
        let cell = grid.cell_of(p).as_ivec3();
        let mut step = IVec3::ZERO;
        let mut t_next = Vec3::splat(f32::INFINITY);
        let mut t_delta = Vec3::splat(f32::INFINITY);
        for a in 0..3 {
            let d = ray.dir[a];
            if d == 0.0 {
                continue;
            }
            // The face ahead of the start cell on this axis, in world units.
            let face = min[a] + (cell[a] + (d > 0.0) as i32) as f32 / cpu[a];
            step[a] = if d > 0.0 { 1 } else { -1 };
            // A start point rounded onto the wrong side of the face gives a
            // (tiny) negative distance: the crossing is then at t0.
            t_next[a] = t0 + ((face - p[a]) / d).max(0.0);
            t_delta[a] = 1.0 / (cpu[a] * d.abs());
        }
        Self {
            grid,
            cell,
            step,
            t_next,
            t_delta,
            t: t0,
            t_end: t1,
            done: t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater),
        }
    }
}

impl Iterator for Dda<'_> {
    type Item = MajorantSegment;

    #[inline]
    fn next(&mut self) -> Option<MajorantSegment> {
        if self.done {
            return None;
        }
        let [max, min] = self.grid.cell(self.cell.as_uvec3());
        let axis = if self.t_next.x <= self.t_next.y && self.t_next.x <= self.t_next.z {
            0
        } else if self.t_next.y <= self.t_next.z {
            1
        } else {
            2
        };
        let exit = self.t_next[axis];
        let next_cell = self.cell[axis] + self.step[axis];
        let res = self.grid.resolution().as_ivec3();
        let end = if exit >= self.t_end || next_cell < 0 || next_cell >= res[axis] {
            self.done = true;
            self.t_end
        } else {
            self.cell[axis] = next_cell;
            self.t_next[axis] += self.t_delta[axis];
            exit
        };
        let seg = MajorantSegment { t0: self.t, t1: end, max, min };
        self.t = end;
        Some(seg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::density::{Density, Grid};
    use crate::rng::PixelSampler;
    use crate::shape::Shape;
    use glam::UVec3;
    use std::sync::Arc;

    fn grid() -> MajorantGrid {
        // Voxel values that identify their cell: 4 x 3 x 5 cells of one voxel-block each.
        let res = UVec3::new(8, 6, 10);
        let g = Grid::from_fn(res, Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 0.5, 1.5), |p| {
            1.0 + (p.x + 1.0) + 10.0 * (p.y + 1.0) + 100.0 * (p.z + 1.0)
        });
        let (min, max) = g.bounds();
        MajorantGrid::build(&Density::Grid(Arc::new(g)), Shape::Box { min, max }, 5).unwrap()
    }

    #[test]
    fn segments_tile_the_interval_and_each_lies_in_its_cell() {
        let m = grid();
        let (min, max) = m.bounds_box();
        let s = PixelSampler::new(4, 2, 0).stream(1);
        for i in 0..2000u32 {
            let u = |k: u32| s.get(6 * i + k);
            let a = min + Vec3::new(u(0), u(1), u(2)) * (max - min);
            let mut dir = Vec3::new(u(3) - 0.5, u(4) - 0.5, u(5) - 0.5);
            // Some rays along axes and planes: zero direction components.
            match i % 5 {
                0 => dir.y = 0.0,
                1 => dir = Vec3::new(0.0, 0.0, dir.z.signum()),
                _ => {}
            }
            let ray = Ray { origin: a, dir: dir.normalize() };
            let Some((t0, t1)) = (Shape::Box { min, max }).intersect(&ray) else { continue };
            let segs: Vec<_> = Dda::new(&m, &ray, t0, t1).collect();
            assert_eq!(segs.first().unwrap().t0, t0);
            assert_eq!(segs.last().unwrap().t1, t1);
            for w in segs.windows(2) {
                assert_eq!(w[0].t1, w[1].t0, "segments must be contiguous");
            }
            for seg in &segs {
                assert!(seg.t1 >= seg.t0);
                if seg.t1 - seg.t0 > 1e-4 {
                    // The middle of a segment is in the cell whose bounds it carries.
                    let mid = ray.at(0.5 * (seg.t0 + seg.t1));
                    assert_eq!(m.cell(m.cell_of(mid)), [seg.max, seg.min], "ray {i} at {mid}");
                }
            }
            // Never more segments than cells crossed on the three axes plus one.
            let r = m.resolution();
            assert!(segs.len() as u32 <= r.x + r.y + r.z + 1, "{} segments", segs.len());
        }
    }

    #[test]
    fn an_empty_interval_has_no_segments() {
        let m = grid();
        let ray = Ray { origin: Vec3::ZERO, dir: Vec3::X };
        assert_eq!(Dda::new(&m, &ray, 0.5, 0.5).count(), 0);
    }
}
