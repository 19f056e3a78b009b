//! The ray marcher's own bakes for an OpenVDB density (`render.auto_bake`, on
//! by default): a dense copy of the sparse grid, and the light depth at a
//! resolution taken from the grid's voxels, so that a file opened as it comes
//! renders at the speed a hand-tuned scene gets.
//!
//! How it works: both bakes are chosen in the build, after the file is read,
//! from what the grid and the volume are.
//!
//! - **Density.** A sparse lookup finds each of its eight voxels through the
//!   top table, a chunk and a brick; a dense grid's lookup is arithmetic on one
//!   array, eight at a time in the marcher's forward loop. The dense copy has
//!   one cell per voxel, centred on it, over the volume's bounds widened by one
//!   voxel, filled with the voxels' stored values: trilinear lookups inside the
//!   volume then blend the same eight values with the same weights as the
//!   sparse lookup (equal to float rounding, tested), so the image is the
//!   sparse grid's. That holds only when voxel centres line up with the world
//!   axes, which they do for every map the reader accepts (scale and
//!   translation per axis) and after quarter turns (`up = "z"`, rotations by
//!   multiples of 90 degrees); another turn keeps the sparse grid. The copy is
//!   made when it holds at most
//!   [`DENSE_MAX_CELLS`], and filling it costs one voxel read per cell, less
//!   than the lookups it saves in the first frame (a 256x256 frame of 64 steps
//!   is 4.2 million lookups; a 48^3 Blender cache is 12 thousand cells).
//! - **Light.** With no `render.bake_light` given, the optical depth toward the
//!   light is baked at [`LIGHT_CELLS_PER_VOXEL`] cells per voxel along the
//!   volume's longest axis, within [`LIGHT_RES`]. The bake marches
//!   `light_steps` from each of its cells, the work one frame's light rays do
//!   from that many samples, so the range's top, 160^3 = 4.1 million cells,
//!   pays within one 256x256 frame.
//!
//! With motion blur (`render.shutter` > 0) neither bake is made: the shutter
//! moves the sparse grid's lookups in time, and a bake holds one time.
//!
//! Empty-space skipping needs no choice here: the marcher turns it on where
//! enough of the majorant grid is empty (`KernelFeatures::skip_empty`), for a
//! dense copy as for the sparse grid. The study's rows (`render.auto_bake =
//! false`, and each bake by hand) measure what each choice costs and buys.

use crate::density::{Grid, Placement, SparseGrid};
use crate::shape::Shape;
use glam::{DVec3, UVec3, Vec3};
use std::ops::RangeInclusive;

/// The largest dense copy made by itself: 2^24 cells, 64 MiB of float32, the
/// size of a 256^3 light bake.
pub const DENSE_MAX_CELLS: u64 = 1 << 24;

/// Light-bake cells per voxel of the grid. The baked depth is interpolated
/// trilinearly, and its error is a bias that frames do not average away.
/// Measured by the study on Blender's frame 12 (`tests/fixtures/blender`,
/// upright, 64x64, docs/benchmarks.md "Files from Blender"): bakes at 32 and
/// 64 cells (1.3 and 2.5 a voxel) never reached 0.1 % relative error; 4 a
/// voxel (101 cells) reached it in 12.2 ms, 128 cells in 9.5 ms, at 2.3 to 2.4
/// ms a frame alike.
pub const LIGHT_CELLS_PER_VOXEL: f64 = 4.0;

/// Resolutions of the light bake chosen by itself, along the volume's longest
/// axis: at least 32 (a grid of a few voxels still gets a smooth shadow), at
/// most 160 (see the module doc).
pub const LIGHT_RES: RangeInclusive<u32> = 32..=160;

/// Where a dense copy of `sparse` over `shape` lies: its cells per axis and its
/// world box, cells centred on voxels. None when it would hold more than
/// [`DENSE_MAX_CELLS`] or the grid has no active voxels.
pub fn dense_layout(sparse: &SparseGrid, shape: Shape) -> Option<(UVec3, Vec3, Vec3)> {
    sparse.active_index_bounds()?;
    let world_from_index = sparse.placement();
    // Voxel centres line up with the world axes only where each index axis
    // maps onto one world axis (a scale, maybe after quarter turns).
    let axes = world_from_index.axis_permutation()?;
    let index_from_world = world_from_index.inverse()?;
    let (lo, hi) = shape.bounds();
    let (a, b) = index_from_world.box_of(lo.as_dvec3(), hi.as_dvec3());
    // One voxel beyond the volume's bounds on each side: a lookup anywhere in
    // the volume blends voxels whose cells are all in the copy, and none falls
    // in its outer half cell, where a dense grid clamps to the edge.
    let i0 = a.floor() - 1.0;
    let i1 = b.ceil() + 1.0;
    if !(i0.is_finite() && i1.is_finite()) {
        return None;
    }
    let (w0, w1) = world_from_index.box_of(i0 - 0.5, i1 + 0.5);
    // Cells per world axis: the voxels of the index axis that maps onto it.
    let index_res = i1 - i0 + DVec3::ONE;
    let mut res = DVec3::ZERO;
    for (c, (axis, _)) in axes.iter().enumerate() {
        res[*axis] = index_res[c];
    }
    let cells = res.x * res.y * res.z;
    if cells > DENSE_MAX_CELLS as f64 {
        return None;
    }
    Some((res.as_uvec3(), w0.as_vec3(), w1.as_vec3()))
}

/// The dense copy of `sparse` over `shape` (see the module doc), or None where
/// [`dense_layout`] says none is made.
pub fn dense_copy(sparse: &SparseGrid, shape: Shape) -> Option<Grid> {
    let (res, min, max) = dense_layout(sparse, shape)?;
    // A cell's centre maps to its voxel's integer index up to rounding: the
    // nearest integer is that voxel.
    Some(Grid::from_fn(res, min, max, |p| sparse.voxel(sparse.index_of(p).round().as_ivec3())))
}

/// The light bake's resolution for `sparse` in `shape`:
/// [`LIGHT_CELLS_PER_VOXEL`] times the voxels along the volume's longest axis,
/// within [`LIGHT_RES`].
pub fn light_res(sparse: &SparseGrid, shape: Shape) -> u32 {
    let (lo, hi) = shape.bounds();
    // A voxel's extent along each world axis (its turned and scaled box).
    let p = sparse.placement();
    let voxel = Placement::rotation(p.linear).box_of(DVec3::ZERO, DVec3::ONE);
    let voxels = (hi - lo).as_dvec3() / (voxel.1 - voxel.0);
    let longest = voxels.max_element();
    let res =
        if longest.is_finite() { (LIGHT_CELLS_PER_VOXEL * longest).ceil().min(f64::from(u32::MAX)) as u32 } else { 0 };
    res.clamp(*LIGHT_RES.start(), *LIGHT_RES.end())
}

/// One line for the report: what was baked by itself.
pub fn describe(dense: Option<&Grid>, light_res: Option<u32>) -> String {
    let mut parts = Vec::new();
    if let Some(g) = dense {
        let r = g.resolution();
        let mb = r.as_u64vec3().element_product() as f64 * 4.0 / 1e6;
        parts.push(format!("density dense {} x {} x {} ({mb:.2} MB)", r.x, r.y, r.z));
    }
    if let Some(r) = light_res {
        parts.push(format!("light depth at {r} cells"));
    }
    if parts.is_empty() { String::new() } else { format!("; auto bake: {}", parts.join(", ")) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::density::DensityField;
    use crate::vdb::{IndexToWorld, Leaf, Tree};
    use glam::IVec3;

    /// A leaf of varied values at index (8, 0, -8), voxel size 0.1, shifted.
    fn grid(scale: DVec3) -> SparseGrid {
        let values = (0..512).map(|n: i32| ((n * 37) % 101) as f32 / 25.0).collect();
        let tree = Tree {
            background: 0.0,
            leaves: vec![Leaf { origin: IVec3::new(8, 0, -8), values, active: 512, mask: vec![u64::MAX; 8] }],
            tiles: vec![],
        };
        let map = IndexToWorld { scale, translation: DVec3::new(-1.2, -0.4, 0.5), map_type: "ScaleTranslateMap" };
        SparseGrid::from_tree(&tree, map).unwrap()
    }

    fn volume(g: &SparseGrid) -> Shape {
        let (lo, hi) = g.world_bounds().unwrap();
        Shape::Box { min: lo, max: hi }
    }

    #[test]
    fn the_dense_copy_looks_up_as_the_sparse_grid_does_in_the_volume() {
        // A mirrored axis (negative scale) too: the copy's box is the same box.
        let turned = |g: SparseGrid, deg: [f64; 3]| {
            let p = g.placement().then(&Placement::rotation(crate::density::rotation_xyz_deg(deg)));
            g.with_placement(p).unwrap()
        };
        let grids = [
            grid(DVec3::splat(0.1)),
            grid(DVec3::new(0.1, -0.05, 0.2)),
            // Quarter turns (Blender's Z-up stood upright, and a turn about y).
            turned(grid(DVec3::new(0.1, -0.05, 0.2)), [-90.0, 0.0, 0.0]),
            turned(grid(DVec3::new(0.1, 0.05, 0.2)), [0.0, 90.0, 0.0]),
        ];
        for g in grids {
            let scale = g.placement().linear;
            let shape = volume(&g);
            let d = dense_copy(&g, shape).unwrap();
            let (lo, hi) = shape.bounds();
            let mut worst = 0.0f32;
            let unit = |n: u32| crate::rng::unit_f32(crate::rng::pcg_hash(n));
            for n in 0..20_000u32 {
                let u = Vec3::new(unit(3 * n), unit(3 * n + 1), unit(3 * n + 2));
                let p = lo + (hi - lo) * u;
                worst = worst.max((d.density(p) - g.density(p)).abs());
            }
            // Values up to 4: the same blend of the same values differs by the
            // rounding of the weights, a few 1e-7 relative.
            assert!(worst < 1e-5, "scale {scale}: largest difference {worst}");
        }
    }

    #[test]
    fn a_turn_off_the_axes_keeps_the_sparse_grid() {
        let g = grid(DVec3::splat(0.1));
        let p = g.placement().then(&Placement::rotation(crate::density::rotation_xyz_deg([30.0, 0.0, 0.0])));
        let g = g.with_placement(p).unwrap();
        assert!(dense_layout(&g, volume(&g)).is_none());
    }

    #[test]
    fn a_copy_beyond_the_budget_is_not_made() {
        let g = grid(DVec3::splat(0.1));
        // A volume 300 voxels a side: 2.7e7 cells > 2^24.
        let big = Shape::Box { min: Vec3::splat(-15.0), max: Vec3::splat(15.0) };
        assert!(dense_layout(&g, big).is_none());
        assert!(dense_layout(&g, volume(&g)).is_some());
    }

    #[test]
    fn the_light_bake_follows_the_voxels_within_its_range() {
        let g = grid(DVec3::splat(0.1));
        // The volume spans 9 voxel lengths (centres 7 to 16: the 8 active
        // voxels widened by one on each side): 36 cells.
        assert_eq!(light_res(&g, volume(&g)), 36);
        // 4 voxels: 16, raised to the floor of 32; 30 voxels: 120.
        let small = Shape::Box { min: Vec3::splat(-0.2), max: Vec3::splat(0.2) };
        assert_eq!(light_res(&g, small), 32);
        let wide = Shape::Box { min: Vec3::splat(-1.5), max: Vec3::splat(1.5) };
        assert_eq!(light_res(&g, wide), 120);
        let huge = Shape::Box { min: Vec3::splat(-30.0), max: Vec3::splat(30.0) };
        assert_eq!(light_res(&g, huge), 160);
    }
}
