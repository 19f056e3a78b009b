//! A sparse voxel grid in bricks of 8^3 (OpenVDB's leaves), for OpenVDB
//! densities and temperatures: only the bricks that hold something are stored,
//! so a grid whose dense box would not fit in memory, or in a GPU buffer, still
//! renders.
//!
//! How it works: index space (integer voxel coordinates, a voxel's value at its
//! coordinate, as in OpenVDB) is cut into chunks of 128^3 voxels (16^3 bricks).
//! A dense top table over the chunks that the tree reaches holds a chunk number
//! for each; a chunk is 4096 brick numbers; a brick is 512 values, x fastest.
//! Chunk 0 and brick 0 are the background: everything outside the tree's leaves
//! and tiles points there, and space outside the top table is the background
//! too. A tile of the lower internal node (8^3) is one shared constant brick; a
//! tile of the upper internal node (128^3) or of the root (4096^3) is a shared
//! constant chunk (one per value), so tiles cost no memory per voxel. A lookup
//! maps the world point to continuous index coordinates by the inverse of the
//! grid's [`Placement`] (any affine map: a turned grid renders exactly, with no
//! resampling; a scale-translate map inverts per axis, `1 / scale`, as it always
//! did, so its lookups keep their bits), takes the eight voxels around it
//! (`floor`, `floor + 1`) through the two tables and blends them trilinearly;
//! when all eight lie in one brick (7 lookups in 8 per axis) the brick is found
//! once. The GPU backend uploads the same three arrays.
//!
//! Densities are >= 0 by the conventions: negative and NaN values (a level set's
//! inside, a broken file) are stored as 0, and counted in [`SparseStats`].
//!
//! Boxes cross between world and index space by their eight corners
//! ([`Placement::box_of`]), so [`SparseGrid::world_bounds`] and
//! [`SparseGrid::bounds_in`] stay conservative under any turn.
//!
//! Where the pieces are: this file holds the storage, the lookups and the
//! bounds the majorant grid reads; `build` makes the tables from an OpenVDB
//! tree ([`SparseGrid::from_tree`]); `placement` the affine map.

mod build;
mod placement;

pub use placement::{Placement, rotation_xyz_deg};

use glam::{IVec3, Mat3, UVec3, Vec3};

/// log2 of a brick's edge in voxels (OpenVDB's leaf).
pub const BRICK_LOG2: u32 = 3;
/// log2 of a chunk's edge in bricks.
pub const CHUNK_LOG2: u32 = 4;
/// Values per brick.
pub const BRICK_VALUES: usize = 1 << (3 * BRICK_LOG2);
/// Bricks per chunk.
pub const CHUNK_BRICKS: usize = 1 << (3 * CHUNK_LOG2);
/// log2 of a chunk's edge in voxels.
const CHUNK_VOXELS_LOG2: u32 = BRICK_LOG2 + CHUNK_LOG2;
/// Most top-table entries accepted: 2^24 chunks (a 64 MiB table) cover a box of
/// 32768^3 voxels; a tree reaching further (far-apart tiles, a corrupt origin)
/// is refused rather than allocated.
pub const MAX_TOP_ENTRIES: u64 = 1 << 24;
/// Most distinct tile values: each costs a constant brick and chunk (18 KiB),
/// and real files have a handful (the background, a fog's 1); a corrupt file
/// with thousands would otherwise cost memory out of all proportion to its size.
pub const MAX_CONSTANT_VALUES: usize = 4096;
/// Continuous index coordinates beyond this magnitude are outside any tree the
/// top table can hold (and far from i32 overflow in `floor + 1`).
const INDEX_LIMIT: f32 = (1u32 << 30) as f32;

/// What a sparse grid holds, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SparseStats {
    /// Active voxels of the tree (leaf voxels plus active tile volume).
    pub active_voxels: u64,
    /// Bricks stored, the background and constant bricks included.
    pub bricks: u32,
    /// Chunks stored, the background and constant chunks included.
    pub chunks: u32,
    /// Top-table entries.
    pub top_entries: u32,
    /// Bytes of the three arrays.
    pub bytes: u64,
    /// Negative or NaN values stored as 0.
    pub clamped_values: u64,
}

/// Why a tree cannot become a sparse grid.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SparseError {
    /// The tree reaches too far for the top table.
    #[error(
        "the grid spans {chunks} chunks of 128^3 voxels (index {lo} to {hi}); at most {MAX_TOP_ENTRIES} are supported"
    )]
    TooLarge {
        /// Chunks its box would need.
        chunks: u64,
        /// Lowest index reached.
        lo: IVec3,
        /// Highest index reached.
        hi: IVec3,
    },
    /// A tree reaching beyond the index range lookups handle.
    #[error("the grid reaches index {lo} .. {hi}, beyond the +-2^30 volscope handles")]
    OutOfRange {
        /// Lowest index reached.
        lo: IVec3,
        /// Highest index reached.
        hi: IVec3,
    },
    /// More distinct tile values than constant bricks are kept for.
    #[error("more than {MAX_CONSTANT_VALUES} distinct tile values (a constant brick and chunk each)")]
    TooManyTileValues,
    /// An index-to-world map that f32 cannot hold, or that cannot be inverted.
    #[error(
        "the transform (matrix {}, offset {}) is singular or not representable in 32-bit floats",
        .placement.linear,
        .placement.offset
    )]
    BadTransform {
        /// The index-to-world map (boxed: a matrix would make every error large).
        placement: Box<Placement>,
    },
    /// More bricks than 32-bit brick numbers address.
    #[error("{0} bricks exceed the 2^32 that brick numbers address")]
    TooManyBricks(u64),
}

/// A sparse grid of densities placed in the world by an index-to-world map.
#[derive(Clone, Debug, PartialEq)]
pub struct SparseGrid {
    /// The chunk coordinate of the top table's first entry.
    chunk_origin: IVec3,
    /// Top-table size in chunks per axis.
    chunk_dims: UVec3,
    /// Chunk number per top entry, x fastest.
    top: Vec<u32>,
    /// Brick numbers, [`CHUNK_BRICKS`] per chunk, x fastest inside the chunk.
    chunks: Vec<u32>,
    /// Values, [`BRICK_VALUES`] per brick, x fastest inside the brick.
    bricks: Vec<f32>,
    /// Largest and smallest value of each brick.
    brick_range: Vec<[f32; 2]>,
    /// Largest and smallest value of each chunk, and whether all its bricks are
    /// one (a tile or the background): the majorant reads whole chunks at once.
    chunk_range: Vec<([f32; 2], bool)>,
    /// The value outside the bricks (>= 0).
    background: f32,
    /// Index to world.
    placement: Placement,
    /// The inverse of `placement` in f32: index = index_from_world * world + index_offset.
    index_from_world: Mat3,
    index_offset: Vec3,
    /// `index_from_world`'s diagonal, and whether it is all there is: an
    /// unturned grid's lookup then takes 3 multiplies, not 9 (a vdb_plume frame
    /// took 9% longer with the full matrix, release, shared machine).
    index_scale: Vec3,
    axis_aligned: bool,
    /// Inclusive index bounds of the active voxels (None: no active voxel).
    active_bounds: Option<(IVec3, IVec3)>,
    stats: SparseStats,
}

/// The f32 world-to-index map lookups use (the inverse of `p`), refusing maps
/// that are singular, or whose f32 form is infinite, NaN or has a zero row or
/// column (an f64 scale that f32 rounds to 0 or infinity): the grid would
/// silently vanish. A map with one non-zero entry per row and column (a scale,
/// maybe after quarter turns) takes the f32 reciprocals of its f32 entries,
/// `1.0f32 / scale as f32`, as scale-translate maps always did (the f64
/// reciprocal rounded to f32 can differ by an ulp, which changes images).
fn world_to_index(p: &Placement) -> Result<(Mat3, Vec3), SparseError> {
    let bad = || SparseError::BadTransform { placement: Box::new(*p) };
    let inv = p.inverse().ok_or_else(bad)?;
    let forward = p.linear.as_mat3();
    let m = if p.axis_permutation().is_some() {
        Mat3::from_cols_array(&forward.transpose().to_cols_array().map(|v| if v != 0.0 { 1.0 / v } else { 0.0 }))
    } else {
        inv.linear.as_mat3()
    };
    let offset = inv.offset.as_vec3();
    let rows_nonzero = (0..3).all(|r| m.row(r) != Vec3::ZERO && forward.col(r) != Vec3::ZERO);
    let ok = m.is_finite() && offset.is_finite() && forward.is_finite() && rows_nonzero;
    if ok { Ok((m, offset)) } else { Err(bad()) }
}

/// The diagonal of the world-to-index matrix `m` of the placement `p`, and
/// whether it is all of `m`: where `p` is a scale with no turn
/// ([`Placement::is_diagonal`]; `m` is then its entrywise reciprocal).
fn diagonal(m: &Mat3, p: &Placement) -> (Vec3, bool) {
    (Vec3::new(m.x_axis.x, m.y_axis.y, m.z_axis.z), p.is_diagonal())
}

/// Offset of local coordinates `l` in a cube of 2^log2 per axis, x fastest.
#[inline(always)]
fn local(l: IVec3, log2: u32) -> usize {
    (l.x as usize) | ((l.y as usize) << log2) | ((l.z as usize) << (2 * log2))
}

impl SparseGrid {
    /// What the grid holds.
    pub fn stats(&self) -> SparseStats {
        self.stats
    }

    /// Index to world.
    pub fn placement(&self) -> Placement {
        self.placement
    }

    /// The same values placed by another index-to-world map (the scene's own
    /// transform, `fit`).
    pub fn with_placement(mut self, placement: Placement) -> Result<Self, SparseError> {
        (self.index_from_world, self.index_offset) = world_to_index(&placement)?;
        (self.index_scale, self.axis_aligned) = diagonal(&self.index_from_world, &placement);
        self.placement = placement;
        Ok(self)
    }

    /// The value outside the bricks.
    pub fn background(&self) -> f32 {
        self.background
    }

    /// Inclusive index bounds of the active voxels (None when there are none).
    pub fn active_index_bounds(&self) -> Option<(IVec3, IVec3)> {
        self.active_bounds
    }

    /// The world box where the grid can differ from its background: the
    /// active voxels' index box widened by one voxel on every side (the reach
    /// of the trilinear blend), mapped to the world by its eight corners (a
    /// turned grid's box is the box around the turned one). None without
    /// active voxels.
    pub fn world_bounds(&self) -> Option<(Vec3, Vec3)> {
        let (lo, hi) = self.active_bounds?;
        let (a, b) = self.placement.box_of(lo.as_dvec3() - 1.0, hi.as_dvec3() + 1.0);
        Some((a.as_vec3(), b.as_vec3()))
    }

    /// The value of voxel `ijk` (index space).
    #[inline]
    pub fn voxel(&self, ijk: IVec3) -> f32 {
        self.bricks[self.brick_of(ijk) * BRICK_VALUES + local(ijk & IVec3::splat(7), BRICK_LOG2)]
    }

    /// The brick number holding voxel `ijk` (0, the background, outside the table).
    #[inline]
    fn brick_of(&self, ijk: IVec3) -> usize {
        let c = (ijk >> CHUNK_VOXELS_LOG2 as i32) - self.chunk_origin;
        let d = self.chunk_dims.as_ivec3();
        if c.cmplt(IVec3::ZERO).any() || c.cmpge(d).any() {
            return 0;
        }
        let t = c.x as usize + d.x as usize * (c.y as usize + d.y as usize * c.z as usize);
        let chunk = self.top[t] as usize;
        let in_chunk = (ijk >> BRICK_LOG2 as i32) & IVec3::splat((1 << CHUNK_LOG2) - 1);
        self.chunks[chunk * CHUNK_BRICKS + local(in_chunk, CHUNK_LOG2)] as usize
    }

    /// Continuous index coordinates of the world point `p`.
    #[inline]
    pub fn index_of(&self, p: Vec3) -> Vec3 {
        // The branch goes one way for the whole grid (well predicted).
        if self.axis_aligned {
            p * self.index_scale + self.index_offset
        } else {
            self.index_from_world * p + self.index_offset
        }
    }

    /// Trilinear lookup at world point `p` between voxel values at integer
    /// index coordinates; the background beyond the bricks.
    #[inline]
    pub fn lookup(&self, p: Vec3) -> f32 {
        let g = self.index_of(p);
        // Every axis compared, so that a NaN on any of them fails the test too.
        if !g.abs().cmplt(Vec3::splat(INDEX_LIMIT)).all() {
            return self.background;
        }
        // floor(g) by truncation and a correction below 0: `f32::floor` is a libm
        // call without SSE4.1 (7.6% of a vdb_plume frame, perf); |g| < 2^30 here.
        let t = g.as_ivec3();
        let i = t - IVec3::select(g.cmplt(t.as_vec3()), IVec3::ONE, IVec3::ZERO);
        let f = g - i.as_vec3();
        let l = i & IVec3::splat(7);
        let c = if l.cmplt(IVec3::splat(7)).all() {
            // All eight voxels in one brick (7 lookups in 8 per axis).
            let brick = self.brick_of(i);
            if brick == 0 {
                // The background brick: most lookups of a sparse grid, in its
                // empty space, end here without blending.
                return self.background;
            }
            let d = &self.bricks[brick * BRICK_VALUES..][..BRICK_VALUES];
            let o = local(l, BRICK_LOG2);
            [d[o], d[o + 1], d[o + 8], d[o + 9], d[o + 64], d[o + 65], d[o + 72], d[o + 73]]
        } else {
            // The eight voxels straddle bricks on the axes where l is 7: find
            // each brick once (up to 8 when all three cross, 2 when one does).
            let cross = l.cmpeq(IVec3::splat(7));
            let step = IVec3::select(cross, IVec3::ONE, IVec3::ZERO);
            let mut bricks = [usize::MAX; 8];
            let mut c = [0.0f32; 8];
            for (n, v) in c.iter_mut().enumerate() {
                let o = IVec3::new(n as i32 & 1, (n as i32 >> 1) & 1, (n as i32 >> 2) & 1);
                let m = o * step;
                let key = (m.x | (m.y << 1) | (m.z << 2)) as usize;
                if bricks[key] == usize::MAX {
                    bricks[key] = self.brick_of(i + m);
                }
                *v = self.bricks[bricks[key] * BRICK_VALUES + local((l + o) & IVec3::splat(7), BRICK_LOG2)];
            }
            c
        };
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let y0 = lerp(lerp(c[0], c[1], f.x), lerp(c[2], c[3], f.x), f.y);
        let y1 = lerp(lerp(c[4], c[5], f.x), lerp(c[6], c[7], f.x), f.y);
        lerp(y0, y1, f.z)
    }

    /// (max, min) of every value a lookup inside the world box [`lo`, `hi`] can
    /// blend: the bricks reached by the voxels around the box's index range,
    /// the background where they are missing. For the majorant grid.
    pub fn bounds_in(&self, lo: Vec3, hi: Vec3) -> [f32; 2] {
        // The index box around the eight corners' images, each mapped as a
        // lookup maps it (f32), so a lookup inside the box lies inside it up to
        // the rounding the one-voxel margin below absorbs.
        let (mut gmin, mut gmax) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for n in 0..8 {
            let corner = Vec3::select(glam::BVec3::new(n & 1 != 0, n & 2 != 0, n & 4 != 0), hi, lo);
            let g = self.index_of(corner);
            (gmin, gmax) = (gmin.min(g), gmax.max(g));
        }
        let clamp = |v: Vec3| v.clamp(Vec3::splat(-INDEX_LIMIT), Vec3::splat(INDEX_LIMIT));
        // A lookup at g blends voxels floor(g) and floor(g) + 1; one voxel more on
        // each side absorbs the f32 rounding of the world-to-index map.
        let i0 = (clamp(gmin).floor().as_ivec3() - 1) >> BRICK_LOG2 as i32;
        let i1 = (clamp(gmax).floor().as_ivec3() + 2) >> BRICK_LOG2 as i32;
        // Bricks outside the top table are all background: clip the loop to the
        // table, and count the background if the box reaches beyond it.
        let t0 = self.chunk_origin << CHUNK_LOG2 as i32;
        let t1 = t0 + (self.chunk_dims.as_ivec3() << CHUNK_LOG2 as i32) - 1;
        let (c0, c1) = (i0.max(t0), i1.min(t1));
        let mut out = [f32::MIN, f32::MAX];
        let mut add = |r: [f32; 2]| {
            out = [out[0].max(r[0]), out[1].min(r[1])];
        };
        if i0.cmplt(t0).any() || i1.cmpgt(t1).any() || c0.cmpgt(c1).any() {
            add([self.background, self.background]);
        }
        if c0.cmpgt(c1).any() {
            return out;
        }
        // Chunk by chunk: a chunk wholly inside the range, or made of one brick,
        // counts by its own range; only the chunks the range cuts are walked
        // brick by brick (so a coarse cell over a huge grid costs its chunks).
        let (k0, k1) = (c0 >> CHUNK_LOG2 as i32, c1 >> CHUNK_LOG2 as i32);
        let d = self.chunk_dims.as_ivec3();
        for kz in k0.z..=k1.z {
            for ky in k0.y..=k1.y {
                for kx in k0.x..=k1.x {
                    let k = IVec3::new(kx, ky, kz);
                    let c = k - self.chunk_origin;
                    let chunk = self.top[c.x as usize + d.x as usize * (c.y as usize + d.y as usize * c.z as usize)];
                    let (range, uniform) = self.chunk_range[chunk as usize];
                    let (b0, b1) = (k << CHUNK_LOG2 as i32, (k << CHUNK_LOG2 as i32) + (1 << CHUNK_LOG2) - 1);
                    if uniform || (c0.cmple(b0).all() && c1.cmpge(b1).all()) {
                        add(range);
                        continue;
                    }
                    let (l0, l1) = (c0.max(b0), c1.min(b1));
                    for z in l0.z..=l1.z {
                        for y in l0.y..=l1.y {
                            for x in l0.x..=l1.x {
                                let brick = self.brick_of(IVec3::new(x, y, z) << BRICK_LOG2 as i32);
                                add(self.brick_range[brick]);
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The three arrays, for the GPU: top table, chunks, bricks.
    pub fn arrays(&self) -> (&[u32], &[u32], &[f32]) {
        (&self.top, &self.chunks, &self.bricks)
    }

    /// The top table's first chunk coordinate and size.
    pub fn table_box(&self) -> (IVec3, UVec3) {
        (self.chunk_origin, self.chunk_dims)
    }

    /// The continuous index coordinates are `matrix * p + offset`: the two,
    /// for the GPU.
    pub fn index_from_world(&self) -> (Mat3, Vec3) {
        (self.index_from_world, self.index_offset)
    }

    /// Largest value (for limits and normalisation).
    pub fn max_value(&self) -> f32 {
        self.brick_range.iter().fold(self.background, |m, r| m.max(r[0]))
    }

    /// Multiplies every value by `s`.
    pub fn scaled(mut self, s: f32) -> Self {
        if s != 1.0 {
            self.bricks.iter_mut().for_each(|v| *v *= s);
            self.brick_range.iter_mut().for_each(|r| *r = [r[0] * s, r[1] * s]);
            self.chunk_range.iter_mut().for_each(|(r, _)| *r = [r[0] * s, r[1] * s]);
            self.background *= s;
        }
        self
    }

    /// Samples the grid at the cell centres of a dense grid of `res` cells over
    /// the world box [`min`, `max`] (for `volscope convert`).
    pub fn resample(&self, res: UVec3, min: Vec3, max: Vec3) -> super::Grid {
        super::Grid::from_fn(res, min, max, |p| self.lookup(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vdb::{IndexToWorld, Leaf, Tile, Tree};
    use glam::DVec3;

    fn unit_map() -> IndexToWorld {
        IndexToWorld { scale: DVec3::ONE, translation: DVec3::ZERO, map_type: "ScaleMap" }
    }

    fn tile(origin: IVec3, log2: u32, value: f32) -> Tile {
        Tile { origin, log2, value, active: true }
    }

    /// A root tile (4096^3), an upper-node tile (128^3), a lower-node tile (8^3)
    /// and a leaf, at negative and positive origins.
    fn tree() -> Tree {
        let values = (0..512).map(|n| (n >> 6) as f32).collect(); // x of the voxel
        Tree {
            background: 0.25,
            leaves: vec![Leaf { origin: IVec3::new(-8, 0, 0), values, active: 512, mask: vec![u64::MAX; 8] }],
            tiles: vec![
                tile(IVec3::new(-4096, -4096, 0), 12, 2.0),
                tile(IVec3::new(128, 0, 0), 7, 3.0),
                tile(IVec3::new(0, 8, 0), 3, 4.0),
            ],
        }
    }

    #[test]
    fn tiles_at_every_level_and_leaves_read_back() {
        let g = SparseGrid::from_tree(&tree(), unit_map()).unwrap();
        assert_eq!(g.voxel(IVec3::new(-1, -1, 5)), 2.0);
        assert_eq!(g.voxel(IVec3::new(-4096, -4096, 4095)), 2.0);
        assert_eq!(g.voxel(IVec3::new(200, 100, 127)), 3.0);
        assert_eq!(g.voxel(IVec3::new(3, 12, 7)), 4.0);
        assert_eq!(g.voxel(IVec3::new(-3, 2, 1)), 5.0);
        assert_eq!(g.voxel(IVec3::new(5000, 0, 0)), 0.25);
        assert_eq!(g.voxel(IVec3::new(0, 0, -1)), 0.25);
        // Trilinear between a leaf voxel (x = 7, value 7) and the background.
        assert!((g.lookup(Vec3::new(-0.5, 2.0, 1.0)) - 0.5 * (7.0 + 0.25)).abs() < 1e-6);
        // Three tiles as constant bricks and chunks: a handful of bricks only.
        let st = g.stats();
        assert!(st.bricks <= 6, "{st:?}");
        assert_eq!(st.active_voxels, 4096u64.pow(3) + 128u64.pow(3) + 512 + 512);
    }

    #[test]
    fn bounds_never_fall_below_a_lookup() {
        let g = SparseGrid::from_tree(&tree(), unit_map()).unwrap();
        let rng = crate::rng::PixelSampler::new(3, 0, 9);
        let mut stream = crate::rng::Cursor::new(rng.stream(0));
        for _ in 0..2000 {
            let c = Vec3::new(stream.next() * 400.0 - 200.0, stream.next() * 60.0 - 30.0, stream.next() * 60.0 - 30.0);
            let h = Vec3::splat(stream.next() * 20.0 + 0.1);
            let [hi, lo] = g.bounds_in(c - h, c + h);
            for _ in 0..8 {
                let p = c - h + 2.0 * h * Vec3::new(stream.next(), stream.next(), stream.next());
                let v = g.lookup(p);
                assert!(v <= hi && v >= lo, "{v} outside [{lo}, {hi}] at {p} in {c} +- {h}");
            }
        }
    }

    #[test]
    fn far_apart_tiles_are_refused_not_allocated() {
        let t = Tree {
            background: 0.0,
            leaves: vec![],
            tiles: vec![tile(IVec3::ZERO, 12, 1.0), tile(IVec3::splat(1 << 29), 12, 1.0)],
        };
        assert!(matches!(SparseGrid::from_tree(&t, unit_map()), Err(SparseError::TooLarge { .. })));
    }

    #[test]
    fn negative_and_nan_values_are_stored_as_zero() {
        let mut values = vec![-1.0f32; 512];
        values[0] = f32::NAN;
        values[1] = 2.0;
        let t = Tree {
            background: -3.0,
            leaves: vec![Leaf { origin: IVec3::ZERO, values, active: 512, mask: vec![u64::MAX; 8] }],
            tiles: vec![],
        };
        let g = SparseGrid::from_tree(&t, unit_map()).unwrap();
        assert_eq!(g.background(), 0.0);
        assert_eq!(g.voxel(IVec3::ZERO), 0.0);
        // OpenVDB's offset 1 is z = 1.
        assert_eq!(g.voxel(IVec3::new(0, 0, 1)), 2.0);
        assert_eq!(g.stats().clamped_values, 512 - 1 + 1);
    }
}
