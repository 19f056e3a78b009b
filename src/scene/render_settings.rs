//! `[render]`: the integrator's settings as the scene file writes them
//! (unvalidated; [`crate::RenderScene::build`] checks each, naming its key),
//! with the default of every key.

use super::{FreeFlight, IntegratorKind, March, Quadrature, SamplerKind, Termination, Tonemap, TransmittanceEstimator};
use serde::{Deserialize, Serialize};

/// `[render]`: integrator settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderSettings {
    /// Subsegments per camera ray; default 64.
    pub steps: u32,
    /// If set, subsegments of at most this length (scene units) instead of `steps`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_length: Option<f64>,
    /// Subsegments per light ray where the light transmittance is marched; default 16.
    pub light_steps: u32,
    /// Sample at a uniformly random point of each subsegment (else its middle); default true.
    pub jitter: bool,
    /// Send each frame's ray through a random point of the pixel (else its centre); default true.
    pub pixel_jitter: bool,
    /// `"forward"` (default) or `"backward"`.
    pub march: March,
    /// `"riemann"` or `"energy_conserving"` (default).
    pub quadrature: Quadrature,
    /// `"none"` (default), `"cutoff"` or `"roulette"`.
    pub termination: Termination,
    /// Transmittance below which termination acts, in [0, 1]; default 0.001.
    pub roulette_threshold: f64,
    /// Roulette survives with probability 1/d and scales by d, d >= 1; default 2.
    pub roulette_d: f64,
    /// Seed of the random numbers; default 0.
    pub seed: u32,
    /// How each pixel's random numbers relate across frames and pixels:
    /// `"independent"` (white noise), `"sobol"` (default) or `"blue_noise"`
    /// (see `rng.rs`).
    pub sampler: SamplerKind,
    /// Ray marcher: skip the subsegments that lie wholly in majorant-grid cells
    /// whose density bound is 0 (the same image, fewer lookups); default true.
    pub skip_empty: bool,
    /// Bake a procedural density into a grid of this many cells along the longest
    /// axis of the volume's bounds before rendering (0: evaluate noise directly).
    pub bake_density: u32,
    /// Bake the optical depth toward the light into a grid of this resolution
    /// (0: march `light_steps` per sample, unless `auto_bake` chooses a bake).
    /// Only for heterogeneous media.
    pub bake_light: u32,
    /// The ray marcher bakes an OpenVDB density by itself: a dense copy of the
    /// grid and, where `bake_light` is 0, the light depth at a resolution from
    /// the grid's voxels (`render_scene::auto_bake`); default true. False
    /// marches the sparse grid and the light as the keys say.
    pub auto_bake: bool,
    /// `"ray_march"` (default) or `"volpath"`.
    pub integrator: IntegratorKind,
    /// Scattering events per path (volpath): 0 emission and background only, 1
    /// single scattering; default 64. Signed so that a negative value is refused
    /// with the key named rather than by the parser.
    pub max_bounces: i64,
    /// Shadow-ray transmittance estimator of volpath; default `"ratio"`.
    pub transmittance: TransmittanceEstimator,
    /// Free-flight sampling of volpath's path segments: `"delta"` (default) or
    /// `"decomposition"` (the same image in expectation, fewer lookups where the
    /// minorant is high).
    pub free_flight: FreeFlight,
    /// Ray marcher: octaves of Wrenninge's multiple-scattering approximation,
    /// 1 (default: single scattering) to `limits::MAX_OCTAVES`. Signed so that
    /// a negative value is refused with the key named.
    pub octaves: i64,
    /// Octave i scales sigma_s by `octave_a`^i, in (0, 1]; default fitted
    /// against volpath (`integrator::ray_march::octaves`).
    pub octave_a: f64,
    /// Octave i scales the extinction toward the light by `octave_b`^i, in (0, 1].
    pub octave_b: f64,
    /// Octave i scales g by `octave_c`^i, in (0, 1].
    pub octave_c: f64,
    /// Majorant grid cells along the volume's longest axis (volpath); default 32.
    pub majorant_res: i64,
    /// Multiplies every majorant (>= 1): a looser bound, the same image, more null
    /// collisions. A teaching and testing knob; default 1.
    pub majorant_scale: f64,
    /// Motion blur: the shutter's length as a fraction of a frame, in [0, 1],
    /// centred on the frame; each camera sample reads the medium moved back
    /// along the density file's `velocity` grid to its time. Default 0: none
    /// (no velocity is read, the image is unchanged).
    #[serde(skip_serializing_if = "is_zero")]
    pub shutter: f64,
    /// What the velocity grid's values are multiplied by to be the file's
    /// world units per second (before the density's placement turns and
    /// scales them). Default 1: the file stores world units per second, as
    /// `volscope simulate`, Houdini and EmberGen do; a Blender (Mantaflow)
    /// cache stores cells per Mantaflow time unit, 2.5 * voxel size * its
    /// domain's time scale (docs/vdb.md), which opening such a file sets.
    #[serde(skip_serializing_if = "is_one")]
    pub velocity_scale: f64,
    /// The old name of `display.exposure`, still read (and moved there when
    /// the scene is loaded, so it is `None` in every loaded scene).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exposure: Option<f64>,
    /// The old name of `display.tonemap`, still read (see `exposure`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tonemap: Option<Tonemap>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            steps: 64,
            step_length: None,
            light_steps: 16,
            jitter: true,
            pixel_jitter: true,
            march: March::Forward,
            quadrature: Quadrature::EnergyConserving,
            termination: Termination::None,
            roulette_threshold: 0.001,
            roulette_d: 2.0,
            seed: 0,
            sampler: SamplerKind::default(),
            skip_empty: true,
            bake_density: 0,
            bake_light: 0,
            auto_bake: true,
            integrator: IntegratorKind::RayMarch,
            max_bounces: 64,
            transmittance: TransmittanceEstimator::Ratio,
            free_flight: FreeFlight::Delta,
            octaves: 1,
            octave_a: crate::integrator::ray_march::octaves::DEFAULT_A,
            octave_b: crate::integrator::ray_march::octaves::DEFAULT_B,
            octave_c: crate::integrator::ray_march::octaves::DEFAULT_C,
            majorant_res: 32,
            majorant_scale: 1.0,
            shutter: 0.0,
            velocity_scale: 1.0,
            exposure: None,
            tonemap: None,
        }
    }
}

/// For `skip_serializing_if`: a key at its default 0 is left out of saved scenes.
impl RenderSettings {
    /// Whether the shutter is open (motion blur), decided in f32 as the
    /// renderer decides it: a shutter that rounds to 0 there is none, and the
    /// bakes are made as without one.
    pub fn has_shutter(&self) -> bool {
        self.shutter as f32 > 0.0
    }
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
