//! Reading OpenVDB files: scalar float grids (32-bit, saved as half, or 64-bit)
//! with their index-to-world transforms, for densities and temperatures, and
//! vec3 grids ([`vec3`]: velocities); writing them ([`write`]).
//!
//! How it works: the whole file is read into memory and parsed with a
//! bounds-checked cursor ([`bytes`]): the header (magic, format version, UUID,
//! file metadata) and the grid descriptors (name, tree type, offsets), in
//! [`header`]; and, for the grid asked for, its compression flags, metadata, transform
//! ([`transform`]) and tree ([`tree`]: leaves and tiles at every level, with
//! their inactive values restored as OpenVDB does). Blosc buffers are
//! decompressed by the pure-Rust [`blosc`] decoder, zlib ones by `flate2`.
//! [`crate::density::SparseGrid`] turns a tree into the renderers' brick
//! storage.
//!
//! Why our own reader and not the `vdb-rs` crate (0.6.0, evaluated for this
//! module): it reads float and half grids and the common scale-translate maps,
//! but (1) its magic-number check compares against a constant that can never
//! match, so any file is accepted as far as the parser gets; (2) it reads the
//! root's tiles and background value and throws them away, so active root tiles
//! and non-zero backgrounds are lost; (3) it calls `todo!()`, `panic!`,
//! `assert!` and `unwrap()` on old versions, unknown maps, multi-buffer trees
//! and seek errors; (4) it allocates the sizes it reads from the file before
//! checking them against the file, so a corrupt count aborts the process (an
//! allocation failure is not a panic and cannot be caught); (5) it hands
//! untrusted buffers to C-Blosc, whose decompressor trusts the sizes in its
//! header; and (6) it pins glam <= 0.24, a second copy beside ours. A reader of
//! the parts volscope needs is about as long as the wrapper that would contain
//! those problems. Panics are still contained: [`VdbFile::read_grid`] runs the
//! parser under `catch_unwind`, so a bug here becomes an error, not a crash.
//!
//! Supported: file format versions 222 to 224 (OpenVDB 3.0 and later), trees
//! `Tree_float_5_4_3` (optionally `_HalfFloat`) and `Tree_double_5_4_3`
//! (and, through [`VdbFile::read_vec3_grid`], `Tree_vec3s_5_4_3`, optionally
//! `_HalfFloat`, and `Tree_vec3d_5_4_3`: the same tree reader over `[f32; 3]`),
//! compression none, zlib, Blosc (blosclz, lz4, lz4hc, zlib inside), with or
//! without active-mask compression, instanced grids, and the maps of
//! [`transform`]. Everything else is an error naming what was found.

mod blosc;
mod bytes;
pub mod classes;
mod header;
pub mod roles;
pub mod transform;
pub mod tree;
mod values;
mod vec3;
pub mod write;

pub use classes::{GridClass, VectorType};
pub use header::{MAX_FORMAT_VERSION, MIN_FORMAT_VERSION};
pub use transform::IndexToWorld;
pub use tree::{Leaf, Tile, Tree, VoxelValue};
pub use vec3::VdbVec3Grid;

use bytes::Bytes;
use header::{parse_header, skip_metadata, string_metadata};
use std::path::{Path, PathBuf};

/// Why an OpenVDB file could not be read; the messages name the offending values.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum VdbError {
    /// The file ends before something it announces.
    #[error("truncated at byte {offset}: {what} needs {needed} more bytes")]
    Truncated {
        /// Offset where the read started.
        offset: u64,
        /// Bytes it needed.
        needed: u64,
        /// What was being read.
        what: &'static str,
    },
    /// The first 8 bytes are not OpenVDB's magic number.
    #[error("not an OpenVDB file: the first 8 bytes are {found:02x?}, expected 20 42 44 56 00 00 00 00 (\" BDV\")")]
    BadMagic {
        /// The bytes found.
        found: Vec<u8>,
    },
    /// A format version outside [`MIN_FORMAT_VERSION`]..=[`MAX_FORMAT_VERSION`].
    #[error(
        "file format version {0} is not supported (versions {MIN_FORMAT_VERSION} to {MAX_FORMAT_VERSION}, OpenVDB 3.0 and later; re-save older files with a current OpenVDB)"
    )]
    Version(u32),
    /// A value that cannot be right.
    #[error("corrupt at byte {offset}: {reason}")]
    Corrupt {
        /// Offset of the offending field.
        offset: u64,
        /// What is wrong.
        reason: String,
    },
    /// A map other than scale and translation.
    #[error("unsupported transform {map}: {reason}")]
    UnsupportedTransform {
        /// The map type.
        map: String,
        /// Why.
        reason: String,
    },
    /// No grid of that name.
    #[error("no grid named {name:?}; the file has {available}")]
    NoSuchGrid {
        /// The name asked for.
        name: String,
        /// The grids, with their types.
        available: String,
    },
    /// A grid whose values are not scalar floats.
    #[error("grid {name:?} is a {type_name}, not a scalar float grid (float, half or double)")]
    NotFloat {
        /// The grid.
        name: String,
        /// Its tree type.
        type_name: String,
    },
    /// A grid that is not a vector grid, asked for as one.
    #[error("grid {name:?} is a {type_name}, not a vector grid (vec3s, half or vec3d)")]
    NotVec3 {
        /// The grid.
        name: String,
        /// Its tree type.
        type_name: String,
    },
    /// The file has no scalar float grid at all.
    #[error("the file has no scalar float grid; it has {available}")]
    NoFloatGrid {
        /// The grids, with their types.
        available: String,
    },
    /// Something the format allows that this reader does not.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// The file could not be read at all.
    #[error("cannot read the file: {0}")]
    Read(String),
    /// The parser panicked (a bug); contained and reported.
    #[error("internal error while parsing (please report): {0}")]
    Internal(String),
}

/// An error of reading a named file.
#[derive(Debug, thiserror::Error)]
pub enum VdbLoadError {
    /// The file could not be read.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// The file could not be parsed.
    #[error("{path}: {source}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// Cause.
        #[source]
        source: VdbError,
    },
}

/// A grid's compression flags (OpenVDB's `COMPRESS_*`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Compression {
    /// Values compressed with zlib.
    pub zip: bool,
    /// Inactive values left out where they can be restored.
    pub active_mask: bool,
    /// Values compressed with Blosc.
    pub blosc: bool,
}

impl Compression {
    fn from_bits(bits: u32, offset: usize) -> Result<Self, VdbError> {
        if bits & !0x7 != 0 {
            return Err(VdbError::Corrupt {
                offset: offset as u64,
                reason: format!("compression flags {bits:#x}, expected a combination of 0x1, 0x2, 0x4"),
            });
        }
        Ok(Self { zip: bits & 1 != 0, active_mask: bits & 2 != 0, blosc: bits & 4 != 0 })
    }

    /// A short description, e.g. "blosc + active mask".
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.blosc {
            parts.push("blosc");
        }
        if self.zip {
            parts.push("zip");
        }
        if parts.is_empty() {
            parts.push("none");
        }
        if self.active_mask {
            parts.push("active mask");
        }
        parts.join(" + ")
    }
}

/// How a grid's voxel values are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueKind {
    /// 32-bit floats.
    Float,
    /// 32-bit floats saved as 16-bit halves.
    Half,
    /// 64-bit floats.
    Double,
    /// 64-bit floats saved as 16-bit halves.
    DoubleAsHalf,
    /// Anything else (vectors, integers, masks, points): listed, not read.
    Other,
}

impl ValueKind {
    /// A short name for listings.
    pub fn name(self) -> &'static str {
        match self {
            Self::Float => "float",
            Self::Half => "half",
            Self::Double => "double",
            Self::DoubleAsHalf => "half (double grid)",
            Self::Other => "other",
        }
    }
}

/// A grid as the file's descriptor table lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct GridInfo {
    /// The grid's name.
    pub name: String,
    /// The tree type, e.g. `Tree_float_5_4_3_HalfFloat`.
    pub type_name: String,
    /// How its values are stored.
    pub kind: ValueKind,
    /// The grid whose tree this one shares (instancing), if any.
    pub instance_parent: Option<String>,
    grid_pos: u64,
    block_pos: u64,
}

/// A grid read from a file.
#[derive(Clone, Debug)]
pub struct VdbGrid {
    /// The grid's name.
    pub name: String,
    /// How its values were stored.
    pub kind: ValueKind,
    /// Its compression.
    pub compression: Compression,
    /// Index to world.
    pub transform: IndexToWorld,
    /// Leaves, tiles and background.
    pub tree: Tree,
}

/// Which grid [`VdbFile::choose`] picked, and why (for the report).
#[derive(Clone, Debug, PartialEq)]
pub enum GridChoice {
    /// The grid named by the scene.
    Named,
    /// No name given: the grid called "density".
    Density,
    /// No name given and no "density": the first scalar float grid.
    FirstFloat,
}

/// An OpenVDB file held in memory, its grids listed.
#[derive(Clone, Debug)]
pub struct VdbFile {
    data: Vec<u8>,
    /// Format version (222 to 224).
    pub format_version: u32,
    /// Version of the OpenVDB library that wrote it (major, minor).
    pub library_version: (u32, u32),
    grids: Vec<GridInfo>,
}

impl VdbFile {
    /// Reads and lists the file at `path`.
    pub fn open(path: &Path) -> Result<Self, VdbLoadError> {
        let data = std::fs::read(path).map_err(|source| VdbLoadError::Io { path: path.to_owned(), source })?;
        Self::from_bytes(data).map_err(|source| VdbLoadError::Parse { path: path.to_owned(), source })
    }

    /// Lists the grids of a file's bytes.
    pub fn from_bytes(data: Vec<u8>) -> Result<Self, VdbError> {
        let header = contained(|| parse_header(&data))?;
        let (format_version, library_version, grids) = header;
        Ok(Self { data, format_version, library_version, grids })
    }

    /// The grids, in file order.
    pub fn grids(&self) -> &[GridInfo] {
        &self.grids
    }

    fn available(&self) -> String {
        if self.grids.is_empty() {
            return "no grids".into();
        }
        self.grids.iter().map(|g| format!("{:?} ({})", g.name, g.type_name)).collect::<Vec<_>>().join(", ")
    }

    /// The scalar float grid a scene means by `name`: that grid; without a name
    /// the one called "density", else the first scalar float grid.
    pub fn choose(&self, name: Option<&str>) -> Result<(&GridInfo, GridChoice), VdbError> {
        let float = |g: &&GridInfo| g.kind != ValueKind::Other;
        let (grid, choice) = match name {
            Some(n) => (self.find(n)?, GridChoice::Named),
            None => match self.grids.iter().find(|g| g.name == "density") {
                Some(g) => (g, GridChoice::Density),
                None => match self.grids.iter().find(float) {
                    Some(g) => (g, GridChoice::FirstFloat),
                    None => return Err(VdbError::NoFloatGrid { available: self.available() }),
                },
            },
        };
        if grid.kind == ValueKind::Other {
            return Err(VdbError::NotFloat { name: grid.name.clone(), type_name: grid.type_name.clone() });
        }
        Ok((grid, choice))
    }

    fn find(&self, name: &str) -> Result<&GridInfo, VdbError> {
        self.grids
            .iter()
            .find(|g| g.name == name)
            .ok_or_else(|| VdbError::NoSuchGrid { name: name.to_owned(), available: self.available() })
    }

    /// Reads the scalar float grid `name`.
    pub fn read_grid(&self, name: &str) -> Result<VdbGrid, VdbError> {
        let info = self.find(name)?;
        if info.kind == ValueKind::Other {
            return Err(VdbError::NotFloat { name: info.name.clone(), type_name: info.type_name.clone() });
        }
        // An instance shares its parent's tree but has its own transform.
        let tree_of = match &info.instance_parent {
            Some(parent) => {
                let p = self.find(parent)?;
                if p.instance_parent.is_some() {
                    return Err(VdbError::Unsupported(format!(
                        "grid {name:?} instances {parent:?}, itself an instance"
                    )));
                }
                Some(p.clone())
            }
            None => None,
        };
        let info = info.clone();
        contained(|| read_grid(&self.data, &info, tree_of.as_ref()))
    }
}

/// Runs the parser, turning a panic (a bug) into [`VdbError::Internal`].
fn contained<T>(f: impl FnOnce() -> Result<T, VdbError>) -> Result<T, VdbError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(VdbError::Internal(msg))
        }
    }
}

fn read_grid(data: &[u8], info: &GridInfo, tree_of: Option<&GridInfo>) -> Result<VdbGrid, VdbError> {
    let p = read_parts::<f32>(data, info, tree_of, |g| g.kind)?;
    Ok(VdbGrid {
        name: info.name.clone(),
        kind: info.kind,
        compression: p.compression,
        transform: p.transform,
        tree: p.tree,
    })
}

/// What [`read_parts`] reads of a grid.
struct GridParts<T> {
    compression: Compression,
    /// The grid's string-valued metadata (name, value).
    meta: Vec<(String, String)>,
    transform: IndexToWorld,
    tree: Tree<T>,
}

/// Reads a grid's compression, metadata, transform and tree (the tree of
/// `tree_of` for an instance); `scalar` gives how a grid's scalars are stored.
fn read_parts<T: tree::VoxelValue>(
    data: &[u8],
    info: &GridInfo,
    tree_of: Option<&GridInfo>,
    scalar: impl Fn(&GridInfo) -> ValueKind,
) -> Result<GridParts<T>, VdbError> {
    let mut r = Bytes::new(data);
    r.seek(info.grid_pos, "grid")?;
    let at = r.pos();
    let compression = Compression::from_bits(r.u32("grid compression")?, at)?;
    let meta = string_metadata(&mut r)?;
    let transform = transform::read_map(&mut r)?;
    let (compression, tree) = match tree_of {
        None => {
            let enc = values::Encoding { compression, kind: scalar(info) };
            (compression, tree::read_tree(&mut r, enc, info.block_pos)?)
        }
        Some(parent) => {
            let mut p = Bytes::new(data);
            p.seek(parent.grid_pos, "instanced grid")?;
            let at = p.pos();
            let c = Compression::from_bits(p.u32("grid compression")?, at)?;
            skip_metadata(&mut p)?;
            transform::read_map(&mut p)?;
            let enc = values::Encoding { compression: c, kind: scalar(parent) };
            (c, tree::read_tree(&mut p, enc, parent.block_pos)?)
        }
    };
    Ok(GridParts { compression, meta, transform, tree })
}

#[cfg(test)]
mod tests {
    use super::*;

    const BLOB: &[u8] = include_bytes!("../../assets/vdb/blob_float.vdb");

    /// Offset of the first grid descriptor (its name's length prefix).
    fn descriptor_start() -> usize {
        let name = b"\x07\0\0\0density";
        BLOB.windows(name.len()).position(|w| w == name).unwrap()
    }

    #[test]
    fn a_panic_in_the_parser_is_contained_as_an_internal_error() {
        let r: Result<(), VdbError> = contained(|| panic!("index out of bounds: the len is 3 but the index is 7"));
        assert!(matches!(&r, Err(VdbError::Internal(m)) if m.contains("index out of bounds")), "{r:?}");
        let e = r.unwrap_err().to_string();
        assert!(e.starts_with("internal error while parsing"), "{e}");
    }

    #[test]
    fn reads_the_fixture() {
        let f = VdbFile::from_bytes(BLOB.to_vec()).unwrap();
        assert_eq!(f.grids().len(), 1);
        let g = f.read_grid("density").unwrap();
        assert_eq!(g.tree.active_voxel_count(), 7208);
    }

    #[test]
    fn a_grid_count_the_file_cannot_hold_is_corrupt() {
        let mut b = BLOB.to_vec();
        let s = descriptor_start();
        b[s - 4..s].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = VdbFile::from_bytes(b).unwrap_err();
        assert!(matches!(&e, VdbError::Corrupt { reason, .. } if reason.contains("4294967295 grids")), "{e}");
    }

    #[test]
    fn a_descriptor_ending_before_itself_is_corrupt_not_a_loop() {
        let mut b = BLOB.to_vec();
        let s = descriptor_start();
        // name (4 + 7), type (4 + 16), parent (4 + 0), grid and block positions.
        let end_field = s + 11 + 20 + 4 + 16;
        b[end_field..end_field + 8].copy_from_slice(&(s as u64).to_le_bytes());
        let e = VdbFile::from_bytes(b).unwrap_err();
        assert!(e.to_string().contains("before its descriptor"), "{e}");
    }
}
