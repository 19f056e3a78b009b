//! A voxel grid of densities filling an axis-aligned box, with the conventions'
//! lookup: values at cell centres, trilinear between them, clamped to the edge
//! voxel out to the box faces, zero outside the box.
//!
//! How it works: a world point maps to continuous voxel coordinates
//! `g = (p - min) / cell - 0.5`, where integer g are cell centres. g is clamped to
//! [0, res - 1] per axis (the clamp-to-edge rule), split into a base index and a
//! fraction, and the eight neighbours are blended.
//!
//! The voxels are stored in bricks of 4 x 4 x 4 (the resolution padded up to a
//! multiple of 4 on each axis, the padding never read), bricks x fastest, then y,
//! then z, and inside a brick x fastest too. A voxel's offset is the sum of three
//! per-axis offsets ([`AxisOffsets`]), so a lookup computes six of them for its
//! eight neighbours. Why: a trilinear lookup in a plain x-fastest 256^3 grid
//! touches four cache lines spread over two 256 KiB-apart slices, and the ray
//! marcher was bound by those misses (half of a frame of the baked
//! `scratchapixel_noise` in `Grid::lookup`, measured with perf); in a brick the
//! four voxels of one z plane share one 64-byte line and the two planes are
//! neighbours. [`Grid::to_linear`] gives the x-fastest order back for files and
//! the GPU, whose caches are built for buffers read this way.

use super::chunk::{CHUNK, PointChunk};
use glam::{UVec3, Vec3};
use rayon::prelude::*;

/// log2 of the brick edge in voxels.
const BRICK_LOG2: u32 = 2;
/// Brick edge in voxels.
const BRICK: u32 = 1 << BRICK_LOG2;
/// Voxels per brick.
const BRICK_VOXELS: usize = (BRICK * BRICK * BRICK) as usize;

/// The offsets of voxel coordinate `i` along one axis: `(i / 4) * brick_stride +
/// (i % 4) * voxel_stride`; a voxel's offset in the brick storage is the sum of
/// its three axes' offsets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct AxisOffsets {
    pub(super) brick_stride: usize,
    pub(super) voxel_stride: usize,
}

impl AxisOffsets {
    #[inline(always)]
    fn at(self, i: u32) -> usize {
        (i >> BRICK_LOG2) as usize * self.brick_stride + (i & (BRICK - 1)) as usize * self.voxel_stride
    }
}

/// Per axis, for each voxel coordinate i, the offsets of i and of its upper
/// neighbour min(i + 1, res - 1): a lookup reads its six offsets from these
/// small tables (cached after the first rays) instead of computing them, and the
/// clamp of the neighbour is built in.
fn neighbour_tables(res: UVec3, axes: &[AxisOffsets; 3]) -> [Vec<[u32; 2]>; 3] {
    std::array::from_fn(|a| {
        let n = res[a];
        // Offsets fit u32: `Grid::new` refuses grids of more than u32::MAX voxels
        // (with padding).
        (0..n).map(|i| [axes[a].at(i) as u32, axes[a].at((i + 1).min(n - 1)) as u32]).collect()
    })
}

/// A density grid in a world-space box.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub(super) res: UVec3,
    /// The voxels in bricks (see the module doc).
    pub(super) bricks: Vec<f32>,
    /// Per-axis offsets into `bricks`.
    pub(super) axes: [AxisOffsets; 3],
    /// [`neighbour_tables`].
    pairs: [Vec<[u32; 2]>; 3],
    pub(super) min: Vec3,
    pub(super) max: Vec3,
    /// res / (max - min): voxels per unit length on each axis.
    pub(super) voxels_per_unit: Vec3,
    /// res - 1 per axis: the upper end of the clamp-to-edge rule, kept as floats
    /// so a lookup converts nothing but its own coordinates.
    pub(super) hi: Vec3,
}

/// Per-axis resolution with `res_longest` cells on the longest axis.
pub(crate) fn resolution_for(min: Vec3, max: Vec3, res_longest: u32) -> UVec3 {
    let extent = max - min;
    let longest = extent.max_element();
    let r = |e: f32| ((res_longest as f32 * e / longest).round() as u32).max(2);
    UVec3::new(r(extent.x), r(extent.y), r(extent.z))
}

/// The largest float at most `n`: `n` itself below 2^24, where every integer is
/// a float; above, the float below where rounding to nearest would go up.
fn largest_f32_at_most(n: u32) -> f32 {
    let f = n as f32;
    if f as u64 > u64::from(n) { f.next_down() } else { f }
}

/// The clamp's upper bound per axis: res - 1, as a float that truncates to at
/// most res - 1 (the lookups' indices rely on it).
fn clamp_bound(res: UVec3) -> Vec3 {
    Vec3::new(largest_f32_at_most(res.x - 1), largest_f32_at_most(res.y - 1), largest_f32_at_most(res.z - 1))
}

/// Bricks per axis and the axes' offsets for resolution `res`.
fn layout(res: UVec3) -> (UVec3, [AxisOffsets; 3]) {
    let n = (res + (BRICK - 1)) >> BRICK_LOG2;
    let axes = [
        AxisOffsets { brick_stride: BRICK_VOXELS, voxel_stride: 1 },
        AxisOffsets { brick_stride: BRICK_VOXELS * n.x as usize, voxel_stride: BRICK as usize },
        AxisOffsets {
            brick_stride: BRICK_VOXELS * n.x as usize * n.y as usize,
            voxel_stride: (BRICK * BRICK) as usize,
        },
    ];
    (n, axes)
}

/// Whether every offset of the padded brick storage of `res` fits a u32.
fn fits_u32(res: UVec3) -> bool {
    let n = ((res + (BRICK - 1)) >> BRICK_LOG2).as_u64vec3();
    n.x * n.y * n.z * BRICK_VOXELS as u64 <= u32::MAX as u64
}

impl Grid {
    /// The empty brick storage of `res` and its axes.
    fn storage(res: UVec3) -> (Vec<f32>, [AxisOffsets; 3]) {
        let (n, axes) = layout(res);
        (vec![0.0; n.x as usize * n.y as usize * n.z as usize * BRICK_VOXELS], axes)
    }

    #[inline(always)]
    fn offset(&self, x: u32, y: u32, z: u32) -> usize {
        self.axes[0].at(x) + self.axes[1].at(y) + self.axes[2].at(z)
    }

    /// A grid from data laid out x fastest; `data.len()` must be the voxel count.
    pub fn new(res: UVec3, data: Vec<f32>, min: Vec3, max: Vec3) -> Option<Self> {
        let count = res.x as usize * res.y as usize * res.z as usize;
        if count == 0 || data.len() != count || !(max.cmpgt(min).all()) {
            return None;
        }
        if !fits_u32(res) {
            return None;
        }
        let (bricks, axes) = Self::storage(res);
        let pairs = neighbour_tables(res, &axes);
        let mut g = Self {
            res,
            bricks,
            axes,
            pairs,
            min,
            max,
            voxels_per_unit: res.as_vec3() / (max - min),
            hi: clamp_bound(res),
        };
        let mut values = data.into_iter();
        for z in 0..res.z {
            for y in 0..res.y {
                for x in 0..res.x {
                    let o = g.offset(x, y, z);
                    g.bricks[o] = values.next().unwrap_or(0.0);
                }
            }
        }
        Some(g)
    }

    /// A grid whose voxel values are `f(voxel centre)`, computed in parallel over
    /// slabs of one brick's depth.
    /// A zero resolution on an axis is taken as 1: the lookups index the grid
    /// unchecked and need a voxel on every axis (callers ask for 2 or more).
    pub fn from_fn(res: UVec3, min: Vec3, max: Vec3, f: impl Fn(Vec3) -> f32 + Sync) -> Self {
        let res = res.max(UVec3::ONE);
        let cell = (max - min) / res.as_vec3();
        let (mut bricks, axes) = Self::storage(res);
        let slab = axes[2].brick_stride;
        bricks.par_chunks_mut(slab).enumerate().for_each(|(bz, out)| {
            let z0 = bz as u32 * BRICK;
            for z in z0..(z0 + BRICK).min(res.z) {
                for y in 0..res.y {
                    for x in 0..res.x {
                        let p = min + (Vec3::new(x as f32, y as f32, z as f32) + 0.5) * cell;
                        out[axes[0].at(x) + axes[1].at(y) + axes[2].at(z - z0)] = f(p);
                    }
                }
            }
        });
        let pairs = neighbour_tables(res, &axes);
        Self { res, bricks, axes, pairs, min, max, voxels_per_unit: res.as_vec3() / (max - min), hi: clamp_bound(res) }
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

    /// The number of voxels.
    pub fn voxel_count(&self) -> usize {
        self.res.x as usize * self.res.y as usize * self.res.z as usize
    }

    /// The voxel values, x fastest (a copy out of the bricks: for files and the GPU).
    pub fn to_linear(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.voxel_count());
        for z in 0..self.res.z {
            for y in 0..self.res.y {
                for x in 0..self.res.x {
                    out.push(self.voxel(x, y, z));
                }
            }
        }
        out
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

    /// Multiplies every value by `s` (the padding is 0 and stays 0).
    pub fn scaled(mut self, s: f32) -> Self {
        if s != 1.0 {
            self.bricks.iter_mut().for_each(|v| *v *= s);
        }
        self
    }

    /// Largest value (at least 0: the padding voxels are 0).
    pub fn max_value(&self) -> f32 {
        self.bricks.iter().copied().fold(0.0, f32::max)
    }

    /// The value of voxel (x, y, z).
    #[inline]
    pub fn voxel(&self, x: u32, y: u32, z: u32) -> f32 {
        self.bricks[self.offset(x, y, z)]
    }

    /// Trilinear, cell-centred lookup at world point `p`; 0 outside the box (and
    /// for a NaN coordinate).
    ///
    /// The hot loop of a baked scene (half of a frame, measured with perf), so it
    /// is inlined into the march and leaves out what cannot happen: after the
    /// clamp the coordinates lie in [0, res - 1], which makes the float-to-integer
    /// conversions exact and every index in range, unchecked.
    #[inline(always)]
    pub fn lookup(&self, p: Vec3) -> f32 {
        // Written as "inside" so that NaN, which compares false, is outside.
        if !(p.cmpge(self.min).all() && p.cmple(self.max).all()) {
            return 0.0;
        }
        let g = ((p - self.min) * self.voxels_per_unit - 0.5).clamp(Vec3::ZERO, self.hi);
        debug_assert!(g.cmpge(Vec3::ZERO).all() && g.cmple(self.hi).all(), "{g}");
        // SAFETY: the clamp puts every coordinate in [0, hi], an infinite or NaN
        // one included (glam's max and min return the bound when their
        // comparison fails), and hi truncates to at most res - 1
        // (`clamp_bound`), so each converts to a u32 below res; for g >= 0
        // truncation is the floor.
        let base = unsafe { UVec3::new(g.x.to_int_unchecked(), g.y.to_int_unchecked(), g.z.to_int_unchecked()) };
        debug_assert!(base.cmplt(self.res).all(), "{base} for {}", self.res);
        let f = g - base.as_vec3();
        // SAFETY: each table has res[axis] entries and base < res.
        let [[x0, x1], [y0, y1], [z0, z1]] = unsafe {
            [
                *self.pairs[0].get_unchecked(base.x as usize),
                *self.pairs[1].get_unchecked(base.y as usize),
                *self.pairs[2].get_unchecked(base.z as usize),
            ]
        }
        .map(|p| p.map(|o| o as usize));
        // SAFETY: the tables hold offsets of voxels inside the grid (base and its
        // upper neighbour clamped to res - 1), whose sum is a voxel's offset in
        // the brick storage, which holds every voxel of the padded resolution.
        let v = |o: usize| unsafe { *self.bricks.get_unchecked(o) };
        let c00 = lerp(v(x0 + y0 + z0), v(x1 + y0 + z0), f.x);
        let c10 = lerp(v(x0 + y1 + z0), v(x1 + y1 + z0), f.x);
        let c01 = lerp(v(x0 + y0 + z1), v(x1 + y0 + z1), f.x);
        let c11 = lerp(v(x0 + y1 + z1), v(x1 + y1 + z1), f.x);
        lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z)
    }
}

impl Grid {
    /// [`Self::lookup`] at the first `len` points of a chunk, bit for bit the
    /// same values (entries from `len` on are unspecified): eight at a time with
    /// AVX2 where the CPU has it (`grid_avx2`), one by one otherwise.
    #[inline]
    pub fn lookup_chunk(&self, points: &PointChunk, len: usize, out: &mut [f32; CHUNK]) {
        #[cfg(target_arch = "x86_64")]
        if super::chunk::avx2() && super::grid_avx2::fits_gather(self) {
            // SAFETY: AVX2 was detected and the storage fits the gathers.
            unsafe { super::grid_avx2::lookup_chunk(self, points, len, out) };
            return;
        }
        self.lookup_chunk_scalar(points, len, out);
    }

    /// [`Self::lookup_chunk`] one point at a time (where AVX2 is missing).
    #[inline]
    fn lookup_chunk_scalar(&self, points: &PointChunk, len: usize, out: &mut [f32; CHUNK]) {
        points.map_into(len, out, |p| self.lookup(p));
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
    fn the_clamp_bound_never_truncates_past_the_last_voxel() {
        for n in [0u32, 1, 255, (1 << 24) - 1, 1 << 24, (1 << 24) + 1, (1 << 24) + 3, (1 << 25) - 1, u32::MAX - 1] {
            let f = largest_f32_at_most(n);
            assert!(u64::from(f as u32) <= u64::from(n), "{n}: {f}");
            // And it is the largest such float.
            assert!(f64::from(f.next_up()) > f64::from(n), "{n}: {f}");
        }
        assert_eq!(largest_f32_at_most(1000), 1000.0);
    }

    #[test]
    fn chunk_lookups_are_the_scalar_lookups_bit_for_bit() {
        // A resolution that is no multiple of the brick edge on any axis (the
        // padding, the clamped upper neighbours), in a box off the origin.
        let res = UVec3::new(7, 5, 9);
        let (min, max) = (Vec3::new(-1.0, 0.5, 2.0), Vec3::new(2.5, 1.75, 6.0));
        let mut state = 12345u32;
        let mut next = || {
            state = crate::rng::pcg_hash(state);
            crate::rng::unit_f32(state)
        };
        let data: Vec<f32> = (0..res.x * res.y * res.z).map(|_| next() * 3.0).collect();
        let g = Grid::new(res, data, min, max).unwrap();
        if !crate::density::chunk::avx2() {
            eprintln!("skipped: the AVX2 lookup (this CPU has no AVX2); only the scalar chunk path is checked");
        }
        let mut specials =
            vec![min, max, Vec3::new(min.x, 1.0, 3.0), Vec3::new(max.x, max.y, 3.0), Vec3::new(f32::NAN, 1.0, 3.0)];
        specials.push(Vec3::new(f32::INFINITY, 1.0, 3.0));
        specials.push(Vec3::new(0.0, f32::NEG_INFINITY, 3.0));
        // Voxel-centre planes and cell faces.
        specials.push(min + (Vec3::new(3.0, 2.0, 4.0) + 0.5) * (max - min) / res.as_vec3());
        specials.push(min + Vec3::new(4.0, 1.0, 8.0) * (max - min) / res.as_vec3());
        for round in 0..200 {
            let mut points = PointChunk::default();
            for k in 0..CHUNK {
                let p = match specials.get(round * CHUNK + k) {
                    Some(&p) => p,
                    // The box widened by a fifth on each side: inside and outside.
                    None => min - 0.2 * (max - min) + Vec3::new(next(), next(), next()) * 1.4 * (max - min),
                };
                points.set(k, p);
            }
            let (mut out, mut scalar) = ([f32::NAN; CHUNK], [f32::NAN; CHUNK]);
            // Every length: a short chunk looks up its first half only.
            let len = [CHUNK, 1, 8, 9][round % 4];
            g.lookup_chunk(&points, len, &mut out);
            g.lookup_chunk_scalar(&points, len, &mut scalar);
            for (k, (v, w)) in out.iter().zip(scalar).enumerate().take(len) {
                let p = points.get(k);
                assert_eq!(v.to_bits(), g.lookup(p).to_bits(), "{p}: chunk {v}, scalar {}", g.lookup(p));
                assert_eq!(w.to_bits(), g.lookup(p).to_bits(), "{p}: scalar chunk {w}");
            }
        }
        // NaN is outside (0), as is infinity.
        assert_eq!(g.lookup(Vec3::new(f32::NAN, 1.0, 3.0)), 0.0);
    }

    #[test]
    fn a_zero_resolution_axis_is_one_voxel() {
        let g = Grid::from_fn(UVec3::new(4, 4, 0), Vec3::ZERO, Vec3::ONE, |_| 2.0);
        assert_eq!(g.resolution(), UVec3::new(4, 4, 1));
        assert_eq!(g.lookup(Vec3::splat(0.5)), 2.0);
    }

    #[test]
    fn from_fn_samples_centres() {
        let g = Grid::from_fn(UVec3::new(4, 4, 4), Vec3::ZERO, Vec3::ONE, |p| p.x);
        assert_eq!(g.voxel(0, 0, 0), 0.125);
        assert_eq!(g.voxel(3, 1, 2), 0.875);
        assert!((g.lookup(Vec3::new(0.5, 0.3, 0.3)) - 0.5).abs() < 1e-6);
    }
}
