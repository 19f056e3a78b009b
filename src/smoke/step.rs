//! One time step of the smoke solver, in the order of [`super`]'s module doc,
//! timed part by part.
//!
//! How it works: emit, advect (the velocity into `vel_next` along the old
//! velocity, density and temperature into `next`, swapped in), dissipate, swap the advected velocity in, add buoyancy and
//! vorticity confinement, zero the walls' normal velocity, project. The timings
//! are wall-clock milliseconds of each part (they do not change the state).

use super::Smoke;
use super::advect::{advect_scalars, advect_velocity};
use super::forces;
use super::pressure::ProjectionStats;
use std::time::Instant;

/// What one step did and cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepStats {
    /// Emitting and advecting, milliseconds.
    pub advect_ms: f64,
    /// Dissipation, buoyancy, vorticity confinement, walls, milliseconds.
    pub forces_ms: f64,
    /// The pressure projection, milliseconds.
    pub project_ms: f64,
    /// The projection's iterations and divergence.
    pub projection: ProjectionStats,
}

impl StepStats {
    /// The whole step, milliseconds.
    pub fn total_ms(&self) -> f64 {
        self.advect_ms + self.forces_ms + self.project_ms
    }
}

impl Smoke {
    /// Advances the state by `dt_secs` (see the module doc).
    pub fn step(&mut self) -> StepStats {
        let dt = self.desc.dt_secs as f32;
        let ambient = self.desc.ambient_temperature_k as f32;
        let t_secs = self.time_secs();
        let d = &self.desc;
        let t0 = Instant::now();
        self.emitter.emit(&mut self.density, &mut self.temperature, &mut self.vel, ambient, t_secs, dt);
        advect_velocity(&self.vel, dt, &mut self.vel_next);
        let [nd, nt] = &mut self.next;
        let [hd, ht] = &mut self.hat;
        let traces = self.vorticity.cell_scratch();
        advect_scalars([&self.density, &self.temperature], &self.vel, dt, d.advection, [nd, nt], [hd, ht], traces);
        std::mem::swap(&mut self.density, nd);
        std::mem::swap(&mut self.temperature, nt);
        let t1 = Instant::now();
        forces::dissipate(
            &mut self.density,
            &mut self.temperature,
            d.density_dissipation as f32,
            d.temperature_dissipation as f32,
            ambient,
            dt,
        );
        std::mem::swap(&mut self.vel, &mut self.vel_next);
        let (alpha, beta) = (d.buoyancy_alpha as f32, d.buoyancy_beta as f32);
        forces::buoyancy(&mut self.vel, &self.density, &self.temperature, alpha, beta, ambient, dt);
        forces::vorticity_confinement(&mut self.vel, d.vorticity as f32, dt, &mut self.vorticity);
        self.vel.enforce_walls(d.boundary);
        let t2 = Instant::now();
        let projection = self.pressure.project(&mut self.vel, d.tolerance as f32, d.max_iterations);
        let t3 = Instant::now();
        self.steps += 1;
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        StepStats { advect_ms: ms(t0, t1), forces_ms: ms(t1, t2), project_ms: ms(t2, t3), projection }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{SMOKE_BYTES_PER_CELL, SmokeBoundary, SmokeDesc};
    use glam::Vec3;

    fn desc(res: u32) -> SmokeDesc {
        SmokeDesc { resolution: [res; 3], ..SmokeDesc::default() }
    }

    fn solver(d: &SmokeDesc) -> Smoke {
        Smoke::new(d, Vec3::splat(-1.0), Vec3::splat(1.0)).unwrap()
    }

    /// Density-weighted mean height (cell rows) and the total density.
    fn height_and_mass(s: &Smoke) -> (f64, f64) {
        let [nx, ny, nz] = s.res;
        let (mut m, mut y) = (0f64, 0f64);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let d = f64::from(s.density()[i + nx * (j + ny * k)]);
                    m += d;
                    y += d * (j as f64 + 0.5);
                }
            }
        }
        (y / m, m)
    }

    /// A puff of smoke, hot or at ambient, in the lower middle, no emitter.
    fn puff(hot: bool) -> Smoke {
        let mut d = desc(32);
        d.emitter.density_rate = 0.0;
        d.emitter.temperature_k = 0.0;
        d.boundary = SmokeBoundary::Closed;
        d.density_dissipation = 0.0;
        d.temperature_dissipation = 0.0;
        let mut s = solver(&d);
        let (den, temp) = s.fields_mut();
        for k in 12..20 {
            for j in 6..14 {
                for i in 12..20 {
                    let o = i + 32 * (j + 32 * k);
                    den[o] = 1.0;
                    if hot {
                        temp[o] = 1200.0;
                    }
                }
            }
        }
        s
    }

    #[test]
    fn buoyancy_lifts_hot_smoke() {
        let (mut hot, mut cold) = (puff(true), puff(false));
        let (y0, _) = height_and_mass(&hot);
        for _ in 0..12 {
            hot.step();
            cold.step();
        }
        let (y_hot, _) = height_and_mass(&hot);
        let (y_cold, _) = height_and_mass(&cold);
        // 0.5 s at beta (T - T_amb) = 1.8 units/s^2 would lift a free parcel
        // 0.225 units (3.6 cells); the fluid the puff pushes aside slows it (the
        // projection), so a rise of more than one cell is the bar (measured 1.2).
        // Cool smoke (alpha > 0) sinks.
        assert!(y_hot > y0 + 1.0, "hot smoke centre {y0} -> {y_hot} cells");
        assert!(y_cold < y0, "cool smoke centre {y0} -> {y_cold} cells");
    }

    #[test]
    fn a_rising_puff_keeps_its_mass_within_the_stated_fraction() {
        // The whole solver on a hot puff: no sources, no dissipation, walls all
        // round, 24 steps (1 s). Advection is not conservative (see advect's
        // test); the puff's sharp edges and the buoyant flow through it cost
        // more (measured: semi-Lagrangian -7.7 %, MacCormack -4.6 %). 10 % is the
        // stated bound.
        for mode in [crate::scene::SmokeAdvection::SemiLagrangian, crate::scene::SmokeAdvection::MacCormack] {
            let mut s = puff(true);
            s.desc.advection = mode;
            let (_, m0) = height_and_mass(&s);
            for _ in 0..24 {
                s.step();
            }
            let (_, m1) = height_and_mass(&s);
            let change = (m1 - m0) / m0;
            assert!(change.abs() < 0.10, "{mode:?}: mass {m0} -> {m1} ({:.2} %)", 100.0 * change);
        }
    }

    #[test]
    fn steps_meet_the_tolerance() {
        let mut s = solver(&desc(32));
        for _ in 0..10 {
            let st = s.step();
            let p = st.projection;
            assert!(p.relative_divergence < 1e-3, "{st:?}");
            assert!(p.iterations < s.desc.max_iterations, "{st:?}");
        }
        let (_, mass) = height_and_mass(&s);
        assert!(mass > 0.0, "the emitter emits");
    }

    #[test]
    fn bit_identical_on_one_and_four_threads() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut d = desc(24);
                d.emitter.velocity = [0.1, 0.5, 0.0];
                let mut s = solver(&d);
                for _ in 0..6 {
                    s.step();
                }
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let vel: Vec<u32> = s.vel.c.iter().flat_map(|c| bits(&c.data)).collect();
                (bits(s.density()), bits(s.temperature()), vel, bits(&s.pressure.q))
            })
        };
        let (one, four) = (run(1), run(4));
        assert!(one.0.iter().any(|&b| b != 0), "some smoke");
        assert!(one == four, "fields differ between 1 and 4 threads");
    }

    #[test]
    fn bytes_per_cell_within_the_stated_bound() {
        for res in [4, 17, 64] {
            let s = solver(&desc(res));
            let per_cell = s.bytes() as u64 / u64::from(res).pow(3);
            assert!(per_cell <= SMOKE_BYTES_PER_CELL, "{res}^3: {per_cell} bytes a cell");
        }
    }

    #[test]
    fn grids_sit_in_the_box() {
        let mut s = solver(&desc(16));
        s.step();
        let g = s.density_grid().unwrap();
        assert_eq!(g.resolution(), glam::UVec3::splat(16));
        let t = s.temperature_grid().unwrap();
        assert!(t.max_value() >= 300.0);
        assert_eq!(s.velocity_at_centres().len(), 16 * 16 * 16);
    }
}
