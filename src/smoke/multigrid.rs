//! The multigrid preconditioner of the pressure solve (MGPCG in the spirit of
//! McAdams, Sifakis and Teran 2010): one V-cycle approximates `A^-1 r`.
//!
//! How it works: levels halve the cell count per axis (`ceil(n / 2)`) until the
//! longest axis has at most 4 cells. On each level the operator is rediscretised
//! ([`Level::coarser`]: the same stencil with cells twice as large). A V-cycle from
//! a zero guess: [`PRE_SWEEPS`] Jacobi sweeps, the residual restricted to the
//! coarser level (each coarse cell the sum of its up-to-8 children over 8), the
//! cycle on that level, its correction prolonged back by injection (each child
//! gets its parent's value), then [`PRE_SWEEPS`] more sweeps; the coarsest level
//! takes [`COARSE_SWEEPS`] sweeps.
//!
//! Conjugate gradients needs a symmetric positive definite preconditioner: the
//! restriction is a constant times the prolongation's transpose, the same
//! smoother runs before and after, and the cycle starts from zero, so the cycle is
//! a fixed symmetric linear map. Every pass is a slab-parallel map, so the cycle is
//! bit-identical on any number of threads.

use super::field::slabs_mut;
use super::poisson::Level;

/// Jacobi sweeps before (and after) the coarse correction.
const PRE_SWEEPS: u32 = 2;
/// Jacobi sweeps on the coarsest level (at most 4^3 cells: cheap).
const COARSE_SWEEPS: u32 = 24;
/// The coarsest level's longest axis, in cells.
const COARSEST: usize = 4;

/// One level's operator and vectors.
#[derive(Clone, Debug)]
struct Storage {
    level: Level,
    x: Vec<f32>,
    b: Vec<f32>,
    r: Vec<f32>,
    tmp: Vec<f32>,
}

/// The V-cycle's levels, finest first.
#[derive(Clone, Debug)]
pub struct Multigrid {
    levels: Vec<Storage>,
}

impl Multigrid {
    /// The hierarchy under `finest`.
    pub fn new(finest: Level) -> Self {
        let mut levels = Vec::new();
        let mut l = finest;
        loop {
            let c = l.cells();
            levels.push(Storage { level: l, x: vec![0.0; c], b: vec![0.0; c], r: vec![0.0; c], tmp: vec![0.0; c] });
            if l.n.iter().all(|&n| n <= COARSEST) {
                break;
            }
            l = l.coarser();
        }
        Self { levels }
    }

    /// Number of levels.
    pub fn depth(&self) -> usize {
        self.levels.len()
    }

    /// Floats held, all levels together.
    pub fn floats(&self) -> usize {
        self.levels.iter().map(|s| 4 * s.level.cells()).sum()
    }

    /// `z = V-cycle(r)`, an approximation of `A^-1 r`.
    pub fn apply(&mut self, r: &[f32], z: &mut [f32]) {
        self.levels[0].b.copy_from_slice(r);
        vcycle(&mut self.levels);
        z.copy_from_slice(&self.levels[0].x);
    }
}

fn vcycle(levels: &mut [Storage]) {
    let Some((s, rest)) = levels.split_first_mut() else {
        return;
    };
    let l = s.level;
    s.x.iter_mut().for_each(|v| *v = 0.0);
    let Some(coarse) = rest.first_mut() else {
        l.jacobi(&mut s.x, &s.b, &mut s.tmp, COARSE_SWEEPS);
        return;
    };
    l.jacobi(&mut s.x, &s.b, &mut s.tmp, PRE_SWEEPS);
    l.residual(&s.x, &s.b, &mut s.r);
    restrict(&l, &s.r, &coarse.level, &mut coarse.b);
    vcycle(rest);
    let coarse = &rest[0];
    prolong_add(&l, &mut s.x, &coarse.level, &coarse.x);
    l.jacobi(&mut s.x, &s.b, &mut s.tmp, PRE_SWEEPS);
}

/// `coarse_b = (1/8) * sum of children of fine`.
fn restrict(fine: &Level, r: &[f32], coarse: &Level, out: &mut [f32]) {
    let [fx, fy, fz] = fine.n;
    let [cx, cy, _] = coarse.n;
    slabs_mut(out, coarse.slab_len(), |k, s| {
        for j in 0..cy {
            for i in 0..cx {
                let mut sum = 0.0;
                for kk in (2 * k)..(2 * k + 2).min(fz) {
                    for jj in (2 * j)..(2 * j + 2).min(fy) {
                        for ii in (2 * i)..(2 * i + 2).min(fx) {
                            sum += r[ii + fx * (jj + fy * kk)];
                        }
                    }
                }
                s[i + cx * j] = 0.125 * sum;
            }
        }
    });
}

/// `x += injection of coarse`.
fn prolong_add(fine: &Level, x: &mut [f32], coarse: &Level, e: &[f32]) {
    let [fx, fy, _] = fine.n;
    let [cx, cy, _] = coarse.n;
    slabs_mut(x, fine.slab_len(), |k, s| {
        for j in 0..fy {
            for i in 0..fx {
                s[i + fx * j] += e[i / 2 + cx * (j / 2 + cy * (k / 2))];
            }
        }
    });
}
