//! The BloscLZ decoder: BloscLZ is c-blosc's own codec, a FastLZ-like LZ77
//! format of literal runs and back-references (`blosc/blosclz.c`, whose 1.x
//! and 2.x versions write the same format).
//!
//! How it works: [`blosclz_decompress`] reads control bytes one after another
//! (the format is on that function); a literal run is copied from the input, a
//! match is copied from the output already written, at most `distance` bytes
//! at a time so that overlapping matches repeat what they produce. Every read
//! and write is checked: a truncated or corrupt stream is an error, never a
//! panic.

/// BloscLZ's `MAX_DISTANCE` (blosclz.c): the longest distance of a near
/// match; far matches store `distance - MAX_DISTANCE - 1` in 16 bits.
const BLOSCLZ_MAX_DISTANCE: usize = 8191;

/// Decodes one BloscLZ stream into `out`, returning the bytes written.
///
/// The format (blosclz.c, BloscLZ 1.x and 2.x share it): the low 5 bits of
/// the first byte are a literal-run control (its top 3 bits are a format
/// marker). Each control byte `c` is then either
/// * `c < 32`: a literal run of `c + 1` bytes that follow;
/// * `c >= 32`: a match of length `(c >> 5) + 2`, where a length field of 7
///   is extended by the following bytes (added while they are 255), then a
///   distance byte `d`: the match copies from `((c & 31) << 8) + d + 1`
///   bytes back; when `c & 31 == 31` and `d == 255` two more bytes give a
///   big-endian 16-bit distance `D`, the match copying from `D + 8192` back.
///
/// A control byte follows every instruction until the input ends. Matches
/// may overlap what they produce (byte-by-byte copy semantics).
pub(super) fn blosclz_decompress(input: &[u8], out: &mut [u8]) -> Result<usize, String> {
    let mut ip = 0usize;
    let next = |ip: &mut usize| -> Option<usize> {
        let b = input.get(*ip)?;
        *ip += 1;
        Some(usize::from(*b))
    };
    let Some(first) = next(&mut ip) else {
        return Err("empty blosclz stream".to_string());
    };
    let mut ctrl = first & 31;
    let mut op = 0usize;
    let truncated = |ip: usize| format!("blosclz stream truncated at byte {ip}");
    loop {
        if ctrl >= 32 {
            // Match: length field 1..=7, 7 extended by following bytes.
            let mut len = (ctrl >> 5) - 1;
            if len == 6 {
                loop {
                    let code = next(&mut ip).ok_or_else(|| truncated(ip))?;
                    len += code;
                    if code != 255 {
                        break;
                    }
                }
            }
            len += 3;
            let hi = (ctrl & 31) << 8;
            let code = next(&mut ip).ok_or_else(|| truncated(ip))?;
            let distance = if code == 255 && hi == 31 << 8 {
                let d_hi = next(&mut ip).ok_or_else(|| truncated(ip))?;
                let d_lo = next(&mut ip).ok_or_else(|| truncated(ip))?;
                ((d_hi << 8) | d_lo) + BLOSCLZ_MAX_DISTANCE + 1
            } else {
                hi + code + 1
            };
            if distance > op {
                return Err(format!("blosclz match at output {op} reaches {distance} bytes back"));
            }
            let end = op
                .checked_add(len)
                .filter(|&e| e <= out.len())
                .ok_or_else(|| format!("blosclz match of {len} bytes at output {op} overflows {} bytes", out.len()))?;
            if distance == 1 {
                // A run of the previous byte.
                let b = out[op - 1];
                out[op..end].fill(b);
            } else {
                // LZ77 semantics, out[i] = out[i - distance] in order: copy
                // at most `distance` bytes at a time so that no copy reads
                // bytes it has not written yet.
                let mut at = op;
                while at < end {
                    let n = distance.min(end - at);
                    out.copy_within(at - distance..at - distance + n, at);
                    at += n;
                }
            }
            op = end;
        } else {
            let run = ctrl + 1;
            let lit = input.get(ip..ip + run).ok_or_else(|| truncated(input.len()))?;
            let dst = out
                .get_mut(op..op + run)
                .ok_or_else(|| format!("blosclz literal run of {run} bytes at output {op} overflows"))?;
            dst.copy_from_slice(lit);
            ip += run;
            op += run;
        }
        match next(&mut ip) {
            Some(c) => ctrl = c,
            None => break,
        }
    }
    Ok(op)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blosclz_hand_made_streams() {
        // Literal run of 3, then a match of length 3 at distance 3, then a
        // run (distance 1) of length 9 + 2 = 11 (extended length field).
        let stream = [0x20 | 2, b'a', b'b', b'c', 1 << 5, 2, 7 << 5, 2, 0];
        let mut out = [0u8; 17];
        assert_eq!(blosclz_decompress(&stream, &mut out), Ok(17));
        assert_eq!(&out, b"abcabcccccccccccc");
        // Distance past the start is refused, so is a too long match.
        assert!(blosclz_decompress(&[0, b'a', 1 << 5, 5], &mut [0u8; 8]).is_err());
        assert!(blosclz_decompress(&[0, b'a', 1 << 5, 0], &mut [0u8; 3]).is_err());
        assert!(blosclz_decompress(&[], &mut [0u8; 3]).is_err());
    }
}
