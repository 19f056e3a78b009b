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

    /// Calls `f(c, ax, diag)` for every cell of z-slab k (c its index in the
    /// slab), `(ax, diag)` as [`Level::row`] gives them. Cells with all six
    /// neighbours inside take a branch-free path with the same operations in the
    /// same order (so the same bits): most of a level's cells.
    #[inline(always)]
    fn slab_rows(&self, x: &[f32], k: usize, mut f: impl FnMut(usize, f32, f32)) {
        let [nx, ny, nz] = self.n;
        let sl = nx * ny;
        let [wx, wy, wz] = self.w;
        let diag_inner = 0.0 + wx + wx + wy + wy + wz + wz;
        for j in 0..ny {
            // The open top only touches the top layer (j + 1 == ny): never interior.
            let interior_row = nx > 2 && j > 0 && j + 1 < ny && k > 0 && k + 1 < nz;
            if !interior_row {
                for i in 0..nx {
                    let (ax, diag) = self.row(x, i, j, k);
                    f(i + nx * j, ax, diag);
                }
                continue;
            }
            let o = nx * (j + ny * k);
            // The five rows the stencil reads, each nx long (one bounds check each).
            let c = &x[o..o + nx];
            let (ym, yp) = (&x[o - nx..o], &x[o + nx..o + 2 * nx]);
            let (zm, zp) = (&x[o - sl..o - sl + nx], &x[o + sl..o + sl + nx]);
            let (ax, diag) = self.row(x, 0, j, k);
            f(nx * j, ax, diag);
            for i in 1..nx - 1 {
                let xc = c[i];
                let mut ax = 0.0;
                ax += wx * (xc - c[i - 1]);
                ax += wx * (xc - c[i + 1]);
                ax += wy * (xc - ym[i]);
                ax += wy * (xc - yp[i]);
                ax += wz * (xc - zm[i]);
                ax += wz * (xc - zp[i]);
                f(i + nx * j, ax, diag_inner);
            }
            let (ax, diag) = self.row(x, nx - 1, j, k);
            f(nx - 1 + nx * j, ax, diag);
        }
    }

    /// `out = A x`.
    pub fn apply(&self, x: &[f32], out: &mut [f32]) {
        slabs_mut(out, self.slab_len(), |k, s| self.slab_rows(x, k, |c, ax, _| s[c] = ax));
    }

    /// `out = b - A x`.
    pub fn residual(&self, x: &[f32], b: &[f32], out: &mut [f32]) {
        let sl = self.slab_len();
        slabs_mut(out, sl, |k, s| {
            let bk = &b[sl * k..sl * (k + 1)];
            self.slab_rows(x, k, |c, ax, _| s[c] = bk[c] - ax);
        });
    }

    /// `sweeps` damped Jacobi sweeps on `A x = b`, `tmp` a scratch vector.
    pub fn jacobi(&self, x: &mut Vec<f32>, b: &[f32], tmp: &mut Vec<f32>, sweeps: u32) {
        let sl = self.slab_len();
        for _ in 0..sweeps {
            let xr = &**x;
            slabs_mut(tmp, sl, |k, s| {
                let (bk, xk) = (&b[sl * k..sl * (k + 1)], &xr[sl * k..sl * (k + 1)]);
                self.slab_rows(xr, k, |c, ax, diag| {
                    // A 1-cell level with walls all round has no row: keep x.
                    s[c] = if diag > 0.0 { xk[c] + OMEGA * (bk[c] - ax) / diag } else { xk[c] };
                });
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
