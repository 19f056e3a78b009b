//! Owen-scrambled, shuffled Sobol points: the stratified sequence of the
//! `sobol` sampler, one per pixel and dimension, in 32-bit integer arithmetic
//! that WGSL repeats bit for bit (`shaders/rng.wgsl`).
//!
//! How it works. The first two dimensions of the Sobol sequence are a
//! (0, 2)-sequence in base 2: every aligned run of 2^m points puts exactly one
//! point in every elementary interval of area 2^-m (every [i/2^a, (i+1)/2^a) x
//! [j/2^b, (j+1)/2^b) with a + b = m). Dimension 0 is the bit-reversed index
//! (van der Corput); dimension 1 XORs, for each set bit j of the index, the
//! direction number v_j, with v_0 = 2^31 and v_j = v_{j-1} ^ (v_{j-1} >> 1).
//!
//! Each value is then Owen-scrambled: every base-2 digit is flipped or not
//! depending on the seed and on the digits above it, which keeps the
//! stratification and makes each point uniformly distributed, so estimates are
//! unbiased. The scramble is the hash-based one of Laine and Karras with the
//! constants of Burley ("Practical Hash-based Owen Scrambling", JCGT 2020): an
//! add and four multiply-xors on the bit-reversed value, each of which changes a
//! bit only from the bits below it (in reversed order: the digits above it).
//!
//! The sample index (the frame) is shuffled the same way before it picks a point:
//! an Owen scramble of the index's reversed bits permutes the indices inside
//! every aligned power-of-two block, so the first 2^m frames still take one whole
//! net, but each pixel and dimension walks it in its own order. Without it, two
//! dimensions scrambled with different seeds would still pair the same indices,
//! and their joint distribution would be far from independent (Burley, section 4).
//! Where a sample needs more than two dimensions, each pair or single dimension
//! gets its own seed ("padding"), so the sequence is stratified within each
//! dimension or pair, and independent across them.

/// Owen scramble of `x`'s bits taken from the lowest up: bit k of the result
/// depends on the seed and bits 0..=k of `x` only (the add, and each
/// multiply by an even constant, carries only upward). A bijection of u32.
#[inline(always)]
pub fn laine_karras_permutation(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Owen scramble of the base-2 digits of the fixed-point fraction `x`
/// (most significant first): each digit flips depending on the seed and the
/// digits before it.
#[inline]
pub fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    laine_karras_permutation(x.reverse_bits(), seed).reverse_bits()
}

/// Dimension 0 of the Sobol sequence, as a 32-bit fixed-point fraction.
#[inline]
pub fn sobol_0(index: u32) -> u32 {
    index.reverse_bits()
}

/// Dimension 1 of the Sobol sequence, as a 32-bit fixed-point fraction.
#[inline]
pub fn sobol_1(mut index: u32) -> u32 {
    let (mut v, mut x) = (1u32 << 31, 0u32);
    while index != 0 {
        if index & 1 != 0 {
            x ^= v;
        }
        index >>= 1;
        v ^= v >> 1;
    }
    x
}

/// The seeds of one dimension (or pair): the index shuffle and the value scrambles.
#[inline(always)]
fn seeds(seed: u32) -> (u32, u32, u32) {
    let a = super::pcg_hash(seed);
    let b = super::pcg_hash(a);
    (seed, a, b)
}

/// Sample `index` of the scrambled, shuffled 1D sequence of `seed`, as a 32-bit
/// fixed-point fraction: stratified across indices (a (0, 1)-sequence).
#[inline]
pub fn scrambled_1d(index: u32, seed: u32) -> u32 {
    scrambled_1d_reversed(index.reverse_bits(), seed)
}

/// [`scrambled_1d`] of the index whose bits reversed are `index_reversed` (a
/// pixel reverses its frame once for all its dimensions). The same value in
/// two bit reversals fewer: the scramble of van der Corput's reversed index
/// undoes one reversal, `nested_uniform_scramble(sobol_0(i), s) =
/// reverse(laine_karras_permutation(i, s))`.
#[inline(always)]
pub fn scrambled_1d_reversed(index_reversed: u32, seed: u32) -> u32 {
    let (shuffle, scramble, _) = seeds(seed);
    let shuffled = laine_karras_permutation(index_reversed, shuffle).reverse_bits();
    laine_karras_permutation(shuffled, scramble).reverse_bits()
}

/// Sample `index` of the scrambled, shuffled 2D sequence of `seed`: a
/// (0, 2)-sequence, both coordinates 32-bit fixed-point fractions.
#[inline]
pub fn scrambled_2d(index: u32, seed: u32) -> (u32, u32) {
    let (shuffle, sx, sy) = seeds(seed);
    let i = nested_uniform_scramble(index, shuffle);
    (nested_uniform_scramble(sobol_0(i), sx), nested_uniform_scramble(sobol_1(i), sy))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether points 2^m * block .. 2^m * (block + 1) of `f` put exactly one
    /// point in every elementary interval of area 2^-m.
    fn is_net(m: u32, block: u32, f: impl Fn(u32) -> (u32, u32)) -> bool {
        let n = 1u32 << m;
        let points: Vec<(u32, u32)> = (0..n).map(|i| f(block * n + i)).collect();
        (0..=m).all(|a| {
            let b = m - a;
            let mut seen = vec![false; n as usize];
            points.iter().all(|&(x, y)| {
                // The top a bits of x and the top b bits of y name the interval.
                let cx = if a == 0 { 0 } else { x >> (32 - a) };
                let cy = if b == 0 { 0 } else { y >> (32 - b) };
                let cell = ((cx << b) | cy) as usize;
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    #[test]
    fn the_unscrambled_sequence_is_a_0_2_sequence() {
        for m in 0..=10 {
            for block in [0, 1, 5] {
                assert!(is_net(m, block, |i| (sobol_0(i), sobol_1(i))), "m {m} block {block}");
            }
        }
        // Dimension 1's first values: 1/2, 3/4, 1/4, 5/8 (the known table).
        let f = |i| sobol_1(i) as f64 / 2f64.powi(32);
        assert_eq!([f(1), f(2), f(3), f(4)], [0.5, 0.75, 0.25, 0.625]);
    }

    #[test]
    fn scrambled_and_shuffled_points_keep_every_net() {
        for seed in [0u32, 1, 0xdead_beef, 12345] {
            for m in 0..=9 {
                for block in [0, 3] {
                    assert!(is_net(m, block, |i| scrambled_2d(i, seed)), "seed {seed} m {m} block {block}");
                    // 1D: one point in each interval of length 2^-m.
                    let n = 1u32 << m;
                    let mut cells: Vec<u32> = (0..n)
                        .map(|i| if m == 0 { 0 } else { scrambled_1d(block * n + i, seed) >> (32 - m) })
                        .collect();
                    cells.sort_unstable();
                    assert!(cells.iter().copied().eq(0..n), "1D seed {seed} m {m}");
                }
            }
        }
    }

    #[test]
    fn the_short_form_is_the_definition() {
        for i in [0u32, 1, 2, 3, 255, 256, 99_999, u32::MAX] {
            for seed in [0u32, 7, 0x8000_0001] {
                let (shuffle, scramble, _) = seeds(seed);
                let long = nested_uniform_scramble(sobol_0(nested_uniform_scramble(i, shuffle)), scramble);
                assert_eq!(scrambled_1d(i, seed), long, "index {i} seed {seed}");
            }
        }
    }

    #[test]
    fn the_scramble_is_a_bijection_and_depends_on_the_seed() {
        let mut v: Vec<u32> = (0..1u32 << 16).map(|x| nested_uniform_scramble(x << 16, 77)).collect();
        v.sort_unstable();
        v.dedup();
        assert_eq!(v.len(), 1 << 16);
        assert_ne!(scrambled_1d(3, 1), scrambled_1d(3, 2));
        // The shuffle reorders the frames of one pixel: not the plain order.
        assert_ne!((0..8).map(|i| scrambled_1d(i, 9) >> 29).collect::<Vec<_>>(), (0..8).collect::<Vec<_>>());
    }

    #[test]
    fn chi_square_of_scrambled_points_across_seeds() {
        // Point 0 of each seed's sequence is uniform over seeds (what makes the
        // estimate unbiased), jointly in 2D on a 16 x 16 grid.
        let mut counts = vec![0u64; 256];
        let n = 256_000u32;
        for s in 0..n {
            let (x, y) = scrambled_2d(0, super::super::pcg_hash(s));
            counts[((x >> 28) * 16 + (y >> 28)) as usize] += 1;
        }
        let e = n as f64 / 256.0;
        let chi2: f64 = counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
        let crit = crate::stats::chi_square_critical(255, 1e-4);
        assert!(chi2 < crit, "chi2 {chi2} >= {crit}");
    }
}
