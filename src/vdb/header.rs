//! The start of an OpenVDB file: the header (magic number, format and library
//! versions, UUID, file metadata) and the table of grid descriptors.
//!
//! How it works: [`parse_header`] reads them with the bounds-checked cursor
//! ([`super::bytes`]), checks the magic number and the format version, and
//! lists one [`GridInfo`] per descriptor: the name (without the suffix OpenVDB
//! adds to tell apart grids of the same name), the tree type and what it means
//! for the values ([`ValueKind`]), the grid it instances, and where the grid
//! and its voxel buffers start. Every position is checked against the file,
//! and each descriptor must end past its start, so a corrupt table is an error
//! rather than a loop. Metadata tables (here and before each grid) are skipped
//! ([`skip_metadata`]), except a grid's string entries (its class and vector
//! type), which [`string_metadata`] keeps.

use super::bytes::Bytes;
use super::{GridInfo, ValueKind, VdbError};

/// The first 8 bytes of every OpenVDB file: " BDV" as a little-endian i64.
const MAGIC: i64 = 0x5644_4220;
/// Oldest format version read: 222 introduced per-grid compression flags and
/// the per-buffer metadata byte (OpenVDB 3.0, 2014).
pub const MIN_FORMAT_VERSION: u32 = 222;
/// Newest format version read (OpenVDB 6 to 12 write 224).
pub const MAX_FORMAT_VERSION: u32 = 224;
/// Separator between a grid's name and the suffix OpenVDB adds to tell apart
/// grids of the same name.
const NAME_SUFFIX_SEPARATOR: char = '\u{1e}';

/// What [`parse_header`] reads: format version, library version (major,
/// minor), grids.
pub(super) type Header = (u32, (u32, u32), Vec<GridInfo>);

/// Reads the header and the grid descriptors: (format version, library
/// version, grids).
pub(super) fn parse_header(data: &[u8]) -> Result<Header, VdbError> {
    let mut r = Bytes::new(data);
    let magic = r.take(8.min(data.len()), "magic")?;
    if magic.len() < 8 || i64::from_le_bytes(magic.try_into().unwrap_or([0; 8])) != MAGIC {
        return Err(VdbError::BadMagic { found: magic.to_vec() });
    }
    let version = r.u32("format version")?;
    if !(MIN_FORMAT_VERSION..=MAX_FORMAT_VERSION).contains(&version) {
        return Err(VdbError::Version(version));
    }
    let library = (r.u32("library major version")?, r.u32("library minor version")?);
    let has_offsets = r.u8("grid offsets flag")? != 0;
    if !has_offsets {
        return Err(VdbError::Unsupported(
            "a stream without grid offsets (written by io::Stream, not io::File)".into(),
        ));
    }
    r.take(36, "file UUID")?;
    skip_metadata(&mut r)?;
    let count = r.u32("grid count")?;
    // A descriptor takes at least 36 bytes (three empty strings, three offsets):
    // a count the rest of the file cannot hold is corrupt, not a loop to run.
    if count as usize > r.remaining() / 36 {
        return Err(VdbError::Corrupt {
            offset: r.pos() as u64,
            reason: format!("{count} grids cannot fit in the {} bytes left", r.remaining()),
        });
    }
    let mut grids = Vec::new();
    for _ in 0..count {
        let descriptor_start = r.pos() as u64;
        let unique = r.string("grid name")?;
        let name = unique.split(NAME_SUFFIX_SEPARATOR).next().unwrap_or_default().to_owned();
        let type_name = r.string("grid type")?;
        let parent = r.string("grid instance parent")?;
        let grid_pos = r.u64("grid position")?;
        let block_pos = r.u64("grid block position")?;
        let end_pos = r.u64("grid end position")?;
        let kind = match type_name.strip_suffix("_HalfFloat") {
            Some("Tree_float_5_4_3") => ValueKind::Half,
            Some("Tree_double_5_4_3") => ValueKind::DoubleAsHalf,
            Some(_) => ValueKind::Other,
            None if type_name == "Tree_float_5_4_3" => ValueKind::Float,
            None if type_name == "Tree_double_5_4_3" => ValueKind::Double,
            None => ValueKind::Other,
        };
        for (what, pos) in [("grid", grid_pos), ("grid block", block_pos), ("grid end", end_pos)] {
            if pos > data.len() as u64 {
                return Err(VdbError::Corrupt {
                    offset: r.pos() as u64,
                    reason: format!(
                        "{what} position {pos} of grid {name:?} is past the end of the {}-byte file",
                        data.len()
                    ),
                });
            }
        }
        // The next descriptor follows this grid: an end that points back would
        // read the same descriptors again and again.
        if end_pos <= descriptor_start {
            return Err(VdbError::Corrupt {
                offset: r.pos() as u64,
                reason: format!(
                    "grid {name:?} ends at byte {end_pos}, before its descriptor at byte {descriptor_start}"
                ),
            });
        }
        let instance_parent =
            (!parent.is_empty()).then(|| parent.split(NAME_SUFFIX_SEPARATOR).next().unwrap_or_default().to_owned());
        grids.push(GridInfo { name, type_name, kind, instance_parent, grid_pos, block_pos });
        // Descriptors are followed by the grid itself; the next descriptor is at its end.
        r.seek(end_pos, "grid end")?;
    }
    Ok((version, library, grids))
}

/// Skips a metadata table: a count, then (name, type name, byte size, value).
pub(super) fn skip_metadata(r: &mut Bytes) -> Result<(), VdbError> {
    let n = r.u32("metadata count")?;
    for _ in 0..n {
        r.string("metadata name")?;
        r.string("metadata type")?;
        let size = r.u32("metadata size")? as usize;
        r.take(size, "metadata value")?;
    }
    Ok(())
}

/// Reads a metadata table, keeping the string-valued entries (name, value) and
/// skipping the others.
pub(super) fn string_metadata(r: &mut Bytes) -> Result<Vec<(String, String)>, VdbError> {
    let n = r.u32("metadata count")?;
    let mut out = Vec::new();
    for _ in 0..n {
        let name = r.string("metadata name")?;
        let type_name = r.string("metadata type")?;
        let size = r.u32("metadata size")? as usize;
        let value = r.take(size, "metadata value")?;
        if type_name == "string" {
            out.push((name, String::from_utf8_lossy(value).into_owned()));
        }
    }
    Ok(out)
}
