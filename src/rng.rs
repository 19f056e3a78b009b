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
//! **Samplers** (`render.sampler`, [`SamplerKind`]). Every (stream, index) is one
//! *dimension* of the pixel's sample. What differs is how a dimension's numbers
//! relate across frames and pixels:
//! - `independent`: the hash above, fresh for every frame (white noise).
//! - `sobol`: the pixel key leaves the frame out, the dimension's hash seeds an
//!   Owen-scrambled, shuffled Sobol sequence ([`sobol`]) and the frame indexes it,
//!   so each dimension is stratified across the frames of its pixel; the pixel
//!   position ([`Stream::get_2d`] of [`STREAM_PIXEL`]) and the phase-sampled
//!   directions take 2D (0, 2)-sequence points, the rest 1D ones.
//! - `blue_noise`: the key leaves out the frame and the pixel; a dimension's
//!   value is its own scrambled 1D sequence at the frame, shifted (mod 1) by the
//!   pixel's rank in the 64x64 blue-noise mask ([`blue_noise`]) at an offset the
//!   dimension picks. Within a frame, neighbouring pixels get well-separated
//!   values (error as high-frequency noise); across frames, each pixel's values
//!   are stratified. The issue proposed advancing by the golden ratio each frame;
//!   one shared increment keeps the difference of two dimensions of a pixel fixed
//!   across frames, so products of two dimensions (pixel position times step
//!   offset) would converge to the wrong value for a fixed seed; the dimension's
//!   own scrambled sequence does not.
//!
//! The layout, which `shaders/` follows number for number (a 2D pair p of a
//! stream is its numbers 2p and 2p + 1 under `independent` and `blue_noise`):
//!
//! | stream | numbers |
//! |---|---|
//! | [`STREAM_PIXEL`] | pair 0: the point in the pixel |
//! | [`STREAM_CAMERA`] | i: jitter of camera-ray sample i (ray marcher) |
//! | [`STREAM_ROULETTE`] | i: roulette after camera sample i (ray marcher) |
//! | [`STREAM_ENV_DIR`] | pair i: the phase-sampled environment direction of camera sample i (ray marcher) |
//! | [`STREAM_TIME`] | 0: the sample's time in the shutter (only with `render.shutter` > 0, both integrators) |
//! | [`STREAM_LIGHT_BASE`] + i | j: jitter of light sample j for camera sample i |
//! | [`STREAM_ENV_LIGHT_BASE`] + i | j: jitter of environment-ray sample j for camera sample i |
//! | [`path_stream`]`(b, PATH_FLIGHT)` | 2k: the exponential step to tentative collision k of path segment b (b scattering events so far); 2k + 1: the event chosen there |
//! | [`path_stream`]`(b, PATH_SHADOW)` | the shadow ray toward the light from scattering vertex b + 1: one number per tentative collision (ratio, residual ratio: the step; delta: step and event, in that order), then its roulette |
//! | [`path_stream`]`(b, PATH_DIRECTION)` | pair 0: the phase-sampled direction leaving vertex b + 1; 2: the path's roulette there |
//! | [`path_stream`]`(b, PATH_ENV)` | the environment shadow ray of the last vertex, as `PATH_SHADOW` |
//!
//! Volpath draws through a [`Cursor`], which hands out a stream's numbers in order.

pub mod blue_noise;
pub mod sobol;

use serde::{Deserialize, Serialize};

/// How the random numbers of a pixel relate across frames and pixels
/// (`render.sampler`); see the module doc.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SamplerKind {
    /// Fresh hashed numbers every frame: white noise.
    Independent,
    /// Owen-scrambled Sobol points across the frames of each pixel (the
    /// default: the shortest time to a given error, README's time-to-error table).
    #[default]
    Sobol,
    /// Blue-noise mask offsets over a stratified sequence across frames.
    BlueNoise,
}

impl SamplerKind {
    /// Every sampler, in the panel's order.
    pub const ALL: [SamplerKind; 3] = [SamplerKind::Independent, SamplerKind::Sobol, SamplerKind::BlueNoise];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Independent => "independent",
            SamplerKind::Sobol => "sobol",
            SamplerKind::BlueNoise => "blue_noise",
        }
    }
}

/// The golden-ratio constant that spreads a stream's indices (2^32 / phi).
const GOLDEN: u32 = 0x9E37_79B9;
/// Salt of the frame-free pixel key of the `sobol` sampler.
pub const SOBOL_SALT: u32 = 0x736f_626c;
/// Salt of the pixel-free key of the `blue_noise` sampler.
pub const BLUE_NOISE_SALT: u32 = 0x626c_7565;
/// Salt of the mask offset a `blue_noise` dimension picks.
pub const BLUE_NOISE_OFFSET_SALT: u32 = 0x6f66_6673;

/// PCG hash of one u32 (a permutation of u32).
#[inline(always)]
pub fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// Maps 32 random bits to a float in [0, 1) using the top 24 bits.
#[inline(always)]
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
/// The time in the shutter of a camera sample (motion blur), one number.
pub const STREAM_TIME: u32 = 4;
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

/// Which sample of which pixel: what every stream of a pixel's frame shares.
#[derive(Clone, Copy, Debug)]
struct SamplePlace {
    kind: SamplerKind,
    frame: u32,
    /// `frame` with its bits reversed, once for every dimension.
    frame_reversed: u32,
    x: u32,
    y: u32,
}

/// The random numbers of one pixel in one frame.
#[derive(Clone, Copy, Debug)]
pub struct PixelSampler {
    key: u32,
    place: SamplePlace,
}

impl PixelSampler {
    /// The `independent` sampler's key for `pixel_index` (row-major), `frame` and
    /// the scene's `seed`.
    #[inline]
    pub fn new(pixel_index: u32, frame: u32, seed: u32) -> Self {
        Self::for_pixel(SamplerKind::Independent, (0, 0), pixel_index, frame, seed)
    }

    /// The numbers of `sampler` for pixel `xy` (whose row-major index is
    /// `pixel_index`) in `frame`, with the scene's `seed`.
    #[inline]
    pub fn for_pixel(sampler: SamplerKind, xy: (u32, u32), pixel_index: u32, frame: u32, seed: u32) -> Self {
        let key = match sampler {
            SamplerKind::Independent => pcg_hash(pixel_index ^ pcg_hash(frame ^ pcg_hash(seed))),
            SamplerKind::Sobol => pcg_hash(pixel_index ^ pcg_hash(seed ^ SOBOL_SALT)),
            SamplerKind::BlueNoise => pcg_hash(seed ^ BLUE_NOISE_SALT),
        };
        let place = SamplePlace { kind: sampler, frame, frame_reversed: frame.reverse_bits(), x: xy.0, y: xy.1 };
        Self { key, place }
    }

    /// One independent stream of numbers.
    #[inline]
    pub fn stream(&self, id: u32) -> Stream {
        Stream { key: pcg_hash(self.key ^ pcg_hash(id)), place: self.place }
    }
}

/// An indexable sequence of uniform numbers in [0, 1).
#[derive(Clone, Copy, Debug)]
pub struct Stream {
    key: u32,
    place: SamplePlace,
}

impl Stream {
    /// The hash of dimension `index` of this stream.
    #[inline(always)]
    fn dimension(&self, index: u32) -> u32 {
        pcg_hash(self.key.wrapping_add(index.wrapping_mul(GOLDEN)))
    }

    /// The `index`-th number of the stream.
    #[inline(always)]
    pub fn get(&self, index: u32) -> f32 {
        let dim = self.dimension(index);
        match self.place.kind {
            SamplerKind::Independent => unit_f32(dim),
            SamplerKind::Sobol => unit_f32(sobol::scrambled_1d_reversed(self.place.frame_reversed, dim)),
            SamplerKind::BlueNoise => {
                unit_f32(blue_noise_value(self.place.x, self.place.y, self.place.frame_reversed, dim))
            }
        }
    }

    /// Numbers `first..first + out.len()` of the stream, the same values as
    /// [`Self::get`]: under `independent` and `sobol` computed eight lanes at a
    /// time where the CPU has AVX2 (the hashes and scrambles are 32-bit integer
    /// arithmetic, which the compiler vectorises for it).
    #[inline]
    pub fn get_chunk(&self, first: u32, out: &mut [f32; crate::density::chunk::CHUNK]) {
        #[cfg(target_arch = "x86_64")]
        if self.place.kind != SamplerKind::BlueNoise && crate::density::chunk::avx2() {
            // SAFETY: AVX2 was detected.
            unsafe { self.get_chunk_avx2(first, out) };
            return;
        }
        self.get_chunk_lanes(first, out);
    }

    /// [`Self::get_chunk`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn get_chunk_avx2(&self, first: u32, out: &mut [f32; crate::density::chunk::CHUNK]) {
        self.get_chunk_lanes(first, out);
    }

    /// [`Self::get_chunk`]'s loops: one per sampler, each without branches, so
    /// that they vectorise.
    #[inline(always)]
    fn get_chunk_lanes(&self, first: u32, out: &mut [f32; crate::density::chunk::CHUNK]) {
        match self.place.kind {
            SamplerKind::Independent => {
                for (k, v) in out.iter_mut().enumerate() {
                    *v = unit_f32(self.dimension(first.wrapping_add(k as u32)));
                }
            }
            SamplerKind::Sobol => {
                for (k, v) in out.iter_mut().enumerate() {
                    let dim = self.dimension(first.wrapping_add(k as u32));
                    *v = unit_f32(sobol::scrambled_1d_reversed(self.place.frame_reversed, dim));
                }
            }
            SamplerKind::BlueNoise => {
                for (k, v) in out.iter_mut().enumerate() {
                    *v = self.get(first.wrapping_add(k as u32));
                }
            }
        }
    }

    /// Pair `pair` of the stream: numbers 2 pair and 2 pair + 1, except under
    /// `sobol`, where the two are one point of a 2D (0, 2)-sequence.
    #[inline]
    pub fn get_2d(&self, pair: u32) -> (f32, f32) {
        match self.place.kind {
            SamplerKind::Sobol => {
                let (u, v) = sobol::scrambled_2d(self.place.frame, self.dimension(2 * pair));
                (unit_f32(u), unit_f32(v))
            }
            _ => (self.get(2 * pair), self.get(2 * pair + 1)),
        }
    }
}

/// The `blue_noise` sampler's value of dimension `dim` at pixel (`x`, `y`) in
/// the frame whose bits reversed are `frame_reversed`, as a 32-bit fixed-point
/// fraction: the dimension's scrambled 1D sequence at the frame plus the
/// pixel's mask rank (at the dimension's offset into the tiled mask) over 4096,
/// mod 1.
#[inline]
pub fn blue_noise_value(x: u32, y: u32, frame_reversed: u32, dim: u32) -> u32 {
    let offset = pcg_hash(dim ^ BLUE_NOISE_OFFSET_SALT);
    let wrap = blue_noise::SIZE - 1;
    let (mx, my) = (x.wrapping_add(offset) & wrap, y.wrapping_add(offset >> blue_noise::LOG2_SIZE) & wrap);
    let rank = blue_noise::mask().get(((my << blue_noise::LOG2_SIZE) | mx) as usize).copied().unwrap_or(0);
    // 4096 ranks: rank / 4096 is rank << 20 in 32-bit fixed point.
    (u32::from(rank) << (32 - 2 * blue_noise::LOG2_SIZE))
        .wrapping_add(sobol::scrambled_1d_reversed(frame_reversed, dim))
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

    /// Pixel `p` of a 512-wide image under `kind`.
    fn sampler(kind: SamplerKind, p: u32, frame: u32, seed: u32) -> PixelSampler {
        PixelSampler::for_pixel(kind, (p % 512, p / 512), p, frame, seed)
    }

    #[test]
    fn chi_square_along_a_stream() {
        // Independent: the numbers of one stream. The stratified samplers: one
        // dimension over the frames of one pixel (their sequence).
        let s = PixelSampler::new(12345, 3, 9).stream(STREAM_CAMERA);
        let (chi2, crit) = chi_square_uniform((0..200_000).map(|i| s.get(i)), 256);
        assert!(chi2 < crit, "chi2 {chi2} >= critical {crit}");
        for kind in [SamplerKind::Sobol, SamplerKind::BlueNoise] {
            let values = (0..200_000).map(|f| sampler(kind, 12345, f, 9).stream(STREAM_CAMERA).get(5));
            let (chi2, crit) = chi_square_uniform(values, 256);
            assert!(chi2 < crit, "{kind:?}: chi2 {chi2} >= critical {crit}");
        }
    }

    #[test]
    fn chi_square_across_pixels_and_frames() {
        for kind in SamplerKind::ALL {
            let (chi2, crit) = chi_square_uniform(
                (0..100_000u32).flat_map(|p| {
                    let s = sampler(kind, p, p % 7, 0).stream(STREAM_CAMERA);
                    [s.get(0), s.get(1)]
                }),
                256,
            );
            assert!(chi2 < crit, "{kind:?}: chi2 {chi2} >= critical {crit}");
        }
    }

    #[test]
    fn chi_square_of_2d_pixel_positions() {
        // Joint uniformity of the (u, v) pixel offsets on a 16 x 16 grid of cells,
        // over pixels, and (stratified samplers) over the frames of one pixel.
        for kind in SamplerKind::ALL {
            for over_frames in [false, true] {
                let mut counts = vec![0u64; 256];
                let n = 256_000u32;
                for i in 0..n {
                    let s = match (over_frames, kind) {
                        (true, _) => sampler(kind, 777, i, 1),
                        // One frame of blue noise repeats every 64 x 64 pixels (its
                        // pairs come from one tile): tiles over frames instead.
                        (false, SamplerKind::BlueNoise) => {
                            sampler(kind, (i % 4096) % 64 + (i % 4096) / 64 * 512, i / 4096, 1)
                        }
                        (false, _) => sampler(kind, i, 0, 1),
                    };
                    let (u, v) = s.stream(STREAM_PIXEL).get_2d(0);
                    counts[(u * 16.0) as usize * 16 + (v * 16.0) as usize] += 1;
                }
                let e = n as f64 / 256.0;
                let chi2: f64 = counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
                let crit = chi_square_critical(255, 1e-4);
                assert!(chi2 < crit, "{kind:?} over frames {over_frames}: chi2 {chi2} >= {crit}");
            }
        }
    }

    #[test]
    fn independent_pairs_are_the_streams_numbers() {
        let s = PixelSampler::new(3, 4, 5).stream(STREAM_ENV_DIR);
        assert_eq!(s.get_2d(3), (s.get(6), s.get(7)));
    }

    #[test]
    fn sobol_pixel_positions_are_a_0_2_net_over_frames() {
        // The first 2^m frames of one pixel: exactly one point in every
        // elementary interval of area 2^-m; and one step offset per 1/2^m.
        for pixel in [0u32, 99, 4095] {
            for m in 1..=8u32 {
                let n = 1u32 << m;
                for a in 0..=m {
                    let mut seen = vec![false; n as usize];
                    for f in 0..n {
                        let (u, v) = sampler(SamplerKind::Sobol, pixel, f, 3).stream(STREAM_PIXEL).get_2d(0);
                        let cell = (((u * (1 << a) as f32) as u32) << (m - a)) | (v * (1 << (m - a)) as f32) as u32;
                        assert!(!std::mem::replace(&mut seen[cell as usize], true), "pixel {pixel} m {m} a {a}");
                    }
                }
                let mut cells: Vec<u32> = (0..n)
                    .map(|f| (sampler(SamplerKind::Sobol, pixel, f, 3).stream(STREAM_CAMERA).get(17) * n as f32) as u32)
                    .collect();
                cells.sort_unstable();
                assert!(cells.iter().copied().eq(0..n), "pixel {pixel} m {m}");
            }
        }
    }

    #[test]
    fn blue_noise_is_the_mask_in_space_and_stratified_in_time() {
        let dim = PixelSampler::for_pixel(SamplerKind::BlueNoise, (0, 0), 0, 0, 7).stream(STREAM_CAMERA).dimension(3);
        let size = blue_noise::SIZE;
        for frame in [0u32, 5] {
            // In one frame, a dimension's values over a 64 x 64 tile are the mask's
            // ranks (at the dimension's offset) plus one shift, mod 1: the tile's
            // order is a rotation of a blue-noise mask's.
            let shift = sobol::scrambled_1d(frame, dim);
            let mut ranks: Vec<u32> = (0..size * size)
                .map(|i| {
                    let v = blue_noise_value(i % size + 64 * 3, i / size + 64, frame.reverse_bits(), dim);
                    v.wrapping_sub(shift) >> 20
                })
                .collect();
            ranks.sort_unstable();
            assert!(ranks.iter().copied().eq(0..size * size), "frame {frame}");
        }
        // Over frames, a pixel's values less its rank are a (0, 1)-sequence.
        for m in 1..=10u32 {
            let n = 1u32 << m;
            let rank = blue_noise_value(5, 9, 0, dim).wrapping_sub(sobol::scrambled_1d(0, dim));
            let mut cells: Vec<u32> =
                (0..n).map(|f| blue_noise_value(5, 9, f.reverse_bits(), dim).wrapping_sub(rank) >> (32 - m)).collect();
            cells.sort_unstable();
            assert!(cells.iter().copied().eq(0..n), "m {m}");
        }
    }

    #[test]
    fn samplers_are_reproducible_and_differ_by_seed_and_pixel() {
        for kind in SamplerKind::ALL {
            let a = sampler(kind, 1000, 3, 2).stream(STREAM_LIGHT_BASE + 4);
            assert_eq!(a.get(2), sampler(kind, 1000, 3, 2).stream(STREAM_LIGHT_BASE + 4).get(2));
            assert_ne!(a.get(2), sampler(kind, 1000, 3, 3).stream(STREAM_LIGHT_BASE + 4).get(2), "{kind:?}");
            assert_ne!(a.get(2), sampler(kind, 1001, 3, 2).stream(STREAM_LIGHT_BASE + 4).get(2), "{kind:?}");
            assert_ne!(a.get(2), a.get(3), "{kind:?}");
            for f in 0..1000 {
                let v = sampler(kind, 1000, f, 2).stream(STREAM_PIXEL).get_2d(0);
                assert!((0.0..1.0).contains(&v.0) && (0.0..1.0).contains(&v.1));
            }
        }
    }

    #[test]
    fn chunks_are_the_streams_numbers() {
        if !crate::density::chunk::avx2() {
            eprintln!("skipped: the AVX2 chunk path (this CPU has no AVX2); only the scalar chunk path is checked");
        }
        for kind in SamplerKind::ALL {
            for (pixel, frame) in [(0u32, 0u32), (777, 5), (262_143, 1023)] {
                let s = sampler(kind, pixel, frame, 3).stream(STREAM_CAMERA);
                // Index ranges near 0, in the middle and wrapping past u32::MAX.
                for first in [0u32, 16, 1000, u32::MAX - 7] {
                    let mut out = [f32::NAN; crate::density::chunk::CHUNK];
                    let mut lanes = out;
                    s.get_chunk(first, &mut out);
                    s.get_chunk_lanes(first, &mut lanes);
                    for (k, (v, w)) in out.iter().zip(lanes).enumerate() {
                        let want = s.get(first.wrapping_add(k as u32)).to_bits();
                        assert_eq!(v.to_bits(), want, "{kind:?} pixel {pixel} frame {frame} number {first}+{k}");
                        assert_eq!(w.to_bits(), want, "{kind:?} scalar lanes, number {first}+{k}");
                    }
                }
            }
        }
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
