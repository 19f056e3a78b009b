//! The shuffle filters of c-blosc, undone: the byte shuffle and the bit
//! shuffle that a writer applies to a block before compressing it (layouts in
//! the module doc of `vdb::blosc`).
//!
//! How it works: [`byte_unshuffle`] gathers byte `k` of every element back from
//! row `k`; [`bit_unshuffle`] takes, for each group of 8 elements and each byte
//! position, the 8 bit rows' bytes as an 8x8 bit matrix and transposes it
//! ([`transpose_8x8`]), giving that byte of the 8 elements. Trailing bytes that
//! do not fill an element are copied as they are.

/// Undoes c-blosc's byte shuffle of one block: `src` holds byte 0 of every
/// element, then byte 1 of every element, ...; trailing bytes that do not
/// fill an element are copied as they are.
pub(super) fn byte_unshuffle(typesize: usize, src: &[u8], dst: &mut [u8]) {
    let n = src.len() / typesize;
    let body = n * typesize;
    for (k, row) in src[..body].chunks_exact(n.max(1)).enumerate() {
        for (elem, &b) in dst[..body].chunks_exact_mut(typesize).zip(row) {
            elem[k] = b;
        }
    }
    dst[body..].copy_from_slice(&src[body..]);
}

/// Transposes the 8x8 bit matrix held in `x` (row `r` is byte `r`, column
/// `c` bit `c`): bit `8r + c` moves to bit `8c + r`. Three rounds of swaps
/// between 1x1, 2x2 and 4x4 sub-blocks (the classic recursive transpose);
/// the shifts 7, 14, 28 are the index distances between the swapped bits.
fn transpose_8x8(mut x: u64) -> u64 {
    let mut t = (x ^ (x >> 7)) & 0x00AA_00AA_00AA_00AA;
    x ^= t ^ (t << 7);
    t = (x ^ (x >> 14)) & 0x0000_CCCC_0000_CCCC;
    x ^= t ^ (t << 14);
    t = (x ^ (x >> 28)) & 0x0000_0000_F0F0_F0F0;
    x ^= t ^ (t << 28);
    x
}

/// Undoes c-blosc's bit shuffle of one block (see the `vdb::blosc` module doc
/// for the layout); blocks whose element count is not a multiple of 8 were stored
/// unshuffled, and trailing bytes that do not fill an element are copied.
pub(super) fn bit_unshuffle(typesize: usize, src: &[u8], dst: &mut [u8]) {
    let n = src.len() / typesize;
    if !n.is_multiple_of(8) {
        dst.copy_from_slice(src);
        return;
    }
    let body = n * typesize;
    let row = n / 8;
    if row > 0 {
        // `rows[8 * k + b]` holds bit `b` of byte `k` of every element.
        // Rows 8k..8k+8 (`bit_rows`) hold the 8 bits of byte k of every element.
        for (k, bit_rows) in src[..body].chunks_exact(8 * row).enumerate() {
            for (g, group) in dst[..body].chunks_exact_mut(8 * typesize).enumerate() {
                // Byte b of x: bit b of byte k of the 8 elements of group g.
                let mut x = 0u64;
                for (b, r) in bit_rows.chunks_exact(row).enumerate() {
                    x |= u64::from(r[g]) << (8 * b);
                }
                // Byte e of the transpose: the 8 bits of byte k of element e.
                let y = transpose_8x8(x).to_le_bytes();
                for (elem, &v) in group.chunks_exact_mut(typesize).zip(y.iter()) {
                    elem[k] = v;
                }
            }
        }
    }
    dst[body..].copy_from_slice(&src[body..]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bit_unshuffle_matches_the_bitwise_definition() {
        for typesize in [1usize, 2, 3, 4, 8] {
            for n in [8usize, 16, 64] {
                let extra = 3 % typesize;
                let len = n * typesize + extra;
                let src: Vec<u8> = (0..len).map(|i| (i * 37 + 11) as u8 ^ (i >> 3) as u8).collect();
                let mut expect = vec![0u8; len];
                for e in 0..n {
                    for k in 0..typesize {
                        for b in 0..8 {
                            let r = 8 * k + b;
                            let bit = (src[r * (n / 8) + e / 8] >> (e % 8)) & 1;
                            expect[e * typesize + k] |= bit << b;
                        }
                    }
                }
                expect[n * typesize..].copy_from_slice(&src[n * typesize..]);
                let mut got = vec![0u8; len];
                bit_unshuffle(typesize, &src, &mut got);
                assert_eq!(got, expect, "typesize {typesize}, {n} elements");
            }
        }
        // Element counts not a multiple of 8: stored unshuffled.
        let src: Vec<u8> = (0..36u8).collect();
        let mut got = vec![0u8; 36];
        bit_unshuffle(4, &src, &mut got);
        assert_eq!(got, src);
    }

    #[test]
    fn byte_unshuffle_layout() {
        let src = [0u8, 1, 2, 10, 11, 12, 99];
        let mut dst = [0u8; 7];
        byte_unshuffle(2, &src, &mut dst);
        assert_eq!(dst, [0, 10, 1, 11, 2, 12, 99]);
    }
}
