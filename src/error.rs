//! The library's error types. Every message names the offending key or value.

use std::path::PathBuf;

/// A scene that cannot be read or rendered.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The TOML text is malformed or has unknown keys or wrong types.
    #[error("{origin}: {message}")]
    Parse {
        /// Path or preset name of the text.
        origin: String,
        /// toml's message, with line and column.
        message: String,
    },
    /// A `--set` override could not be applied.
    #[error("--set {setting}: {message}")]
    Override {
        /// The override as given.
        setting: String,
        /// What is wrong with it.
        message: String,
    },
    /// A value is outside the range the renderer accepts.
    #[error("{key} = {value}: {reason}")]
    Invalid {
        /// Dotted key, e.g. `medium.g`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What the renderer needs instead.
        reason: String,
    },
    /// The density grid named by the scene could not be used.
    #[error("medium.density.path = {path:?}: {source}")]
    Grid {
        /// The path as resolved.
        path: PathBuf,
        /// Why it failed.
        #[source]
        source: VolError,
    },
    /// The OpenVDB file named by the scene could not be used, or a grid in it
    /// (the key says which: `medium.density.path` or a `grid` key).
    #[error("{path:?} ({key}): {source}")]
    Vdb {
        /// The scene key naming the file or grid.
        key: &'static str,
        /// The path as resolved.
        path: PathBuf,
        /// Why it failed.
        #[source]
        source: crate::vdb::VdbError,
    },
    /// An OpenVDB grid too large for the sparse storage.
    #[error("{path:?}: {source}")]
    Sparse {
        /// The path as resolved.
        path: PathBuf,
        /// Why.
        #[source]
        source: crate::density::SparseError,
    },
    /// No preset of that name is embedded.
    #[error("no preset named {name:?}; presets are: {known}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The embedded preset names, comma separated.
        known: String,
    },
}

impl SceneError {
    pub(crate) fn invalid(key: &str, value: impl std::fmt::Debug, reason: impl Into<String>) -> Self {
        Self::Invalid { key: key.to_owned(), value: format!("{value:?}"), reason: reason.into() }
    }
}

/// A `.vol` grid file that cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum VolError {
    /// Reading or writing failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The file is shorter than the 48-byte header.
    #[error("file is {len} bytes, shorter than the 48-byte .vol header")]
    TruncatedHeader {
        /// File length in bytes.
        len: u64,
    },
    /// The first three bytes are not `VOL`.
    #[error("bad magic {found:?}, expected \"VOL\"")]
    BadMagic {
        /// The three bytes found.
        found: [u8; 3],
    },
    /// A version other than 3.
    #[error("version {0}, only version 3 is supported")]
    BadVersion(u8),
    /// An encoding other than 1 (float32).
    #[error("encoding {0}, only 1 (float32) is supported")]
    BadEncoding(i32),
    /// A density grid must have one channel.
    #[error("{0} channels, a density grid has exactly 1")]
    BadChannels(i32),
    /// A resolution that is zero or negative.
    #[error("resolution {x} x {y} x {z}: every axis needs at least one voxel")]
    BadResolution {
        /// x resolution.
        x: i32,
        /// y resolution.
        y: i32,
        /// z resolution.
        z: i32,
    },
    /// More voxels than volscope will allocate.
    #[error("{voxels} voxels would need {bytes} bytes; the limit is {limit} voxels")]
    TooLarge {
        /// Voxel count asked for (u128: three i32 axes cannot overflow it).
        voxels: u128,
        /// Memory that would need.
        bytes: u128,
        /// The limit.
        limit: u64,
    },
    /// The data section's size disagrees with the header.
    #[error("header says {x} x {y} x {z} float32 voxels ({expected} bytes in all) but the file has {actual} bytes")]
    SizeMismatch {
        /// x resolution.
        x: u32,
        /// y resolution.
        y: u32,
        /// z resolution.
        z: u32,
        /// Expected file length.
        expected: u64,
        /// Actual file length.
        actual: u64,
    },
    /// A voxel value that is NaN, infinite or negative.
    #[error("voxel ({x}, {y}, {z}) holds {value}; densities must be finite and >= 0")]
    BadValue {
        /// Voxel x index.
        x: u32,
        /// Voxel y index.
        y: u32,
        /// Voxel z index.
        z: u32,
        /// The value.
        value: f32,
    },
}

/// An image or grid that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The destination exists and overwriting was not asked for.
    #[error("{0} already exists; choose another name or pass --force to replace it")]
    Exists(PathBuf),
    /// The extension names no format volscope writes.
    #[error("{0}: unknown output format; use .exr (linear radiance) or .png (display)")]
    UnknownFormat(PathBuf),
    /// Encoding failed.
    #[error("encoding {path}: {message}")]
    Encode {
        /// Destination.
        path: PathBuf,
        /// Encoder's message.
        message: String,
    },
    /// File system error.
    #[error("writing {path}: {source}")]
    Io {
        /// Destination.
        path: PathBuf,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
}
