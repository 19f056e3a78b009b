//! The pressure projection: makes the MAC velocity divergence-free to a stated
//! tolerance by multigrid-preconditioned conjugate gradients (MGPCG).
//!
//! How it works: with `q` the pressure scaled by `dt / rho` (units: length^2 per
//! second), the projected velocity is `u - grad q` (on each interior face the
//! difference of its two cells over h; on the open top face `(0 - q_top) / h`),
//! and it is divergence-free when `A q = -div u` ([`super::poisson`]'s operator).
//! Then the residual `r = -div u - A q` is exactly minus the divergence the
//! projected velocity would have, so the solve watches
//!
//! `relative divergence = max_c |r_c| * h_min / max |u|`
//!
//! (max |u| of the velocity entering the projection) and stops when it is at most
//! `tolerance`, or after `max_iterations`. After the update the achieved value is
//! measured again on the projected field itself (its own divergence and max |u|,
//! [`Mac::relative_divergence`]) and reported per step.
//!
//! PCG: `r = b - A q` from the last step's `q` (warm start: the pressure changes
//! little between steps), `z = M r` with M one V-cycle ([`super::multigrid`]),
//! the usual updates; dot products are f64 sums of per-slab partials, added in
//! slab order (deterministic). In a closed box A is singular: `b` and every `z`
//! are kept at zero mean (the system is then consistent and CG stays in A's range).

use super::field::slabs_mut;
use super::mac::Mac;
use super::multigrid::Multigrid;
use super::poisson::Level;
use rayon::prelude::*;

/// What one projection did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectionStats {
    /// PCG iterations run (0: the warm start already met the tolerance).
    pub iterations: u32,
    /// The residual's relative divergence when PCG stopped (see the module doc).
    pub solver_divergence: f32,
    /// max |div u| * h_min / max |u| of the projected velocity.
    pub relative_divergence: f32,
}

/// The pressure and the solver's vectors.
#[derive(Clone, Debug)]
pub struct Pressure {
    level: Level,
    /// The scaled pressure q (warm start of the next solve).
    pub q: Vec<f32>,
    b: Vec<f32>,
    r: Vec<f32>,
    z: Vec<f32>,
    p: Vec<f32>,
    ap: Vec<f32>,
    mg: Multigrid,
}

impl Pressure {
    /// A zero pressure over `res` cells of edges `h`.
    pub fn new(res: [usize; 3], h: [f32; 3], open_top: bool) -> Self {
        let level = Level { n: res, w: h.map(|h| 1.0 / (h * h)), open_top };
        let c = level.cells();
        let v = || vec![0.0; c];
        Self { level, q: v(), b: v(), r: v(), z: v(), p: v(), ap: v(), mg: Multigrid::new(level) }
    }

    /// Floats held (pressure, PCG vectors, multigrid levels).
    pub fn floats(&self) -> usize {
        6 * self.level.cells() + self.mg.floats()
    }

    /// Multigrid levels.
    pub fn levels(&self) -> usize {
        self.mg.depth()
    }

    /// Projects `vel` (see the module doc).
    pub fn project(&mut self, vel: &mut Mac, tolerance: f32, max_iterations: u32) -> ProjectionStats {
        let l = self.level;
        let [nx, ny, _] = l.n;
        {
            let v = &*vel;
            slabs_mut(&mut self.b, l.slab_len(), |k, s| {
                for j in 0..ny {
                    for i in 0..nx {
                        s[i + nx * j] = -v.divergence(i, j, k);
                    }
                }
            });
        }
        if l.singular() {
            l.remove_mean(&mut self.b);
        }
        let u_max = vel.max_abs();
        let h_min = vel.h_min();
        let rel = |r: &[f32]| {
            // A max is independent of the order it is taken in.
            let m = r.par_iter().map(|v| v.abs()).reduce(|| 0.0, f32::max);
            if u_max == 0.0 { 0.0 } else { m * h_min / u_max }
        };
        l.residual(&self.q, &self.b, &mut self.r);
        let mut iterations = 0;
        let mut achieved = rel(&self.r);
        if achieved > tolerance {
            self.precondition();
            self.p.copy_from_slice(&self.z);
            let mut rz = l.dot(&self.r, &self.z);
            while iterations < max_iterations {
                l.apply(&self.p, &mut self.ap);
                let pap = l.dot(&self.p, &self.ap);
                // pAp = 0 only when p = 0 (A is definite on the zero-mean space):
                // the residual is already 0.
                if pap <= 0.0 || rz == 0.0 {
                    break;
                }
                let alpha = (rz / pap) as f32;
                axpy(&l, alpha, &self.p, &mut self.q);
                axpy(&l, -alpha, &self.ap, &mut self.r);
                iterations += 1;
                achieved = rel(&self.r);
                if achieved <= tolerance {
                    break;
                }
                self.precondition();
                let rz_new = l.dot(&self.r, &self.z);
                let beta = (rz_new / rz) as f32;
                rz = rz_new;
                let z = &self.z;
                let sl = l.slab_len();
                slabs_mut(&mut self.p, sl, |k, s| {
                    for (c, pc) in s.iter_mut().enumerate() {
                        *pc = z[k * sl + c] + beta * *pc;
                    }
                });
            }
        }
        subtract_gradient(vel, &self.q, l.open_top);
        ProjectionStats { iterations, solver_divergence: achieved, relative_divergence: vel.relative_divergence() }
    }

    /// `z = M r`, kept at zero mean in a closed box.
    fn precondition(&mut self) {
        self.mg.apply(&self.r, &mut self.z);
        if self.level.singular() {
            self.level.remove_mean(&mut self.z);
        }
    }
}

/// `y += a x`.
fn axpy(l: &Level, a: f32, x: &[f32], y: &mut [f32]) {
    let sl = l.slab_len();
    slabs_mut(y, sl, |k, s| {
        for (c, yc) in s.iter_mut().enumerate() {
            *yc += a * x[k * sl + c];
        }
    });
}

/// `u -= grad q` on every face that is not a wall.
fn subtract_gradient(vel: &mut Mac, q: &[f32], open_top: bool) {
    let res = vel.res();
    let [nx, ny, _] = res;
    let h = vel.h;
    let cell = |c: [usize; 3]| q[c[0] + nx * (c[1] + ny * c[2])];
    vel.map_faces(|a, c, v| {
        if c[a] == 0 {
            return v;
        }
        let mut lower = c;
        lower[a] -= 1;
        if c[a] < res[a] {
            v - (cell(c) - cell(lower)) / h[a]
        } else if a == 1 && open_top {
            v + cell(lower) / h[a]
        } else {
            v
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SmokeBoundary;

    /// A random velocity (the project's counter-based hash, fixed seed) in
    /// [-1, 1) world units per second, walls zeroed.
    fn random_velocity(res: [usize; 3], h: f32, seed: u32, boundary: SmokeBoundary) -> Mac {
        let mut m = Mac::new(res, [h; 3]);
        for a in 0..3 {
            for (o, v) in m.c[a].data.iter_mut().enumerate() {
                let bits = crate::rng::pcg_hash(seed ^ crate::rng::pcg_hash(o as u32 * 3 + a as u32));
                *v = 2.0 * crate::rng::unit_f32(bits) - 1.0;
            }
        }
        m.enforce_walls(boundary);
        m
    }

    #[test]
    fn projection_meets_the_tolerance_on_random_fields() {
        let res = [32, 32, 32];
        for (seed, boundary) in [(1, SmokeBoundary::Closed), (2, SmokeBoundary::OpenTop), (3, SmokeBoundary::Closed)] {
            let mut vel = random_velocity(res, 1.0 / 32.0, seed, boundary);
            let before = vel.relative_divergence();
            let mut p = Pressure::new(res, vel.h, boundary == SmokeBoundary::OpenTop);
            let s = p.project(&mut vel, 1e-4, 200);
            // The achieved value is measured on the projected field itself; f32
            // rounding of the update may leave it a little above the solver's, so
            // allow 2x the tolerance (still 5x under the 1e-3 goal).
            assert!(s.relative_divergence < 2e-4, "{boundary:?}: {s:?} (before: {before})");
            assert!(before > 0.1, "a random field is far from divergence-free: {before}");
            assert!(s.iterations < 200, "did not converge: {s:?}");
        }
    }
}
