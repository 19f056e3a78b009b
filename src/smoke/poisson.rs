//! The pressure Poisson operator on one grid level, and its Jacobi smoother.
//!
//! How it works: on a level of `n` cells with edges `h`, the operator is the
//! standard 7-point negative Laplacian, symmetric positive (semi-)definite:
//! `(A q)_c = sum over axes a of w_a * sum over c's neighbours m along a inside the
//! box of (q_c - q_m)`, with `w_a = 1 / h_a^2`. A wall (closed face) adds nothing
//! (zero normal pressure gradient, Neumann); the open top adds `w_y * q_c` for the
//! top layer (pressure 0 beyond it, Dirichlet). A closed box makes A singular (the
//! constants are its null space); the solver keeps its vectors at zero mean.
//!
//! The damped Jacobi sweep `x += omega * (b - A x) / diag(A)` with omega = 6/7 (the
//! weight that damps the high half of the 3D 7-point spectrum best) is the
//! multigrid smoother: every cell reads only the old iterate, so slabs run in
//! parallel in any order.

use super::field::{slabs_mut, sum_slabs};

/// Jacobi damping (see the module doc).
const OMEGA: f32 = 6.0 / 7.0;

/// One grid level's operator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level {
    /// Cells per axis.
    pub n: [usize; 3],
    /// `1 / h_a^2` per axis.
    pub w: [f32; 3],
    /// The top (+y) face is open (Dirichlet) rather than a wall.
    pub open_top: bool,
}

impl Level {
    /// Cells on the level.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Cells per z-slab.
    pub fn slab_len(&self) -> usize {
        self.n[0] * self.n[1]
    }

    /// The level with cells twice as large (`ceil(n / 2)` per axis).
    pub fn coarser(&self) -> Self {
        Self { n: self.n.map(|c| c.div_ceil(2)), w: self.w.map(|w| w * 0.25), open_top: self.open_top }
    }

    /// `(A x)_c` and `diag(A)_c` at cell (i, j, k).
    #[inline(always)]
    fn row(&self, x: &[f32], i: usize, j: usize, k: usize) -> (f32, f32) {
        let [nx, ny, nz] = self.n;
        let o = i + nx * (j + ny * k);
        let xc = x[o];
        let mut ax = 0.0;
        let mut diag = 0.0;
        let mut nb = |inside: bool, off: usize, up: bool, w: f32| {
            if inside {
                let m = if up { x[o + off] } else { x[o - off] };
                ax += w * (xc - m);
                diag += w;
            }
        };
        nb(i > 0, 1, false, self.w[0]);
        nb(i + 1 < nx, 1, true, self.w[0]);
        nb(j > 0, nx, false, self.w[1]);
        nb(j + 1 < ny, nx, true, self.w[1]);
        nb(k > 0, nx * ny, false, self.w[2]);
        nb(k + 1 < nz, nx * ny, true, self.w[2]);
        if self.open_top && j + 1 == ny {
            ax += self.w[1] * xc;
            diag += self.w[1];
        }
        (ax, diag)
    }

    /// `out = A x`.
    pub fn apply(&self, x: &[f32], out: &mut [f32]) {
        let [nx, ny, _] = self.n;
        slabs_mut(out, self.slab_len(), |k, s| {
            for j in 0..ny {
                for i in 0..nx {
                    s[i + nx * j] = self.row(x, i, j, k).0;
                }
            }
        });
    }

    /// `out = b - A x`.
    pub fn residual(&self, x: &[f32], b: &[f32], out: &mut [f32]) {
        let [nx, ny, _] = self.n;
        let sl = self.slab_len();
        slabs_mut(out, sl, |k, s| {
            for j in 0..ny {
                for i in 0..nx {
                    s[i + nx * j] = b[i + nx * j + sl * k] - self.row(x, i, j, k).0;
                }
            }
        });
    }

    /// `sweeps` damped Jacobi sweeps on `A x = b`, `tmp` a scratch vector.
    pub fn jacobi(&self, x: &mut Vec<f32>, b: &[f32], tmp: &mut Vec<f32>, sweeps: u32) {
        let [nx, ny, _] = self.n;
        let sl = self.slab_len();
        for _ in 0..sweeps {
            let xr = &**x;
            slabs_mut(tmp, sl, |k, s| {
                for j in 0..ny {
                    for i in 0..nx {
                        let o = i + nx * j + sl * k;
                        let (ax, diag) = self.row(xr, i, j, k);
                        // A 1-cell level with walls all round has no row: keep x.
                        s[i + nx * j] = if diag > 0.0 { xr[o] + OMEGA * (b[o] - ax) / diag } else { xr[o] };
                    }
                }
            });
            std::mem::swap(x, tmp);
        }
    }

    /// Whether A is singular here: a closed box.
    pub fn singular(&self) -> bool {
        !self.open_top
    }

    /// Sum of `x` over the level (deterministic).
    pub fn sum(&self, x: &[f32]) -> f64 {
        let sl = self.slab_len();
        sum_slabs(self.n[2], |k| x[k * sl..(k + 1) * sl].iter().map(|&v| f64::from(v)).sum())
    }

    /// `x -= mean(x)`: the component in A's null space of a closed box.
    pub fn remove_mean(&self, x: &mut [f32]) {
        let mean = (self.sum(x) / self.cells() as f64) as f32;
        slabs_mut(x, self.slab_len(), |_, s| s.iter_mut().for_each(|v| *v -= mean));
    }

    /// `sum x_c y_c` (f64, deterministic).
    pub fn dot(&self, x: &[f32], y: &[f32]) -> f64 {
        let sl = self.slab_len();
        sum_slabs(self.n[2], |k| {
            let r = k * sl..(k + 1) * sl;
            x[r.clone()].iter().zip(&y[r]).map(|(&a, &b)| f64::from(a) * f64::from(b)).sum()
        })
    }
}
