//! The staggered (MAC) velocity: one [`Field`] per axis on the cell faces normal
//! to it, in world units per second, with the box's walls.
//!
//! How it works: component a of cell c's face at its lower side along a is
//! sample c of `c[a]` (there are res[a] + 1 faces along a). A face's flux
//! difference over the cell gives the divergence exactly; velocity elsewhere is
//! each component's trilinear sample at its own staggered positions.
//!
//! Walls: with [`Boundary::Closed`] the normal velocity on all six box faces is 0
//! (nothing crosses them); with [`Boundary::OpenTop`] the top face (+y) is left
//! free (the pressure beyond it is 0, smoke leaves through it), the other five are
//! walls.

use super::field::{Field, axis_weight, slabs_mut};
use crate::scene::SmokeBoundary as Boundary;

/// Velocity components on the cell faces (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Mac {
    /// Component along x, y, z.
    pub c: [Field; 3],
    /// Cell edge per axis, world units.
    pub h: [f32; 3],
}

impl Mac {
    /// Zero velocity over `res` cells of edges `h`.
    pub fn new(res: [usize; 3], h: [f32; 3]) -> Self {
        Self { c: std::array::from_fn(|a| Field::faces(res, a)), h }
    }

    /// Cells per axis.
    pub fn res(&self) -> [usize; 3] {
        let n = self.c[1].n;
        [n[0], n[1] - 1, n[2]]
    }

    /// Velocity (world units per second) at cell coordinates `p`: each
    /// component's [`Field::sample`], the same bits, with the per-axis weights
    /// worked out once for the face lattice (offset 0) and once for the centred one
    /// (offset 0.5), six instead of nine.
    #[inline(always)]
    pub fn sample(&self, p: [f32; 3]) -> [f32; 3] {
        let n = self.c[1].n;
        let res = [n[0], n[1] - 1, n[2]];
        // Written out, not `array::from_fn` (not inlined here: see Field::sample).
        let f = [axis_weight(p[0], res[0] + 1), axis_weight(p[1], res[1] + 1), axis_weight(p[2], res[2] + 1)];
        let c = [axis_weight(p[0] - 0.5, res[0]), axis_weight(p[1] - 0.5, res[1]), axis_weight(p[2] - 0.5, res[2])];
        [
            self.c[0].trilinear([f[0], c[1], c[2]]),
            self.c[1].trilinear([c[0], f[1], c[2]]),
            self.c[2].trilinear([c[0], c[1], f[2]]),
        ]
    }

    /// Velocity at the centre of cell (i, j, k): each component the mean of the
    /// cell's two faces along it.
    #[inline]
    pub fn centre(&self, i: usize, j: usize, k: usize) -> [f32; 3] {
        let [u, v, w] = &self.c;
        [
            0.5 * (u.at(i, j, k) + u.at(i + 1, j, k)),
            0.5 * (v.at(i, j, k) + v.at(i, j + 1, k)),
            0.5 * (w.at(i, j, k) + w.at(i, j, k + 1)),
        ]
    }

    /// Velocity at a lattice sample, from the MAC samples around it without a
    /// trilinear lookup: `face = None` is the centre of cell (i, j, k)
    /// ([`Mac::centre`]); `Some(a)` is face (i, j, k) of component a, where
    /// component a is exact and each other one the mean of its 4 samples around
    /// the face (clamped to the box, as [`Field::sample`]).
    #[inline]
    pub fn at_lattice(&self, face: Option<usize>, i: usize, j: usize, k: usize) -> [f32; 3] {
        let Some(a) = face else {
            return self.centre(i, j, k);
        };
        let res = self.res();
        let c = [i, j, k];
        let component = |b: usize| {
            if b == a {
                return self.c[a].at(i, j, k);
            }
            // Along a: the cells on either side of the face (clamped at the box);
            // along b: the two faces of the cell.
            let a_lo = c[a].saturating_sub(1);
            let a_hi = c[a].min(res[a] - 1);
            let mut sum = 0.0;
            for ca in [a_lo, a_hi] {
                for cb in [c[b], c[b] + 1] {
                    let mut q = c;
                    q[a] = ca;
                    q[b] = cb;
                    sum += self.c[b].at(q[0], q[1], q[2]);
                }
            }
            0.25 * sum
        };
        // Three calls, not `array::from_fn` (not inlined here: see Field::sample).
        [component(0), component(1), component(2)]
    }

    /// Divergence of cell (i, j, k), per second.
    #[inline]
    pub fn divergence(&self, i: usize, j: usize, k: usize) -> f32 {
        let [u, v, w] = &self.c;
        (u.at(i + 1, j, k) - u.at(i, j, k)) / self.h[0]
            + (v.at(i, j + 1, k) - v.at(i, j, k)) / self.h[1]
            + (w.at(i, j, k + 1) - w.at(i, j, k)) / self.h[2]
    }

    /// Largest |component| over all faces (world units per second).
    pub fn max_abs(&self) -> f32 {
        self.c.iter().map(Field::max_abs).fold(0.0, f32::max)
    }

    /// max |div u| * h_min / max |u|: the relative divergence the projection
    /// drives down (0 for a field at rest).
    pub fn relative_divergence(&self) -> f32 {
        use rayon::prelude::*;
        let [nx, ny, nz] = self.res();
        // A max is independent of the order it is taken in: no slab partials needed.
        let max_div = (0..nz)
            .into_par_iter()
            .map(|k| {
                let mut m = 0f32;
                for j in 0..ny {
                    for i in 0..nx {
                        m = m.max(self.divergence(i, j, k).abs());
                    }
                }
                m
            })
            .reduce(|| 0.0, f32::max);
        let u_max = self.max_abs();
        if u_max == 0.0 { 0.0 } else { max_div * self.h_min() / u_max }
    }

    /// The smallest cell edge.
    pub fn h_min(&self) -> f32 {
        self.h[0].min(self.h[1]).min(self.h[2])
    }

    /// Replaces every face value by `f(axis, face index, value)`, slab-parallel
    /// (f must depend only on its arguments and shared reads).
    pub fn map_faces(&mut self, f: impl Fn(usize, [usize; 3], f32) -> f32 + Sync + Send) {
        for a in 0..3 {
            let field = &mut self.c[a];
            let (n, sl) = (field.n, field.slab_len());
            slabs_mut(&mut field.data, sl, |k, s| {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let v = &mut s[i + n[0] * j];
                        *v = f(a, [i, j, k], *v);
                    }
                }
            });
        }
    }

    /// Sets the normal velocity on the walls to 0 (see the module doc).
    pub fn enforce_walls(&mut self, boundary: Boundary) {
        let res = self.res();
        self.map_faces(|a, c, v| {
            let open_top = a == 1 && boundary == Boundary::OpenTop;
            let wall = c[a] == 0 || (c[a] == res[a] && !open_top);
            if wall { 0.0 } else { v }
        });
    }
}
