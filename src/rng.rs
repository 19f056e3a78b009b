//! Counter-based random numbers: every random number is a pure function of
//! (pixel, frame, seed, stream, index), so renders are reproducible, pixels and
//! frames can run in any order on any thread, and a GPU shader can compute the very
//! same numbers with 32-bit integer arithmetic.
//!
//! How it works: [`pcg_hash`] is the PCG-RXS-M-XS 32-bit output permutation applied
//! to one LCG step (a bijection on u32). A pixel's key chains the hash over seed,
//! frame and pixel index; a stream (camera jitter, roulette, the light march of
//! step i, ...) hashes the key with its id; the n-th number of a stream hashes the
//! stream key plus n times the golden-ratio constant. Floats take the top 24 bits,
//! so values lie in [0, 1) and are exactly representable in f32.
//!
//! The layout, which `shaders/` follows number for number:
//!
//! | stream | numbers |
//! |---|---|
//! | [`STREAM_PIXEL`] | 0, 1: the point in the pixel |
//! | [`STREAM_CAMERA`] | i: jitter of camera-ray sample i (ray marcher) |
//! | [`STREAM_ROULETTE`] | i: roulette after camera sample i (ray marcher) |
//! | [`STREAM_ENV_DIR`] | 2i, 2i + 1: the phase-sampled environment direction of camera sample i (ray marcher) |
//! | [`STREAM_LIGHT_BASE`] + i | j: jitter of light sample j for camera sample i |
//! | [`STREAM_ENV_LIGHT_BASE`] + i | j: jitter of environment-ray sample j for camera sample i |
//! | [`path_stream`]`(b, PATH_FLIGHT)` | 2k: the exponential step to tentative collision k of path segment b (b scattering events so far); 2k + 1: the event chosen there |
//! | [`path_stream`]`(b, PATH_SHADOW)` | the shadow ray toward the light from scattering vertex b + 1: one number per tentative collision (ratio, residual ratio: the step; delta: step and event, in that order), then its roulette |
//! | [`path_stream`]`(b, PATH_DIRECTION)` | 0, 1: the phase-sampled direction leaving vertex b + 1; 2: the path's roulette there |
//! | [`path_stream`]`(b, PATH_ENV)` | the environment shadow ray of the last vertex, as `PATH_SHADOW` |
//!
//! Volpath draws through a [`Cursor`], which hands out a stream's numbers in order.

/// PCG hash of one u32 (a permutation of u32).
#[inline]
pub fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// Maps 32 random bits to a float in [0, 1) using the top 24 bits.
#[inline]
pub fn unit_f32(bits: u32) -> f32 {
    // 2^-24: every result is a multiple of it, the largest is 1 - 2^-24 < 1.
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Stream ids. Light-march streams are `STREAM_LIGHT_BASE + camera step index`.
pub const STREAM_PIXEL: u32 = 0;
/// Jitter of the camera-ray samples.
pub const STREAM_CAMERA: u32 = 1;
/// Russian roulette decisions, one per camera step.
pub const STREAM_ROULETTE: u32 = 2;
/// Phase-sampled environment directions of the ray marcher, two per camera step.
pub const STREAM_ENV_DIR: u32 = 3;
/// First light-march stream.
pub const STREAM_LIGHT_BASE: u32 = 16;
/// First environment-march stream of the ray marcher (+ camera step index); far
/// above the light-march streams, which may number up to `MAX_STEPS`.
pub const STREAM_ENV_LIGHT_BASE: u32 = 0x4000_0000;
/// First volpath stream: path segment b owns `PATH_BASE + PATH_STREAMS * b + k`.
pub const STREAM_PATH_BASE: u32 = 0x8000_0000;
/// Streams per path segment.
pub const PATH_STREAMS: u32 = 4;
/// Free flight and event choices along a path segment.
pub const PATH_FLIGHT: u32 = 0;
/// The shadow ray toward the directional light.
pub const PATH_SHADOW: u32 = 1;
/// The next direction and the path's roulette.
pub const PATH_DIRECTION: u32 = 2;
/// The environment shadow ray after the last allowed bounce.
pub const PATH_ENV: u32 = 3;

/// The id of stream `kind` (one of `PATH_*`) of path segment `bounce`. Ids wrap
/// after 2^29 segments, far beyond `limits::MAX_BOUNCES`.
#[inline]
pub fn path_stream(bounce: u32, kind: u32) -> u32 {
    STREAM_PATH_BASE.wrapping_add(bounce.wrapping_mul(PATH_STREAMS)).wrapping_add(kind)
}

/// The random numbers of one pixel in one frame.
#[derive(Clone, Copy, Debug)]
pub struct PixelSampler {
    key: u32,
}

impl PixelSampler {
    /// Key for `pixel_index` (row-major), `frame` and the scene's `seed`.
    #[inline]
    pub fn new(pixel_index: u32, frame: u32, seed: u32) -> Self {
        Self { key: pcg_hash(pixel_index ^ pcg_hash(frame ^ pcg_hash(seed))) }
    }

    /// One independent stream of numbers.
    #[inline]
    pub fn stream(&self, id: u32) -> Stream {
        Stream { key: pcg_hash(self.key ^ pcg_hash(id)) }
    }
}

/// An indexable sequence of uniform numbers in [0, 1).
#[derive(Clone, Copy, Debug)]
pub struct Stream {
    key: u32,
}

impl Stream {
    /// The `index`-th number of the stream.
    #[inline]
    pub fn get(&self, index: u32) -> f32 {
        unit_f32(pcg_hash(self.key.wrapping_add(index.wrapping_mul(0x9E37_79B9))))
    }
}

/// A stream read in order: the n-th call of [`Cursor::next`] returns the
/// stream's n-th number. What volpath draws with, where how many numbers a ray
/// needs is only known as it goes.
#[derive(Clone, Copy, Debug)]
pub struct Cursor {
    stream: Stream,
    index: u32,
}

impl Cursor {
    /// Reads `stream` from its first number.
    #[inline]
    pub fn new(stream: Stream) -> Self {
        Self { stream, index: 0 }
    }

    /// The next number, in [0, 1).
    #[inline]
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f32 {
        let v = self.stream.get(self.index);
        self.index = self.index.wrapping_add(1);
        v
    }

    /// How many numbers have been read.
    pub fn drawn(&self) -> u32 {
        self.index
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::chi_square_critical;

    #[test]
    fn unit_floats_stay_in_range() {
        assert_eq!(unit_f32(0), 0.0);
        assert!(unit_f32(u32::MAX) < 1.0);
    }

    #[test]
    fn hash_is_a_permutation_on_a_sample() {
        // Distinct inputs give distinct outputs (checked over 2^20 consecutive inputs).
        let mut seen: Vec<u32> = (0..1u32 << 20).map(pcg_hash).collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 1 << 20);
    }

    fn chi_square_uniform(values: impl Iterator<Item = f32>, bins: usize) -> (f64, f64) {
        let mut counts = vec![0u64; bins];
        let mut n = 0u64;
        for v in values {
            counts[((v * bins as f32) as usize).min(bins - 1)] += 1;
            n += 1;
        }
        let expected = n as f64 / bins as f64;
        let chi2 = counts.iter().map(|&c| (c as f64 - expected).powi(2) / expected).sum();
        (chi2, chi_square_critical(bins - 1, 1e-4))
    }

    #[test]
    fn chi_square_along_a_stream() {
        let s = PixelSampler::new(12345, 3, 9).stream(STREAM_CAMERA);
        let (chi2, crit) = chi_square_uniform((0..200_000).map(|i| s.get(i)), 256);
        assert!(chi2 < crit, "chi2 {chi2} >= critical {crit}");
    }

    #[test]
    fn chi_square_across_pixels_and_frames() {
        let (chi2, crit) = chi_square_uniform(
            (0..100_000u32).flat_map(|p| {
                let s = PixelSampler::new(p, p % 7, 0).stream(STREAM_PIXEL);
                [s.get(0), s.get(1)]
            }),
            256,
        );
        assert!(chi2 < crit, "chi2 {chi2} >= critical {crit}");
    }

    #[test]
    fn chi_square_of_2d_pixel_positions() {
        // Joint uniformity of the (u, v) pixel offsets on a 16 x 16 grid of cells.
        let mut counts = vec![0u64; 256];
        let n = 256_000u32;
        for p in 0..n {
            let s = PixelSampler::new(p, 0, 1).stream(STREAM_PIXEL);
            let (u, v) = (s.get(0), s.get(1));
            counts[(u * 16.0) as usize * 16 + (v * 16.0) as usize] += 1;
        }
        let e = n as f64 / 256.0;
        let chi2: f64 = counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
        let crit = chi_square_critical(255, 1e-4);
        assert!(chi2 < crit, "chi2 {chi2} >= {crit}");
    }

    #[test]
    fn streams_and_frames_differ() {
        let a = PixelSampler::new(1, 0, 0);
        let b = PixelSampler::new(1, 1, 0);
        assert_ne!(a.stream(1).get(0), b.stream(1).get(0));
        assert_ne!(a.stream(1).get(0), a.stream(2).get(0));
        assert_eq!(a.stream(1).get(5), PixelSampler::new(1, 0, 0).stream(1).get(5));
    }
}
