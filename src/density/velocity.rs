//! A velocity field v(x) in world units per second, from an OpenVDB vector grid
//! (Blender's, Houdini's, EmberGen's or `volscope simulate`'s `velocity`), for
//! motion blur ([`crate::medium::motion`]).
//!
//! How it works: the three components are kept as three [`SparseGrid`]s with
//! the density's brick layout, so that the CPU and the GPU read them with the
//! density's own sparse lookup. A sparse grid stores values >= 0 (it is a
//! density store), so each component is stored shifted by an offset, the
//! largest |component| of the grid (every stored value is then at least 0),
//! and the lookup subtracts it again; trilinear blending is linear, so
//! `lookup(v + o) - o` is the blend of `v` up to the f32 rounding of `o`
//! (relative 6e-8 of the grid's largest speed). The background (0 velocity)
//! is stored as `o`, so empty space reads 0.
//!
//! - **Cell-centred** (class other than "staggered"): component c of voxel
//!   (i, j, k) sits at the voxel's centre, like a density.
//! - **Staggered** (a MAC grid, Blender's `velocity`): component x of voxel
//!   (i, j, k) sits at the voxel's -x face centre, index (i - 1/2, j, k), and
//!   likewise y and z. Each component grid is placed half a voxel back along
//!   its own axis, so a trilinear lookup at a voxel centre is the average of
//!   the two face values around it (the cell-centred value), and between
//!   centres it is the MAC grid's own trilinear interpolation.
//!
//! Placement: the component grids are placed like the density (the file's map,
//! then the scene's `transform` and `fit`); the vectors themselves are moved by
//! the linear part of that placement, [`VelocityField::linear`], made by
//! [`place_vector`], the one function that maps a velocity into the scene's
//! world (a displacement per second moves like a displacement).

use super::sparse::{Placement, SparseError, SparseGrid};
use crate::vdb::{IndexToWorld, Leaf, Tile, Tree, VdbVec3Grid};
use glam::{DVec3, Mat3, Vec3};

/// The velocity grid names looked for, in order (`velocity` by Blender,
/// Houdini and `volscope simulate`; `vel` by EmberGen and older Houdini files).
pub const VELOCITY_GRID_NAMES: [&str; 2] = ["velocity", "vel"];

/// The velocity grid of a file with `grids`: the first of
/// [`VELOCITY_GRID_NAMES`] that is a vector grid (what motion blur and the
/// probe read, and what brings the viewer's shutter).
pub fn velocity_grid_name(grids: &[crate::vdb::GridInfo]) -> Option<&'static str> {
    VELOCITY_GRID_NAMES.into_iter().find(|n| grids.iter().any(|g| g.name == *n && g.vec3_kind().is_some()))
}

/// A velocity field: three sparse component grids and the map into the scene.
#[derive(Clone, Debug)]
pub struct VelocityField {
    /// Components x, y, z as stored (grid axes, file units), each shifted by
    /// `offset`.
    components: [SparseGrid; 3],
    /// Added to every stored component (>= 0): stored values are >= 0.
    offset: f32,
    /// Grid-axis velocity to scene-world velocity ([`place_vector`]).
    linear: Mat3,
    /// The largest |component| of the placed velocity on each world axis, a
    /// bound over every lookup (trilinear blends are convex).
    max_abs: Vec3,
    /// Whether the file's grid was staggered.
    staggered: bool,
}

/// A velocity `v` in the file's world mapped into the scene's world by the
/// density's placement (its `up`, `transform` and `fit` after the file's map):
/// a velocity moves like a displacement, by the linear part alone (turned and
/// scaled, never translated). The one place where a velocity is placed.
pub fn place_vector(placement: &Placement, v: DVec3) -> DVec3 {
    placement.vector(v)
}

/// The component `c` of every value of `tree`, plus `offset`.
fn component_tree(tree: &Tree<[f32; 3]>, c: usize, offset: f32) -> Tree<f32> {
    let clean = |v: [f32; 3]| {
        // A NaN component is read as 0 speed (the density's rule for NaN).
        let x = v[c];
        if x.is_nan() { offset } else { x + offset }
    };
    Tree {
        background: clean(tree.background),
        leaves: tree
            .leaves
            .iter()
            .map(|l| Leaf {
                origin: l.origin,
                values: l.values.iter().map(|&v| clean(v)).collect(),
                active: l.active,
                mask: l.mask.clone(),
            })
            .collect(),
        tiles: tree
            .tiles
            .iter()
            .map(|t| Tile { origin: t.origin, log2: t.log2, value: clean(t.value), active: t.active })
            .collect(),
    }
}

/// Each component's largest |value| over `tree` (0 for none), infinite where
/// one is (so that the field's bound says so); NaN is read as 0.
fn largest_components(tree: &Tree<[f32; 3]>) -> Vec3 {
    let leaves = tree.leaves.iter().flat_map(|l| l.values.iter());
    let tiles = tree.tiles.iter().map(|t| &t.value);
    std::iter::once(&tree.background).chain(leaves).chain(tiles).fold(Vec3::ZERO, |m, v| {
        // f32::max ignores a NaN operand: NaN leaves the bound as it was.
        Vec3::new(m.x.max(v[0].abs()), m.y.max(v[1].abs()), m.z.max(v[2].abs()))
    })
}

impl VelocityField {
    /// The field of the vector grid `grid`, its values times `scale` (the
    /// file's unit in its world units per second), placed by the density's
    /// `placement` after the file's own map. Infinite components are refused
    /// by the caller (they would move density without bound): they make
    /// [`Self::max_speed`] infinite.
    pub fn from_vdb(grid: &VdbVec3Grid, placement: &Placement, scale: f32) -> Result<Self, SparseError> {
        // Each component's largest |value| bounds that component; the largest
        // of the three is the storage offset (one for all: the GPU reads one).
        let largest = largest_components(&grid.tree);
        let offset = largest.max_element();
        let map = |c: usize| {
            let mut t: IndexToWorld = grid.transform;
            if grid.staggered {
                // Component c of voxel i sits at index i - 1/2 on axis c.
                let mut shift = DVec3::ZERO;
                shift[c] = -0.5;
                t.translation += shift * t.scale;
            }
            Placement::from(t).then(placement)
        };
        let grid_of = |c: usize| SparseGrid::from_tree(&component_tree(&grid.tree, c, offset), map(c));
        let components = [grid_of(0)?, grid_of(1)?, grid_of(2)?];
        let col = |axis: DVec3| place_vector(placement, axis).as_vec3();
        let linear = Mat3::from_cols(col(DVec3::X), col(DVec3::Y), col(DVec3::Z)) * scale;
        let abs = Mat3::from_cols(linear.x_axis.abs(), linear.y_axis.abs(), linear.z_axis.abs());
        // Per component, so that a plume rising fast along one axis does not
        // widen the majorant along the others by its speed.
        // Each stored value is shifted by `offset` and shifted back after the
        // blend: f32 rounding of that is about 1.2e-7 * offset, so a
        // component that never moves may read as moving by that much (1e-6
        // * offset covers it with room).
        let max_abs = abs * (largest + Vec3::splat(offset * 1e-6));
        Ok(Self { components, offset, linear, max_abs, staggered: grid.staggered })
    }

    /// The velocity at world point `p`, world units per second.
    #[inline]
    pub fn at(&self, p: Vec3) -> Vec3 {
        let o = self.offset;
        let [x, y, z] = &self.components;
        self.linear * Vec3::new(x.lookup(p) - o, y.lookup(p) - o, z.lookup(p) - o)
    }

    /// A bound of |v_c| on each world axis c over every lookup.
    pub fn max_abs(&self) -> Vec3 {
        self.max_abs
    }

    /// The largest speed any lookup can return (world units per second).
    pub fn max_speed(&self) -> f32 {
        self.max_abs.length()
    }

    /// The component grids (for the GPU), the offset they are stored with and
    /// the grid-to-world matrix.
    pub fn parts(&self) -> (&[SparseGrid; 3], f32, Mat3) {
        (&self.components, self.offset, self.linear)
    }

    /// Whether the file's grid was staggered (a MAC grid).
    pub fn staggered(&self) -> bool {
        self.staggered
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vdb::{Compression, GridClass, ValueKind, VectorType};

    fn grid(staggered: bool, value: impl Fn(glam::IVec3) -> [f32; 3]) -> VdbVec3Grid {
        let mut values = vec![[0.0f32; 3]; 512];
        for (i, v) in values.iter_mut().enumerate() {
            // OpenVDB's order: offset (x << 6) | (y << 3) | z.
            *v = value(glam::IVec3::new((i >> 6) as i32, ((i >> 3) & 7) as i32, (i & 7) as i32));
        }
        VdbVec3Grid {
            name: "velocity".into(),
            kind: ValueKind::Float,
            compression: Compression::default(),
            transform: IndexToWorld { scale: DVec3::splat(0.5), translation: DVec3::ZERO, map_type: "ScaleMap" },
            class: GridClass::from_name(Some(if staggered { "staggered" } else { "unknown" })),
            vector_type: VectorType::from_name(None),
            staggered,
            tree: Tree {
                background: [0.0; 3],
                leaves: vec![Leaf { origin: glam::IVec3::ZERO, values, active: 512, mask: vec![u64::MAX; 8] }],
                tiles: vec![],
            },
        }
    }

    #[test]
    fn a_staggered_grid_reads_the_face_average_at_cell_centres() {
        // Component x grows with i: faces i and i + 1 average to i + 1/2.
        let g = grid(true, |ijk| [ijk.x as f32, -2.0 * ijk.y as f32, 3.0]);
        let f = VelocityField::from_vdb(&g, &Placement::IDENTITY, 1.0).unwrap();
        let v = f.at(Vec3::new(3.0, 3.0, 3.0) * 0.5);
        assert!((v - Vec3::new(3.5, -7.0, 3.0)).abs().max_element() < 1e-5, "{v}");
        let c = grid(false, |ijk| [ijk.x as f32, -2.0 * ijk.y as f32, 3.0]);
        let f = VelocityField::from_vdb(&c, &Placement::IDENTITY, 1.0).unwrap();
        let v = f.at(Vec3::new(3.0, 3.0, 3.0) * 0.5);
        assert!((v - Vec3::new(3.0, -6.0, 3.0)).abs().max_element() < 1e-5, "{v}");
    }

    #[test]
    fn placement_scales_the_vectors_and_the_bound_holds() {
        let g = grid(false, |_| [1.0, -4.0, 2.0]);
        let f =
            VelocityField::from_vdb(&g, &Placement::scale_translate(DVec3::new(2.0, 0.5, 1.0), DVec3::splat(7.0)), 1.0)
                .unwrap();
        let p = (Vec3::splat(3.0) * 0.5) * Vec3::new(2.0, 0.5, 1.0) + 7.0;
        assert!((f.at(p) - Vec3::new(2.0, -2.0, 2.0)).abs().max_element() < 1e-5, "{}", f.at(p));
        // Empty space reads 0, not the stored offset.
        assert_eq!(f.at(Vec3::splat(-100.0)), Vec3::ZERO);
        assert!(f.max_abs().cmpge(Vec3::new(2.0, 2.0, 2.0)).all(), "{}", f.max_abs());
    }

    #[test]
    fn the_unit_scale_multiplies_velocity_and_bound_and_an_infinite_component_shows() {
        let g = grid(false, |_| [1.0, -4.0, 2.0]);
        let p = Vec3::splat(1.5);
        let f = VelocityField::from_vdb(&g, &Placement::IDENTITY, 0.25).unwrap();
        assert!((f.at(p) - Vec3::new(0.25, -1.0, 0.5)).abs().max_element() < 1e-6, "{}", f.at(p));
        // Per component (not the largest of the three on every axis), padded
        // for the f32 rounding of the stored offset.
        let want = Vec3::new(0.25, 1.0, 0.5);
        assert!(f.max_abs().cmpge(want).all() && (f.max_abs() - want).abs().max_element() < 1e-5, "{}", f.max_abs());
        for bad in [f32::INFINITY, f32::NEG_INFINITY] {
            let g = grid(false, move |ijk| if ijk.x == 2 { [0.0, bad, 0.0] } else { [1.0, 0.0, 0.0] });
            let speed = VelocityField::from_vdb(&g, &Placement::IDENTITY, 1.0).map(|f| f.max_speed());
            assert!(!matches!(speed, Ok(s) if s.is_finite()), "{bad}: {speed:?}");
        }
        // NaN reads as 0 speed, and leaves the bound finite.
        let g = grid(false, |ijk| if ijk.x == 2 { [f32::NAN, 0.0, 0.0] } else { [1.0, 0.0, 0.0] });
        let f = VelocityField::from_vdb(&g, &Placement::IDENTITY, 1.0).unwrap();
        assert!((f.max_speed() - 1.0).abs() < 1e-5, "{}", f.max_speed());
    }
}
