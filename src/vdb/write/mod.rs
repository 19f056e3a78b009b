//! Writing OpenVDB files: scalar float grids (densities, temperatures) and
//! vec3 float grids (velocities), sparse, that OpenVDB itself reads.
//!
//! How it works: a [`GridToWrite`] holds a name, a class, a vector type (vector
//! grids), an index-to-world map and a tree of leaves ([`Tree`], made from a
//! dense box by [`sparse_from_dense`] or given as leaves). [`encode_vdb`] checks
//! the grids and lays them out as OpenVDB 10 does ([`encode`]: format 224, a
//! 5-4-3 tree of only the leaves that hold active voxels, active-mask
//! compression, raw or zlib); [`write_vdb`] writes those bytes to a temporary
//! file in the target's directory, flushes it to disk and then moves it into
//! place, so the target is never half written. Without
//! [`WriteOptions::overwrite`] an existing target is refused (the move is a
//! hard link, which fails if the target appeared meanwhile); on any error the
//! temporary file is removed.
//!
//! Not written: tiles (a tree given with tiles is refused), halves, Blosc
//! (OpenVDB's own default; zlib is what a reader without Blosc also reads),
//! instancing.

mod encode;
mod sparse;

pub use encode::FORMAT_VERSION;
pub use sparse::{DenseVoxels, sparse_from_dense};

use super::{GridClass, IndexToWorld, Tree, VectorType};
use glam::{DVec3, UVec3};
use std::path::{Path, PathBuf};

/// How the voxel buffers are stored. Both leave out inactive values (OpenVDB's
/// active-mask compression).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WriteCompression {
    /// Raw values (flags 0x2): fastest to write and read.
    None,
    /// zlib at the default level (flags 0x3): smaller, slower.
    #[default]
    Zlib,
}

impl WriteCompression {
    /// The grid's compression flags.
    fn flags(self) -> u32 {
        match self {
            Self::None => 0x2,
            Self::Zlib => 0x3,
        }
    }

    /// OpenVDB's name for the flags (`file_compression` metadata).
    fn name(self) -> &'static str {
        match self {
            Self::None => "active values",
            Self::Zlib => "zip + active values",
        }
    }
}

/// Options of [`write_vdb`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// How voxel buffers are stored.
    pub compression: WriteCompression,
    /// Replace the target if it exists (default: refuse).
    pub overwrite: bool,
}

/// A grid's voxels.
#[derive(Clone, Debug, PartialEq)]
pub enum GridValues {
    /// A float grid (`Tree_float_5_4_3`).
    Scalar(Tree<f32>),
    /// A vec3 float grid (`Tree_vec3s_5_4_3`).
    Vec3(Tree<[f32; 3]>),
}

/// One grid of a file to write.
#[derive(Clone, Debug, PartialEq)]
pub struct GridToWrite {
    /// Its name (unique in the file, not empty).
    pub name: String,
    /// Its class (`class` metadata).
    pub class: GridClass,
    /// For a vector grid, how its vectors transform (`vector_type` metadata);
    /// ignored for a scalar grid.
    pub vector_type: Option<VectorType>,
    /// Index to world: `UniformScaleTranslateMap` when the scale is the same
    /// on all axes, else `ScaleTranslateMap`.
    pub transform: IndexToWorld,
    /// Leaves only (no tiles); inactive voxels are written as the background.
    pub values: GridValues,
}

impl GridToWrite {
    /// A fog volume (density, temperature): a float grid of class "fog volume".
    pub fn fog_volume(name: &str, transform: IndexToWorld, tree: Tree<f32>) -> Self {
        Self {
            name: name.into(),
            class: GridClass::FogVolume,
            vector_type: None,
            transform,
            values: GridValues::Scalar(tree),
        }
    }

    /// A cell-centred velocity: a vec3 grid of class "unknown" (what Blender
    /// writes for cell-centred vectors) and vector type "contravariant
    /// relative" (a displacement per time, what Houdini calls a velocity).
    pub fn velocity(name: &str, transform: IndexToWorld, tree: Tree<[f32; 3]>) -> Self {
        Self {
            name: name.into(),
            class: GridClass::Unknown,
            vector_type: Some(VectorType::ContravariantRelative),
            transform,
            values: GridValues::Vec3(tree),
        }
    }
}

/// The map that puts voxel (i, j, k)'s centre at the centre of cell (i, j, k)
/// of a box from `min` to `max` cut into `res` cells: scale (max - min) / res,
/// translation min + scale / 2 (the scene conventions' cell centres).
pub fn cell_centred_transform(min: DVec3, max: DVec3, res: UVec3) -> IndexToWorld {
    let scale = (max - min) / res.as_dvec3();
    let mut t = IndexToWorld { scale, translation: min + 0.5 * scale, map_type: "" };
    t.map_type = encode::map_type(&t);
    t
}

/// Why a file could not be written; the messages name the path or grid.
#[derive(Debug, thiserror::Error)]
pub enum VdbWriteError {
    /// The target exists and overwriting was not asked for.
    #[error("{path} exists; not overwriting it")]
    Exists {
        /// The target.
        path: PathBuf,
    },
    /// A file-system operation failed.
    #[error("writing {path}: {what}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What was being done.
        what: &'static str,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// No grids given.
    #[error("no grids to write")]
    NoGrids,
    /// A grid name that is empty, repeated, or holds OpenVDB's separator.
    #[error("grid name {name:?}: {reason}")]
    BadName {
        /// The name.
        name: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A map OpenVDB would not accept.
    #[error(
        "grid {grid:?}: transform scale {scale} and translation {translation} must be finite with a non-zero scale"
    )]
    BadTransform {
        /// The grid.
        grid: String,
        /// Its scale.
        scale: DVec3,
        /// Its translation.
        translation: DVec3,
    },
    /// A dense box whose value (or mask) count is not its size.
    #[error("a dense box of {dims:?} voxels needs {expected} values (and mask entries), got {found}")]
    DenseSize {
        /// The box's voxels per axis.
        dims: [u32; 3],
        /// Voxels in the box.
        expected: u64,
        /// Entries given.
        found: usize,
    },
    /// A tree with tiles (the writer writes leaves only).
    #[error("grid {grid:?} has {count} tiles (the first at {first:?}); only leaves are written")]
    Tiles {
        /// The grid.
        grid: String,
        /// Its tiles.
        count: usize,
        /// The first tile's origin.
        first: [i32; 3],
    },
    /// A malformed leaf.
    #[error("grid {grid:?}: {reason}")]
    BadLeaf {
        /// The grid.
        grid: String,
        /// What is wrong.
        reason: String,
    },
    /// An active voxel (or the background) that is NaN or infinite.
    #[error("grid {grid:?}: active voxel {index:?} holds {value}, not finite")]
    NonFinite {
        /// The grid.
        grid: String,
        /// The voxel.
        index: [i32; 3],
        /// Its value.
        value: String,
    },
}

/// The bytes of an OpenVDB file holding `grids`, after checking them.
pub fn encode_vdb(grids: &[GridToWrite], compression: WriteCompression) -> Result<Vec<u8>, VdbWriteError> {
    if grids.is_empty() {
        return Err(VdbWriteError::NoGrids);
    }
    for (i, g) in grids.iter().enumerate() {
        let bad = |reason| VdbWriteError::BadName { name: g.name.clone(), reason };
        if g.name.is_empty() {
            return Err(bad("empty"));
        }
        // OpenVDB separates a name from the suffix it adds to duplicates with 0x1e.
        if g.name.contains('\u{1e}') {
            return Err(bad("holds the character 0x1e, OpenVDB's name-suffix separator"));
        }
        if grids[..i].iter().any(|h| h.name == g.name) {
            return Err(bad("given twice (names in a file must be unique)"));
        }
        let (s, t) = (g.transform.scale, g.transform.translation);
        if !s.is_finite() || !t.is_finite() || s.cmpeq(DVec3::ZERO).any() {
            return Err(VdbWriteError::BadTransform { grid: g.name.clone(), scale: s, translation: t });
        }
        match &g.values {
            GridValues::Scalar(t) => sparse::check_leaves(&g.name, t)?,
            GridValues::Vec3(t) => sparse::check_leaves(&g.name, t)?,
        }
    }
    encode::encode_file(grids, compression)
}

/// Writes `grids` to `path` (see the module doc: never half written, never
/// overwritten unless `options.overwrite`).
pub fn write_vdb(path: &Path, grids: &[GridToWrite], options: WriteOptions) -> Result<(), VdbWriteError> {
    let io = |what| move |source| VdbWriteError::Io { path: path.to_owned(), what, source };
    if !options.overwrite && path.symlink_metadata().is_ok() {
        return Err(VdbWriteError::Exists { path: path.to_owned() });
    }
    let bytes = encode_vdb(grids, options.compression)?;
    let (tmp, mut file) = Temporary::create(path).map_err(io("creating a temporary file beside it"))?;
    let tmp_path = &tmp.path;
    let tmp_io = |what| move |source| VdbWriteError::Io { path: tmp_path.clone(), what, source };
    {
        use std::io::Write;
        file.write_all(&bytes).map_err(tmp_io("writing"))?;
        file.sync_all().map_err(tmp_io("flushing to disk"))?;
    }
    drop(file);
    tmp.persist(path, options.overwrite)
}

/// A temporary file beside the target, removed when dropped unless persisted.
struct Temporary {
    path: PathBuf,
}

impl Temporary {
    /// Creates `.NAME.PID.N.tmp` in `target`'s directory (a new name: never an
    /// existing file).
    fn create(target: &Path) -> std::io::Result<(Self, std::fs::File)> {
        static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out.vdb".into());
        let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
        let file = std::fs::OpenOptions::new().write(true).create_new(true).open(&path)?;
        Ok((Self { path }, file))
    }

    /// Moves the file to `target`: a rename when overwriting, else a hard link
    /// (which refuses an existing target atomically) and the removal of the
    /// temporary name.
    fn persist(self, target: &Path, overwrite: bool) -> Result<(), VdbWriteError> {
        let io = |what, source| VdbWriteError::Io { path: target.to_owned(), what, source };
        if overwrite {
            return std::fs::rename(&self.path, target).map_err(|e| io("moving the temporary file into place", e));
        }
        match std::fs::hard_link(&self.path, target) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                Err(VdbWriteError::Exists { path: target.to_owned() })
            }
            // File systems without hard links: check, then rename (a target
            // created between the two would be replaced).
            Err(_) if !target.exists() => {
                std::fs::rename(&self.path, target).map_err(|e| io("moving the temporary file into place", e))
            }
            Err(_) => Err(VdbWriteError::Exists { path: target.to_owned() }),
        }
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        // After a rename the name is gone already; any other failure leaves
        // nothing to report to (the write's own error is returned).
        let _ = std::fs::remove_file(&self.path);
    }
}
