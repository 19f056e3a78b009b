//! The single-scattering ray marcher: the volume rendering equation with one
//! bounce toward a directional light, estimated along the camera ray between its
//! entry and exit points t0 and t1.
//!
//! How it works: [t0, t1] is cut into n equal subsegments; each gets one sample
//! (its middle, or a uniform point with jitter). At a sample x with density d:
//! sigma_t = d * (sigma_a + sigma_s), the subsegment's attenuation is
//! `att = exp(-sigma_t dx)` and its source is
//! `S = d sigma_s * phase * E * T_light(x) + d sigma_a * Le`. The subsegment adds
//! `T_before * w * S` where the weight w is
//! - Riemann (the lesson's sum): `att * dx`, i.e. the source times dx times the
//!   transmittance to the subsegment's far end;
//! - energy-conserving: `(1 - att) / sigma_t`, the exact integral of
//!   `exp(-sigma_t s)` over the subsegment (see [`quadrature`]).
//!
//! Forward marching carries T from t0; backward marching composites from t1 as
//! `L = L * att + w S`, which is the same sum in the other order (so the same image
//! for the same samples, up to rounding). Termination (forward only): below the
//! threshold a cut-off stops and treats the rest as opaque (biased: dark by what
//! lies behind), roulette survives with probability 1/d and multiplies T by d
//! (unbiased).
//!
//! What a scene needs is decided once, by [`super::KernelFeatures::for_scene`]:
//! [`trace`] (this file) turns the shared and the ray marcher's features into a
//! loop monomorphised for the density field, the light strategy and whether the
//! medium scatters or emits: the density field becomes a concrete type (a
//! constant folded into the coefficients, the noise, or the grid), the light
//! strategy the one the features name ([`NoLight`] where nothing scatters), and
//! (scatter, emit) const parameters of the loop. The phase value depends only on
//! the ray, so it is evaluated once per ray, by the phase function the kernel
//! takes ([`crate::medium::Medium::phase_for`]: isotropic costs no evaluation).
//! The GPU turns the same features into pipeline constants
//! (`gpu::pipeline_constants`).
//!
//! With `render.octaves` above 1 the source's light term is the sum of
//! Wrenninge's octaves of multiple scattering ([`octaves`]): one optical depth
//! toward the light per sample, exponentiated once per octave.
//!
//! The pieces, each in its own file: [`quadrature`] (the quadrature weights),
//! [`light`] (transmittance toward the light: closed form, marched, baked),
//! [`octaves`] (the multiple-scattering approximation),
//! [`march`] (the loop over subsegments) and [`skip`] (which subsegments
//! empty-space skipping may leave out, from the majorant grid).
//!
//! Names are the same in Rust and in `shaders/integrator/ray_march.wgsl` (the
//! quadrature, the light transmittance and the march, in that order), with the
//! pipeline constants in `shaders/integrator/features.wgsl` and `attenuation()`
//! in `shaders/medium/medium.wgsl`. WGSL has one namespace, so where a bare Rust
//! name would clash the module becomes a prefix (`trace` is `ray_march_trace()`,
//! beside volpath's `volpath_trace()`):
//!
//! | Rust | WGSL |
//! |---|---|
//! | [`march::Marcher`] (coefficients, settings) | `scene: SceneParams` |
//! | [`super::RayMarchFeatures`] (`light`, `termination`, `backward`, `energy_conserving`, `jitter`, `octaves`; `skip_empty` is CPU-only) | `LIGHT_KIND`, `TERMINATION`, `BACKWARD`, `ENERGY_CONSERVING`, `JITTER`, `OCTAVES` |
//! | [`march::MarchInputs`] (what every subsegment of one ray shares) | `MarchInputs` (`MarchInputs.ray`, `MarchInputs.t0`, `MarchInputs.dx`, `MarchInputs.phase_irradiance`, `MarchInputs.cam`; the sampler is `MarchInputs.pixel`, the roulette stream `MarchInputs.roulette`) |
//! | [`march::ConstantSubsegment`] (`density`, `factors`) | `MarchInputs.constant` (the factors; the density is `scene.density` clamped to `MAX_DENSITY`) |
//! | [`march::Marcher::subsegment`] | `subsegment()` |
//! | [`march::Subsegment`] | `Subsegment` (the WGSL struct keeps `Subsegment.attenuation` and `Subsegment.weighted_source`; the probe's extra fields are CPU-only) |
//! | [`quadrature::Factors`], [`quadrature::factors`] | `Factors`, `factors()` |
//! | [`quadrature::energy_conserving_weight`] and its `ec_weight_1` (`factors` calls `energy_conserving_weight_from`, which reuses the attenuation: the same bits) | `energy_conserving_weight()`, `ec_weight_1()` |
//! | [`march::MarchState`], `forward_step`, `backward_step` (which returns false when the ray is terminated) | `MarchState`, `forward_step()`, `backward_step()` (`MarchState.done`: terminated) |
//! | [`crate::medium::attenuation`] | `attenuation()` |
//! | [`light::LightTransmittance::depth`] ([`light::ClosedFormLight`], [`light::MarchedLight`], [`light::BakedLight`]) | `light_depth()` (`LIGHT_KIND_CLOSED_FORM`, `LIGHT_KIND_MARCHED`, `LIGHT_KIND_BAKED`) |
//! | [`light::LightTransmittance::transmittance`] | `light_transmittance()` |
//! | [`crate::density::optical_depth`] | the `LIGHT_KIND_MARCHED` loop of `light_depth()` and the loop of `env_depth()`, over `light_sample()` |
//! | `Marcher::env_depth`, [`march::EnvLight`] | `env_depth()` (and `env_transmittance()`, `env_direction()`), with `ENV` |
//! | [`octaves::Octaves`] (`a`, `b`, `c`; `count` is `RayMarchFeatures::octaves`) | `scene.octave_a`, `scene.octave_b`, `scene.octave_c` |
//! | [`octaves::OctaveSet::sun_weights`] (into `MarchInputs::octave_sun`) and `OctaveSet::env_weights` | `set_octave_weights()` (into the private `octave_sun` and `octave_env`) |
//! | [`octaves::octave_sum`] | `octave_sum()` |
//! | [`crate::render_scene::IntegratorSettings::step_count`] | `step_count()` |
//! | [`march::Marcher::march`] | the loops of `ray_march_trace()`, unrolled `UNROLL` times |
//! | [`trace`] | `ray_march_trace()` |

pub mod light;
pub mod march;
pub mod octaves;
pub mod quadrature;
pub mod skip;

use super::features::{LightKind, RayMarchFeatures, SharedFeatures};
use crate::camera::Ray;
use crate::density::{ConstantDensity, Density, DensityField};
use crate::medium::motion::Moved;
use crate::render_scene::RenderScene;
use crate::rng::PixelSampler;
use glam::Vec3;
use light::{BakedLight, ClosedFormLight, LightTransmittance, MarchedLight, NoLight};
use march::{EnvLight, MarchObserver, MarchResult, Marcher};

/// Radiance arriving at the ray's origin: background through the volume plus
/// what the medium scatters and emits toward it, by the kernel the features
/// name, reporting every camera-ray subsegment to `observer` (the ray probe).
pub fn trace<O: MarchObserver>(
    scene: &RenderScene,
    shared: &SharedFeatures,
    features: &RayMarchFeatures,
    ray: &Ray,
    sampler: &PixelSampler,
    observer: &mut O,
) -> Vec3 {
    let Some(hit) = scene.shape.intersect(ray) else {
        return scene.background;
    };
    let m = &scene.medium;
    let s = &scene.settings;
    let (f, sh) = (features, shared);
    let phase = m.phase_for(sh.hg);
    let phase_irradiance = if sh.scatter {
        phase.eval(ray.dir.dot(scene.light.dir_to_light)) * scene.light.irradiance
    } else {
        Vec3::ZERO
    };
    let dir = scene.light.dir_to_light;
    let skip = match (&m.majorant, f.skip_empty) {
        (crate::medium::Majorant::Grid(g), true) => Some(g.as_ref()),
        _ => None,
    };
    let env = sh.env.then_some(EnvLight { radiance: scene.background, shape: scene.shape });
    let octaves = if f.octaves > 1 {
        let env_radiance = env.map_or(Vec3::ZERO, |e| e.radiance);
        s.octaves.set(sh.hg.then(|| m.phase.g()), dir, scene.light.irradiance, env_radiance)
    } else {
        None
    };
    macro_rules! go {
        ($density:expr, $light:expr) => {
            run(
                &Marcher {
                    medium: m.view($density, phase, sh.emit),
                    light: $light,
                    settings: s,
                    features: *f,
                    env,
                    skip,
                    octaves,
                },
                sh,
                ray,
                hit,
                phase_irradiance,
                sampler,
                observer,
            )
        };
    }
    macro_rules! marched {
        ($density:expr) => {
            MarchedLight {
                density: $density,
                sigma_t: m.sigma_t,
                shape: scene.shape,
                dir,
                steps: s.light_steps,
                jitter: f.jitter,
            }
        };
    }
    let baked = scene.light_depth.as_deref().filter(|_| f.light == LightKind::Baked);
    if let (Some(motion), Density::Sparse(g)) = (&m.motion, &m.density) {
        // Motion blur: the sample's density at its time in the shutter (never
        // baked: a bake holds one time, `Scene::bakes`).
        let moved = Moved { density: g.as_ref(), velocity: &motion.velocity, dt_secs: motion.time(sampler) };
        let r = if sh.scatter { go!(&moved, marched!(&moved)) } else { go!(&moved, NoLight) };
        return scene.background * r.transmittance + r.radiance;
    }
    let r = match (&m.density, sh.scatter) {
        (Density::Constant(d), false) => go!(&ConstantDensity(*d), NoLight),
        (Density::Constant(d), true) => {
            let c = ConstantDensity(*d);
            if f.light == LightKind::ClosedForm {
                go!(&c, ClosedFormLight { sigma_t: m.sigma_t * *d, shape: scene.shape, dir })
            } else {
                go!(&c, marched!(&c))
            }
        }
        (Density::Grid(g), false) => go!(g.as_ref(), NoLight),
        (Density::Noise(n), false) => go!(n.as_ref(), NoLight),
        (Density::Grid(g), true) => match baked {
            Some(light_depth) => go!(g.as_ref(), BakedLight { light_depth, sigma_t: m.sigma_t }),
            None => go!(g.as_ref(), marched!(g.as_ref())),
        },
        (Density::Sparse(g), false) => go!(g.as_ref(), NoLight),
        (Density::Sparse(g), true) => match baked {
            Some(light_depth) => go!(g.as_ref(), BakedLight { light_depth, sigma_t: m.sigma_t }),
            None => go!(g.as_ref(), marched!(g.as_ref())),
        },
        (Density::Noise(n), true) => match baked {
            Some(light_depth) => go!(n.as_ref(), BakedLight { light_depth, sigma_t: m.sigma_t }),
            None => go!(n.as_ref(), marched!(n.as_ref())),
        },
    };
    scene.background * r.transmittance + r.radiance
}

/// Dispatches on (scatters, emits).
#[inline]
fn run<D: DensityField + ?Sized, L: LightTransmittance, O: MarchObserver>(
    marcher: &Marcher<D, L>,
    f: &SharedFeatures,
    ray: &Ray,
    hit: (f32, f32),
    pe: Vec3,
    sampler: &PixelSampler,
    observer: &mut O,
) -> MarchResult {
    match (f.scatter, f.emit) {
        (true, true) => marcher.march::<true, true, O>(ray, hit, pe, sampler, observer),
        (true, false) => marcher.march::<true, false, O>(ray, hit, pe, sampler, observer),
        (false, true) => marcher.march::<false, true, O>(ray, hit, pe, sampler, observer),
        (false, false) => marcher.march::<false, false, O>(ray, hit, pe, sampler, observer),
    }
}
