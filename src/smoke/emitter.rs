//! The emitter: where smoke and heat enter, with seeded noise so the plume is not
//! a symmetric blob.
//!
//! How it works: each step, every cell whose centre lies in the emitter's region
//! (a sphere or a box, world units) gets a weight
//! `m = clamp(0.5 + perlin(f * x, t), 0, 1)`, with `perlin` the `noise` crate's
//! improved Perlin noise in 4D (seeded by `seed`, the scene's fixed seed; the
//! fourth coordinate is the simulated time in seconds, so the pattern drifts at one
//! noise cell per second) and `f` the noise frequency. Density grows by
//! `density_rate * m * dt`; the temperature rises to at least
//! `T_ambient + (temperature_k - T_ambient) * m` (an emitter heats, it never
//! cools). A nonzero emitter velocity is imposed on every face whose position
//! lies in the region. Perlin noise is a pure function of its inputs, so the
//! emitter is the same on any number of threads.

use super::field::{Field, slabs2_mut};
use super::mac::Mac;
use crate::scene::{EmitterDesc, EmitterShape};
use noise::{NoiseFn, Perlin};

/// A validated emitter in world units (f32), placed in the solver's box.
#[derive(Clone, Debug)]
pub struct Emitter {
    desc: EmitterDesc,
    perlin: Perlin,
    /// World position of cell coordinates (0, 0, 0).
    origin: [f32; 3],
    /// Cell edges.
    h: [f32; 3],
}

impl Emitter {
    /// The emitter of `desc` in a grid with corner `origin` and cell edges `h`,
    /// its noise seeded by `seed`.
    pub fn new(desc: EmitterDesc, seed: u32, origin: [f32; 3], h: [f32; 3]) -> Self {
        Self { desc, perlin: Perlin::new(seed), origin, h }
    }

    /// World position of cell coordinates `p`.
    #[inline]
    fn world(&self, p: [f32; 3]) -> [f64; 3] {
        std::array::from_fn(|a| f64::from(self.origin[a] + p[a] * self.h[a]))
    }

    /// Whether world point `x` lies in the region.
    #[inline]
    fn contains(&self, x: [f64; 3]) -> bool {
        let d = &self.desc;
        match d.shape {
            EmitterShape::Sphere => (0..3).map(|a| (x[a] - d.center[a]).powi(2)).sum::<f64>() <= d.radius * d.radius,
            EmitterShape::Box => (0..3).all(|a| x[a] >= d.min[a] && x[a] <= d.max[a]),
        }
    }

    /// The noise weight m at world point `x` and time `t` (see the module doc).
    #[inline]
    fn weight(&self, x: [f64; 3], t_secs: f64) -> f32 {
        let f = self.desc.noise_frequency;
        let n = self.perlin.get([f * x[0], f * x[1], f * x[2], t_secs]);
        (0.5 + n).clamp(0.0, 1.0) as f32
    }

    /// Emits over `dt` seconds at time `t_secs` (see the module doc).
    pub fn emit(
        &self,
        density: &mut Field,
        temperature: &mut Field,
        vel: &mut Mac,
        ambient_k: f32,
        t_secs: f64,
        dt: f32,
    ) {
        let n = density.n;
        let rate = self.desc.density_rate as f32;
        let heat = self.desc.temperature_k as f32 - ambient_k;
        let cell = |i: usize, j: usize, k: usize| {
            let x = self.world([i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5]);
            if self.contains(x) { Some(self.weight(x, t_secs)) } else { None }
        };
        slabs2_mut(&mut density.data, &mut temperature.data, n[0] * n[1], |k, sd, st| {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    if let Some(m) = cell(i, j, k) {
                        let o = i + n[0] * j;
                        sd[o] += rate * m * dt;
                        st[o] = st[o].max(ambient_k + heat * m);
                    }
                }
            }
        });
        let v = self.desc.velocity.map(|c| c as f32);
        if v == [0.0; 3] {
            return;
        }
        let off = |a: usize, c: usize, axis: usize| c as f32 + if axis == a { 0.0 } else { 0.5 };
        vel.map_faces(|a, c, value| {
            let p = [off(a, c[0], 0), off(a, c[1], 1), off(a, c[2], 2)];
            if self.contains(self.world(p)) { v[a] } else { value }
        });
    }
}
