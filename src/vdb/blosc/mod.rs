//! A pure-Rust decoder for Blosc 1 buffers, the compressed containers that
//! OpenVDB (through c-blosc 1.x) writes for voxel buffers.
//!
//! # Why a decoder of our own
//!
//! VDB files come from anywhere. Linking C-Blosc would run C code over
//! untrusted bytes, where a missed check is a memory-safety hole rather than
//! an error, and would add a C build to ours. This decoder is safe Rust,
//! never panics on any input (every offset and size is checked, arithmetic
//! is checked or saturating), and allocates only after the header has been
//! validated: the output (`expected_len` bytes, which must equal the header's
//! size and stay within the largest expansion the codec can achieve from the
//! compressed bytes present) plus one scratch block no larger than the
//! output. A corrupt size field in a file therefore cannot make us allocate
//! gigabytes from a few bytes of input.
//!
//! # How it works
//!
//! [`decompress`] parses and checks the header, copies memcpyed buffers
//! out, and otherwise walks the blocks through their offset array: each
//! block's streams are decoded (or copied when stored raw) into a scratch
//! block, then unshuffled into the output; blocks without a shuffle are
//! decoded into the output directly.
//!
//! Where the pieces are: this file holds the header, the errors and the walk
//! over the blocks; `codec` the codecs, their expansion bounds and the
//! decoding of one block's streams (with the LZ4 and zlib glue); `blosclz`
//! the BloscLZ decoder; `shuffle` the byte and bit unshuffle filters.
//!
//! # The format (c-blosc 1.x, format version 2)
//!
//! Facts read from c-blosc 1.x's `blosc/blosc.c` (`blosc_d`,
//! `blosc_run_decompression_with_context`, `split_block`,
//! `write_compression_header`), `blosc/shuffle.c`, `blosc/shuffle-generic.h`,
//! `blosc/bitshuffle-generic.c` and `blosc/blosclz.c` (versions 1.3 to
//! 1.21.7); the code here is written from those facts.
//!
//! A 16-byte header, all integers little-endian:
//!
//! | offset | field                                                        |
//! |-------:|--------------------------------------------------------------|
//! | 0      | format version, always 2 for c-blosc 1.x                     |
//! | 1      | codec format version (`versionlz`), always 1                 |
//! | 2      | flags (below)                                                |
//! | 3      | typesize, the element size in bytes (1 to 255)               |
//! | 4      | `nbytes`, the uncompressed size (u32)                        |
//! | 8      | `blocksize` (u32)                                            |
//! | 12     | `cbytes`, the compressed size, header included (u32)         |
//!
//! Flags: bit 0 byte shuffle, bit 1 "memcpyed" (the `nbytes` data follow the
//! header unchanged and `cbytes == nbytes + 16`), bit 2 bit shuffle, bit 3
//! reserved (c-blosc refuses buffers that set it), bit 4 "don't split"
//! (written since c-blosc 1.11), bits 5 to 7 the codec format: 0 BloscLZ,
//! 1 LZ4 (LZ4HC writes the same format), 2 Snappy, 3 Zlib, 4 Zstd.
//!
//! Unless memcpyed, the header is followed by `nblocks = ceil(nbytes /
//! blocksize)` i32 offsets, one per block, to where that block's data start;
//! the last block is `nbytes % blocksize` bytes long when that is not zero
//! (the "leftover" block). A block is one stream or, when it is *split*,
//! `typesize` streams, each decoding to `blocksize / typesize` bytes (the
//! k-th byte of every element after the byte shuffle). Each stream is an i32
//! compressed size followed by that many bytes; a size equal to the
//! uncompressed size means the bytes are stored raw.
//!
//! **The split rule** (c-blosc 1.21 `blosc_d`): a block is split iff the
//! don't-split flag is clear, typesize <= 16 (`MAX_SPLITS`),
//! `blocksize / typesize >= 128` (`MIN_BUFFERSIZE`) and the block is not the
//! leftover block. It does not depend on the shuffle flags. Writers before
//! 1.11 had no flag and split on the size conditions alone (for every codec);
//! writers since 1.11 record their choice in bit 4 (the default
//! "forward compatible" mode splits all codecs but Zstd under the same size
//! conditions), and the decoder's size conditions keep old buffers readable
//! (1.11.0 alone lacked them; 1.11.1 restored them, "for compatibility with
//! before the introduction of the split flag"). c-blosc's writer in its
//! non-default `ALWAYS` split mode splits typesizes above 16 too, which
//! c-blosc's own decoder then reads wrongly; like that decoder, we don't
//! split those.
//!
//! After the streams of a block are decoded, the block is unshuffled:
//! * byte shuffle (flag bit 0, typesize > 1): the block holds byte 0 of every
//!   element, then byte 1 of every element, and so on; the trailing
//!   `block % typesize` bytes are stored as they are;
//! * bit shuffle (flag bit 2, block >= typesize, and only when bit 0 is
//!   clear): when the element count `n = block / typesize` is a multiple of
//!   8, the block holds `8 * typesize` rows of `n / 8` bytes, row
//!   `8 * byte + bit` holding that bit of that byte of every element, element
//!   `e` at bit `e % 8` of the row's byte `e / 8`; the trailing
//!   `block % typesize` bytes are stored as they are (writers before c-blosc
//!   1.17.2 left them unwritten: those bytes were garbage already). When `n`
//!   is not a multiple of 8 the whole block is stored unshuffled.
//!
//! # Codecs
//!
//! LZ4 and LZ4HC are decoded by `lz4_flex` (block format), Zlib streams
//! (zlib header, as written by zlib's `compress2`) by `flate2`, and BloscLZ,
//! a FastLZ-like LZ77 format, by `blosclz::blosclz_decompress`. Snappy and
//! Zstd are refused with [`BloscError::UnsupportedCodec`]; OpenVDB writes LZ4.
//! Blosc2 frames and chunks (format versions 3 and up) are refused with
//! [`BloscError::UnsupportedVersion`].

mod blosclz;
mod codec;
mod shuffle;

use codec::{BlockCtx, Codec};
use flate2::Decompress;
use shuffle::{bit_unshuffle, byte_unshuffle};

/// Size of the Blosc 1 header (`BLOSC_MIN_HEADER_LENGTH` in c-blosc).
const HEADER_LEN: usize = 16;
/// The only container format version c-blosc 1.x writes and reads.
const FORMAT_VERSION: u8 = 2;
/// The codec format version c-blosc 1.x writes for every codec.
const CODEC_FORMAT_VERSION: u8 = 1;

const FLAG_SHUFFLE: u8 = 0x01;
const FLAG_MEMCPYED: u8 = 0x02;
const FLAG_BITSHUFFLE: u8 = 0x04;
/// c-blosc refuses buffers with this bit ("compressor flags from the future").
const FLAG_RESERVED: u8 = 0x08;
const FLAG_DONT_SPLIT: u8 = 0x10;

/// c-blosc's `MAX_SPLITS`: larger typesizes are never split.
const MAX_SPLITS: usize = 16;
/// c-blosc's `MIN_BUFFERSIZE`: blocks of fewer elements are never split.
const MIN_BUFFERSIZE: usize = 128;
/// c-blosc's `BLOSC_MAX_BUFFERSIZE` (`INT_MAX - 16`): sizes are i32 in c-blosc.
const MAX_BUFFERSIZE: usize = i32::MAX as usize - HEADER_LEN;
/// c-blosc's `BLOSC_MAX_BLOCKSIZE`, `(INT_MAX - 255 * 4) / 3`: c-blosc
/// refuses larger blocks, so do we.
const MAX_BLOCKSIZE: usize = (i32::MAX as usize - 255 * 4) / 3;

/// Errors of [`decompress`], each naming what is wrong with the values seen.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BloscError {
    /// The buffer (or the compressed size its header records) ends before
    /// the data it must hold.
    #[error("truncated Blosc buffer: {needed} bytes needed, {available} available")]
    Truncated {
        /// Bytes the buffer must have for the part being read.
        needed: usize,
        /// Bytes it has.
        available: usize,
    },
    /// The container format version is not 2, the one c-blosc 1.x writes.
    #[error("unsupported Blosc format version {0} (only version 2, from c-blosc 1.x, is read)")]
    UnsupportedVersion(u8),
    /// The codec is one this decoder does not implement (Snappy, Zstd) or
    /// an unknown code.
    #[error("unsupported Blosc codec {name} (codec format {code})")]
    UnsupportedCodec {
        /// The codec format in header flag bits 5 to 7.
        code: u8,
        /// Its name: "snappy", "zstd" or "unknown".
        name: &'static str,
    },
    /// The codec's format version (header byte 1) is not the one c-blosc
    /// 1.x writes.
    #[error("unsupported {codec} format version {version} (expected 1)")]
    UnsupportedCodecVersion {
        /// The codec's name.
        codec: &'static str,
        /// The version byte seen.
        version: u8,
    },
    /// The uncompressed size in the header is not the one the caller expects.
    #[error("Blosc header says {header} uncompressed bytes, expected {expected}")]
    SizeMismatch {
        /// The header's `nbytes`.
        header: usize,
        /// The caller's `expected_len`.
        expected: usize,
    },
    /// The header claims more output than the codec can produce from the
    /// compressed bytes present: refused before allocating it.
    #[error("Blosc buffer of {compressed} bytes cannot hold {uncompressed} bytes of {codec} data (at most {ratio}:1)")]
    Implausible {
        /// The uncompressed size claimed.
        uncompressed: usize,
        /// The compressed size present.
        compressed: usize,
        /// The codec's name.
        codec: &'static str,
        /// The codec's largest expansion ratio.
        ratio: usize,
    },
    /// Any other inconsistency: header fields, block offsets, stream sizes
    /// or a codec stream that does not decode to its exact size.
    #[error("corrupt Blosc buffer: {0}")]
    Corrupt(String),
}

/// The 16-byte header, sizes widened to `usize`.
struct Header {
    version: u8,
    codec_version: u8,
    flags: u8,
    typesize: usize,
    nbytes: usize,
    blocksize: usize,
    cbytes: usize,
}

fn read_u32(src: &[u8], at: usize) -> Option<u32> {
    let end = at.checked_add(4)?;
    let bytes: [u8; 4] = src.get(at..end)?.try_into().ok()?;
    Some(u32::from_le_bytes(bytes))
}

/// Widens a u32 header field (infallible on 32- and 64-bit targets).
fn widen(v: u32) -> Result<usize, BloscError> {
    usize::try_from(v).map_err(|_| BloscError::Corrupt(format!("size {v} does not fit in memory")))
}

impl Header {
    fn parse(src: &[u8]) -> Result<Self, BloscError> {
        let head = src.get(..HEADER_LEN).ok_or(BloscError::Truncated { needed: HEADER_LEN, available: src.len() })?;
        let field =
            |at: usize| read_u32(head, at).ok_or(BloscError::Truncated { needed: HEADER_LEN, available: src.len() });
        Ok(Header {
            version: head[0],
            codec_version: head[1],
            flags: head[2],
            typesize: usize::from(head[3]),
            nbytes: widen(field(4)?)?,
            blocksize: widen(field(8)?)?,
            cbytes: widen(field(12)?)?,
        })
    }
}

/// Decompresses one Blosc 1 buffer `src` (header included) whose uncompressed
/// size must be `expected_len` bytes (the caller knows it); returns exactly that many bytes.
///
/// Bytes of `src` past the compressed size recorded in the header are
/// ignored. Never panics; allocates `expected_len` bytes plus one block of
/// scratch, and only once the header is consistent with `expected_len` and
/// with `src.len()` (see [`BloscError::Implausible`]).
pub fn decompress(src: &[u8], expected_len: usize) -> Result<Vec<u8>, BloscError> {
    let h = Header::parse(src)?;
    if h.version != FORMAT_VERSION {
        return Err(BloscError::UnsupportedVersion(h.version));
    }
    if h.nbytes != expected_len {
        return Err(BloscError::SizeMismatch { header: h.nbytes, expected: expected_len });
    }
    if h.flags & FLAG_RESERVED != 0 {
        return Err(BloscError::Corrupt(format!("reserved flag bit 3 set (flags {:#04x})", h.flags)));
    }
    if h.nbytes > MAX_BUFFERSIZE {
        return Err(BloscError::Corrupt(format!(
            "uncompressed size {} exceeds Blosc's maximum {MAX_BUFFERSIZE}",
            h.nbytes
        )));
    }
    if h.cbytes < HEADER_LEN {
        return Err(BloscError::Corrupt(format!(
            "compressed size {} is smaller than the {HEADER_LEN}-byte header",
            h.cbytes
        )));
    }
    if h.cbytes > src.len() {
        return Err(BloscError::Truncated { needed: h.cbytes, available: src.len() });
    }
    // The buffer proper: everything past `cbytes` is not ours.
    let buf = &src[..h.cbytes];
    if h.nbytes == 0 {
        // c-blosc returns at once for an empty buffer, whatever follows.
        return Ok(Vec::new());
    }
    if h.typesize == 0 {
        return Err(BloscError::Corrupt("typesize 0".to_string()));
    }
    if h.blocksize == 0 || h.blocksize > h.nbytes || h.blocksize > MAX_BLOCKSIZE {
        return Err(BloscError::Corrupt(format!(
            "blocksize {} outside 1..={} (uncompressed size {})",
            h.blocksize,
            h.nbytes.min(MAX_BLOCKSIZE),
            h.nbytes
        )));
    }

    if h.flags & FLAG_MEMCPYED != 0 {
        // Stored: the header's compressed size must be exactly header + data.
        let stored = &buf[HEADER_LEN..];
        if stored.len() != h.nbytes {
            return Err(BloscError::Corrupt(format!(
                "memcpyed buffer has compressed size {}, expected {} + {HEADER_LEN}",
                h.cbytes, h.nbytes
            )));
        }
        return Ok(stored.to_vec());
    }

    let codec = Codec::from_code(h.flags >> 5)?;
    if h.codec_version != CODEC_FORMAT_VERSION {
        return Err(BloscError::UnsupportedCodecVersion { codec: codec.name(), version: h.codec_version });
    }
    let max_out = h.cbytes.saturating_mul(codec.max_ratio());
    if h.nbytes > max_out {
        return Err(BloscError::Implausible {
            uncompressed: h.nbytes,
            compressed: h.cbytes,
            codec: codec.name(),
            ratio: codec.max_ratio(),
        });
    }

    let leftover = h.nbytes % h.blocksize;
    let nblocks = h.nbytes / h.blocksize + usize::from(leftover > 0);
    // The block-start array must fit in the buffer (checked before any
    // allocation; this also bounds nblocks by cbytes / 4).
    let starts_end = nblocks
        .checked_mul(4)
        .and_then(|n| n.checked_add(HEADER_LEN))
        .ok_or_else(|| BloscError::Corrupt(format!("{nblocks} blocks overflow the block-start array")))?;
    if starts_end > buf.len() {
        return Err(BloscError::Truncated { needed: starts_end, available: buf.len() });
    }

    let doshuffle = h.flags & FLAG_SHUFFLE != 0 && h.typesize > 1;
    let bitshuffle_flag = h.flags & FLAG_BITSHUFFLE != 0;
    let mut out = vec![0u8; h.nbytes];
    // Scratch for the shuffled block, only when some block needs it.
    let mut scratch = if doshuffle || bitshuffle_flag { vec![0u8; h.blocksize] } else { Vec::new() };
    // One inflate state for all zlib streams, reset before each.
    let mut zlib = (codec == Codec::Zlib).then(|| Decompress::new(true));

    for (j, block) in out.chunks_mut(h.blocksize).enumerate() {
        let at = HEADER_LEN + 4 * j;
        let start = read_u32(buf, at).ok_or(BloscError::Truncated { needed: at + 4, available: buf.len() })?;
        let start = i32::from_le_bytes(start.to_le_bytes());
        let start = usize::try_from(start)
            .map_err(|_| BloscError::Corrupt(format!("block {j} starts at negative offset {start}")))?;
        let bsize = block.len();
        let is_leftover = leftover > 0 && j + 1 == nblocks;
        let dobitshuffle = !doshuffle && bitshuffle_flag && bsize >= h.typesize;
        let split = h.flags & FLAG_DONT_SPLIT == 0
            && h.typesize <= MAX_SPLITS
            && bsize / h.typesize >= MIN_BUFFERSIZE
            && !is_leftover;
        let nsplits = if split { h.typesize } else { 1 };
        let mut ctx = BlockCtx { buf, codec, block: j, nsplits, zlib: &mut zlib };
        if doshuffle || dobitshuffle {
            let tmp = scratch.get_mut(..bsize).ok_or_else(|| {
                BloscError::Corrupt(format!("block {j} of {bsize} bytes exceeds blocksize {}", h.blocksize))
            })?;
            ctx.decode_streams(start, tmp)?;
            if doshuffle {
                byte_unshuffle(h.typesize, tmp, block);
            } else {
                bit_unshuffle(h.typesize, tmp, block);
            }
        } else {
            ctx.decode_streams(start, block)?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn fixture_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/blosc")
    }

    /// The input of the `big*` fixtures, as `big_u32()` in make.py makes it:
    /// u32 LE values v(i) = i / 5 + (i / 1000) % 7, 1 MiB + 1000 bytes.
    fn big_input() -> Vec<u8> {
        let n = (1024 * 1024 + 1000) / 4;
        (0..n as u32).flat_map(|i| (i / 5 + (i / 1000) % 7).to_le_bytes()).collect()
    }

    /// The raw input of a fixture: `INPUT.raw` for `INPUT.*.blosc`.
    fn raw_for(name: &str) -> Vec<u8> {
        let input = name.split('.').next().unwrap();
        match input {
            "big" => big_input(),
            "big80000" => big_input()[..80000].to_vec(),
            _ => std::fs::read(fixture_dir().join(format!("{input}.raw"))).unwrap(),
        }
    }

    fn fixtures() -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(fixture_dir())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".blosc"))
            .map(|n| {
                let data = std::fs::read(fixture_dir().join(&n)).unwrap();
                (n, data)
            })
            .collect();
        v.sort();
        v
    }

    fn fixture(name: &str) -> Vec<u8> {
        std::fs::read(fixture_dir().join(name)).unwrap()
    }

    #[test]
    fn decodes_every_c_blosc_fixture() {
        let all = fixtures();
        assert!(all.len() >= 75, "only {} fixtures found", all.len());
        let mut decoded = 0;
        for (name, data) in &all {
            let raw = raw_for(name);
            let got = decompress(data, raw.len());
            if name.contains(".zstd.") {
                assert_eq!(got, Err(BloscError::UnsupportedCodec { code: 4, name: "zstd" }), "{name}");
                continue;
            }
            let got = got.unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(got == raw, "{name}: decoded bytes differ from the raw input");
            decoded += 1;
        }
        assert!(decoded >= 75);
    }

    /// The fixtures cover what they are meant to: every codec, shuffle
    /// flags, split and unsplit blocks, memcpyed buffers, raw streams.
    #[test]
    fn fixtures_cover_the_format() {
        let all = fixtures();
        let flags: Vec<u8> = all.iter().map(|(_, d)| d[2]).collect();
        for codec in [0u8, 1, 3, 4] {
            assert!(flags.iter().any(|f| f >> 5 == codec && f & FLAG_MEMCPYED == 0), "codec {codec}");
        }
        for bit in [FLAG_SHUFFLE, FLAG_BITSHUFFLE, FLAG_MEMCPYED, FLAG_DONT_SPLIT] {
            assert!(flags.iter().any(|f| f & bit != 0), "flag {bit:#x}");
        }
        let big = &fixture("big.lz4.shuffle.blosc");
        let blocksize = read_u32(big, 8).unwrap() as usize;
        assert!(big_input().len() / blocksize >= 16 && !big_input().len().is_multiple_of(blocksize));
    }

    fn header(flags: u8, typesize: u8, nbytes: u32, blocksize: u32, cbytes: u32) -> Vec<u8> {
        let mut h = vec![2, 1, flags, typesize];
        for v in [nbytes, blocksize, cbytes] {
            h.extend_from_slice(&v.to_le_bytes());
        }
        h
    }

    #[test]
    fn snappy_zstd_and_unknown_codecs_are_unsupported() {
        let zstd = fixture("smooth_f32.zstd.shuffle.blosc");
        assert_eq!(decompress(&zstd, 8192), Err(BloscError::UnsupportedCodec { code: 4, name: "zstd" }));
        // python-blosc has no snappy: a snappy header with a valid layout.
        let mut snappy = header(2 << 5, 1, 1000, 1000, 16 + 4 + 4 + 10);
        snappy.extend_from_slice(&24u32.to_le_bytes());
        snappy.extend_from_slice(&10u32.to_le_bytes());
        snappy.extend_from_slice(&[0; 10]);
        assert_eq!(decompress(&snappy, 1000), Err(BloscError::UnsupportedCodec { code: 2, name: "snappy" }));
        let mut unknown = snappy.clone();
        unknown[2] = 6 << 5;
        assert_eq!(decompress(&unknown, 1000), Err(BloscError::UnsupportedCodec { code: 6, name: "unknown" }));
        // A memcpyed buffer names a codec but needs none.
        let mut stored = header(FLAG_MEMCPYED | 4 << 5, 1, 3, 3, 19);
        stored.extend_from_slice(&[7, 8, 9]);
        assert_eq!(decompress(&stored, 3), Ok(vec![7, 8, 9]));
    }

    #[test]
    fn header_errors_name_the_values() {
        let data = fixture("smooth_f32.lz4.shuffle.blosc");
        assert_eq!(decompress(&data, 8000), Err(BloscError::SizeMismatch { header: 8192, expected: 8000 }));
        assert_eq!(decompress(&data[..10], 8192), Err(BloscError::Truncated { needed: 16, available: 10 }));
        let cbytes = data.len();
        assert_eq!(
            decompress(&data[..cbytes - 1], 8192),
            Err(BloscError::Truncated { needed: cbytes, available: cbytes - 1 })
        );
        let mut v3 = data.clone();
        v3[0] = 3;
        assert_eq!(decompress(&v3, 8192), Err(BloscError::UnsupportedVersion(3)));
        let mut lzv = data.clone();
        lzv[1] = 2;
        assert_eq!(decompress(&lzv, 8192), Err(BloscError::UnsupportedCodecVersion { codec: "lz4", version: 2 }));
        // A header claiming 2 GiB from a few KiB is refused before allocating.
        let mut huge = data.clone();
        huge[4..8].copy_from_slice(&0x7FFF_0000u32.to_le_bytes());
        assert!(matches!(decompress(&huge, 0x7FFF_0000), Err(BloscError::Implausible { .. })));
        huge[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(matches!(decompress(&huge, u32::MAX as usize), Err(BloscError::Corrupt(_))));
        // Trailing bytes past cbytes are ignored.
        let mut longer = data.clone();
        longer.extend_from_slice(&[0xAB; 7]);
        assert_eq!(decompress(&longer, 8192).unwrap(), raw_for("smooth_f32"));
        // Empty buffer.
        assert_eq!(decompress(&header(0x20, 4, 0, 0, 16), 0), Ok(Vec::new()));
    }

    /// Pre-1.11 writers had no don't-split flag: a typesize-32 block was not
    /// split although bit 4 is clear. The decoder's size rule must hold.
    #[test]
    fn split_rule_ignores_a_clear_flag_for_large_typesizes() {
        for name in ["wide_t32.lz4.shuffle.blosc", "wide_t32.blosclz.bitshuffle.blosc"] {
            let mut data = fixture(name);
            assert_ne!(data[2] & FLAG_DONT_SPLIT, 0);
            data[2] &= !FLAG_DONT_SPLIT;
            assert_eq!(decompress(&data, 4096).unwrap(), raw_for(name), "{name}");
        }
        // Conversely small blocks (64 floats of 256 bytes) are never split.
        let mut data = fixture("smooth_f32.lz4.shuffle.bs256.blosc");
        data[2] &= !FLAG_DONT_SPLIT;
        assert_eq!(decompress(&data, 8192).unwrap(), raw_for("smooth_f32"));
    }

    /// Tiny deterministic generator for the mutation tests.
    struct XorShift(u64);
    impl XorShift {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
    }

    fn check(src: &[u8], expected_len: usize) {
        if let Ok(v) = decompress(src, expected_len) {
            assert_eq!(v.len(), expected_len);
        }
    }

    const MUTATED: &[&str] = &[
        "smooth_f32.lz4.shuffle.bs256.blosc",
        "smooth_f32.blosclz.bitshuffle.bs256.blosc",
        "smooth_f32.zlib.noshuffle.bs384.blosc",
        "half_u16.blosclz.shuffle.blosc",
        "noisy_f32.lz4.bitshuffle.blosc",
        "tail8258.lz4.bitshuffle.bs256.blosc",
        "tail1001.blosclz.noshuffle.blosc",
        "zeros_f32.zlib.bitshuffle.blosc",
        "zeros_f32.blosclz.shuffle.blosc",
        "short100.lz4.shuffle.blosc",
        "bytes_t1.lz4.bitshuffle.blosc",
        "big80000.zlib.bitshuffle.blosc",
    ];

    #[test]
    fn mutations_never_panic() {
        let mut rng = XorShift(0x2545_F491_4F6C_DD1D);
        for name in MUTATED {
            let data = fixture(name);
            let n = raw_for(name).len();
            // Every truncation, with the right and with a wrong length.
            for cut in 0..data.len() {
                check(&data[..cut], n);
                let mut cut_fixed = data[..cut].to_vec();
                if cut >= 16 {
                    cut_fixed[12..16].copy_from_slice(&(cut as u32).to_le_bytes());
                }
                check(&cut_fixed, n);
            }
            // Every byte position flipped three ways.
            let mut m = data.clone();
            for pos in 0..data.len() {
                for x in [0xFFu8, 0x01, 0x80] {
                    m[pos] ^= x;
                    check(&m, n);
                    m[pos] ^= x;
                }
            }
            // Random multi-byte damage.
            for _ in 0..2000 {
                let mut m = data.clone();
                for _ in 0..1 + rng.next() % 4 {
                    let pos = (rng.next() % m.len() as u64) as usize;
                    m[pos] = rng.next() as u8;
                }
                check(&m, n);
            }
            // Header sizes and block offsets set to extremes.
            for field in [4usize, 8, 12, 16, 20] {
                for v in [0u32, 1, 15, 16, 17, 255, 0x7FFF_FFFF, 0x8000_0000, 0xFFFF_FFF0, u32::MAX] {
                    let mut m = data.clone();
                    if field + 4 > m.len() {
                        continue;
                    }
                    m[field..field + 4].copy_from_slice(&v.to_le_bytes());
                    check(&m, n);
                    check(&m, v as usize);
                }
            }
            // Every flags and typesize value.
            for (at, vals) in [(2usize, 0..=255u8), (3, 0..=255u8)] {
                for v in vals {
                    let mut m = data.clone();
                    m[at] = v;
                    check(&m, n);
                }
            }
        }
    }

    #[test]
    fn random_buffers_never_panic() {
        let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
        for _ in 0..20_000 {
            let len = (rng.next() % 200) as usize;
            let mut m: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
            // Mostly plausible headers so that the block code is reached.
            if len >= 16 {
                let nbytes = (rng.next() % 5000) as u32;
                m[0] = 2;
                m[1] = 1;
                m[2] &= 0xF7;
                m[4..8].copy_from_slice(&nbytes.to_le_bytes());
                m[8..12].copy_from_slice(&((rng.next() % 600) as u32).to_le_bytes());
                m[12..16].copy_from_slice(&(len as u32).to_le_bytes());
                check(&m, nbytes as usize);
            }
            check(&m, (rng.next() % 10_000) as usize);
        }
    }
}
