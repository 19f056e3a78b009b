//! The codecs a Blosc 1 buffer can name, and the decoding of one block's
//! streams with them.
//!
//! How it works: [`Codec`] reads the codec format from the header's flag bits
//! 5 to 7 (refusing Snappy, Zstd and unknown codes) and knows each codec's
//! largest expansion, which bounds what a buffer may claim before anything is
//! allocated. [`BlockCtx::decode_streams`] walks the `nsplits` streams of one
//! block (each an i32 compressed size and that many bytes), copies a stream
//! whose size equals its uncompressed size as it is, and hands the others to
//! the codec: LZ4 (and LZ4HC, the same format) to `lz4_flex`'s block decoder,
//! Zlib to one `flate2` inflate state reset before each stream, BloscLZ to
//! `blosclz::blosclz_decompress`. Every stream must decode to its
//! exact size.

use super::blosclz::blosclz_decompress;
use super::{BloscError, read_u32};
use flate2::{Decompress, FlushDecompress, Status};

/// Largest expansion of LZ4 and BloscLZ: both extend a match length with
/// bytes worth at most 255 output bytes each, so one input byte never yields
/// more than 255 output bytes (256 leaves room for the short fixed parts).
const MAX_RATIO_LZ: usize = 256;
/// Largest expansion of Deflate: a 258-byte match coded in 2 bits (1-bit
/// length and distance codes), 258 * 8 / 2 = 1032 output bytes per byte.
const MAX_RATIO_DEFLATE: usize = 1032;

/// The codecs a Blosc 1 buffer can name (flag bits 5 to 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Codec {
    BloscLz,
    Lz4,
    Zlib,
}

impl Codec {
    pub(super) fn from_code(code: u8) -> Result<Self, BloscError> {
        match code {
            0 => Ok(Codec::BloscLz),
            1 => Ok(Codec::Lz4),
            3 => Ok(Codec::Zlib),
            2 => Err(BloscError::UnsupportedCodec { code, name: "snappy" }),
            4 => Err(BloscError::UnsupportedCodec { code, name: "zstd" }),
            _ => Err(BloscError::UnsupportedCodec { code, name: "unknown" }),
        }
    }

    pub(super) fn name(self) -> &'static str {
        match self {
            Codec::BloscLz => "blosclz",
            Codec::Lz4 => "lz4",
            Codec::Zlib => "zlib",
        }
    }

    pub(super) fn max_ratio(self) -> usize {
        match self {
            Codec::BloscLz | Codec::Lz4 => MAX_RATIO_LZ,
            Codec::Zlib => MAX_RATIO_DEFLATE,
        }
    }
}

/// What decoding one block's streams needs to know.
pub(super) struct BlockCtx<'a> {
    /// The whole buffer, header included, cut at its compressed size.
    pub(super) buf: &'a [u8],
    pub(super) codec: Codec,
    /// Block index, for error messages.
    pub(super) block: usize,
    pub(super) nsplits: usize,
    /// The inflate state, for zlib buffers.
    pub(super) zlib: &'a mut Option<Decompress>,
}

impl BlockCtx<'_> {
    /// Decodes the `nsplits` streams starting at `pos` into `dest`, each
    /// filling `dest.len() / nsplits` bytes.
    pub(super) fn decode_streams(&mut self, mut pos: usize, dest: &mut [u8]) -> Result<(), BloscError> {
        let j = self.block;
        if dest.is_empty() || !dest.len().is_multiple_of(self.nsplits) {
            return Err(BloscError::Corrupt(format!(
                "block {j} of {} bytes cannot be split into {} streams",
                dest.len(),
                self.nsplits
            )));
        }
        let neblock = dest.len() / self.nsplits;
        for (s, part) in dest.chunks_exact_mut(neblock).enumerate() {
            let size_end = pos.saturating_add(4);
            let csize =
                read_u32(self.buf, pos).ok_or(BloscError::Truncated { needed: size_end, available: self.buf.len() })?;
            let csize = i32::from_le_bytes(csize.to_le_bytes());
            let csize = usize::try_from(csize).map_err(|_| {
                BloscError::Corrupt(format!("block {j} stream {s} has negative compressed size {csize}"))
            })?;
            let data_end = size_end.saturating_add(csize);
            let data = self
                .buf
                .get(size_end..data_end)
                .ok_or(BloscError::Truncated { needed: data_end, available: self.buf.len() })?;
            if csize == neblock {
                // Incompressible stream stored as it is.
                part.copy_from_slice(data);
            } else {
                self.decode_one(data, part)
                    .map_err(|why| BloscError::Corrupt(format!(
                        "block {j} stream {s}: {} stream of {csize} bytes, expected to decode to {neblock} bytes: {why}",
                        self.codec.name()
                    )))?;
            }
            pos = data_end;
        }
        Ok(())
    }

    /// Decodes one codec stream that must fill `out` exactly.
    fn decode_one(&mut self, data: &[u8], out: &mut [u8]) -> Result<(), String> {
        match self.codec {
            Codec::Lz4 => {
                let n = lz4_flex::block::decompress_into(data, out).map_err(|e| e.to_string())?;
                if n != out.len() {
                    return Err(format!("decoded {n} bytes"));
                }
                Ok(())
            }
            Codec::Zlib => {
                // One call with the whole input: zlib's `uncompress` semantics.
                let z = self.zlib.get_or_insert_with(|| Decompress::new(true));
                z.reset(true);
                let status = z.decompress(data, out, FlushDecompress::Finish).map_err(|e| e.to_string())?;
                let n = z.total_out();
                if status != Status::StreamEnd || n != out.len() as u64 {
                    return Err(format!("zlib stream incomplete after {n} bytes ({status:?})"));
                }
                Ok(())
            }
            Codec::BloscLz => {
                let n = blosclz_decompress(data, out)?;
                if n != out.len() {
                    return Err(format!("decoded {n} bytes"));
                }
                Ok(())
            }
        }
    }
}
