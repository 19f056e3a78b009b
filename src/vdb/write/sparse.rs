//! The voxels a grid writes: a [`Tree`] of leaves only, made from a dense box of
//! values (with an activity rule) or given as leaves, and checked.
//!
//! How it works: [`sparse_from_dense`] walks the dense box leaf by leaf (8^3
//! blocks aligned to multiples of 8 in index space) and keeps a leaf only if it
//! has an active voxel. A voxel is active where the mask says so, or, without a
//! mask, where its value differs from the background (for a vector, where any
//! component differs); inactive voxels hold the background, which is what a
//! reader restores for them. [`check_leaves`] is what the writer asks of any
//! tree: no tiles, aligned leaves of 512 values, no leaf twice, finite active
//! values.

use super::VdbWriteError;
use crate::vdb::tree::{LEAF_LOG2, LEAF_VOXELS, Leaf, Tree, VoxelValue, slot};
use glam::{IVec3, UVec3};
use std::collections::HashMap;

/// A dense box of voxel values: voxel `origin + (x, y, z)` is
/// `values[x + dims.x * (y + dims.y * z)]` (x fastest, as in a `.vol` file).
#[derive(Clone, Debug, PartialEq)]
pub struct DenseVoxels<T> {
    /// Index of the box's first voxel.
    pub origin: IVec3,
    /// Voxels along x, y and z.
    pub dims: UVec3,
    /// The values, x fastest.
    pub values: Vec<T>,
}

/// A leaf tree of `dense`'s voxels: active where `mask` (same layout as the
/// values) is true, or, without a mask, where the value is not `background`.
pub fn sparse_from_dense<T: VoxelValue>(
    dense: &DenseVoxels<T>,
    background: T,
    mask: Option<&[bool]>,
) -> Result<Tree<T>, VdbWriteError> {
    let d = dense.dims.as_ivec3();
    let n = dense.dims.as_u64vec3();
    let expected = n.x.saturating_mul(n.y).saturating_mul(n.z);
    if dense.values.len() as u64 != expected || dense.dims.cmpgt(UVec3::splat(i32::MAX as u32)).any() {
        return Err(VdbWriteError::DenseSize { dims: dense.dims.to_array(), expected, found: dense.values.len() });
    }
    if let Some(m) = mask
        && m.len() != dense.values.len()
    {
        return Err(VdbWriteError::DenseSize { dims: dense.dims.to_array(), expected, found: m.len() });
    }
    let mut tree = Tree { background, leaves: Vec::new(), tiles: Vec::new() };
    if expected == 0 {
        return Ok(tree);
    }
    let (lo, hi) = (dense.origin, dense.origin + d - IVec3::ONE);
    let leaf_lo = lo >> LEAF_LOG2 as i32;
    let leaf_hi = hi >> LEAF_LOG2 as i32;
    for lx in leaf_lo.x..=leaf_hi.x {
        for ly in leaf_lo.y..=leaf_hi.y {
            for lz in leaf_lo.z..=leaf_hi.z {
                let origin = IVec3::new(lx, ly, lz) << LEAF_LOG2 as i32;
                if let Some(leaf) = dense_leaf(dense, background, mask, origin) {
                    tree.leaves.push(leaf);
                }
            }
        }
    }
    Ok(tree)
}

/// The leaf at `origin` of a dense box, or None if none of its voxels is active.
fn dense_leaf<T: VoxelValue>(
    dense: &DenseVoxels<T>,
    background: T,
    mask: Option<&[bool]>,
    origin: IVec3,
) -> Option<Leaf<T>> {
    let d = dense.dims.as_ivec3();
    // The leaf's part of the box, in box coordinates (x, y, z ranges).
    let lo = (origin - dense.origin).max(IVec3::ZERO);
    let hi = (origin + IVec3::splat(8) - dense.origin).min(d);
    let mut leaf: Option<Leaf<T>> = None;
    for z in lo.z..hi.z {
        for y in lo.y..hi.y {
            let row = d.x as usize * (y as usize + d.y as usize * z as usize);
            for x in lo.x..hi.x {
                let i = row + x as usize;
                let v = dense.values[i];
                let on = match mask {
                    Some(m) => m[i],
                    None => v != background,
                };
                if !on {
                    continue;
                }
                let l = leaf.get_or_insert_with(|| Leaf {
                    origin,
                    values: vec![background; LEAF_VOXELS],
                    active: 0,
                    mask: vec![0u64; LEAF_VOXELS / 64],
                });
                let p = IVec3::new(x, y, z) + dense.origin - origin;
                let n = (p.x as usize) << 6 | (p.y as usize) << 3 | p.z as usize;
                l.values[n] = v;
                l.mask[n / 64] |= 1 << (n % 64);
                l.active += 1;
            }
        }
    }
    leaf
}

/// Checks a tree the writer is given (see the module doc); `grid` names it in errors.
pub(super) fn check_leaves<T: VoxelValue>(grid: &str, tree: &Tree<T>) -> Result<(), VdbWriteError> {
    if let Some(t) = tree.tiles.first() {
        return Err(VdbWriteError::Tiles {
            grid: grid.to_owned(),
            count: tree.tiles.len(),
            first: t.origin.to_array(),
        });
    }
    let bad = |reason: String| VdbWriteError::BadLeaf { grid: grid.to_owned(), reason };
    if tree.background.components().iter().any(|c| !c.is_finite()) {
        return Err(bad(format!("the background {:?} is not finite", tree.background)));
    }
    let mut seen = HashMap::new();
    for (i, l) in tree.leaves.iter().enumerate() {
        if l.origin & IVec3::splat(7) != IVec3::ZERO {
            return Err(bad(format!("leaf {i} has origin {}, not a multiple of 8", l.origin)));
        }
        if l.values.len() != LEAF_VOXELS || l.mask.len() != LEAF_VOXELS / 64 {
            return Err(bad(format!(
                "leaf {i} at {} has {} values and {} mask words, expected 512 and 8",
                l.origin,
                l.values.len(),
                l.mask.len()
            )));
        }
        if let Some(j) = seen.insert(l.origin.to_array(), i) {
            return Err(bad(format!("leaves {j} and {i} both have origin {}", l.origin)));
        }
        for n in (0..LEAF_VOXELS).filter(|&n| l.mask[n / 64] >> (n % 64) & 1 == 1) {
            if l.values[n].components().iter().any(|c| !c.is_finite()) {
                let at = l.origin + slot(n, LEAF_LOG2);
                return Err(VdbWriteError::NonFinite {
                    grid: grid.to_owned(),
                    index: at.to_array(),
                    value: format!("{:?}", l.values[n]),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dense_box_keeps_only_leaves_with_active_voxels() {
        // 20 x 9 x 3 voxels from (-4, 0, 5): leaves at x -8, 0, 8 and z 0, 8 (y 0, 8).
        let dims = UVec3::new(20, 9, 3);
        let mut values = vec![0.0f32; 20 * 9 * 3];
        values[0] = 1.0; // (-4, 0, 5): leaf (-8, 0, 0)
        values[19 + 20 * (8 + 9 * 2)] = 2.0; // (15, 8, 7): leaf (8, 8, 0)
        let dense = DenseVoxels { origin: IVec3::new(-4, 0, 5), dims, values };
        let t = sparse_from_dense(&dense, 0.0, None).unwrap();
        let origins: Vec<_> = t.leaves.iter().map(|l| l.origin).collect();
        assert_eq!(origins, [IVec3::new(-8, 0, 0), IVec3::new(8, 8, 0)]);
        assert_eq!(t.active_voxel_count(), 2);
        assert_eq!(t.active_index_bounds(), Some((IVec3::new(-4, 0, 5), IVec3::new(15, 8, 7))));
        // (-4, 0, 5) is slot (4, 0, 5) of its leaf.
        assert_eq!(t.leaves[0].values[4 << 6 | 5], 1.0);
        // With a mask, a zero voxel can be active and a non-zero one inactive.
        let mut mask = vec![false; dense.values.len()];
        mask[1] = true;
        let t = sparse_from_dense(&dense, 0.0, Some(&mask)).unwrap();
        assert_eq!((t.leaves.len(), t.active_voxel_count()), (1, 1));
        assert_eq!(t.leaves[0].values[4 << 6 | 5], 0.0, "inactive voxels hold the background");
    }

    #[test]
    fn a_vector_is_active_where_any_component_differs() {
        let dense =
            DenseVoxels { origin: IVec3::ZERO, dims: UVec3::new(2, 1, 1), values: vec![[0.0, 0.0, 0.5], [0.0; 3]] };
        let t = sparse_from_dense(&dense, [0.0; 3], None).unwrap();
        assert_eq!(t.active_voxel_count(), 1);
    }

    #[test]
    fn wrong_sizes_bad_leaves_and_nan_are_refused() {
        let dense = DenseVoxels { origin: IVec3::ZERO, dims: UVec3::new(2, 2, 2), values: vec![1.0f32; 7] };
        let e = sparse_from_dense(&dense, 0.0, None).unwrap_err();
        assert!(e.to_string().contains("[2, 2, 2]") && e.to_string().contains('7'), "{e}");
        let dense = DenseVoxels { origin: IVec3::ZERO, dims: UVec3::new(2, 1, 1), values: vec![1.0f32, f32::NAN] };
        let t = sparse_from_dense(&dense, 0.0, None).unwrap();
        let e = check_leaves("density", &t).unwrap_err();
        assert!(matches!(&e, VdbWriteError::NonFinite { index: [1, 0, 0], .. }), "{e}");
        let mut t2 = sparse_from_dense(&DenseVoxels { values: vec![1.0f32, 1.0], ..dense }, 0.0, None).unwrap();
        t2.leaves.push(t2.leaves[0].clone());
        assert!(check_leaves("density", &t2).unwrap_err().to_string().contains("both have origin"));
        t2.leaves[1].origin = IVec3::new(3, 0, 0);
        assert!(check_leaves("density", &t2).unwrap_err().to_string().contains("not a multiple of 8"));
    }
}
