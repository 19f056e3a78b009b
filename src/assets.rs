//! Resolving files a scene names (density grids): relative to the scene file's
//! folder, or among the assets embedded in the binary for presets.
//!
//! How it works: presets live in `assets/scenes/`, so an embedded preset's relative
//! path is joined to that folder and normalised (`..` folded) before looking it up
//! in [`EMBEDDED`].

use crate::density::{Grid, vol_file};
use crate::error::SceneError;
use std::path::{Component, Path, PathBuf};

/// Where relative paths in a scene (grid files) are resolved.
#[derive(Clone, Debug)]
pub enum AssetSource {
    /// Relative to this folder (the scene file's).
    Dir(PathBuf),
    /// Among the assets embedded in the binary (presets).
    Embedded,
}

/// (path from the repository root, bytes) of every embedded asset.
pub const EMBEDDED: &[(&str, &[u8])] = &[
    ("assets/grids/cloud64.vol", include_bytes!("../assets/grids/cloud64.vol")),
    ("assets/vdb/plume.vdb", include_bytes!("../assets/vdb/plume.vdb")),
    // The smoke_sequence preset: twelve frames written by `volscope simulate`.
    ("assets/vdb/smoke_seq/smoke_0001.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0001.vdb")),
    ("assets/vdb/smoke_seq/smoke_0002.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0002.vdb")),
    ("assets/vdb/smoke_seq/smoke_0003.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0003.vdb")),
    ("assets/vdb/smoke_seq/smoke_0004.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0004.vdb")),
    ("assets/vdb/smoke_seq/smoke_0005.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0005.vdb")),
    ("assets/vdb/smoke_seq/smoke_0006.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0006.vdb")),
    ("assets/vdb/smoke_seq/smoke_0007.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0007.vdb")),
    ("assets/vdb/smoke_seq/smoke_0008.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0008.vdb")),
    ("assets/vdb/smoke_seq/smoke_0009.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0009.vdb")),
    ("assets/vdb/smoke_seq/smoke_0010.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0010.vdb")),
    ("assets/vdb/smoke_seq/smoke_0011.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0011.vdb")),
    ("assets/vdb/smoke_seq/smoke_0012.vdb", include_bytes!("../assets/vdb/smoke_seq/smoke_0012.vdb")),
];

fn normalize(p: &Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                parts.pop();
            }
            Component::Normal(s) => parts.push(s.to_string_lossy().into_owned()),
            _ => {}
        }
    }
    parts.join("/")
}

/// Where a path written in a scene leads.
enum Located {
    /// A file on disk.
    File(PathBuf),
    /// An embedded asset: its key and bytes.
    Embedded(PathBuf, &'static [u8]),
    /// An embedded source without that asset: the key looked for.
    NotEmbedded(PathBuf),
}

/// Resolves `path` (as written in the scene) against `source`. An absolute
/// path names a file wherever the scene came from (a preset with `--set
/// medium.density=...`); a preset's relative path is joined to
/// `assets/scenes` and looked up among [`EMBEDDED`].
fn locate(source: &AssetSource, path: &str) -> Located {
    match source {
        _ if Path::new(path).is_absolute() => Located::File(PathBuf::from(path)),
        AssetSource::Dir(dir) => Located::File(dir.join(path)),
        AssetSource::Embedded => {
            let key = normalize(&Path::new("assets/scenes").join(path));
            match EMBEDDED.iter().find(|(k, _)| *k == key) {
                Some((_, bytes)) => Located::Embedded(PathBuf::from(key), bytes),
                None => Located::NotEmbedded(PathBuf::from(key)),
            }
        }
    }
}

const NOT_EMBEDDED: &str = "not among the embedded assets";

/// Reads the OpenVDB file at `path` (as written in the scene) from `source`,
/// with the path as resolved (for messages and caches). `key` is the scene key
/// that names the file, for messages.
pub fn load_vdb(
    source: &AssetSource,
    path: &str,
    key: &'static str,
) -> Result<(PathBuf, crate::vdb::VdbFile), SceneError> {
    let read_error =
        |path: PathBuf, why: String| SceneError::Vdb { key, path, source: crate::vdb::VdbError::Read(why) };
    let (resolved, bytes) = match locate(source, path) {
        Located::File(full) => match std::fs::read(&full) {
            Ok(b) => (full, b),
            Err(e) => return Err(read_error(full, e.to_string())),
        },
        Located::Embedded(k, b) => (k, b.to_vec()),
        Located::NotEmbedded(k) => return Err(read_error(k, NOT_EMBEDDED.into())),
    };
    match crate::vdb::VdbFile::from_bytes(bytes) {
        Ok(f) => Ok((resolved, f)),
        Err(source) => Err(SceneError::Vdb { key, path: resolved, source }),
    }
}

/// The names of the files in `folder` (as written in a scene, "" for the scene's
/// own folder), for frame patterns: on disk, or among the embedded assets.
pub fn list_folder(source: &AssetSource, folder: &str) -> Result<Vec<String>, String> {
    let embedded = matches!(source, AssetSource::Embedded) && !Path::new(folder).is_absolute();
    if embedded {
        let key = normalize(&Path::new("assets/scenes").join(folder));
        let names = EMBEDDED
            .iter()
            .filter_map(|(k, _)| k.strip_prefix(key.as_str())?.strip_prefix('/'))
            .filter(|rest| !rest.contains('/'))
            .map(str::to_owned)
            .collect();
        return Ok(names);
    }
    let mut dir = folder_shown(source, folder);
    if dir.as_os_str().is_empty() {
        // A scene file given by a bare name lives in the current folder.
        dir = PathBuf::from(".");
    }
    let entries = std::fs::read_dir(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("{}: {e}", dir.display()))?;
        if entry.file_type().is_ok_and(|t| t.is_file()) {
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    Ok(names)
}

/// The folder `folder` (as written in a scene) resolves to, for messages.
pub fn folder_shown(source: &AssetSource, folder: &str) -> PathBuf {
    match source {
        _ if Path::new(folder).is_absolute() => PathBuf::from(folder),
        AssetSource::Dir(dir) => dir.join(folder),
        AssetSource::Embedded => PathBuf::from(normalize(&Path::new("assets/scenes").join(folder))),
    }
}

/// Loads the grid at `path` (as written in the scene) from `source`.
pub fn load_grid(source: &AssetSource, path: &str) -> Result<Grid, SceneError> {
    match locate(source, path) {
        Located::File(full) => vol_file::read_vol(&full).map_err(|source| SceneError::Grid { path: full, source }),
        Located::Embedded(k, b) => vol_file::read_vol_bytes(b).map_err(|source| SceneError::Grid { path: k, source }),
        Located::NotEmbedded(k) => Err(SceneError::Grid {
            path: k,
            source: crate::error::VolError::Io(std::io::Error::new(std::io::ErrorKind::NotFound, NOT_EMBEDDED)),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalizes_relative_paths() {
        assert_eq!(normalize(Path::new("assets/scenes/../grids/cloud64.vol")), "assets/grids/cloud64.vol");
    }
}
