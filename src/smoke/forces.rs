//! Body forces and decay: buoyancy, vorticity confinement, dissipation.
//!
//! How it works:
//! - **Buoyancy** (Fedkiw, Stam and Jensen 2001): the upward (+y) acceleration
//!   `f = -alpha * density + beta * (T - T_ambient)` at the cell centres; each
//!   y-face gets the mean of its two cells (one cell at the open top) and
//!   `v += dt * f`. Heavy smoke sinks, hot smoke rises.
//! - **Vorticity confinement** (same paper): the cell-centred velocity's curl
//!   `w` by central differences (one-sided at the walls), `N = grad|w| / |grad|w||`,
//!   and the force `f = epsilon * h * (N x w)`, with h the mean cell edge so that
//!   epsilon is dimensionless; it spins up the small swirls that advection smears
//!   away. Each face gets the mean of its two cells' forces.
//! - **Dissipation**: per second, density decays by `exp(-k_density * dt)` and
//!   temperature relaxes toward the ambient by `exp(-k_temperature * dt)`.

use super::field::{Field, slabs_mut};
use super::mac::Mac;

/// `dt * (-alpha * d + beta * (T - T_amb))` added to every interior y-face (and
/// the open top face, from its one cell).
pub fn buoyancy(vel: &mut Mac, density: &Field, temperature: &Field, alpha: f32, beta: f32, ambient_k: f32, dt: f32) {
    let [nx, ny, _] = vel.res();
    let cell = |i, j, k| -alpha * density.at(i, j, k) + beta * (temperature.at(i, j, k) - ambient_k);
    let v = &mut vel.c[1];
    let sl = v.slab_len();
    slabs_mut(&mut v.data, sl, |k, s| {
        for j in 1..=ny {
            for i in 0..nx {
                let f = if j == ny { cell(i, j - 1, k) } else { 0.5 * (cell(i, j - 1, k) + cell(i, j, k)) };
                s[i + nx * j] += dt * f;
            }
        }
    });
}

/// Central difference of `g` along `axis` at cell c (one-sided at the ends),
/// per cell edge.
#[inline]
fn diff<T: Fn(usize) -> f32>(g: T, c: usize, n: usize) -> f32 {
    let lo = c.saturating_sub(1);
    let hi = (c + 1).min(n - 1);
    if hi == lo { 0.0 } else { (g(hi) - g(lo)) / (hi - lo) as f32 }
}

/// Per-cell buffers of the vorticity confinement, kept between steps.
#[derive(Clone, Debug, Default)]
pub struct VorticityScratch {
    /// Cell-centred velocity, then the confinement force.
    centre: Vec<[f32; 3]>,
    /// The curl.
    curl: Vec<[f32; 3]>,
    /// |curl|.
    mag: Vec<f32>,
}

impl VorticityScratch {
    /// Buffers for `cells` cells.
    pub fn new(cells: usize) -> Self {
        Self { centre: vec![[0.0; 3]; cells], curl: vec![[0.0; 3]; cells], mag: vec![0.0; cells] }
    }

    /// The per-cell 3-vector buffer, free between vorticity passes: the
    /// advection keeps its back-traced positions there (no buffer of its own).
    pub fn cell_scratch(&mut self) -> &mut [[f32; 3]] {
        &mut self.curl
    }

    /// Floats held.
    pub fn floats(&self) -> usize {
        3 * self.centre.len() + 3 * self.curl.len() + self.mag.len()
    }
}

/// Adds `dt * epsilon * h * (N x w)` to the faces (see the module doc).
pub fn vorticity_confinement(vel: &mut Mac, epsilon: f32, dt: f32, scratch: &mut VorticityScratch) {
    if epsilon == 0.0 {
        return;
    }
    let res = vel.res();
    let [nx, ny, _] = res;
    let h = vel.h;
    let at = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
    let VorticityScratch { centre, curl, mag } = scratch;
    {
        let v = &*vel;
        slabs_mut(centre, nx * ny, |k, s| {
            for j in 0..ny {
                for i in 0..nx {
                    s[i + nx * j] = v.centre(i, j, k);
                }
            }
        });
    }
    let centre_v = &*centre;
    slabs_mut(curl, nx * ny, |k, s| {
        for j in 0..ny {
            for i in 0..nx {
                let d = |c: usize, axis: usize| {
                    let (n, p) = (res[axis], [i, j, k][axis]);
                    diff(
                        |q| {
                            let mut ijk = [i, j, k];
                            ijk[axis] = q;
                            centre_v[at(ijk[0], ijk[1], ijk[2])][c]
                        },
                        p,
                        n,
                    ) / h[axis]
                };
                s[i + nx * j] = [d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1)];
            }
        }
    });
    let curl_v = &*curl;
    slabs_mut(mag, nx * ny, |k, s| {
        for (c, m) in s.iter_mut().enumerate() {
            let w = curl_v[k * nx * ny + c];
            *m = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        }
    });
    let mag_v = &*mag;
    let scale = epsilon * (h[0] + h[1] + h[2]) / 3.0;
    // The centre velocity is not needed any more: its buffer takes the force.
    let force = centre;
    slabs_mut(force, nx * ny, |k, s| {
        for j in 0..ny {
            for i in 0..nx {
                let grad = |axis: usize| {
                    let p = [i, j, k][axis];
                    diff(
                        |q| {
                            let mut ijk = [i, j, k];
                            ijk[axis] = q;
                            mag_v[at(ijk[0], ijk[1], ijk[2])]
                        },
                        p,
                        res[axis],
                    ) / h[axis]
                };
                let g = [grad(0), grad(1), grad(2)];
                let len = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
                // Below this the gradient has no direction worth following (flat
                // |w|); 1e-20 is far under any real gradient in units per second
                // per unit length.
                if len < 1e-20 {
                    s[i + nx * j] = [0.0; 3];
                    continue;
                }
                let nv = g.map(|x| x / len);
                let w = curl_v[at(i, j, k)];
                s[i + nx * j] = [
                    scale * (nv[1] * w[2] - nv[2] * w[1]),
                    scale * (nv[2] * w[0] - nv[0] * w[2]),
                    scale * (nv[0] * w[1] - nv[1] * w[0]),
                ];
            }
        }
    });
    let force = &*force;
    vel.map_faces(|a, c, v| {
        // Faces on the box's faces are walls (or the open top): leave them.
        if c[a] == 0 || c[a] == res[a] {
            return v;
        }
        let mut lower = c;
        lower[a] -= 1;
        v + dt * 0.5 * (force[at(lower[0], lower[1], lower[2])][a] + force[at(c[0], c[1], c[2])][a])
    });
}

/// Density decay and temperature relaxation over `dt` (see the module doc).
pub fn dissipate(
    density: &mut Field,
    temperature: &mut Field,
    k_density: f32,
    k_temperature: f32,
    ambient_k: f32,
    dt: f32,
) {
    let fd = (-k_density * dt).exp();
    let ft = (-k_temperature * dt).exp();
    if fd != 1.0 {
        let sl = density.slab_len();
        slabs_mut(&mut density.data, sl, |_, s| s.iter_mut().for_each(|d| *d *= fd));
    }
    if ft != 1.0 {
        let sl = temperature.slab_len();
        slabs_mut(&mut temperature.data, sl, |_, s| s.iter_mut().for_each(|t| *t = ambient_k + (*t - ambient_k) * ft));
    }
}
