//! Majorant grids: a coarse grid over the volume's bounds whose cells hold an
//! upper bound (and a lower bound) of the density anywhere inside them, so that
//! delta and ratio tracking can sample tentative collisions against a
//! piecewise-constant sampling density sigma_bar (a bound times max_c sigma_t,
//! [`super::MediumView::sigma_bar`]) that is never below the true sigma_t.
//!
//! How it works: [`MajorantGrid::build`] bounds each cell from what the density
//! can return there, never from sampled points:
//! - a voxel grid: the max (min) over the voxels whose trilinear footprint reaches
//!   the cell, widened by one voxel on every side (a lookup blends the 8 voxels
//!   around it, and the clamp-to-edge rule maps the border to edge voxels);
//! - the fBm noise: fBm lies in [-A, A] with A = sum of the octave amplitudes
//!   (each octave's Perlin value is clamped to [-1, 1]), so the density is at most
//!   `scale * max(0, A + offset)` times the falloff's largest value over the cell,
//!   which is its value at the cell's smallest normalised radius (the falloff
//!   decreases with the radius); the minorant uses `-A` and the largest radius;
//! - a constant density has no grid: [`ConstantMajorant`] is one segment.
//!
//! Every bound is padded by [`MAJORANT_PAD`] (the f32 rounding of a lookup) and
//! clamped like a lookup to [`MAX_DENSITY`]. A 3D DDA ([`dda`]) walks a ray through
//! the cells and yields [`MajorantSegment`]s.
//!
//! Bounds are densities; a tracker multiplies them by the largest channel of
//! sigma_t (and by `render.majorant_scale`).

pub mod dda;

pub use dda::{Dda, MajorantSegment};

use crate::camera::Ray;
use crate::density::{Density, Grid, NoiseDensity};
use crate::limits::{MAJORANT_PAD, MAX_DENSITY};
use crate::shape::Shape;
use glam::{UVec3, Vec3};

/// Where a tracker finds the majorant along a ray.
pub trait MajorantSource: Sync {
    /// The segments iterator.
    type Segments: Iterator<Item = MajorantSegment>;
    /// Segments covering [t0, t1] of `ray`, in order.
    fn segments(&self, ray: &Ray, t0: f32, t1: f32) -> Self::Segments;
}

/// One pair of bounds for a whole ray: a homogeneous medium's density (both
/// bounds), or any bounds known to hold everywhere.
#[derive(Clone, Copy, Debug)]
pub struct ConstantMajorant {
    /// Upper bound of the density.
    pub max: f32,
    /// Lower bound of the density.
    pub min: f32,
}

impl ConstantMajorant {
    /// Both bounds equal to a homogeneous medium's density.
    pub fn homogeneous(density: f32) -> Self {
        Self { max: density, min: density }
    }
}

impl MajorantSource for ConstantMajorant {
    type Segments = std::iter::Once<MajorantSegment>;

    #[inline]
    fn segments(&self, _ray: &Ray, t0: f32, t1: f32) -> Self::Segments {
        std::iter::once(MajorantSegment { t0, t1, max: self.max, min: self.min })
    }
}

/// Per-cell density bounds over a box.
#[derive(Clone, Debug, PartialEq)]
pub struct MajorantGrid {
    res: UVec3,
    min: Vec3,
    max: Vec3,
    cells_per_unit: Vec3,
    /// (max, min) density per cell, x fastest.
    bounds: Vec<[f32; 2]>,
    /// [`MajorantGrid::empty_fraction`], counted once when built.
    empty_inside: f32,
    /// [`MajorantGrid::max_value`], found once when built (the viewer asks
    /// every frame, and a 256^3 grid has 16 M cells).
    max_bound: f32,
}

/// Cells per axis with `res_longest` along the longest axis (at least 1 each).
fn cells_for(min: Vec3, max: Vec3, res_longest: u32) -> UVec3 {
    let extent = max - min;
    let longest = extent.max_element();
    let r = |e: f32| ((res_longest as f32 * e / longest).round() as u32).clamp(1, res_longest.max(1));
    UVec3::new(r(extent.x), r(extent.y), r(extent.z))
}

impl MajorantGrid {
    /// Bounds of `density` over `res_longest` cells along the longest axis of
    /// `shape`'s bounds. `None` for a constant density (use [`ConstantMajorant`]).
    pub fn build(density: &Density, shape: Shape, res_longest: u32) -> Option<Self> {
        Self::build_widened(density, shape, res_longest, Vec3::ZERO)
    }

    /// [`Self::build`] with each cell's bounds taken over its box widened by
    /// `reach` on every side (motion blur: a lookup in the cell may read the
    /// field up to `reach` away, [`super::motion::Motion::reach`]). A zero
    /// reach is [`Self::build`] to the bit.
    pub fn build_widened(density: &Density, shape: Shape, res_longest: u32, reach: Vec3) -> Option<Self> {
        let (min, max) = shape.bounds();
        let res = cells_for(min, max, res_longest);
        let f = |cell_min: Vec3, cell_max: Vec3| match density {
            Density::Constant(_) => None,
            Density::Grid(g) => Some(grid_bounds(g, cell_min, cell_max)),
            Density::Noise(n) => Some(noise_bounds(n, cell_min, cell_max)),
            Density::Sparse(g) => Some(g.bounds_in(cell_min, cell_max)),
        };
        let cell = (max - min) / res.as_vec3();
        let mut bounds = Vec::with_capacity((res.x * res.y * res.z) as usize);
        for z in 0..res.z {
            for y in 0..res.y {
                for x in 0..res.x {
                    let lo = min + UVec3::new(x, y, z).as_vec3() * cell;
                    let hi = if x + 1 == res.x && y + 1 == res.y && z + 1 == res.z {
                        max
                    } else {
                        (min + (UVec3::new(x, y, z) + 1).as_vec3() * cell).min(max)
                    };
                    let [hi_d, lo_d] = f(lo - reach, hi + reach)?;
                    bounds.push([pad_up(hi_d), pad_down(lo_d)]);
                }
            }
        }
        let max_bound = bounds.iter().map(|b| b[0]).fold(0.0, f32::max);
        let cells_per_unit = res.as_vec3() / (max - min);
        let mut grid = Self { res, min, max, cells_per_unit, bounds, empty_inside: 0.0, max_bound };
        grid.empty_inside = grid.count_empty_inside(shape);
        Some(grid)
    }

    /// Cells per axis.
    pub fn resolution(&self) -> UVec3 {
        self.res
    }

    /// The box the grid covers.
    pub fn bounds_box(&self) -> (Vec3, Vec3) {
        (self.min, self.max)
    }

    /// Cells per unit length on each axis.
    pub fn cells_per_unit(&self) -> Vec3 {
        self.cells_per_unit
    }

    /// (max, min) density of each cell, x fastest: what the GPU uploads.
    pub fn cells(&self) -> &[[f32; 2]] {
        &self.bounds
    }

    /// The cell holding `p`, clamped to the grid (points on the max faces belong
    /// to the last cell).
    #[inline]
    pub fn cell_of(&self, p: Vec3) -> UVec3 {
        // Truncation of a value >= 0 is its floor (the cast saturates huge values).
        let g = ((p - self.min) * self.cells_per_unit).max(Vec3::ZERO);
        g.as_uvec3().min(self.res - 1)
    }

    /// (max, min) density of cell `c`.
    #[inline]
    pub fn cell(&self, c: UVec3) -> [f32; 2] {
        self.bounds[((c.z * self.res.y + c.y) * self.res.x + c.x) as usize]
    }

    /// The upper bound at `p` (its cell's).
    pub fn majorant_at(&self, p: Vec3) -> f32 {
        self.cell(self.cell_of(p))[0]
    }

    /// The fraction of the cells whose centre lies inside the volume that are
    /// empty (bound 0): what a ray through the volume can expect to skip.
    pub fn empty_fraction(&self) -> f32 {
        self.empty_inside
    }

    fn count_empty_inside(&self, shape: Shape) -> f32 {
        let cell = (self.max - self.min) / self.res.as_vec3();
        let (mut inside, mut empty) = (0u64, 0u64);
        for z in 0..self.res.z {
            for y in 0..self.res.y {
                for x in 0..self.res.x {
                    let c = UVec3::new(x, y, z);
                    if shape.normalized_radius(self.min + (c.as_vec3() + 0.5) * cell) <= 1.0 {
                        inside += 1;
                        empty += (self.cell(c)[0] <= 0.0) as u64;
                    }
                }
            }
        }
        if inside == 0 { 0.0 } else { empty as f32 / inside as f32 }
    }

    /// The largest bound of all cells.
    pub fn max_value(&self) -> f32 {
        self.max_bound
    }
}

impl<'a> MajorantSource for &'a MajorantGrid {
    type Segments = Dda<'a>;

    #[inline]
    fn segments(&self, ray: &Ray, t0: f32, t1: f32) -> Dda<'a> {
        Dda::new(self, ray, t0, t1)
    }
}

/// Rounds a bound up by the padding (see the module doc), clamped like a lookup.
fn pad_up(v: f32) -> f32 {
    (v * (1.0 + MAJORANT_PAD)).min(MAX_DENSITY)
}

/// Rounds a lower bound down by the padding.
fn pad_down(v: f32) -> f32 {
    (v * (1.0 - MAJORANT_PAD)).clamp(0.0, MAX_DENSITY)
}

/// [max, min] of the voxels a lookup inside [lo, hi] can blend, widened by one.
fn grid_bounds(g: &Grid, lo: Vec3, hi: Vec3) -> [f32; 2] {
    let res = g.resolution();
    let (gmin, _) = g.bounds();
    let vpu = g.voxels_per_unit();
    let last = res.as_ivec3() - 1;
    // Continuous voxel coordinates: integer values are voxel centres; a lookup
    // at coordinate c blends voxels floor(c) and floor(c) + 1.
    let c0 = ((lo - gmin) * vpu - 0.5).floor().as_ivec3() - 1;
    let c1 = ((hi - gmin) * vpu - 0.5).floor().as_ivec3() + 2;
    let (a, b) = (c0.clamp(glam::IVec3::ZERO, last), c1.clamp(glam::IVec3::ZERO, last));
    let (mut mx, mut mn) = (0.0f32, f32::INFINITY);
    for z in a.z..=b.z {
        for y in a.y..=b.y {
            for x in a.x..=b.x {
                let v = g.voxel(x as u32, y as u32, z as u32);
                mx = mx.max(v);
                mn = mn.min(v);
            }
        }
    }
    // A cell reaching outside the grid's box sees zeros there.
    let outside = lo.cmplt(gmin).any() || hi.cmpgt(g.bounds().1).any();
    [mx, if outside { 0.0 } else { mn }]
}

/// [max, min] of the noise density over the box [lo, hi].
fn noise_bounds(n: &NoiseDensity, lo: Vec3, hi: Vec3) -> [f32; 2] {
    let d = n.desc();
    let amplitude: f64 = (0..d.octaves).map(|k| d.gain.powi(k as i32)).sum();
    let (r_near, r_far) = normalized_radius_range(n.shape(), lo, hi);
    // Pad the radii too: the density evaluates the radius in f32.
    let pad = MAJORANT_PAD as f64;
    let keep = |r: f64| 1.0 - crate::density::smoothstep(d.falloff_start, d.falloff_end, r);
    let hi_d = d.scale * (amplitude + d.offset).max(0.0) * keep(r_near * (1.0 - pad));
    let lo_d = d.scale * (d.offset - amplitude).max(0.0) * keep(r_far * (1.0 + pad));
    [hi_d as f32, lo_d as f32]
}

/// Smallest and largest normalised radius (as `Shape::normalized_radius`
/// measures it) over the box [lo, hi].
fn normalized_radius_range(shape: Shape, lo: Vec3, hi: Vec3) -> (f64, f64) {
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    match shape {
        Shape::Sphere { center, radius } => {
            let c = center.as_dvec3();
            let near = c.clamp(lo, hi) - c;
            let far = (lo - c).abs().max((hi - c).abs());
            (near.length() / radius as f64, far.length() / radius as f64)
        }
        Shape::Box { min, max } => {
            let (min, max) = (min.as_dvec3(), max.as_dvec3());
            let (c, half) = ((min + max) * 0.5, (max - min) * 0.5);
            let near = ((c.clamp(lo, hi) - c).abs() / half).max_element();
            let far = ((lo - c).abs().max((hi - c).abs()) / half).max_element();
            (near, far)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::density::DensityField;
    use crate::rng::PixelSampler;
    use crate::scene::NoiseDesc;
    use std::sync::Arc;

    fn random_grid(res: UVec3, seed: u32) -> Grid {
        let s = PixelSampler::new(seed, 0, 0).stream(0);
        let n = (res.x * res.y * res.z) as usize;
        // Spiky values: mostly small, a few large, some zero.
        let data = (0..n as u32)
            .map(|i| {
                let u = s.get(i);
                if u < 0.2 { 0.0 } else { (u * 7.0).powi(4) }
            })
            .collect();
        Grid::new(res, data, Vec3::new(-1.0, -0.5, -2.0), Vec3::new(1.5, 1.0, 0.5)).unwrap()
    }

    /// Random points, points on the majorant's cell faces and on the voxel-centre
    /// planes of the grid: density(p) <= majorant(cell(p)) and >= minorant.
    fn check(density: &Density, shape: Shape, res: u32, voxel_planes: Option<(Vec3, Vec3)>) {
        let m = MajorantGrid::build(density, shape, res).unwrap();
        let (lo, hi) = shape.bounds();
        let s = PixelSampler::new(res, 1, 2).stream(3);
        let cells = m.resolution().as_vec3();
        let mut points = Vec::new();
        for i in 0..20_000u32 {
            let u = Vec3::new(s.get(3 * i), s.get(3 * i + 1), s.get(3 * i + 2));
            let p = lo + u * (hi - lo);
            points.push(p);
            // The same point moved onto a cell face of each axis in turn.
            let axis = (i % 3) as usize;
            let mut q = p;
            let k = (u[axis] * cells[axis]).round();
            q[axis] = lo[axis] + k / cells[axis] * (hi[axis] - lo[axis]);
            points.push(q);
            if let Some((gmin, vpu)) = voxel_planes {
                let mut q = p;
                let k = ((p[axis] - gmin[axis]) * vpu[axis] - 0.5).round();
                q[axis] = gmin[axis] + (k + 0.5) / vpu[axis];
                points.push(q);
            }
        }
        let mut tight = 0.0f32;
        for p in points {
            let d = density.density(p);
            let [mx, mn] = m.cell(m.cell_of(p));
            assert!(d <= mx, "density {d} above the majorant {mx} at {p} (cell {})", m.cell_of(p));
            assert!(d >= mn, "density {d} below the minorant {mn} at {p}");
            tight = tight.max(d / mx.max(1e-30));
        }
        assert!(tight > 0.3, "the bound should not be absurdly loose: best ratio {tight}");
    }

    #[test]
    fn grid_majorants_bound_every_lookup() {
        for (res, cells) in [(UVec3::new(7, 5, 9), 4), (UVec3::new(16, 16, 16), 16), (UVec3::new(3, 2, 2), 8)] {
            let g = random_grid(res, cells);
            let (min, max) = g.bounds();
            let planes = Some((min, g.voxels_per_unit()));
            check(&Density::Grid(Arc::new(g)), Shape::Box { min, max }, cells, planes);
        }
    }

    #[test]
    fn noise_majorants_bound_every_lookup() {
        let sphere = Shape::Sphere { center: Vec3::new(0.2, 0.0, -0.1), radius: 1.3 };
        let boxed = Shape::Box { min: Vec3::new(-1.0, -0.5, -1.0), max: Vec3::new(1.0, 0.5, 2.0) };
        for (shape, offset) in [(sphere, 0.0), (boxed, 0.3), (sphere, 0.9)] {
            let desc = NoiseDesc { offset, ..NoiseDesc::default() };
            let d = Density::Noise(Arc::new(NoiseDensity::new(desc, shape)));
            for res in [1, 4, 16] {
                check(&d, shape, res, None);
            }
        }
    }

    #[test]
    fn a_constant_needs_no_grid_and_minorants_are_useful() {
        assert!(
            MajorantGrid::build(&Density::Constant(2.0), Shape::Sphere { center: Vec3::ZERO, radius: 1.0 }, 8)
                .is_none()
        );
        // A grid with a floor of 1 everywhere has minorants of (about) 1 inside.
        let res = UVec3::splat(8);
        let g = Grid::from_fn(res, Vec3::ZERO, Vec3::ONE, |p| 1.0 + p.x);
        let m = MajorantGrid::build(&Density::Grid(Arc::new(g)), Shape::Box { min: Vec3::ZERO, max: Vec3::ONE }, 4)
            .unwrap();
        let [mx, mn] = m.cell(UVec3::new(1, 1, 1));
        assert!(mn > 0.99 && mn < 1.25 && mx > 1.5 && mx < 1.9, "{mx} {mn}");
    }
}
