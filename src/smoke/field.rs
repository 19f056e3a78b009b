//! Grid storage of the smoke solver: a [`Field`] of f32 samples on a regular
//! lattice, and the deterministic parallel helpers every pass uses.
//!
//! How it works: a field holds `n = [nx, ny, nz]` samples laid out x fastest
//! (`i + nx * (j + ny * k)`). Sample (i, j, k) sits at *cell coordinates*
//! `(i, j, k) + offset`, where cell coordinates put cell c's lower corner at c and
//! its centre at c + 0.5. Cell-centred fields (density, temperature, pressure) use
//! offset (0.5, 0.5, 0.5) and n = the resolution; the staggered (MAC) velocity
//! component along axis a has n[a] = res[a] + 1 and offset 0 along a (its samples
//! sit on the cell faces normal to a), 0.5 on the other two axes.
//!
//! [`Field::sample`] is trilinear in cell coordinates, clamped to the outermost
//! samples (the scene conventions' clamp-to-edge rule).
//!
//! Determinism: passes run in parallel over z-slabs (`nx * ny` samples, one k)
//! with [`slabs_mut`]; each slab's values depend only on the inputs, never on which
//! thread ran it. Reductions ([`sum_slabs`]) compute one f64 partial per slab in
//! parallel, collect them in slab order and add them on one thread, so a sum is the
//! same bit for bit on any number of threads.

use rayon::prelude::*;

/// Samples of one scalar quantity on a lattice (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// Samples per axis.
    pub n: [usize; 3],
    /// Cell coordinates of sample (0, 0, 0).
    pub offset: [f32; 3],
    /// The samples, x fastest.
    pub data: Vec<f32>,
}

impl Field {
    /// A field of `n` samples all equal to `value`.
    pub fn new(n: [usize; 3], offset: [f32; 3], value: f32) -> Self {
        Self { n, offset, data: vec![value; n[0] * n[1] * n[2]] }
    }

    /// A cell-centred field over `res` cells.
    pub fn cells(res: [usize; 3], value: f32) -> Self {
        Self::new(res, [0.5; 3], value)
    }

    /// The MAC velocity component along `axis` over `res` cells (zero).
    pub fn faces(res: [usize; 3], axis: usize) -> Self {
        let mut n = res;
        n[axis] += 1;
        let mut offset = [0.5; 3];
        offset[axis] = 0.0;
        Self::new(n, offset, 0.0)
    }

    /// Samples in one z-slab.
    #[inline]
    pub fn slab_len(&self) -> usize {
        self.n[0] * self.n[1]
    }

    /// Linear index of sample (i, j, k).
    #[inline(always)]
    pub fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.n[0] * (j + self.n[1] * k)
    }

    /// Sample (i, j, k).
    #[inline(always)]
    pub fn at(&self, i: usize, j: usize, k: usize) -> f32 {
        self.data[self.idx(i, j, k)]
    }

    /// Trilinear value at cell coordinates `p`, clamped to the outermost samples.
    // Inlined into each caller: the advection's hot loop (60 % of a step in
    // `perf` when it was a call).
    #[inline(always)]
    pub fn sample(&self, p: [f32; 3]) -> f32 {
        // Written out, not `array::from_fn`: that one was not inlined here
        // (callgrind: a sixth of the advection's instructions in its wrapper).
        let (n, o) = (self.n, self.offset);
        self.trilinear([axis_weight(p[0] - o[0], n[0]), axis_weight(p[1] - o[1], n[1]), axis_weight(p[2] - o[2], n[2])])
    }

    /// The trilinear blend of the 2x2x2 samples from base (i, j, k), fractions
    /// (fx, fy, fz), as [`axis_weight`] gives them per axis.
    #[inline(always)]
    pub fn trilinear(&self, w: [(usize, f32); 3]) -> f32 {
        let [(i, fx), (j, fy), (k, fz)] = w;
        let di = usize::from(self.n[0] > 1);
        let dj = if self.n[1] > 1 { self.n[0] } else { 0 };
        let dk = if self.n[2] > 1 { self.slab_len() } else { 0 };
        let o = self.idx(i, j, k);
        let d = &self.data;
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let x00 = lerp(d[o], d[o + di], fx);
        let x10 = lerp(d[o + dj], d[o + dj + di], fx);
        let x01 = lerp(d[o + dk], d[o + dk + di], fx);
        let x11 = lerp(d[o + dk + dj], d[o + dk + dj + di], fx);
        lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz)
    }

    /// The linear indices of the (up to 8, repeated at the edges) samples a
    /// trilinear lookup at `p` blends, weight 0 ones included.
    #[inline(always)]
    pub fn corners(&self, p: [f32; 3]) -> [usize; 8] {
        let lo_hi = |a: usize| {
            let hi = (self.n[a] - 1) as f32;
            let g = (p[a] - self.offset[a]).clamp(0.0, hi);
            let b = g as usize;
            [b.min(self.n[a] - 1), (b + 1).min(self.n[a] - 1)]
        };
        let ([i0, i1], [j0, j1], [k0, k1]) = (lo_hi(0), lo_hi(1), lo_hi(2));
        let idx = |i, j, k| self.idx(i, j, k);
        [
            idx(i0, j0, k0),
            idx(i1, j0, k0),
            idx(i0, j1, k0),
            idx(i1, j1, k0),
            idx(i0, j0, k1),
            idx(i1, j0, k1),
            idx(i0, j1, k1),
            idx(i1, j1, k1),
        ]
    }

    /// The smallest and largest of the samples at `corners` (from
    /// [`Field::corners`]): the MacCormack clamp's bounds.
    #[inline(always)]
    pub fn range_at(&self, corners: &[usize; 8]) -> (f32, f32) {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for &o in corners {
            let v = self.data[o];
            lo = lo.min(v);
            hi = hi.max(v);
        }
        (lo, hi)
    }

    /// The smallest and largest of the (up to 8) samples a trilinear lookup at
    /// `p` blends: the MacCormack clamp's bounds.
    pub fn neighbour_range(&self, p: [f32; 3]) -> (f32, f32) {
        self.range_at(&self.corners(p))
    }

    /// Sum of all samples (f64, deterministic: see the module doc).
    pub fn sum(&self) -> f64 {
        sum_slabs(self.n[2], |k| {
            let s = self.slab_len();
            self.data[k * s..(k + 1) * s].iter().map(|&v| f64::from(v)).sum()
        })
    }

    /// Largest absolute sample.
    pub fn max_abs(&self) -> f32 {
        self.data.par_iter().map(|v| v.abs()).reduce(|| 0.0, f32::max)
    }
}

/// The base sample and fraction along one axis of a trilinear lookup at lattice
/// coordinate `g` (cell coordinates minus the field's offset) over `n` samples.
// The clamp keeps the base index and its upper neighbour in range; at the upper
// end the fraction is 1 on the last pair.
#[inline(always)]
pub fn axis_weight(g: f32, n: usize) -> (usize, f32) {
    let g = g.clamp(0.0, (n - 1) as f32);
    let b = (g as usize).min(n.saturating_sub(2));
    (b, g - b as f32)
}

/// The fewest samples one parallel task gets: on 2 cores, tasks much smaller
/// than this (a 4^3 multigrid level's 16-sample slabs) cost more in scheduling
/// than they compute. Slabs are grouped, never split, so results do not change.
const MIN_TASK_SAMPLES: usize = 16 * 1024;

/// Slabs per parallel task at least, for slabs of `slab_len` samples.
#[inline]
pub fn min_slabs(slab_len: usize) -> usize {
    (MIN_TASK_SAMPLES / slab_len.max(1)).max(1)
}

/// Runs `f(k, slab)` on every z-slab of `data` (slabs of `slab_len` values), in
/// parallel; `f` must depend only on k and its inputs.
pub fn slabs_mut<T: Send>(data: &mut [T], slab_len: usize, f: impl Fn(usize, &mut [T]) + Sync + Send) {
    data.par_chunks_mut(slab_len).enumerate().with_min_len(min_slabs(slab_len)).for_each(|(k, s)| f(k, s));
}

/// [`slabs_mut`] over two arrays of the same layout at once: `f(k, slab_a, slab_b)`.
pub fn slabs2_mut<T: Send>(
    a: &mut [T],
    b: &mut [T],
    slab_len: usize,
    f: impl Fn(usize, &mut [T], &mut [T]) + Sync + Send,
) {
    a.par_chunks_mut(slab_len)
        .zip(b.par_chunks_mut(slab_len))
        .enumerate()
        .with_min_len(min_slabs(slab_len))
        .for_each(|(k, (sa, sb))| f(k, sa, sb));
}

/// `sum_{k < slabs} partial(k)`, the partials computed in parallel and added in
/// slab order on one thread (bit-identical on any number of threads).
pub fn sum_slabs(slabs: usize, partial: impl Fn(usize) -> f64 + Sync + Send) -> f64 {
    let partials: Vec<f64> = (0..slabs).into_par_iter().map(partial).collect();
    partials.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_hits_samples_and_interpolates() {
        let mut f = Field::cells([4, 3, 2], 0.0);
        for k in 0..2 {
            for j in 0..3 {
                for i in 0..4 {
                    let o = f.idx(i, j, k);
                    f.data[o] = (i + 10 * j + 100 * k) as f32;
                }
            }
        }
        // At a cell centre, the cell's value; halfway between two, the mean.
        assert_eq!(f.sample([2.5, 1.5, 0.5]), 12.0);
        assert_eq!(f.sample([2.0, 1.5, 0.5]), 11.5);
        // Clamped to the edge sample outside.
        assert_eq!(f.sample([-3.0, 0.5, 0.5]), 0.0);
        assert_eq!(f.sample([9.0, 9.0, 9.0]), 3.0 + 20.0 + 100.0);
        // The range spans the 8 corners of the lookup's cell, the ones blended
        // with weight 0 included (a conservative clamp).
        assert_eq!(f.neighbour_range([2.0, 1.5, 0.5]), (11.0, 122.0));
    }

    #[test]
    fn faces_are_staggered() {
        let u = Field::faces([4, 3, 2], 0);
        assert_eq!(u.n, [5, 3, 2]);
        assert_eq!(u.offset, [0.0, 0.5, 0.5]);
    }
}
