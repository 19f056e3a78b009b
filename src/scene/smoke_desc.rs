//! `medium.density = { kind = "smoke", ... }`: the keys of the smoke solver
//! ([`crate::smoke`]), their defaults and their validation.
//!
//! How it works: plain serde structs with a default for every key and
//! `deny_unknown_fields` (a misspelt key fails naming it); [`SmokeDesc::validate`]
//! checks every value against the range the solver handles and names the key,
//! e.g. `medium.density.resolution`. The smoke fills the volume's box
//! (`volume.shape = "box"`), whose corners `validate` takes to check the emitter.
//!
//! Memory: a cell costs at most [`SMOKE_BYTES_PER_CELL`] bytes (the solver's
//! fields, the pressure solve's vectors and multigrid levels, the vorticity
//! scratch; `Smoke::bytes` counts them), so the [`SMOKE_MAX_CELLS`] limit bounds a
//! solver at 2 GiB.

use crate::error::SceneError;
use serde::{Deserialize, Serialize};
use std::ops::RangeInclusive;

/// Cells per axis the solver accepts (4: the smallest grid with interior cells
/// and a multigrid level under it; 512 keeps one axis' index arithmetic small).
pub const SMOKE_RES: RangeInclusive<u32> = 4..=512;
/// Most cells of one solver (e.g. 256^3).
pub const SMOKE_MAX_CELLS: u64 = 1 << 24;
/// Upper bound of the bytes one cell costs (see the module doc).
pub const SMOKE_BYTES_PER_CELL: u64 = 128;

/// How the solver advects (see [`crate::smoke`]'s advection).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmokeAdvection {
    /// One RK2 back-trace and a trilinear lookup (stable, smears).
    SemiLagrangian,
    /// Semi-Lagrangian forward and back, the error estimate removed, clamped
    /// (sharper, twice the cost).
    #[default]
    MacCormack,
}

/// What the box's faces do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmokeBoundary {
    /// All six faces are walls: nothing leaves (mass stays in the box).
    Closed,
    /// The top (+y) face is open (smoke leaves through it), the others walls.
    #[default]
    OpenTop,
}

/// The emitter's region.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EmitterShape {
    /// A ball of `radius` around `center`.
    #[default]
    Sphere,
    /// The box from `min` to `max`.
    Box,
}

/// `medium.density.emitter`: where smoke and heat come in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EmitterDesc {
    /// `"sphere"` (default) or `"box"`.
    pub shape: EmitterShape,
    /// Sphere centre, world units; default (0, -0.7, 0).
    pub center: [f64; 3],
    /// Sphere radius, world units; default 0.2.
    pub radius: f64,
    /// Box corner, world units; default (-0.2, -0.95, -0.2).
    pub min: [f64; 3],
    /// Box corner, world units; default (0.2, -0.75, 0.2).
    pub max: [f64; 3],
    /// Density added per second where the noise is 1; default 4.
    pub density_rate: f64,
    /// Temperature the emitter heats to where the noise is 1, kelvin; default 1500.
    pub temperature_k: f64,
    /// Velocity imposed inside the emitter, world units per second; default 0
    /// (none imposed).
    pub velocity: [f64; 3],
    /// Spatial frequency of the emitter's noise, cycles per world unit; default 6.
    pub noise_frequency: f64,
}

impl Default for EmitterDesc {
    fn default() -> Self {
        Self {
            shape: EmitterShape::Sphere,
            center: [0.0, -0.7, 0.0],
            radius: 0.2,
            min: [-0.2, -0.95, -0.2],
            max: [0.2, -0.75, 0.2],
            density_rate: 4.0,
            temperature_k: 1500.0,
            velocity: [0.0; 3],
            noise_frequency: 6.0,
        }
    }
}

/// `medium.density = { kind = "smoke", ... }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmokeDesc {
    /// Cells per axis [x, y, z]; default [64, 64, 64].
    pub resolution: [u32; 3],
    /// Seconds per solver step; default 1/24.
    pub dt_secs: f64,
    /// Buoyancy's density weight alpha (world units per second^2 per density):
    /// smoke sinks by it; default 0.1.
    pub buoyancy_alpha: f64,
    /// Buoyancy's temperature weight beta (world units per second^2 per kelvin):
    /// heat rises by it; default 0.002.
    pub buoyancy_beta: f64,
    /// The temperature buoyancy is measured from, kelvin; default 300.
    pub ambient_temperature_k: f64,
    /// Vorticity confinement epsilon (dimensionless); default 0.3.
    pub vorticity: f64,
    /// Density decay rate, per second (>= 0); default 0.05.
    pub density_dissipation: f64,
    /// Temperature's relaxation rate toward the ambient, per second (>= 0); default 0.5.
    pub temperature_dissipation: f64,
    /// `"mac_cormack"` (default) or `"semi_lagrangian"`.
    pub advection: SmokeAdvection,
    /// `"open_top"` (default) or `"closed"`.
    pub boundary: SmokeBoundary,
    /// The emitter.
    pub emitter: EmitterDesc,
    /// Seed of the emitter's noise; default 0.
    pub seed: u32,
    /// The projection stops at this relative divergence (max |div u| * h / max |u|);
    /// default 1e-4.
    pub tolerance: f64,
    /// The projection's iteration cap; default 100.
    pub max_iterations: u32,
}

impl Default for SmokeDesc {
    fn default() -> Self {
        Self {
            resolution: [64, 64, 64],
            dt_secs: 1.0 / 24.0,
            buoyancy_alpha: 0.1,
            buoyancy_beta: 0.002,
            ambient_temperature_k: 300.0,
            vorticity: 0.3,
            density_dissipation: 0.05,
            temperature_dissipation: 0.5,
            advection: SmokeAdvection::MacCormack,
            boundary: SmokeBoundary::OpenTop,
            emitter: EmitterDesc::default(),
            seed: 0,
            tolerance: 1e-4,
            max_iterations: 100,
        }
    }
}

/// `v` if it lies in `range` (which excludes NaN), else an error naming `key`.
fn within(key: &str, v: f64, range: RangeInclusive<f64>) -> Result<f64, SceneError> {
    if range.contains(&v) {
        Ok(v)
    } else {
        Err(SceneError::invalid(key, v, format!("must be a number in [{}, {}]", range.start(), range.end())))
    }
}

/// Every component of `v` finite and within `limit` of 0.
fn point(key: &str, v: [f64; 3], limit: f64) -> Result<(), SceneError> {
    if v.iter().all(|c| (-limit..=limit).contains(c)) {
        Ok(())
    } else {
        Err(SceneError::invalid(key, v, format!("must be three finite numbers in [-{limit}, {limit}]")))
    }
}

/// Largest magnitude of a rate, a coefficient or a coordinate the solver takes
/// (far beyond any useful value, well inside f32).
const LIMIT: f64 = 1e6;

impl SmokeDesc {
    /// Cells of the grid (u64: cannot overflow for three u32 axes under the limit).
    pub fn cells(&self) -> u64 {
        self.resolution.iter().map(|&r| u64::from(r)).product()
    }

    /// Checks every key against the solver's ranges; `box_min`/`box_max` are the
    /// volume's corners (the emitter must reach into the box).
    pub fn validate(&self, box_min: [f64; 3], box_max: [f64; 3]) -> Result<(), SceneError> {
        const P: &str = "medium.density.";
        let key = |k: &str| format!("{P}{k}");
        if self.resolution.iter().any(|r| !SMOKE_RES.contains(r)) {
            let (lo, hi) = (SMOKE_RES.start(), SMOKE_RES.end());
            return Err(SceneError::invalid(&key("resolution"), self.resolution, format!("each axis in [{lo}, {hi}]")));
        }
        if self.cells() > SMOKE_MAX_CELLS {
            let bytes = self.cells() * SMOKE_BYTES_PER_CELL;
            return Err(SceneError::invalid(
                &key("resolution"),
                self.resolution,
                format!(
                    "{} cells is over the limit of {SMOKE_MAX_CELLS} (at {SMOKE_BYTES_PER_CELL} bytes a cell, {bytes} bytes)",
                    self.cells()
                ),
            ));
        }
        // 10 s a step: beyond it nothing of the box is left unmoved anyway.
        within(&key("dt_secs"), self.dt_secs, 1e-6..=10.0)?;
        within(&key("buoyancy_alpha"), self.buoyancy_alpha, -LIMIT..=LIMIT)?;
        within(&key("buoyancy_beta"), self.buoyancy_beta, -LIMIT..=LIMIT)?;
        within(&key("ambient_temperature_k"), self.ambient_temperature_k, 0.0..=LIMIT)?;
        within(&key("vorticity"), self.vorticity, 0.0..=LIMIT)?;
        within(&key("density_dissipation"), self.density_dissipation, 0.0..=LIMIT)?;
        within(&key("temperature_dissipation"), self.temperature_dissipation, 0.0..=LIMIT)?;
        // Below 1e-7 f32 rounding of the residual sets the floor, not the solver.
        within(&key("tolerance"), self.tolerance, 1e-7..=1.0)?;
        if !(1..=100_000).contains(&self.max_iterations) {
            return Err(SceneError::invalid(&key("max_iterations"), self.max_iterations, "must be in [1, 100000]"));
        }
        self.emitter.validate(box_min, box_max)
    }
}

impl EmitterDesc {
    /// The emitter's bounding box, world units.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match self.shape {
            EmitterShape::Sphere => (self.center.map(|c| c - self.radius), self.center.map(|c| c + self.radius)),
            EmitterShape::Box => (self.min, self.max),
        }
    }

    fn validate(&self, box_min: [f64; 3], box_max: [f64; 3]) -> Result<(), SceneError> {
        const P: &str = "medium.density.emitter.";
        let key = |k: &str| format!("{P}{k}");
        within(&key("density_rate"), self.density_rate, 0.0..=LIMIT)?;
        within(&key("temperature_k"), self.temperature_k, 0.0..=LIMIT)?;
        within(&key("noise_frequency"), self.noise_frequency, 0.0..=LIMIT)?;
        point(&key("velocity"), self.velocity, LIMIT)?;
        let where_key = match self.shape {
            EmitterShape::Sphere => {
                point(&key("center"), self.center, LIMIT)?;
                within(&key("radius"), self.radius, 1e-9..=LIMIT)?;
                key("center")
            }
            EmitterShape::Box => {
                point(&key("min"), self.min, LIMIT)?;
                point(&key("max"), self.max, LIMIT)?;
                if (0..3).any(|a| self.max[a] <= self.min[a]) {
                    return Err(SceneError::invalid(
                        &key("max"),
                        self.max,
                        format!("must exceed min = {:?}", self.min),
                    ));
                }
                key("min")
            }
        };
        let (lo, hi) = self.bounds();
        let overlaps = (0..3).all(|a| lo[a] < box_max[a] && hi[a] > box_min[a]);
        if !overlaps {
            return Err(SceneError::invalid(
                &where_key,
                (lo, hi),
                format!("the emitter lies outside the smoke's box {box_min:?} to {box_max:?}"),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::DensityDesc;

    #[derive(Deserialize)]
    struct W {
        density: DensityDesc,
    }

    const BOX: ([f64; 3], [f64; 3]) = ([-1.0; 3], [1.0; 3]);

    fn smoke(keys: &str) -> SmokeDesc {
        let w: W = toml::from_str(&format!("density = {{ kind = \"smoke\"{keys} }}")).unwrap();
        let DensityDesc::Smoke(s) = w.density else { panic!("{:?}", w.density) };
        s
    }

    fn refused(keys: &str) -> String {
        smoke(keys).validate(BOX.0, BOX.1).err().map(|e| e.to_string()).unwrap_or_default()
    }

    #[test]
    fn reads_keys_with_defaults() {
        let s = smoke(", resolution = [32, 48, 32], emitter = { shape = \"box\", temperature_k = 900 }");
        assert_eq!(s.resolution, [32, 48, 32]);
        assert_eq!(s.emitter.shape, EmitterShape::Box);
        assert_eq!(s.emitter.temperature_k, 900.0);
        assert_eq!(s.emitter.density_rate, 4.0);
        assert_eq!(s.tolerance, 1e-4);
        s.validate(BOX.0, BOX.1).unwrap();
        SmokeDesc::default().validate(BOX.0, BOX.1).unwrap();
    }

    #[test]
    fn unknown_keys_are_named() {
        let e = toml::from_str::<W>("density = { kind = \"smoke\", resolutoin = [8, 8, 8] }").err().unwrap();
        assert!(e.to_string().contains("resolutoin"), "{e}");
        let e = toml::from_str::<W>("density = { kind = \"smoke\", emitter = { raduis = 1 } }").err().unwrap();
        assert!(e.to_string().contains("raduis"), "{e}");
    }

    #[test]
    fn bad_values_are_refused_naming_the_key() {
        for (keys, key) in [
            (", resolution = [0, 64, 64]", "medium.density.resolution"),
            (", resolution = [513, 64, 64]", "medium.density.resolution"),
            (", resolution = [512, 512, 512]", "medium.density.resolution"),
            (", density_dissipation = -0.1", "medium.density.density_dissipation"),
            (", temperature_dissipation = -1", "medium.density.temperature_dissipation"),
            (", vorticity = nan", "medium.density.vorticity"),
            (", buoyancy_beta = inf", "medium.density.buoyancy_beta"),
            (", dt_secs = 0", "medium.density.dt_secs"),
            (", tolerance = nan", "medium.density.tolerance"),
            (", max_iterations = 0", "medium.density.max_iterations"),
            (", emitter = { center = [0, 5, 0] }", "medium.density.emitter.center"),
            (", emitter = { center = [nan, 0, 0] }", "medium.density.emitter.center"),
            (", emitter = { radius = -1 }", "medium.density.emitter.radius"),
            (", emitter = { shape = \"box\", min = [2, 2, 2], max = [3, 3, 3] }", "medium.density.emitter.min"),
            (", emitter = { shape = \"box\", min = [0, 0, 0], max = [0, 1, 1] }", "medium.density.emitter.max"),
            (", emitter = { velocity = [0, inf, 0] }", "medium.density.emitter.velocity"),
            (", emitter = { density_rate = -1 }", "medium.density.emitter.density_rate"),
        ] {
            let e = refused(keys);
            assert!(e.starts_with(&format!("{key} = ")), "{keys}: {e:?}");
        }
    }
}
