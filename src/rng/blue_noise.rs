//! A tileable 64x64 blue-noise rank mask, generated deterministically by Ulichney's
//! void-and-cluster method (1993).
//!
//! The mask gives each of the 4096 pixels a distinct rank 0..4095. Thresholding it at any
//! rank k (the pixels with rank < k) gives k points spread evenly over the tile with no
//! clumps and no holes, and the spread holds across the tile's edges, so tiled copies
//! join seamlessly. Used as a per-pixel offset it turns sampling error into
//! high-frequency noise, which the eye (and a small blur) forgives far more readily
//! than white noise.
//!
//! How it works. Every pixel that is on in a binary pattern adds a Gaussian bump
//! (sigma 1.5 pixels) to an energy field; distances are measured on the torus, so the
//! pattern is seamless. Among the on pixels, the one with the most energy sits in the
//! *tightest cluster*; among the off pixels, the one with the least energy sits in the
//! *largest void*. Ties go to the lowest index (y * 64 + x), so there is no randomness
//! beyond the seed.
//!
//! 1. Initial pattern: about 10% of the pixels are switched on by the PCG hash of the
//!    pixel index and the seed (at least one, at most half). It is then relaxed: the
//!    tightest-cluster pixel moves to the largest void until the pixel just taken out is
//!    itself the largest void.
//! 2. Phase 1, ranks below the initial count: starting from the relaxed pattern,
//!    repeatedly switch off the tightest-cluster pixel; it takes the highest rank not
//!    yet given out, counting down to 0.
//! 3. Phase 2, ranks from the initial count to half the pixels: starting again from
//!    the relaxed pattern, repeatedly switch on the largest-void pixel; it takes the
//!    next rank up.
//! 4. Phase 3, the remaining ranks: Ulichney inverts the pattern, the off pixels
//!    becoming the minority, and removes the tightest cluster of off pixels. With a
//!    linear filter the energy of the off pixels is the constant sum of the filter
//!    minus the energy of the on pixels, so that cluster is exactly the largest void of
//!    the on pixels: phase 3 continues phase 2's loop up to rank 4095.
//!
//! Cost: the energies are never recomputed from scratch. A precomputed 64x64 table holds
//! the toroidal Gaussian for every offset, and switching one pixel adds or subtracts
//! that table (shifted) to the 4096 energies, O(N); a cluster or void search is another
//! O(N) scan. With about N = 4096 steps the whole generation is O(N^2), some tens of
//! millions of f64 operations: milliseconds in a release build.
//!
//! Energies are f64 and built from additions and multiplications only (the Gaussian
//! comes from repeated multiplication, not `exp`, whose rounding varies between C
//! libraries), so every IEEE-754 platform produces the very same mask.

use std::sync::OnceLock;

/// Side of the square mask, in pixels.
pub const SIZE: u32 = 64;
/// `log2(SIZE)`: pixel (x, y) is at index `(y << LOG2_SIZE) | x`.
pub const LOG2_SIZE: u32 = 6;
/// The seed of the project's mask, [`mask`].
pub const MASK_SEED: u32 = 1;

const SIDE: usize = SIZE as usize;
const WRAP: usize = SIDE - 1;
const N: usize = SIDE * SIDE;

/// exp(-1 / (2 sigma^2)) with sigma = 1.5, i.e. exp(-2/9): the Gaussian's factor per unit
/// of squared distance. Sigma 1.5 is Ulichney's choice, a compromise across densities:
/// with a much smaller sigma the Gaussian dies off within a pixel or two, so at sparse
/// levels (points about 8 pixels apart at rank 64) a void's energy is set by its nearest
/// point alone and void sizes are barely told apart; with a much larger one, at dense
/// levels the filter averages over many points and no longer sees the local spacing,
/// which lets clumps and lattice-like structure through.
const GAUSS_Q: f64 = 0.800_737_402_916_808_1;

/// Initial density 1 in 10: sparse enough that the pattern is made of isolated minority
/// points whose clusters and voids are well defined, dense enough that the relaxation
/// (whose outcome sets every rank) has a good sample of the tile to arrange.
const INITIAL_ONE_IN: u32 = 10;

/// PCG hash of one u32 (a permutation of u32); a private copy of the project's `rng::pcg_hash`.
fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// The toroidal Gaussian for every offset: entry `dy * 64 + dx` is
/// exp(-(d(dx)^2 + d(dy)^2) / (2 sigma^2)), d(k) = min(k, 64 - k).
fn gaussian_table() -> Vec<f64> {
    // along[k] = GAUSS_Q^(k^2) by repeated multiplication: q^((k+1)^2) = q^(k^2) * q^(2k+1).
    let mut along = [0.0f64; SIDE / 2 + 1];
    let (mut value, mut step) = (1.0f64, GAUSS_Q);
    for a in along.iter_mut() {
        *a = value;
        value *= step;
        step *= GAUSS_Q * GAUSS_Q;
    }
    let fold = |k: usize| along[k.min(SIDE - k)];
    (0..N).map(|i| fold(i >> LOG2_SIZE) * fold(i & WRAP)).collect()
}

/// A binary pattern and the energy its on pixels induce at every pixel.
#[derive(Clone)]
struct Field {
    on: Vec<bool>,
    energy: Vec<f64>,
}

impl Field {
    fn new() -> Self {
        Self { on: vec![false; N], energy: vec![0.0; N] }
    }

    /// Switches pixel `p` on or off, adding or subtracting its Gaussian to every energy.
    fn set(&mut self, table: &[f64], p: usize, on: bool) {
        self.on[p] = on;
        let (px, py) = (p & WRAP, p >> LOG2_SIZE);
        for (y, row) in self.energy.chunks_exact_mut(SIDE).enumerate() {
            let filter = &table[(y.wrapping_sub(py) & WRAP) * SIDE..][..SIDE];
            for (x, e) in row.iter_mut().enumerate() {
                let g = filter[x.wrapping_sub(px) & WRAP];
                if on {
                    *e += g;
                } else {
                    *e -= g;
                }
            }
        }
    }

    /// The pixel in state `on` with the highest (`highest`) or lowest energy; the lowest
    /// index wins ties (strict comparison in an ascending scan). 0 when no pixel is in
    /// that state, which the callers never ask for.
    fn extreme(&self, on: bool, highest: bool) -> usize {
        let mut best: Option<(usize, f64)> = None;
        for (p, (&state, &e)) in self.on.iter().zip(&self.energy).enumerate() {
            let better = match best {
                None => true,
                Some((_, b)) => (highest && e > b) || (!highest && e < b),
            };
            if state == on && better {
                best = Some((p, e));
            }
        }
        best.map_or(0, |(p, _)| p)
    }

    fn tightest_cluster(&self) -> usize {
        self.extreme(true, true)
    }

    fn largest_void(&self) -> usize {
        self.extreme(false, false)
    }
}

/// Generates a 64x64 blue-noise mask by void-and-cluster (see the module docs).
///
/// Returns the rank of every pixel, row-major (index `y * 64 + x`): a permutation of
/// 0..4096. The same seed always gives the same mask, on every platform.
pub fn generate(seed: u32) -> Vec<u16> {
    let table = gaussian_table();
    let key = pcg_hash(seed);
    let mut field = Field::new();
    let mut ones = 0usize;
    for p in 0..N {
        // p < 4096, so the cast is exact.
        if ones < N / 2 && pcg_hash(p as u32 ^ key).is_multiple_of(INITIAL_ONE_IN) {
            field.set(&table, p, true);
            ones += 1;
        }
    }
    if ones == 0 {
        field.set(&table, key as usize & (N - 1), true);
        ones = 1;
    }

    // Relax the initial pattern. Each move strictly lowers the pattern's total pair
    // energy unless it is a tie, so this ends quickly; the cap only guards against a
    // cycle of equal-energy moves.
    for _ in 0..N {
        let cluster = field.tightest_cluster();
        field.set(&table, cluster, false);
        let void = field.largest_void();
        field.set(&table, void, true);
        if void == cluster {
            break;
        }
    }

    // Ranks are < 4096, so the `as u16` casts below are exact.
    let mut rank = vec![0u16; N];
    // Phase 1: strip the relaxed pattern cluster by cluster, ranks ones - 1 down to 0.
    let mut stripped = field.clone();
    for r in (0..ones).rev() {
        let cluster = stripped.tightest_cluster();
        stripped.set(&table, cluster, false);
        rank[cluster] = r as u16;
    }
    // Phases 2 (up to N / 2) and 3 (the rest): fill the largest void, ranks ones..N.
    for r in ones..N {
        let void = field.largest_void();
        field.set(&table, void, true);
        rank[void] = r as u16;
    }
    rank
}

/// The project's mask: [`generate`]`(`[`MASK_SEED`]`)`, computed on first use and cached.
pub fn mask() -> &'static [u16] {
    static MASK: OnceLock<Vec<u16>> = OnceLock::new();
    MASK.get_or_init(|| generate(MASK_SEED))
}

/// The ranks of [`mask`] widened to u32, ready for upload as a GPU storage buffer
/// (WGSL has no 16-bit integers in storage).
pub fn mask_u32() -> Vec<u32> {
    mask().iter().map(|&r| u32::from(r)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A white-noise rank mask: 0..4096 shuffled (Fisher-Yates) by the hash.
    fn white() -> Vec<u16> {
        let mut ranks: Vec<u16> = (0..N as u16).collect();
        for i in (1..N).rev() {
            let j = pcg_hash(i as u32 ^ 0x5eed_5eed) as usize % (i + 1);
            ranks.swap(i, j);
        }
        ranks
    }

    fn assert_permutation(ranks: &[u16]) {
        assert_eq!(ranks.len(), N);
        let mut seen = vec![false; N];
        for &r in ranks {
            assert!(!seen[r as usize], "rank {r} twice");
            seen[r as usize] = true;
        }
    }

    #[test]
    fn permutation_and_deterministic() {
        let a = generate(MASK_SEED);
        assert_permutation(&a);
        assert_eq!(a, generate(MASK_SEED));
        let b = generate(2);
        assert_permutation(&b);
        assert_ne!(a, b);
        assert_eq!(mask(), &a[..]);
        assert_eq!(mask_u32(), a.iter().map(|&r| r as u32).collect::<Vec<_>>());
    }

    /// Mean power at radii 1..=8 over mean power at radii >= 16 (frequency units,
    /// DC excluded) of the mask normalised to [0, 1) with its mean removed.
    fn low_high_ratio(ranks: &[u16]) -> f64 {
        let mean = (N as f64 - 1.0) / 2.0 / N as f64;
        let v: Vec<f64> = ranks.iter().map(|&r| r as f64 / N as f64 - mean).collect();
        let (cos, sin): (Vec<f64>, Vec<f64>) = (0..SIDE)
            .map(|k| {
                let t = -2.0 * std::f64::consts::PI * k as f64 / SIDE as f64;
                (t.cos(), t.sin())
            })
            .unzip();
        // Rows: f[y][kx] = sum_x v[y][x] e^(-2 pi i kx x / 64).
        let mut f = vec![(0.0f64, 0.0f64); N];
        for y in 0..SIDE {
            for kx in 0..SIDE {
                for x in 0..SIDE {
                    let t = (kx * x) & WRAP;
                    f[y * SIDE + kx].0 += v[y * SIDE + x] * cos[t];
                    f[y * SIDE + kx].1 += v[y * SIDE + x] * sin[t];
                }
            }
        }
        let (mut low, mut n_low, mut high, mut n_high) = (0.0, 0, 0.0, 0);
        for ky in 0..SIDE {
            for kx in 0..SIDE {
                let (mut re, mut im) = (0.0, 0.0);
                for y in 0..SIDE {
                    let (a, b) = f[y * SIDE + kx];
                    let t = (ky * y) & WRAP;
                    re += a * cos[t] - b * sin[t];
                    im += a * sin[t] + b * cos[t];
                }
                let signed = |k: usize| if k < SIDE / 2 { k as i64 } else { k as i64 - SIDE as i64 };
                let r2 = signed(kx).pow(2) + signed(ky).pow(2);
                let power = re * re + im * im;
                if (1..=64).contains(&r2) {
                    low += power;
                    n_low += 1;
                } else if r2 >= 256 {
                    high += power;
                    n_high += 1;
                }
            }
        }
        (low / n_low as f64) / (high / n_high as f64)
    }

    #[test]
    fn spectrum_is_blue() {
        let blue = low_high_ratio(mask());
        let blue2 = low_high_ratio(&generate(2));
        let white = low_high_ratio(&white());
        println!("low/high power: blue seed 1 {blue:.5}, seed 2 {blue2:.5}, white {white:.4}");
        // Measured: 0.0002..0.0003 for seeds 0..40, 1.01 for white noise, and 0.005..0.011
        // for masks built without relaxing the initial pattern. The threshold sits between
        // relaxed and unrelaxed masks, far tighter than a merely bluish mask needs (0.25), so a weakened
        // relaxation or filter fails it; white noise fails it by 500x.
        const THRESHOLD: f64 = 0.002;
        assert!(blue < THRESHOLD && blue2 < THRESHOLD, "not blue: {blue} {blue2}");
        assert!(white >= THRESHOLD, "white noise passed: {white}");
    }

    /// Max - min, over the 64 blocks of 8x8 pixels, of the pixels with rank < k.
    fn block_counts(ranks: &[u16], k: u16) -> (u32, u32) {
        let mut count = [0u32; 64];
        for (p, &r) in ranks.iter().enumerate() {
            if r < k {
                count[(p >> LOG2_SIZE) / 8 * 8 + (p & WRAP) / 8] += 1;
            }
        }
        (*count.iter().min().unwrap(), *count.iter().max().unwrap())
    }

    #[test]
    fn thresholds_spread_evenly() {
        // Bounds (min, max) of the count per block for k = 64, 512, 2048 (means 1, 8, 32):
        // 1 + 2, 8 +- 3, 32 +- 5. Seeds 0..40 all stay within 0..=3, 5..=11, 28..=36, and
        // seeds 1 and 2 within 0..=2, 6..=10, 29..=36. White noise (binomial, standard
        // deviation about 1, 2.6, 4 per block) spreads over about 0..=5, 2..=15, 21..=43.
        let (masks, white) = ([(MASK_SEED, mask().to_vec()), (2, generate(2))], white());
        for (k, lo, hi) in [(64u16, 0, 3), (512, 5, 11), (2048, 27, 37)] {
            let (wmin, wmax) = block_counts(&white, k);
            for (seed, ranks) in &masks {
                let (min, max) = block_counts(ranks, k);
                println!("k {k} seed {seed}: blue {min}..={max}, white {wmin}..={wmax}");
                assert!(lo <= min && max <= hi, "k {k} seed {seed}: {min}..={max}");
                assert!(max - min < wmax - wmin, "k {k}: not tighter than white noise");
            }
        }
    }

    #[test]
    fn gaussian_table_is_toroidal_gaussian() {
        let table = gaussian_table();
        for (dx, dy) in [(0usize, 0usize), (1, 0), (0, 1), (2, 3), (5, 63), (32, 32), (40, 7)] {
            let d = |k: usize| k.min(SIDE - k) as f64;
            let exact = (-(d(dx).powi(2) + d(dy).powi(2)) / (2.0 * 1.5 * 1.5)).exp();
            let got = table[dy * SIDE + dx];
            assert!((got - exact).abs() <= 1e-12 * exact, "({dx}, {dy}): {got} vs {exact}");
        }
    }

    #[test]
    fn uniform_values() {
        let mut bins = [0u32; 64];
        for &r in mask() {
            let v = (r as f64 + 0.5) / N as f64;
            bins[(v * 64.0) as usize] += 1;
        }
        assert!(bins.iter().all(|&b| b == 64), "{bins:?}");
    }
}
