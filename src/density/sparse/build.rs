//! Building a [`SparseGrid`] from an OpenVDB tree.
//!
//! How it works: the index box that the tree's leaves and tiles reach sets the
//! top table (refused beyond [`MAX_TOP_ENTRIES`] chunks or the index range
//! lookups handle). Chunk 0 and brick 0 start as the background. Tiles go in
//! largest first: a tile of 128^3 voxels or more points its top entries at a
//! constant chunk, a smaller one points its brick at a constant brick (one of
//! each per distinct value, at most [`MAX_CONSTANT_VALUES`]); then every leaf
//! becomes a brick of its own, its values reordered from OpenVDB's x-slowest
//! order to x fastest. A chunk shared by several entries is copied before one
//! of its bricks is replaced. Last, the largest and smallest value of every
//! brick and chunk, and the [`SparseStats`]. Negative and NaN values are stored
//! as 0 and counted.

use super::{
    BRICK_LOG2, BRICK_VALUES, CHUNK_BRICKS, CHUNK_LOG2, CHUNK_VOXELS_LOG2, INDEX_LIMIT, MAX_CONSTANT_VALUES,
    MAX_TOP_ENTRIES, Placement, SparseError, SparseGrid, SparseStats, diagonal, local, world_to_index,
};
use crate::vdb::Tree;
use glam::{IVec3, UVec3};
use std::collections::HashMap;

/// A density value as stored: negative and NaN become 0.
#[inline]
fn clean(v: f32, clamped: &mut u64) -> f32 {
    if v >= 0.0 {
        v
    } else {
        *clamped += 1;
        0.0
    }
}

struct Builder {
    chunk_origin: IVec3,
    chunk_dims: UVec3,
    top: Vec<u32>,
    chunks: Vec<u32>,
    bricks: Vec<f32>,
    constant_bricks: HashMap<u32, u32>,
    constant_chunks: HashMap<u32, u32>,
    /// Which chunks are shared (constant or background), to copy before writing.
    shared_chunk: Vec<bool>,
    clamped: u64,
}

impl Builder {
    fn top_index(&self, chunk: IVec3) -> Option<usize> {
        let c = chunk - self.chunk_origin;
        if c.cmplt(IVec3::ZERO).any() || c.as_uvec3().cmpge(self.chunk_dims).any() {
            return None;
        }
        let c = c.as_uvec3();
        Some(c.x as usize + self.chunk_dims.x as usize * (c.y as usize + self.chunk_dims.y as usize * c.z as usize))
    }

    fn constant_brick(&mut self, v: f32) -> Result<u32, SparseError> {
        if let Some(&b) = self.constant_bricks.get(&v.to_bits()) {
            return Ok(b);
        }
        if self.constant_bricks.len() >= MAX_CONSTANT_VALUES {
            return Err(SparseError::TooManyTileValues);
        }
        let b = (self.bricks.len() / BRICK_VALUES) as u32;
        self.bricks.extend(std::iter::repeat_n(v, BRICK_VALUES));
        self.constant_bricks.insert(v.to_bits(), b);
        Ok(b)
    }

    fn constant_chunk(&mut self, v: f32) -> Result<u32, SparseError> {
        if let Some(&c) = self.constant_chunks.get(&v.to_bits()) {
            return Ok(c);
        }
        let b = self.constant_brick(v)?;
        let c = (self.chunks.len() / CHUNK_BRICKS) as u32;
        self.chunks.extend(std::iter::repeat_n(b, CHUNK_BRICKS));
        self.shared_chunk.push(true);
        self.constant_chunks.insert(v.to_bits(), c);
        Ok(c)
    }

    /// The chunk at top entry `t`, made private (copied from a shared one) so a
    /// brick in it can be replaced.
    fn private_chunk(&mut self, t: usize) -> u32 {
        let c = self.top[t];
        if !self.shared_chunk[c as usize] {
            return c;
        }
        let start = c as usize * CHUNK_BRICKS;
        let copy: Vec<u32> = self.chunks[start..start + CHUNK_BRICKS].to_vec();
        let n = (self.chunks.len() / CHUNK_BRICKS) as u32;
        self.chunks.extend(copy);
        self.shared_chunk.push(false);
        self.top[t] = n;
        n
    }

    /// Points the brick containing voxel `origin` at brick `b`.
    fn set_brick(&mut self, origin: IVec3, b: u32) {
        let Some(t) = self.top_index(origin >> CHUNK_VOXELS_LOG2 as i32) else { return };
        let c = self.private_chunk(t);
        let in_chunk = (origin >> BRICK_LOG2 as i32) & IVec3::splat((1 << CHUNK_LOG2) - 1);
        self.chunks[c as usize * CHUNK_BRICKS + local(in_chunk, CHUNK_LOG2)] = b;
    }
}

impl SparseGrid {
    /// The grid of `tree` placed by `placement` (index to world: a file's
    /// [`crate::vdb::IndexToWorld`], or that followed by a scene's placement).
    pub fn from_tree(tree: &Tree, placement: impl Into<Placement>) -> Result<Self, SparseError> {
        let placement = placement.into();
        let (index_from_world, index_offset) = world_to_index(&placement)?;
        let (index_scale, axis_aligned) = diagonal(&index_from_world, &placement);
        let mut clamped = 0u64;
        let background = clean(tree.background, &mut clamped);
        // The index box the leaves and tiles reach.
        let regions =
            tree.leaves.iter().map(|l| (l.origin, BRICK_LOG2)).chain(tree.tiles.iter().map(|t| (t.origin, t.log2)));
        let mut reach: Option<(IVec3, IVec3)> = None;
        for (o, log2) in regions {
            let hi = o + IVec3::splat((1 << log2) - 1);
            reach = Some(match reach {
                None => (o, hi),
                Some((a, b)) => (a.min(o), b.max(hi)),
            });
        }
        let (chunk_origin, chunk_dims) = match reach {
            None => (IVec3::ZERO, UVec3::ZERO),
            Some((lo, hi)) => {
                let limit = IVec3::splat(INDEX_LIMIT as i32);
                if lo.cmplt(-limit).any() || hi.cmpge(limit).any() {
                    return Err(SparseError::OutOfRange { lo, hi });
                }
                let (c0, c1) = (lo >> CHUNK_VOXELS_LOG2 as i32, hi >> CHUNK_VOXELS_LOG2 as i32);
                // Up to 2^25 chunks per axis from i32 origins: the product needs
                // more than 64 bits, so saturate.
                let dims = (c1 - c0 + 1).as_i64vec3();
                let chunks = (dims.x as u64).saturating_mul(dims.y as u64).saturating_mul(dims.z as u64);
                if chunks > MAX_TOP_ENTRIES {
                    return Err(SparseError::TooLarge { chunks, lo, hi });
                }
                (c0, (c1 - c0 + 1).as_uvec3())
            }
        };
        let entries = (chunk_dims.x * chunk_dims.y * chunk_dims.z) as usize;
        let mut b = Builder {
            chunk_origin,
            chunk_dims,
            top: vec![0; entries],
            chunks: vec![0; CHUNK_BRICKS],
            bricks: vec![background; BRICK_VALUES],
            constant_bricks: HashMap::from([(background.to_bits(), 0)]),
            constant_chunks: HashMap::from([(background.to_bits(), 0)]),
            shared_chunk: vec![true],
            clamped,
        };
        // Largest tiles first: smaller tiles and leaves inside them (a corrupt
        // tree) then overwrite, never the other way round.
        let mut tiles: Vec<_> = tree.tiles.iter().collect();
        tiles.sort_by_key(|t| std::cmp::Reverse(t.log2));
        for t in tiles {
            let v = clean(t.value, &mut b.clamped);
            if t.log2 >= CHUNK_VOXELS_LOG2 {
                let c = b.constant_chunk(v)?;
                let n = 1i32 << (t.log2 - CHUNK_VOXELS_LOG2);
                let c0 = t.origin >> CHUNK_VOXELS_LOG2 as i32;
                for z in 0..n {
                    for y in 0..n {
                        for x in 0..n {
                            if let Some(i) = b.top_index(c0 + IVec3::new(x, y, z)) {
                                b.top[i] = c;
                            }
                        }
                    }
                }
            } else {
                let brick = b.constant_brick(v)?;
                b.set_brick(t.origin, brick);
            }
        }
        for leaf in &tree.leaves {
            let n = (b.bricks.len() / BRICK_VALUES) as u64;
            if n >= u32::MAX as u64 {
                return Err(SparseError::TooManyBricks(n + 1));
            }
            let mut values = [0.0f32; BRICK_VALUES];
            for (i, v) in leaf.values.iter().enumerate().take(BRICK_VALUES) {
                // OpenVDB's order is x slowest: i = (x << 6) | (y << 3) | z.
                let l = crate::vdb::tree::slot(i, BRICK_LOG2);
                values[local(l, BRICK_LOG2)] = clean(*v, &mut b.clamped);
            }
            b.bricks.extend_from_slice(&values);
            b.set_brick(leaf.origin, n as u32);
        }
        let brick_range: Vec<[f32; 2]> = b
            .bricks
            .chunks_exact(BRICK_VALUES)
            .map(|c| c.iter().fold([f32::MIN, f32::MAX], |[hi, lo], &v| [hi.max(v), lo.min(v)]))
            .collect();
        let chunk_range = b
            .chunks
            .chunks_exact(CHUNK_BRICKS)
            .map(|c| {
                let r = c.iter().fold([f32::MIN, f32::MAX], |[hi, lo], &i| {
                    let r = brick_range[i as usize];
                    [hi.max(r[0]), lo.min(r[1])]
                });
                (r, c.iter().all(|&i| i == c[0]))
            })
            .collect();
        let stats = SparseStats {
            active_voxels: tree.active_voxel_count(),
            bricks: (b.bricks.len() / BRICK_VALUES) as u32,
            chunks: (b.chunks.len() / CHUNK_BRICKS) as u32,
            top_entries: b.top.len() as u32,
            bytes: (b.top.len() * 4 + b.chunks.len() * 4 + b.bricks.len() * 4) as u64,
            clamped_values: b.clamped,
        };
        Ok(Self {
            chunk_origin,
            chunk_dims,
            top: b.top,
            chunks: b.chunks,
            bricks: b.bricks,
            brick_range,
            chunk_range,
            background,
            index_from_world,
            index_offset,
            index_scale,
            axis_aligned,
            placement,
            active_bounds: tree.active_index_bounds(),
            stats,
        })
    }
}
