//! Reading vector grids: `Tree_vec3s_5_4_3` (32-bit components, optionally
//! saved as half) and `Tree_vec3d_5_4_3` (64-bit), cell-centred or staggered.
//!
//! How it works: a vector tree has the layout of a scalar one with three
//! scalars per value, so the same reader ([`super::tree::read_tree`] over
//! `[f32; 3]`) reads it; the grid's `class` and `vector_type` metadata say
//! whether it is staggered (a MAC grid: component x at the voxel's -x face
//! centre, and so on) and how its vectors transform. Values are returned as
//! stored, in the grid's own (index-aligned) axes; a "contravariant relative"
//! velocity in world units per second is already a world vector for the
//! axis-aligned maps volscope reads.

use super::classes::{GridClass, VectorType};
use super::{Compression, GridInfo, IndexToWorld, Tree, ValueKind, VdbError, VdbFile, contained, read_parts};

/// A vector grid read from a file.
#[derive(Clone, Debug)]
pub struct VdbVec3Grid {
    /// The grid's name.
    pub name: String,
    /// How each component was stored (float, half, double).
    pub kind: ValueKind,
    /// Its compression.
    pub compression: Compression,
    /// Index to world.
    pub transform: IndexToWorld,
    /// The grid's class (`class` metadata).
    pub class: GridClass,
    /// How the vectors transform (`vector_type` metadata).
    pub vector_type: VectorType,
    /// Whether the grid is staggered (class "staggered").
    pub staggered: bool,
    /// Leaves, tiles and background, one `[x, y, z]` per voxel.
    pub tree: Tree<[f32; 3]>,
}

impl GridInfo {
    /// For a vector grid (`Tree_vec3s_5_4_3`, `Tree_vec3d_5_4_3`, with or
    /// without `_HalfFloat`), how each component is stored; None for any other
    /// grid.
    pub fn vec3_kind(&self) -> Option<ValueKind> {
        let (base, half) = match self.type_name.strip_suffix("_HalfFloat") {
            Some(b) => (b, true),
            None => (self.type_name.as_str(), false),
        };
        match (base, half) {
            ("Tree_vec3s_5_4_3", false) => Some(ValueKind::Float),
            ("Tree_vec3s_5_4_3", true) => Some(ValueKind::Half),
            ("Tree_vec3d_5_4_3", false) => Some(ValueKind::Double),
            ("Tree_vec3d_5_4_3", true) => Some(ValueKind::DoubleAsHalf),
            _ => None,
        }
    }
}

impl VdbFile {
    /// Reads the vector grid `name`.
    pub fn read_vec3_grid(&self, name: &str) -> Result<VdbVec3Grid, VdbError> {
        let info = self.find(name)?;
        let Some(kind) = info.vec3_kind() else {
            return Err(VdbError::NotVec3 { name: info.name.clone(), type_name: info.type_name.clone() });
        };
        let parent = match &info.instance_parent {
            Some(p) => {
                let p = self.find(p)?;
                if p.vec3_kind().is_none() || p.instance_parent.is_some() {
                    return Err(VdbError::Unsupported(format!(
                        "grid {name:?} instances {:?} ({}), not a stored vector grid",
                        p.name, p.type_name
                    )));
                }
                Some(p.clone())
            }
            None => None,
        };
        let info = info.clone();
        let scalar = |g: &GridInfo| g.vec3_kind().unwrap_or(ValueKind::Float);
        let p = contained(|| read_parts::<[f32; 3]>(&self.data, &info, parent.as_ref(), scalar))?;
        let meta = |key: &str| p.meta.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str());
        let class = GridClass::from_name(meta("class"));
        let vector_type = VectorType::from_name(meta("vector_type"));
        Ok(VdbVec3Grid {
            name: info.name.clone(),
            kind,
            compression: p.compression,
            transform: p.transform,
            class,
            vector_type,
            staggered: class == GridClass::Staggered,
            tree: p.tree,
        })
    }
}
