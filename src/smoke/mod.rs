//! A deterministic stable-fluids smoke solver (`medium.density = { kind = "smoke" }`):
//! the velocity, density and temperature of hot smoke in a box, stepped in time.
//!
//! How it works: the box (world `min` to `max`, +y up as in the scene
//! conventions) holds `res = [x, y, z]` cells of edges `h = (max - min) / res`.
//! Density and temperature (kelvin) sit at the cell centres (the conventions'
//! voxel centres, `min + (i + 0.5) h`); the velocity is staggered (MAC, [`mac`]):
//! each component on the faces normal to it, which makes the divergence and the
//! pressure gradient exact two-point differences and the projection clean. One
//! [`Smoke::step`] of `dt` seconds solves, in order (Stam 1999; Fedkiw, Stam and
//! Jensen 2001):
//!
//! 1. **emit** ([`emitter`]): density `+= rate * m * dt`, temperature up to the
//!    emitter's, m seeded Perlin noise;
//! 2. **advect** ([`advect`]): velocity, density and temperature carried along the
//!    old velocity, `d phi / dt + (u . grad) phi = 0`: the velocity by
//!    semi-Lagrangian steps, density and temperature by MacCormack (default) or
//!    semi-Lagrangian ones;
//! 3. **dissipate** ([`forces::dissipate`]): `d *= exp(-k_d dt)`,
//!    `T = T_amb + (T - T_amb) exp(-k_T dt)`;
//! 4. **forces** ([`forces`]): buoyancy `f = (-alpha d + beta (T - T_amb)) * up`
//!    and vorticity confinement `f = epsilon h (N x w)`, `u += dt f`;
//! 5. **project** ([`pressure`]): `u -= grad q` with `A q = -div u` solved by
//!    multigrid-preconditioned conjugate gradients (warm-started from the last
//!    step's q) to relative divergence `max |div u| * h_min / max |u|` <= the
//!    tolerance, the achieved value reported per step.
//!
//! Boundaries: `closed` (six walls: zero normal velocity, nothing leaves) or
//! `open_top` (the +y face open: pressure 0 beyond it, smoke leaves through it).
//! Advection lookups clamp to the edge samples.
//!
//! Determinism: every pass is a map over fixed z-slabs ([`field::slabs_mut`]),
//! each value a function of the previous state only; the sums of the pressure
//! solve are f64 partials per slab added in slab order. So the same scene and step
//! count give bit-identical fields on any number of rayon threads.
//!
//! Output for the renderer: [`Smoke::density_grid`] and
//! [`Smoke::temperature_grid`] ([`crate::density::Grid`]s in the box, cell
//! centres as its voxel centres), [`Smoke::velocity_at_centres`] (world units per
//! second, x fastest).

pub mod advect;
pub mod emitter;
pub mod field;
pub mod forces;
pub mod mac;
pub mod multigrid;
pub mod poisson;
pub mod pressure;
mod step;

pub use pressure::ProjectionStats;
pub use step::StepStats;

use crate::density::Grid;
use crate::error::SceneError;
use crate::scene::{SmokeBoundary, SmokeDesc};
use field::Field;
use glam::{UVec3, Vec3};
use mac::Mac;

/// The solver's state and buffers.
#[derive(Clone, Debug)]
pub struct Smoke {
    desc: SmokeDesc,
    min: Vec3,
    max: Vec3,
    res: [usize; 3],
    vel: Mac,
    /// Advected velocity (the next state's, before forces).
    vel_next: Mac,
    density: Field,
    temperature: Field,
    /// Advected density and temperature.
    next: [Field; 2],
    /// MacCormack's `phi_hat` of density and temperature.
    hat: [Field; 2],
    pressure: pressure::Pressure,
    vorticity: forces::VorticityScratch,
    emitter: emitter::Emitter,
    steps: u64,
}

impl Smoke {
    /// A solver at rest (no smoke, ambient temperature) for `desc` in the box
    /// `min`..`max`; `desc` is validated first.
    pub fn new(desc: &SmokeDesc, min: Vec3, max: Vec3) -> Result<Self, SceneError> {
        desc.validate(min.as_dvec3().to_array(), max.as_dvec3().to_array())?;
        if !(max.cmpgt(min).all() && min.is_finite() && max.is_finite()) {
            return Err(SceneError::invalid("volume.max", max, format!("must exceed volume.min = {min}")));
        }
        let res = desc.resolution.map(|r| r as usize);
        let hv = (max - min) / Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32);
        let h = hv.to_array();
        let ambient = desc.ambient_temperature_k as f32;
        let cells = res[0] * res[1] * res[2];
        Ok(Self {
            desc: desc.clone(),
            min,
            max,
            res,
            vel: Mac::new(res, h),
            vel_next: Mac::new(res, h),
            density: Field::cells(res, 0.0),
            temperature: Field::cells(res, ambient),
            next: [Field::cells(res, 0.0), Field::cells(res, ambient)],
            hat: [Field::cells(res, 0.0), Field::cells(res, ambient)],
            pressure: pressure::Pressure::new(res, h, desc.boundary == SmokeBoundary::OpenTop),
            vorticity: forces::VorticityScratch::new(cells),
            emitter: emitter::Emitter::new(desc.emitter.clone(), desc.seed, min.to_array(), h),
            steps: 0,
        })
    }

    /// The description it runs.
    pub fn desc(&self) -> &SmokeDesc {
        &self.desc
    }

    /// Steps taken since [`Smoke::new`].
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time, seconds.
    pub fn time_secs(&self) -> f64 {
        self.steps as f64 * self.desc.dt_secs
    }

    /// Cells per axis.
    pub fn resolution(&self) -> UVec3 {
        UVec3::new(self.res[0] as u32, self.res[1] as u32, self.res[2] as u32)
    }

    /// Bytes of all the solver's buffers (at most
    /// [`crate::scene::SMOKE_BYTES_PER_CELL`] a cell).
    pub fn bytes(&self) -> usize {
        let mac = |m: &Mac| m.c.iter().map(|f| f.data.len()).sum::<usize>();
        let floats = mac(&self.vel)
            + mac(&self.vel_next)
            + self.density.data.len()
            + self.temperature.data.len()
            + self.next.iter().chain(&self.hat).map(|f| f.data.len()).sum::<usize>()
            + self.pressure.floats()
            + self.vorticity.floats();
        floats * std::mem::size_of::<f32>()
    }

    /// Multigrid levels of the pressure solve.
    pub fn multigrid_levels(&self) -> usize {
        self.pressure.levels()
    }

    /// The cell-centred density, x fastest.
    pub fn density(&self) -> &[f32] {
        &self.density.data
    }

    /// The cell-centred temperature (kelvin), x fastest.
    pub fn temperature(&self) -> &[f32] {
        &self.temperature.data
    }

    /// The staggered velocity.
    pub fn velocity(&self) -> &Mac {
        &self.vel
    }

    /// Mutable velocity (tests and tools that set up a flow).
    pub fn velocity_mut(&mut self) -> &mut Mac {
        &mut self.vel
    }

    /// Mutable density and temperature (tests and tools that set up a state).
    pub fn fields_mut(&mut self) -> (&mut [f32], &mut [f32]) {
        (&mut self.density.data, &mut self.temperature.data)
    }

    /// The density as a grid filling the box (voxel centres = cell centres);
    /// `None` only for a box [`Smoke::new`] would have refused.
    pub fn density_grid(&self) -> Option<Grid> {
        Grid::new(self.resolution(), self.density.data.clone(), self.min, self.max)
    }

    /// The temperature (kelvin) as a grid filling the box, as [`Smoke::density_grid`].
    pub fn temperature_grid(&self) -> Option<Grid> {
        Grid::new(self.resolution(), self.temperature.data.clone(), self.min, self.max)
    }

    /// The velocity at the cell centres (world units per second), x fastest.
    pub fn velocity_at_centres(&self) -> Vec<[f32; 3]> {
        let [nx, ny, nz] = self.res;
        let mut out = vec![[0f32; 3]; nx * ny * nz];
        field::slabs_mut(&mut out, nx * ny, |k, s| {
            for j in 0..ny {
                for i in 0..nx {
                    s[i + nx * j] = self.vel.centre(i, j, k);
                }
            }
        });
        out
    }
}
