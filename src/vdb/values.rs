//! One value buffer of an OpenVDB tree node: mask compression, then the stored
//! values raw, zlib or Blosc compressed, at full or half precision.
//!
//! How it works: [`read_values`] reads the per-buffer metadata byte, which says
//! which inactive values were left out (mask compression) and how to restore
//! them (the background, its negative, or one or two stored values with a
//! selection mask); then [`read_data`] reads the stored values, raw, zlib or
//! Blosc compressed (the grid's compression flags), as 32-bit floats, 64-bit
//! floats, or 16-bit halves for a grid saved as half. A value is one scalar or
//! three (a vector grid stores its components one after the other, the same
//! precision for all three). The stored inactive values are always at full
//! precision.

use super::bytes::{Bytes, bit, count_ones};
use super::tree::VoxelValue;
use super::{Compression, ValueKind, VdbError};

/// How a grid's values are stored: its compression and the precision of one
/// scalar (a vector grid's components are stored like a scalar grid's values).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Encoding {
    pub compression: Compression,
    pub kind: ValueKind,
}

impl Encoding {
    /// Bytes of one full-precision scalar (background, tiles of the root,
    /// stored inactive values).
    pub(crate) fn full_size(&self) -> usize {
        match self.kind {
            ValueKind::Double | ValueKind::DoubleAsHalf => 8,
            _ => 4,
        }
    }

    /// Reads one full-precision value (`T::COMPONENTS` scalars).
    pub(crate) fn full_value<T: VoxelValue>(&self, r: &mut Bytes, what: &'static str) -> Result<T, VdbError> {
        let mut c = [0.0f32; 3];
        for v in c.iter_mut().take(T::COMPONENTS) {
            *v = match self.kind {
                ValueKind::Double | ValueKind::DoubleAsHalf => r.f64(what)? as f32,
                _ => f32::from_le_bytes(r.array(what)?),
            };
        }
        Ok(T::from_components(&c))
    }
}

/// Per-buffer metadata of mask compression: which inactive values were left out.
mod meta {
    pub const NO_MASK_OR_INACTIVE_VALS: u8 = 0;
    pub const NO_MASK_AND_MINUS_BG: u8 = 1;
    pub const NO_MASK_AND_ONE_INACTIVE_VAL: u8 = 2;
    pub const MASK_AND_NO_INACTIVE_VALS: u8 = 3;
    pub const MASK_AND_ONE_INACTIVE_VAL: u8 = 4;
    pub const MASK_AND_TWO_INACTIVE_VALS: u8 = 5;
    pub const NO_MASK_AND_ALL_VALS: u8 = 6;
}

/// Reads one value buffer of `count` values whose active ones are `value_mask`'s
/// set bits (see the module doc).
pub(crate) fn read_values<T: VoxelValue>(
    r: &mut Bytes,
    enc: Encoding,
    background: T,
    count: usize,
    value_mask: &[u64],
) -> Result<Vec<T>, VdbError> {
    use meta::*;
    let at = r.pos();
    let metadata = r.u8("value buffer metadata")?;
    if metadata > NO_MASK_AND_ALL_VALS {
        return Err(VdbError::Corrupt {
            offset: at as u64,
            reason: format!("value buffer metadata {metadata}, expected 0 to 6"),
        });
    }
    // OpenVDB starts the first inactive value at -background for every code but
    // 0 (NO_MASK_AND_MINUS_BG says exactly that; the others overwrite it or
    // have no inactive values to restore).
    let mut inactive0 = match metadata {
        NO_MASK_OR_INACTIVE_VALS => background,
        NO_MASK_AND_MINUS_BG => background.negated(),
        _ => background.negated(),
    };
    let mut inactive1 = background;
    if matches!(metadata, NO_MASK_AND_ONE_INACTIVE_VAL | MASK_AND_ONE_INACTIVE_VAL | MASK_AND_TWO_INACTIVE_VALS) {
        inactive0 = enc.full_value(r, "inactive value")?;
        if metadata == MASK_AND_TWO_INACTIVE_VALS {
            inactive1 = enc.full_value(r, "second inactive value")?;
        }
    }
    let selection =
        if matches!(metadata, MASK_AND_NO_INACTIVE_VALS | MASK_AND_ONE_INACTIVE_VAL | MASK_AND_TWO_INACTIVE_VALS) {
            Some(r.mask(count, "inactive value selection mask")?)
        } else {
            None
        };
    let stored =
        if enc.compression.active_mask && metadata != NO_MASK_AND_ALL_VALS { count_ones(value_mask) } else { count };
    let data = read_data(r, enc, stored * T::COMPONENTS)?;
    let values = data.chunks_exact(T::COMPONENTS).map(T::from_components);
    if stored == count {
        return Ok(values.collect());
    }
    let mut out = Vec::with_capacity(count);
    let mut next = values;
    for i in 0..count {
        out.push(if bit(value_mask, i) {
            // `stored` is the number of set bits, so the iterator cannot run dry.
            next.next().unwrap_or(background)
        } else if selection.as_deref().is_some_and(|s| bit(s, i)) {
            inactive1
        } else {
            inactive0
        });
    }
    Ok(out)
}

/// The Blosc header's 16 bytes are followed by the data; OpenVDB pads buffers
/// shorter than its minimum with this many bytes before compressing, so a
/// decompressed buffer may be this much longer than asked for.
const BLOSC_PAD_BYTES: usize = 128;

/// Reads `n` stored scalars (raw, zlib or Blosc) as f32.
fn read_data(r: &mut Bytes, enc: Encoding, n: usize) -> Result<Vec<f32>, VdbError> {
    let half = matches!(enc.kind, ValueKind::Half | ValueKind::DoubleAsHalf);
    let size = match enc.kind {
        ValueKind::Half | ValueKind::DoubleAsHalf => 2,
        ValueKind::Double => 8,
        _ => 4,
    };
    // OpenVDB's half reader writes and reads nothing at all for an empty
    // buffer (no size prefix); the float and double paths still have one.
    if n == 0 && half {
        return Ok(Vec::new());
    }
    let want = n * size;
    let bytes: std::borrow::Cow<[u8]> = if enc.compression.blosc || enc.compression.zip {
        let at = r.pos();
        let len = r.i64("compressed buffer size")?;
        if len <= 0 {
            let raw = len.unsigned_abs();
            if raw != want as u64 {
                return Err(VdbError::Corrupt {
                    offset: at as u64,
                    reason: format!("uncompressed chunk of {raw} bytes, expected {want}"),
                });
            }
            r.take(want, "uncompressed values")?.into()
        } else {
            let src = r.take(usize::try_from(len).unwrap_or(usize::MAX), "compressed values")?;
            if enc.compression.blosc { blosc(src, want, at)?.into() } else { zlib(src, want, at)?.into() }
        }
    } else {
        r.take(want, "values")?.into()
    };
    Ok(match enc.kind {
        ValueKind::Half | ValueKind::DoubleAsHalf => {
            bytes.chunks_exact(2).map(|c| half::f16::from_le_bytes([c[0], c[1]]).to_f32()).collect()
        }
        ValueKind::Double => bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]) as f32)
            .collect(),
        _ => bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect(),
    })
}

/// Decompresses a Blosc buffer that must hold `want` bytes (or `want` plus
/// OpenVDB's padding).
fn blosc(src: &[u8], want: usize, at: usize) -> Result<Vec<u8>, VdbError> {
    let corrupt = |reason: String| VdbError::Corrupt { offset: at as u64, reason };
    let header_nbytes = src.get(4..8).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
    let Some(nbytes) = header_nbytes else {
        return Err(corrupt(format!("Blosc buffer of {} bytes, shorter than its header", src.len())));
    };
    if nbytes != want && nbytes != want + BLOSC_PAD_BYTES {
        return Err(corrupt(format!("Blosc buffer holds {nbytes} bytes, expected {want}")));
    }
    let mut out = super::blosc::decompress(src, nbytes).map_err(|e| corrupt(format!("Blosc: {e}")))?;
    out.truncate(want);
    Ok(out)
}

/// Inflates a zlib stream that must hold exactly `want` bytes.
fn zlib(src: &[u8], want: usize, at: usize) -> Result<Vec<u8>, VdbError> {
    use std::io::Read;
    let mut out = Vec::with_capacity(want);
    // One byte more than expected tells a stream that is too long.
    let read = flate2::read::ZlibDecoder::new(src).take(want as u64 + 1).read_to_end(&mut out);
    match read {
        Ok(n) if n == want => Ok(out),
        Ok(n) => Err(VdbError::Corrupt {
            offset: at as u64,
            reason: format!("zlib stream holds {n} bytes, expected {want}"),
        }),
        Err(e) => Err(VdbError::Corrupt { offset: at as u64, reason: format!("zlib: {e}") }),
    }
}
