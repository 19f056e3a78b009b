//! A grid's tree as stored in an OpenVDB file (the standard 5-4-3
//! configuration), read into a flat list of leaves and tiles; the values are
//! scalars (`f32`) or vectors (`[f32; 3]`), see [`VoxelValue`].
//!
//! How it works: the tree is stored in two passes. The topology comes first: the
//! root's background value and its tiles, then, for every root child (an
//! internal node of 32^3 slots, each 128^3 voxels), its child and value masks and
//! its slot values (the tiles), recursively the same for its 16^3-slot children
//! (each slot 8^3 voxels), and for every leaf (8^3 voxels) its value mask. Then
//! come the leaf buffers, in the same order. Inside a node, slot `n` has local
//! coordinates x = n >> 2L, y = (n >> L) & (2^L - 1), z = n & (2^L - 1) (x slowest).
//!
//! Every value buffer goes through [`super::values::read_values`] (mask
//! compression, then raw, zlib or Blosc data, at full or half precision). The
//! root's background and tiles are always at full precision.
//!
//! What is kept: every leaf (its 512 values, active or not, as a lookup in
//! OpenVDB returns them) and every tile, active or not, whose value is not the
//! background or is active (inactive background tiles are the background
//! anyway).

use super::VdbError;
use super::bytes::{Bytes, bit, count_ones};
use super::values::{Encoding, read_values};
use glam::IVec3;

/// A voxel value type of a tree: a scalar or a 3-vector of 32-bit floats,
/// stored as `COMPONENTS` consecutive scalars.
pub trait VoxelValue: Copy + PartialEq + std::fmt::Debug + Send + Sync + 'static {
    /// Scalars per value (1 or 3).
    const COMPONENTS: usize;
    /// The value made of `COMPONENTS` scalars (missing ones read as 0).
    fn from_components(c: &[f32]) -> Self;
    /// The components, in order.
    fn components(&self) -> [f32; 3];
    /// The value with every component negated (OpenVDB's `-background`).
    fn negated(self) -> Self;
}

impl VoxelValue for f32 {
    const COMPONENTS: usize = 1;
    fn from_components(c: &[f32]) -> Self {
        c.first().copied().unwrap_or(0.0)
    }
    fn components(&self) -> [f32; 3] {
        [*self, 0.0, 0.0]
    }
    fn negated(self) -> Self {
        -self
    }
}

impl VoxelValue for [f32; 3] {
    const COMPONENTS: usize = 3;
    fn from_components(c: &[f32]) -> Self {
        let at = |i: usize| c.get(i).copied().unwrap_or(0.0);
        [at(0), at(1), at(2)]
    }
    fn components(&self) -> [f32; 3] {
        *self
    }
    fn negated(self) -> Self {
        self.map(|v| -v)
    }
}

/// log2 of a leaf's edge in voxels.
pub const LEAF_LOG2: u32 = 3;
/// Voxels per leaf.
pub const LEAF_VOXELS: usize = 1 << (3 * LEAF_LOG2);
/// log2 of the edge, in voxels, of the lower internal node (16^3 leaves).
pub const LOWER_TOTAL_LOG2: u32 = 7;
/// log2 of the edge, in voxels, of the upper internal node (32^3 lower nodes).
pub const UPPER_TOTAL_LOG2: u32 = 12;

/// A leaf of 8^3 voxels.
#[derive(Clone, Debug, PartialEq)]
pub struct Leaf<T = f32> {
    /// Index coordinates of the leaf's first voxel (multiples of 8).
    pub origin: IVec3,
    /// Values in OpenVDB's order: offset (x << 6) | (y << 3) | z, local coordinates.
    pub values: Vec<T>,
    /// Number of active voxels.
    pub active: u32,
    /// The value mask: bit n (OpenVDB's order) set for an active voxel.
    pub mask: Vec<u64>,
}

/// A region of constant value: a tile of an internal node or of the root.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tile<T = f32> {
    /// Index coordinates of the tile's first voxel.
    pub origin: IVec3,
    /// log2 of the tile's edge in voxels: 3 (lower-node tile), 7 (upper-node
    /// tile) or 12 (root tile).
    pub log2: u32,
    /// The value everywhere in the tile.
    pub value: T,
    /// Whether the tile is active.
    pub active: bool,
}

/// A grid's tree: background, leaves and tiles.
#[derive(Clone, Debug, PartialEq)]
pub struct Tree<T = f32> {
    /// The value everywhere outside leaves and tiles.
    pub background: T,
    /// The leaves, in file order.
    pub leaves: Vec<Leaf<T>>,
    /// Tiles that are active or not the background.
    pub tiles: Vec<Tile<T>>,
}

impl<T> Tree<T> {
    /// Active voxels: those of leaves plus the volume of active tiles.
    pub fn active_voxel_count(&self) -> u64 {
        let leaves: u64 = self.leaves.iter().map(|l| l.active as u64).sum();
        let tiles: u64 = self.tiles.iter().filter(|t| t.active).map(|t| 1u64 << (3 * t.log2)).sum();
        leaves + tiles
    }

    /// Index bounds (inclusive) of the active voxels, or None for an empty grid.
    pub fn active_index_bounds(&self) -> Option<(IVec3, IVec3)> {
        let mut b: Option<(IVec3, IVec3)> = None;
        let mut add = |lo: IVec3, hi: IVec3| {
            b = Some(match b {
                None => (lo, hi),
                Some((a, c)) => (a.min(lo), c.max(hi)),
            });
        };
        for l in &self.leaves {
            for n in (0..LEAF_VOXELS).filter(|&n| bit(&l.mask, n)) {
                let v = l.origin + slot(n, LEAF_LOG2);
                add(v, v);
            }
        }
        for t in self.tiles.iter().filter(|t| t.active) {
            add(t.origin, t.origin + IVec3::splat((1 << t.log2) - 1));
        }
        b
    }
}

impl Tree<f32> {
    /// The smallest and largest value stored in leaves and tiles (the background
    /// included when the tree has any region left to it, which it always has).
    pub fn value_range(&self) -> (f32, f32) {
        let mut lo = self.background;
        let mut hi = self.background;
        for v in self.leaves.iter().flat_map(|l| l.values.iter()).chain(self.tiles.iter().map(|t| &t.value)) {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        (lo, hi)
    }
}

/// Reads the tree whose topology starts at the cursor and whose buffers start at
/// `block_pos` (right after the topology in every file OpenVDB writes).
pub(crate) fn read_tree<T: VoxelValue>(r: &mut Bytes, enc: Encoding, block_pos: u64) -> Result<Tree<T>, VdbError> {
    let buffers = r.u32("tree buffer count")?;
    if buffers != 1 {
        return Err(VdbError::Unsupported(format!(
            "a tree with {buffers} buffers per node (only 1 is written by OpenVDB)"
        )));
    }
    let background: T = enc.full_value(r, "background value")?;
    let n_tiles = r.u32("root tile count")?;
    let n_children = r.u32("root child count")?;
    let mut tree = Tree { background, leaves: Vec::new(), tiles: Vec::new() };
    // Each tile takes 12 + value + 1 bytes: refuse counts the file cannot hold
    // before looping over them.
    let tile_bytes = 13 + enc.full_size() * T::COMPONENTS;
    if (n_tiles as usize).saturating_mul(tile_bytes) > r.remaining() {
        return Err(VdbError::Truncated {
            offset: r.pos() as u64,
            needed: n_tiles as u64 * tile_bytes as u64,
            what: "root tiles",
        });
    }
    for _ in 0..n_tiles {
        let origin = r.ivec3("root tile origin")?;
        let value = enc.full_value(r, "root tile value")?;
        let active = r.u8("root tile state")? != 0;
        aligned(origin, UPPER_TOTAL_LOG2, r.pos(), "root tile")?;
        if active || value != background {
            tree.tiles.push(Tile { origin, log2: UPPER_TOTAL_LOG2, value, active });
        }
    }
    for _ in 0..n_children {
        let origin = r.ivec3("root child origin")?;
        aligned(origin, UPPER_TOTAL_LOG2, r.pos(), "root child")?;
        read_internal(r, enc, background, 5, origin, &mut tree)?;
    }
    r.seek(block_pos, "grid buffers")?;
    // A valid tree has one node or tile per place; a corrupt one may repeat
    // them (each repeat would cost memory and time when the bricks are built).
    let mut seen = std::collections::HashSet::new();
    tree.tiles.retain(|t| seen.insert((t.origin.to_array(), t.log2)));
    for leaf in &mut tree.leaves {
        let mask = r.mask(LEAF_VOXELS, "leaf value mask")?;
        leaf.active = count_ones(&mask) as u32;
        leaf.values = read_values(r, enc, background, LEAF_VOXELS, &mask)?;
        leaf.mask = mask;
    }
    Ok(tree)
}

/// Checks that a node origin read from the file is a multiple of its extent.
fn aligned(origin: IVec3, log2: u32, offset: usize, what: &str) -> Result<(), VdbError> {
    let m = (1i32 << log2) - 1;
    if (origin & IVec3::splat(m)) != IVec3::ZERO {
        return Err(VdbError::Corrupt {
            offset: offset as u64,
            reason: format!("{what} origin {origin} is not a multiple of {}", m + 1),
        });
    }
    Ok(())
}

/// Local coordinates of slot `n` of a node with 2^log2 slots per axis.
pub(crate) fn slot(n: usize, log2: u32) -> IVec3 {
    let m = (1usize << log2) - 1;
    IVec3::new((n >> (2 * log2)) as i32, ((n >> log2) & m) as i32, (n & m) as i32)
}

/// Reads an internal node's topology (`log2` = 5: upper node, 4: lower node),
/// adding its tiles and its children's leaves (without values yet) to `tree`.
fn read_internal<T: VoxelValue>(
    r: &mut Bytes,
    enc: Encoding,
    background: T,
    log2: u32,
    origin: IVec3,
    tree: &mut Tree<T>,
) -> Result<(), VdbError> {
    let slots = 1usize << (3 * log2);
    let child_log2 = if log2 == 5 { LOWER_TOTAL_LOG2 } else { LEAF_LOG2 };
    let child_mask = r.mask(slots, "internal node child mask")?;
    let value_mask = r.mask(slots, "internal node value mask")?;
    let values = read_values(r, enc, background, slots, &value_mask)?;
    for (n, &value) in values.iter().enumerate() {
        if bit(&child_mask, n) {
            continue;
        }
        let active = bit(&value_mask, n);
        if active || value != background {
            tree.tiles.push(Tile { origin: origin + (slot(n, log2) << child_log2), log2: child_log2, value, active });
        }
    }
    for n in (0..slots).filter(|&n| bit(&child_mask, n)) {
        let child = origin + (slot(n, log2) << child_log2);
        if log2 == 5 {
            read_internal(r, enc, background, 4, child, tree)?;
        } else {
            // The leaf's topology is its value mask; the buffers pass reads it again.
            r.take(LEAF_VOXELS / 8, "leaf topology mask")?;
            tree.leaves.push(Leaf { origin: child, values: Vec::new(), active: 0, mask: Vec::new() });
        }
    }
    Ok(())
}
