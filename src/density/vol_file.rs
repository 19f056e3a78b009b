//! Mitsuba's binary `.vol` grid format (version 3, float32, little-endian), as
//! `scene-conventions.md` specifies: `VOL`, version byte 3, int32 encoding = 1,
//! int32 xres, yres, zres, int32 channels, six float32 bounds, then float32 data
//! with x fastest.
//!
//! How it works: reading checks the header and the file length against each other
//! *before* allocating, refuses grids above [`MAX_VOXELS`], then checks every value
//! (finite, >= 0) and names the first bad voxel. Writing goes through
//! [`crate::output::write_atomically`], so a failed write leaves no partial file.

use super::Grid;
use crate::error::{OutputError, VolError};
use glam::{UVec3, Vec3};
use std::io::Read;
use std::path::Path;

/// Size of the header in bytes.
pub const HEADER_BYTES: u64 = 48;

/// Largest grid volscope allocates: 2^28 voxels, 1 GiB of float32.
pub const MAX_VOXELS: u64 = 1 << 28;

/// A parsed header.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolHeader {
    /// Voxels per axis.
    pub res: UVec3,
    /// The file's bounding box (informative: the scene places the grid).
    pub min: Vec3,
    /// See `min`.
    pub max: Vec3,
}

fn i32_at(b: &[u8], at: usize) -> i32 {
    i32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// The voxel count of an `x` x `y` x `z` grid, or [`VolError::TooLarge`] above
/// [`MAX_VOXELS`]. Counted in u128: three axes can overflow u64, and a wrapped
/// product could pass for a small grid (and match a short file's length).
/// Every dense grid volscope reads, bakes or converts is held to this.
pub fn check_size(x: u32, y: u32, z: u32) -> Result<u64, VolError> {
    let voxels = u128::from(x) * u128::from(y) * u128::from(z);
    if voxels > u128::from(MAX_VOXELS) {
        return Err(VolError::TooLarge { voxels, bytes: voxels * 4, limit: MAX_VOXELS });
    }
    // At most MAX_VOXELS: fits.
    Ok(voxels as u64)
}

/// Parses and checks the 48-byte header against the total file length.
pub fn parse_header(head: &[u8], file_len: u64) -> Result<VolHeader, VolError> {
    if head.len() < HEADER_BYTES as usize || file_len < HEADER_BYTES {
        return Err(VolError::TruncatedHeader { len: file_len.min(head.len() as u64) });
    }
    if &head[0..3] != b"VOL" {
        return Err(VolError::BadMagic { found: [head[0], head[1], head[2]] });
    }
    if head[3] != 3 {
        return Err(VolError::BadVersion(head[3]));
    }
    let encoding = i32_at(head, 4);
    if encoding != 1 {
        return Err(VolError::BadEncoding(encoding));
    }
    let (x, y, z) = (i32_at(head, 8), i32_at(head, 12), i32_at(head, 16));
    if x <= 0 || y <= 0 || z <= 0 {
        return Err(VolError::BadResolution { x, y, z });
    }
    let channels = i32_at(head, 20);
    if channels != 1 {
        return Err(VolError::BadChannels(channels));
    }
    // Positive here, so the casts keep the values.
    let voxels = check_size(x as u32, y as u32, z as u32)?;
    let expected = HEADER_BYTES + voxels * 4;
    if file_len != expected {
        return Err(VolError::SizeMismatch { x: x as u32, y: y as u32, z: z as u32, expected, actual: file_len });
    }
    let b = |i: usize| f32_at(head, 24 + 4 * i);
    Ok(VolHeader {
        res: UVec3::new(x as u32, y as u32, z as u32),
        min: Vec3::new(b(0), b(1), b(2)),
        max: Vec3::new(b(3), b(4), b(5)),
    })
}

fn decode(header: &VolHeader, data: &[u8]) -> Result<Grid, VolError> {
    let values: Vec<f32> = data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    if let Some(i) = values.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        let (rx, ry) = (header.res.x as usize, header.res.y as usize);
        return Err(VolError::BadValue {
            x: (i % rx) as u32,
            y: (i / rx % ry) as u32,
            z: (i / (rx * ry)) as u32,
            value: values[i],
        });
    }
    // The file's box is informative; keep it when it is usable, else the unit cube.
    let (min, max) = if header.max.cmpgt(header.min).all() && header.min.is_finite() && header.max.is_finite() {
        (header.min, header.max)
    } else {
        (Vec3::ZERO, Vec3::ONE)
    };
    Grid::new(header.res, values, min, max).ok_or(VolError::BadResolution {
        x: header.res.x as i32,
        y: header.res.y as i32,
        z: header.res.z as i32,
    })
}

/// Reads a grid from the bytes of a whole `.vol` file.
pub fn read_vol_bytes(bytes: &[u8]) -> Result<Grid, VolError> {
    let header = parse_header(bytes, bytes.len() as u64)?;
    decode(&header, &bytes[HEADER_BYTES as usize..])
}

/// Reads a grid from a `.vol` file, checking sizes before allocating its data.
pub fn read_vol(path: &Path) -> Result<Grid, VolError> {
    let mut file = std::fs::File::open(path)?;
    let len = file.metadata()?.len();
    let mut head = vec![0u8; HEADER_BYTES.min(len) as usize];
    file.read_exact(&mut head)?;
    let header = parse_header(&head, len)?;
    let mut data = Vec::with_capacity((len - HEADER_BYTES) as usize);
    file.read_to_end(&mut data)?;
    if data.len() as u64 != len - HEADER_BYTES {
        // The file changed under us.
        return Err(VolError::SizeMismatch {
            x: header.res.x,
            y: header.res.y,
            z: header.res.z,
            expected: len,
            actual: HEADER_BYTES + data.len() as u64,
        });
    }
    decode(&header, &data)
}

/// Encodes a grid as `.vol` bytes, writing its bounds as the file's box.
pub fn encode_vol(grid: &Grid) -> Vec<u8> {
    let res = grid.resolution();
    let (min, max) = grid.bounds();
    let mut out = Vec::with_capacity(HEADER_BYTES as usize + grid.voxel_count() * 4);
    out.extend_from_slice(b"VOL");
    out.push(3);
    for v in [1i32, res.x as i32, res.y as i32, res.z as i32, 1] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in [min.x, min.y, min.z, max.x, max.y, max.z] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in grid.to_linear() {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Writes a grid to `path` atomically; refuses to replace a file unless `overwrite`.
pub fn write_vol(path: &Path, grid: &Grid, overwrite: bool) -> Result<(), OutputError> {
    crate::output::write_atomically(path, &encode_vol(grid), overwrite)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Grid {
        Grid::from_fn(UVec3::new(5, 3, 2), Vec3::new(-1.0, 0.0, 2.0), Vec3::new(1.0, 1.5, 3.0), |p| p.x * p.x + p.y)
    }

    #[test]
    fn round_trip_is_identical() {
        let g = sample();
        let back = read_vol_bytes(&encode_vol(&g)).unwrap();
        assert_eq!(back, g);
        let dir = std::env::temp_dir().join(format!("volscope-vol-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("g.vol");
        write_vol(&path, &g, true).unwrap();
        assert_eq!(read_vol(&path).unwrap(), g);
        assert!(matches!(write_vol(&path, &g, false), Err(OutputError::Exists(_))));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn layout_is_x_fastest_little_endian() {
        let bytes = encode_vol(&sample());
        assert_eq!(&bytes[0..4], b"VOL\x03");
        assert_eq!(i32_at(&bytes, 8), 5);
        // Voxel (1, 0, 0) follows voxel (0, 0, 0).
        let g = sample();
        assert_eq!(f32_at(&bytes, 48 + 4), g.voxel(1, 0, 0));
        assert_eq!(f32_at(&bytes, 48 + 4 * 5), g.voxel(0, 1, 0));
        assert_eq!(f32_at(&bytes, 48 + 4 * 15), g.voxel(0, 0, 1));
    }

    #[test]
    fn refuses_bad_files_by_name() {
        let good = encode_vol(&sample());
        let mut v = good.clone();
        v[0] = b'X';
        assert!(matches!(read_vol_bytes(&v), Err(VolError::BadMagic { .. })));
        let mut v = good.clone();
        v[3] = 2;
        assert!(matches!(read_vol_bytes(&v), Err(VolError::BadVersion(2))));
        let mut v = good.clone();
        v[4] = 2;
        assert!(matches!(read_vol_bytes(&v), Err(VolError::BadEncoding(2))));
        let mut v = good.clone();
        v[20] = 3;
        assert!(matches!(read_vol_bytes(&v), Err(VolError::BadChannels(3))));
        assert!(matches!(read_vol_bytes(&good[..good.len() - 4]), Err(VolError::SizeMismatch { .. })));
        assert!(matches!(read_vol_bytes(&good[..20]), Err(VolError::TruncatedHeader { len: 20 })));
        let mut v = good.clone();
        v[8..12].copy_from_slice(&100_000i32.to_le_bytes());
        v[12..16].copy_from_slice(&100_000i32.to_le_bytes());
        let e = read_vol_bytes(&v).unwrap_err();
        assert!(matches!(e, VolError::TooLarge { .. }), "{e}");
        // Axes whose product wraps u64 to a small count (64 * 536903681 *
        // 536838145 = 2^64 + 64); it must not pass for a 64-voxel file.
        let mut v = good.clone();
        v[8..12].copy_from_slice(&64i32.to_le_bytes());
        v[12..16].copy_from_slice(&536_903_681i32.to_le_bytes());
        v[16..20].copy_from_slice(&536_838_145i32.to_le_bytes());
        let e = read_vol_bytes(&v).unwrap_err();
        assert!(matches!(e, VolError::TooLarge { voxels, .. } if voxels > 1u128 << 64), "{e}");
        let mut v = good.clone();
        v[12..16].copy_from_slice(&(-3i32).to_le_bytes());
        assert!(matches!(read_vol_bytes(&v), Err(VolError::BadResolution { .. })));
        let mut v = good.clone();
        let at = 48 + 4 * 7;
        v[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = read_vol_bytes(&v).unwrap_err().to_string();
        assert!(e.contains("(2, 1, 0)") && e.contains("NaN"), "{e}");
    }
}
