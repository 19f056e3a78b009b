//! Advection: carries a field along the velocity for one time step.
//!
//! How it works (semi-Lagrangian, Stam 1999): the new value at a sample's
//! position x is the old field at the point the flow brings to x in dt, found by
//! tracing back: an explicit midpoint (RK2) step in cell coordinates,
//! `x_mid = x - 0.5 dt u(x) / h`, `x_back = x - dt u(x_mid) / h`, then a trilinear
//! lookup there (clamped to the edge samples). It is unconditionally stable and
//! smears (trilinear filtering each step).
//!
//! [`Advection::MacCormack`] (Selle et al. 2008) cuts the smearing: a forward
//! semi-Lagrangian step gives `phi_hat`, a backward one of `phi_hat` (tracing
//! forward, `+dt`) gives `phi_back`, and the result is
//! `phi_hat + 0.5 (phi - phi_back)`, the first step's error estimate removed. It is
//! clamped to the range of the old samples the forward lookup blended, which keeps
//! it from creating new extrema (without the clamp it is not stable).
//!
//! Cost: the first RK2 stage reads the velocity at a lattice point from the MAC
//! samples around it ([`Mac::at_lattice`]), not by three trilinear lookups;
//! density and temperature share their traces (both are cell-centred); the
//! velocity itself is always advected semi-Lagrangian (see
//! [`advect_velocity`]), MacCormack applies to density and temperature; its
//! first pass keeps each back-traced position, so the second pass's clamp reads
//! the same 8 samples without tracing again.
//!
//! Every sample's new value depends only on the old fields, so slabs run in
//! parallel with no ordering effect.

use super::field::{Field, min_slabs, slabs_mut, slabs2_mut};
use super::mac::Mac;
pub use crate::scene::SmokeAdvection as Advection;
use rayon::prelude::*;

/// The RK2 trace of cell coordinates `p` over `dt` seconds (negative `dt`
/// traces forward), `u0` the velocity at `p`.
#[inline]
fn trace_from(vel: &Mac, p: [f32; 3], u0: [f32; 3], dt: f32) -> [f32; 3] {
    let h = vel.h;
    let s = [dt / h[0], dt / h[1], dt / h[2]];
    let mid = [p[0] - 0.5 * s[0] * u0[0], p[1] - 0.5 * s[1] * u0[1], p[2] - 0.5 * s[2] * u0[2]];
    let u1 = vel.sample(mid);
    [p[0] - s[0] * u1[0], p[1] - s[1] * u1[1], p[2] - s[2] * u1[2]]
}

/// The position (cell coordinates) of sample (i, j, k) of `f`.
#[inline]
fn position(f: &Field, i: usize, j: usize, k: usize) -> [f32; 3] {
    [i as f32 + f.offset[0], j as f32 + f.offset[1], k as f32 + f.offset[2]]
}

/// One semi-Lagrangian step of the velocity along itself, into `out`. The
/// velocity is always advected semi-Lagrangian: its smearing is what vorticity
/// confinement restores, and it keeps the step within its time budget.
pub fn advect_velocity(vel: &Mac, dt: f32, out: &mut Mac) {
    for a in 0..3 {
        let src = &vel.c[a];
        let n = src.n;
        slabs_mut(&mut out.c[a].data, src.slab_len(), |k, s| {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let q = trace_from(vel, position(src, i, j, k), vel.at_lattice(Some(a), i, j, k), dt);
                    s[i + n[0] * j] = src.sample(q);
                }
            }
        });
    }
}

/// One advection step of the cell-centred pair `src` (density and temperature:
/// one trace serves both) by `mode`, into `out`; `hat` holds MacCormack's
/// `phi_hat` and `traces` (one per cell) its back-traced positions, kept from the
/// first pass for the clamp of the second (both untouched by semi-Lagrangian).
pub fn advect_scalars(
    src: [&Field; 2],
    vel: &Mac,
    dt: f32,
    mode: Advection,
    out: [&mut Field; 2],
    hat: [&mut Field; 2],
    traces: &mut [[f32; 3]],
) {
    let [d, t] = src;
    let n = d.n;
    let sl = d.slab_len();
    let back = |i: usize, j: usize, k: usize| trace_from(vel, position(d, i, j, k), vel.centre(i, j, k), dt);
    let [out_d, out_t] = out;
    if mode == Advection::SemiLagrangian {
        slabs2_mut(&mut out_d.data, &mut out_t.data, sl, |k, sd, st| {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let q = back(i, j, k);
                    sd[i + n[0] * j] = d.sample(q);
                    st[i + n[0] * j] = t.sample(q);
                }
            }
        });
        return;
    }
    let [hat_d, hat_t] = hat;
    hat_d
        .data
        .par_chunks_mut(sl)
        .zip(hat_t.data.par_chunks_mut(sl))
        .zip(traces.par_chunks_mut(sl))
        .enumerate()
        .with_min_len(min_slabs(sl))
        .for_each(|(k, ((sd, st), tr))| {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let q = back(i, j, k);
                    sd[i + n[0] * j] = d.sample(q);
                    st[i + n[0] * j] = t.sample(q);
                    tr[i + n[0] * j] = q;
                }
            }
        });
    let (hd, ht, traces) = (&*hat_d, &*hat_t, &*traces);
    slabs2_mut(&mut out_d.data, &mut out_t.data, sl, |k, sd, st| {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let o = d.idx(i, j, k);
                let corners = d.corners(traces[o]);
                let fwd = trace_from(vel, position(d, i, j, k), vel.centre(i, j, k), -dt);
                for (f, h, s) in [(d, hd, &mut *sd), (t, ht, &mut *st)] {
                    let corrected = h.data[o] + 0.5 * (f.data[o] - h.sample(fwd));
                    let (lo, hi) = f.range_at(&corners);
                    s[i + n[0] * j] = corrected.clamp(lo, hi);
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step of `src` (as both fields of the pair) by `mode`.
    fn advect(src: &Field, vel: &Mac, dt: f32, mode: Advection, out: &mut Field, scratch: &mut Field) {
        let (mut out_t, mut hat_t) = (src.clone(), src.clone());
        let mut traces = vec![[0.0; 3]; src.data.len()];
        advect_scalars([src, src], vel, dt, mode, [out, &mut out_t], [scratch, &mut hat_t], &mut traces);
        assert_eq!(out.data, out_t.data, "one trace, the same result for both fields");
    }

    fn uniform_velocity(res: [usize; 3], h: f32, v: [f32; 3]) -> Mac {
        let mut m = Mac::new(res, [h; 3]);
        for (c, va) in m.c.iter_mut().zip(v) {
            c.data.iter_mut().for_each(|x| *x = va);
        }
        m
    }

    fn swirl(res: [usize; 3], h: f32) -> Mac {
        let mut m = Mac::new(res, [h; 3]);
        for a in 0..3 {
            let f = &mut m.c[a];
            for k in 0..f.n[2] {
                for j in 0..f.n[1] {
                    for i in 0..f.n[0] {
                        let o = f.idx(i, j, k);
                        f.data[o] = ((i * 7 + j * 3 + k * 5 + a) as f32 * 0.37).sin();
                    }
                }
            }
        }
        m
    }

    /// Centre of mass (cell coordinates) of a cell-centred field.
    fn centre_of_mass(f: &Field) -> [f64; 3] {
        let mut c = [0f64; 3];
        let mut m = 0f64;
        for k in 0..f.n[2] {
            for j in 0..f.n[1] {
                for i in 0..f.n[0] {
                    let d = f64::from(f.at(i, j, k));
                    m += d;
                    c[0] += d * (i as f64 + 0.5);
                    c[1] += d * (j as f64 + 0.5);
                    c[2] += d * (k as f64 + 0.5);
                }
            }
        }
        c.map(|x| x / m)
    }

    /// A discretely divergence-free swirl in the xy plane, zero on the walls:
    /// u = d psi / dy, v = -d psi / dx of psi = sin(pi x / X) sin(pi y / Y) at
    /// the cell edges along z (faces' differences of it), `speed` at most.
    fn swirl_xy(res: [usize; 3], h: f32, speed: f32) -> Mac {
        let mut m = Mac::new(res, [h; 3]);
        let psi = |i: usize, j: usize| {
            let x = std::f32::consts::PI * i as f32 / res[0] as f32;
            let y = std::f32::consts::PI * j as f32 / res[1] as f32;
            speed * h * res[0] as f32 / std::f32::consts::PI * x.sin() * y.sin()
        };
        for k in 0..res[2] {
            for j in 0..res[1] {
                for i in 0..=res[0] {
                    let o = m.c[0].idx(i, j, k);
                    m.c[0].data[o] = (psi(i, j + 1) - psi(i, j)) / h;
                }
            }
            for j in 0..=res[1] {
                for i in 0..res[0] {
                    let o = m.c[1].idx(i, j, k);
                    m.c[1].data[o] = -(psi(i + 1, j) - psi(i, j)) / h;
                }
            }
        }
        m
    }

    #[test]
    fn advection_without_sources_keeps_mass_in_a_closed_box() {
        // A Gaussian puff off the centre of a swirl at up to 1 unit/s (0.67 cells
        // a step), walls all round, 24 steps (1 s). Neither scheme is
        // conservative: trilinear lookups along curved paths lose mass (measured:
        // semi-Lagrangian -2.7 %, MacCormack +0.9 % after 24 steps). 4 % is the
        // stated bound.
        let res = [32, 32, 32];
        let vel = swirl_xy(res, 1.0 / 16.0, 1.0);
        assert!(vel.relative_divergence() < 1e-6, "the swirl is divergence-free by construction");
        let mut src = Field::cells(res, 0.0);
        for k in 0..32 {
            for j in 0..32 {
                for i in 0..32 {
                    let r2: f32 =
                        [(i, 10.0), (j, 16.0), (k, 16.0)].iter().map(|&(c, m)| (c as f32 + 0.5 - m).powi(2)).sum();
                    let o = src.idx(i, j, k);
                    src.data[o] = (-r2 / 8.0).exp();
                }
            }
        }
        let m0 = src.sum();
        for mode in [Advection::SemiLagrangian, Advection::MacCormack] {
            let (mut f, mut out, mut scratch) = (src.clone(), src.clone(), src.clone());
            for _ in 0..24 {
                advect(&f, &vel, 1.0 / 24.0, mode, &mut out, &mut scratch);
                std::mem::swap(&mut f, &mut out);
            }
            let change = (f.sum() - m0) / m0;
            assert!(change.abs() < 0.04, "{mode:?}: mass changed by {:.2} %", 100.0 * change);
            // And it moved: the swirl carried the puff away from where it was.
            let moved: f64 = f.data.iter().zip(&src.data).map(|(a, b)| f64::from((a - b).abs())).sum();
            assert!(moved > 0.5 * m0, "{mode:?}: the puff barely moved ({moved} of {m0})");
        }
    }

    #[test]
    fn uniform_field_stays_uniform() {
        // Any velocity: every trilinear lookup of a constant field is that constant
        // (blend weights sum to 1), up to one rounding of the blend.
        let res = [32, 32, 32];
        let vel = swirl(res, 1.0 / 32.0);
        let src = Field::cells(res, 0.75);
        for mode in [Advection::SemiLagrangian, Advection::MacCormack] {
            let (mut out, mut scratch) = (src.clone(), src.clone());
            advect(&src, &vel, 0.05, mode, &mut out, &mut scratch);
            let worst = out.data.iter().map(|v| (v - 0.75).abs()).fold(0.0, f32::max);
            assert!(worst <= 1e-6, "{mode:?}: off by {worst}");
        }
    }

    #[test]
    fn constant_velocity_moves_a_blob_by_v_dt() {
        let res = [32, 32, 32];
        let h = 1.0 / 32.0;
        let v = [0.3, -0.2, 0.1];
        let dt = 0.1;
        let vel = uniform_velocity(res, h, v);
        let mut src = Field::cells(res, 0.0);
        for k in 0..32 {
            for j in 0..32 {
                for i in 0..32 {
                    let r2 = [i, j, k].iter().map(|&c| (c as f32 + 0.5 - 16.0).powi(2)).sum::<f32>();
                    let o = src.idx(i, j, k);
                    src.data[o] = (-r2 / 8.0).exp();
                }
            }
        }
        let before = centre_of_mass(&src);
        for mode in [Advection::SemiLagrangian, Advection::MacCormack] {
            let (mut out, mut scratch) = (src.clone(), src.clone());
            advect(&src, &vel, dt, mode, &mut out, &mut scratch);
            let after = centre_of_mass(&out);
            for a in 0..3 {
                let moved = after[a] - before[a];
                let expect = f64::from(v[a] * dt / h);
                // Within a voxel, as the issue asks; the lookup is exact for a
                // translation, so it lands far closer.
                assert!((moved - expect).abs() < 0.05, "{mode:?} axis {a}: moved {moved}, expected {expect}");
            }
        }
    }
}
