//! A grid's class and a vector grid's vector type: what OpenVDB stores as the
//! string metadata `class` and `vector_type`, read and written by their exact
//! strings.
//!
//! How it works: each enum maps one-to-one to OpenVDB's strings
//! (`GridBase::gridClassToString`, `GridBase::vecTypeToString`); a missing or
//! unknown string reads as OpenVDB reads it (`unknown`, `invariant`).

/// OpenVDB's grid class (`class` metadata).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridClass {
    /// "unknown": no particular meaning (OpenVDB's default; Blender's class for
    /// cell-centred velocities).
    Unknown,
    /// "level set": a narrow-band signed distance field.
    LevelSet,
    /// "fog volume": a density-like scalar field, 0 outside (densities,
    /// temperatures).
    FogVolume,
    /// "staggered": a vector field on a MAC grid, component x stored at the
    /// voxel's -x face centre, y at its -y face, z at its -z face.
    Staggered,
}

impl GridClass {
    /// OpenVDB's string for the class.
    pub fn name(self) -> &'static str {
        match self {
            Self::Unknown => "unknown",
            Self::LevelSet => "level set",
            Self::FogVolume => "fog volume",
            Self::Staggered => "staggered",
        }
    }

    /// The class a `class` string names (an absent or unknown one is
    /// "unknown", as OpenVDB reads it).
    pub fn from_name(s: Option<&str>) -> Self {
        match s {
            Some("level set") => Self::LevelSet,
            Some("fog volume") => Self::FogVolume,
            Some("staggered") => Self::Staggered,
            _ => Self::Unknown,
        }
    }
}

/// How a vector grid's values transform with the index-to-world map
/// (`vector_type` metadata).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VectorType {
    /// "invariant": a tuple that does not transform (colours, UVW; OpenVDB's
    /// default when the metadata is absent, which is what Blender writes).
    Invariant,
    /// "covariant": transforms like a gradient (inverse transpose).
    Covariant,
    /// "covariant normalize": a covariant vector renormalised (normals).
    CovariantNormalize,
    /// "contravariant relative": transforms like a displacement, by the
    /// map's linear part only (velocities; Houdini's "displacement/velocity/
    /// acceleration").
    ContravariantRelative,
    /// "contravariant absolute": a position, transformed with translation.
    ContravariantAbsolute,
}

impl VectorType {
    /// OpenVDB's string for the vector type.
    pub fn name(self) -> &'static str {
        match self {
            Self::Invariant => "invariant",
            Self::Covariant => "covariant",
            Self::CovariantNormalize => "covariant normalize",
            Self::ContravariantRelative => "contravariant relative",
            Self::ContravariantAbsolute => "contravariant absolute",
        }
    }

    /// The type a `vector_type` string names (absent or unknown: invariant, as
    /// OpenVDB reads it).
    pub fn from_name(s: Option<&str>) -> Self {
        match s {
            Some("covariant") => Self::Covariant,
            Some("covariant normalize") => Self::CovariantNormalize,
            Some("contravariant relative") => Self::ContravariantRelative,
            Some("contravariant absolute") => Self::ContravariantAbsolute,
            _ => Self::Invariant,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_strings_read_as_openvdb_reads_them() {
        for c in [GridClass::Unknown, GridClass::LevelSet, GridClass::FogVolume, GridClass::Staggered] {
            assert_eq!(GridClass::from_name(Some(c.name())), c);
        }
        use VectorType::*;
        for v in [Invariant, Covariant, CovariantNormalize, ContravariantRelative, ContravariantAbsolute] {
            assert_eq!(VectorType::from_name(Some(v.name())), v);
        }
        assert_eq!(GridClass::from_name(None), GridClass::Unknown);
        assert_eq!(GridClass::from_name(Some("fog")), GridClass::Unknown);
        assert_eq!(VectorType::from_name(None), Invariant);
    }
}
