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
//!   `exp(-sigma_t s)` over the subsegment, evaluated as `dx (1 - x/2 + x^2/6 -
//!   x^3/24)` for optical thickness x < 0.03, where `1 - exp(-x)` would cancel, and
//!   as `dx` exactly when sigma_t = 0.
//!
//! Forward marching carries T from t0; backward marching composites from t1 as
//! `L = L * att + w S`, which is the same sum in the other order (so the same image
//! for the same samples, up to rounding). Termination (forward only): below the
//! threshold a cut-off stops and treats the rest as opaque (biased: dark by
//! what lies behind), roulette survives with probability 1/d and
//! multiplies T by d (unbiased).
//!
//! With a directional light the phase value depends only on the ray, so it is
//! evaluated once per ray. The loop is generic over the density field, the light
//! transmittance strategy and whether the medium scatters or emits, so each scene
//! runs code with exactly the work it needs; [`trace_general`] is the unspecialised
//! reference that benchmarks and tests compare against.

use crate::camera::Ray;
use crate::density::{ConstantDensity, Density, DensityField, Grid};
use crate::phase::henyey_greenstein;
use crate::render_scene::{IntegratorSettings, RenderScene};
use crate::rng::{PixelSampler, STREAM_CAMERA, STREAM_LIGHT_BASE, STREAM_ROULETTE};
use crate::scene::{March, Quadrature, Termination};
use crate::shape::Shape;
use glam::Vec3;

/// Densities are clamped to this before use: any larger value is already opaque
/// over 1e-20 units, and the clamp keeps d * sigma (sigma <= 1e12) finite in f32.
pub const MAX_DENSITY: f32 = 1e24;

/// Optical thickness below which the energy-conserving weight uses its series.
/// At x = 0.03 the series' truncation error is x^4/120 = 7e-9 relative, and the
/// direct form's cancellation error is 6e-8 / 0.03 = 2e-6 relative.
const SERIES_BELOW: f32 = 0.03;

/// `(1 - exp(-s dx)) / s`, finite for every s >= 0.
#[inline]
fn ec_weight_1(s: f32, dx: f32) -> f32 {
    let x = s * dx;
    if x < SERIES_BELOW { dx * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0)))) } else { (1.0 - (-x).exp()) / s }
}

/// Per-channel `(1 - exp(-sigma_t dx)) / sigma_t`, finite for every sigma_t >= 0.
/// A grey sigma_t (the common case) costs one evaluation instead of three.
#[inline]
pub fn energy_conserving_weight(sigma_t: Vec3, dx: f32) -> Vec3 {
    if sigma_t.x == sigma_t.y && sigma_t.y == sigma_t.z {
        return Vec3::splat(ec_weight_1(sigma_t.x, dx));
    }
    Vec3::new(ec_weight_1(sigma_t.x, dx), ec_weight_1(sigma_t.y, dx), ec_weight_1(sigma_t.z, dx))
}

/// Per-channel exp(-v); one exp for a grey v.
#[inline]
fn exp_neg(v: Vec3) -> Vec3 {
    if v.x == v.y && v.y == v.z {
        return Vec3::splat((-v.x).exp());
    }
    Vec3::new((-v.x).exp(), (-v.y).exp(), (-v.z).exp())
}

/// How the transmittance from a sample point toward the light is obtained.
pub trait LightTransmittance: Sync {
    /// T_light at `p` for camera step `step` (which picks the jitter stream).
    fn transmittance(&self, p: Vec3, step: u32, sampler: &PixelSampler) -> Vec3;
}

/// Homogeneous medium: exp(-sigma_t * chord) in closed form.
pub struct ClosedFormLight {
    /// d * sigma_t.
    pub sigma_t: Vec3,
    /// The volume.
    pub shape: Shape,
    /// Toward the light.
    pub dir: Vec3,
}

impl LightTransmittance for ClosedFormLight {
    #[inline]
    fn transmittance(&self, p: Vec3, _step: u32, _s: &PixelSampler) -> Vec3 {
        exp_neg(self.sigma_t * self.shape.exit_distance(p, self.dir))
    }
}

/// Heterogeneous medium: march `steps` samples (jittered or midpoint) to the exit.
pub struct MarchedLight<'a, D: ?Sized> {
    /// The density field.
    pub density: &'a D,
    /// sigma_t at density 1.
    pub sigma_t: Vec3,
    /// The volume.
    pub shape: Shape,
    /// Toward the light.
    pub dir: Vec3,
    /// Light subsegments.
    pub steps: u32,
    /// Jittered light samples.
    pub jitter: bool,
}

impl<D: DensityField + ?Sized> LightTransmittance for MarchedLight<'_, D> {
    #[inline]
    fn transmittance(&self, p: Vec3, step: u32, sampler: &PixelSampler) -> Vec3 {
        let ray = Ray { origin: p, dir: self.dir };
        let Some((t0, t1)) = self.shape.intersect(&ray) else {
            return Vec3::ONE;
        };
        let dl = (t1 - t0) / self.steps as f32;
        let stream = sampler.stream(STREAM_LIGHT_BASE.wrapping_add(step));
        let mut depth = 0.0f32;
        for j in 0..self.steps {
            let u = if self.jitter { stream.get(j) } else { 0.5 };
            depth += self.density.density(ray.at(t0 + (j as f32 + u) * dl)).min(MAX_DENSITY);
        }
        // depth * dl <= 1e6 steps * 1e24 * 1e6 units: finite; times sigma <= 1e12 may
        // overflow to +inf, which exp maps to 0. Clamping first keeps 0 * inf away.
        exp_neg(self.sigma_t * (depth * dl).min(MAX_DENSITY))
    }
}

/// Baked optical depth toward the light, looked up trilinearly.
pub struct CachedLight<'a> {
    /// Optical depth per unit sigma_t.
    pub depth: &'a Grid,
    /// sigma_t at density 1.
    pub sigma_t: Vec3,
}

impl LightTransmittance for CachedLight<'_> {
    #[inline]
    fn transmittance(&self, p: Vec3, _step: u32, _s: &PixelSampler) -> Vec3 {
        exp_neg(self.sigma_t * self.depth.lookup(p))
    }
}

/// No scattering: never called.
pub struct NoLight;

impl LightTransmittance for NoLight {
    #[inline]
    fn transmittance(&self, _p: Vec3, _step: u32, _s: &PixelSampler) -> Vec3 {
        Vec3::ONE
    }
}

/// One camera-ray sample as the marcher computed it, for the ray probe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleRecord {
    /// Subsegment index (0 nearest the eye).
    pub index: u32,
    /// Ray parameter of the sample.
    pub t: f32,
    /// Density at the sample.
    pub density: f32,
    /// exp(-sigma_t dx) of the subsegment.
    pub attenuation: Vec3,
    /// w * S: the subsegment's source times its quadrature weight.
    pub weighted_source: Vec3,
    /// Transmittance toward the light (1 where nothing scatters).
    pub light_transmittance: Vec3,
}

/// Receives each sample of a march; `()` receives nothing and costs nothing.
pub trait MarchObserver {
    /// Called once per sample, in marching order.
    fn sample(&mut self, record: &SampleRecord);
}

impl MarchObserver for () {
    #[inline(always)]
    fn sample(&mut self, _record: &SampleRecord) {}
}

impl MarchObserver for Vec<SampleRecord> {
    fn sample(&mut self, record: &SampleRecord) {
        self.push(*record);
    }
}

/// What one marching kernel needs.
pub struct Kernel<'a, D: ?Sized, L> {
    /// Density field.
    pub density: &'a D,
    /// Light transmittance strategy.
    pub light: L,
    /// Absorption at density 1.
    pub sigma_a: Vec3,
    /// Scattering at density 1.
    pub sigma_s: Vec3,
    /// Extinction at density 1.
    pub sigma_t: Vec3,
    /// Emitted radiance.
    pub emission: Vec3,
    /// Integrator settings.
    pub settings: &'a IntegratorSettings,
}

/// Result of marching one ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchResult {
    /// In-scattered plus emitted radiance.
    pub radiance: Vec3,
    /// Transmittance from t0 to t1 (after any roulette weighting).
    pub transmittance: Vec3,
}

impl<D: DensityField + ?Sized, L: LightTransmittance> Kernel<'_, D, L> {
    /// Marches [t0, t1]. `phase_irradiance` is phase(cos) * E for this ray.
    #[inline]
    pub fn march<const SCATTER: bool, const EMIT: bool>(
        &self,
        ray: &Ray,
        t0: f32,
        t1: f32,
        phase_irradiance: Vec3,
        sampler: &PixelSampler,
    ) -> MarchResult {
        self.march_observed::<SCATTER, EMIT, ()>(ray, t0, t1, phase_irradiance, sampler, &mut ())
    }

    /// [`Self::march`], reporting every sample to `observer`.
    #[inline]
    pub fn march_observed<const SCATTER: bool, const EMIT: bool, O: MarchObserver>(
        &self,
        ray: &Ray,
        t0: f32,
        t1: f32,
        phase_irradiance: Vec3,
        sampler: &PixelSampler,
        observer: &mut O,
    ) -> MarchResult {
        let s = self.settings;
        let n = s.step_count(t1 - t0);
        let dx = (t1 - t0) / n as f32;
        let cam = sampler.stream(STREAM_CAMERA);
        // Density, attenuation and quadrature weight at density d.
        let factors = |d: f32| -> (Vec3, Vec3) {
            let sigma_t = self.sigma_t * d;
            let att = exp_neg(sigma_t * dx);
            let w = match s.quadrature {
                Quadrature::Riemann => att * dx,
                Quadrature::EnergyConserving => energy_conserving_weight(sigma_t, dx),
            };
            (att, w)
        };
        // A constant density has the same factors on every subsegment: once per ray.
        let (d0, att0, w0) = if D::CONSTANT {
            let d = self.density.density(ray.origin).min(MAX_DENSITY);
            let (a, w) = factors(d);
            (d, a, w)
        } else {
            (0.0, Vec3::ONE, Vec3::ZERO)
        };
        // Attenuation and weighted source w * S of subsegment i.
        let step = |i: u32| -> SampleRecord {
            let u = if s.jitter { cam.get(i) } else { 0.5 };
            let t = t0 + (i as f32 + u) * dx;
            let p = ray.at(t);
            let empty = SampleRecord {
                index: i,
                t,
                density: 0.0,
                attenuation: Vec3::ONE,
                weighted_source: Vec3::ZERO,
                light_transmittance: Vec3::ONE,
            };
            let (d, att, w) = if D::CONSTANT {
                (d0, att0, w0)
            } else {
                let d = self.density.density(p).min(MAX_DENSITY);
                if d <= 0.0 {
                    return empty;
                }
                let (a, w) = factors(d);
                (d, a, w)
            };
            if D::CONSTANT && d <= 0.0 {
                return empty;
            }
            let mut src = Vec3::ZERO;
            let mut light_t = Vec3::ONE;
            if SCATTER {
                light_t = self.light.transmittance(p, i, sampler);
                // (w * d sigma_s) <= 1 first, so huge coefficients never meet a
                // huge phase value in one product.
                src += (w * (self.sigma_s * d)) * phase_irradiance * light_t;
            }
            if EMIT {
                src += (w * (self.sigma_a * d)) * self.emission;
            }
            SampleRecord {
                index: i,
                t,
                density: d,
                attenuation: att,
                weighted_source: src,
                light_transmittance: light_t,
            }
        };

        let mut radiance = Vec3::ZERO;
        let mut transmittance = Vec3::ONE;
        match s.march {
            March::Forward => {
                let roulette = sampler.stream(STREAM_ROULETTE);
                for i in 0..n {
                    let r = step(i);
                    observer.sample(&r);
                    radiance += transmittance * r.weighted_source;
                    transmittance *= r.attenuation;
                    if s.termination != Termination::None && transmittance.max_element() < s.roulette_threshold {
                        if s.termination == Termination::Cutoff {
                            // Treat the rest of the ray as opaque: what lies behind
                            // (medium and background) is dropped, the bias roulette removes.
                            transmittance = Vec3::ZERO;
                            break;
                        }
                        // Survive with probability 1/d: u < 1/d, written as u * d < 1.
                        if roulette.get(i) * s.roulette_d < 1.0 {
                            transmittance *= s.roulette_d;
                        } else {
                            transmittance = Vec3::ZERO;
                            break;
                        }
                    }
                }
            }
            March::Backward => {
                for i in (0..n).rev() {
                    let r = step(i);
                    observer.sample(&r);
                    radiance = radiance * r.attenuation + r.weighted_source;
                    transmittance *= r.attenuation;
                }
            }
        }
        MarchResult { radiance, transmittance }
    }
}

/// Dispatches on (scatters, emits) for a kernel.
#[inline]
#[allow(clippy::too_many_arguments)] // the ray's whole state, passed straight through
fn run<D: DensityField + ?Sized, L: LightTransmittance>(
    k: &Kernel<D, L>,
    scatter: bool,
    emit: bool,
    ray: &Ray,
    t0: f32,
    t1: f32,
    pe: Vec3,
    sampler: &PixelSampler,
) -> MarchResult {
    match (scatter, emit) {
        (true, true) => k.march::<true, true>(ray, t0, t1, pe, sampler),
        (true, false) => k.march::<true, false>(ray, t0, t1, pe, sampler),
        (false, true) => k.march::<false, true>(ray, t0, t1, pe, sampler),
        (false, false) => k.march::<false, false>(ray, t0, t1, pe, sampler),
    }
}

/// Radiance arriving at the ray's origin: background through the volume plus
/// what the medium scatters and emits toward it. Runs the kernel specialised for
/// the scene's medium.
pub fn trace(scene: &RenderScene, ray: &Ray, sampler: &PixelSampler) -> Vec3 {
    let Some((t0, t1)) = scene.shape.intersect(ray) else {
        return scene.background;
    };
    let m = &scene.medium;
    let scatter = m.scatters();
    let emission = m.emission.unwrap_or(Vec3::ZERO);
    let emit = m.emission.is_some();
    let pe =
        if scatter { m.phase.eval(ray.dir.dot(scene.light.dir_to_light)) * scene.light.irradiance } else { Vec3::ZERO };
    let dir = scene.light.dir_to_light;
    let s = &scene.settings;
    macro_rules! kernel {
        ($density:expr, $light:expr) => {
            run(
                &Kernel {
                    density: $density,
                    light: $light,
                    sigma_a: m.sigma_a,
                    sigma_s: m.sigma_s,
                    sigma_t: m.sigma_t,
                    emission,
                    settings: s,
                },
                scatter,
                emit,
                ray,
                t0,
                t1,
                pe,
                sampler,
            )
        };
    }
    let r = match (&m.density, &scene.light_cache, scatter) {
        (Density::Constant(d), _, _) => {
            let light = ClosedFormLight { sigma_t: m.sigma_t * *d, shape: scene.shape, dir };
            kernel!(&ConstantDensity(*d), light)
        }
        (Density::Grid(g), _, false) => kernel!(g.as_ref(), NoLight),
        (Density::Noise(n), _, false) => kernel!(n.as_ref(), NoLight),
        (Density::Grid(g), Some(c), true) => kernel!(g.as_ref(), CachedLight { depth: c, sigma_t: m.sigma_t }),
        (Density::Noise(n), Some(c), true) => kernel!(n.as_ref(), CachedLight { depth: c, sigma_t: m.sigma_t }),
        (Density::Grid(g), None, true) => {
            let light = MarchedLight {
                density: g.as_ref(),
                sigma_t: m.sigma_t,
                shape: scene.shape,
                dir,
                steps: s.light_steps,
                jitter: s.jitter,
            };
            kernel!(g.as_ref(), light)
        }
        (Density::Noise(n), None, true) => {
            let light = MarchedLight {
                density: n.as_ref(),
                sigma_t: m.sigma_t,
                shape: scene.shape,
                dir,
                steps: s.light_steps,
                jitter: s.jitter,
            };
            kernel!(n.as_ref(), light)
        }
    };
    scene.background * r.transmittance + r.radiance
}

/// The unspecialised path: density looked up through the run-time enum, light
/// transmittance marched (or the scene's baked cache) even where a closed form exists, HG always evaluated, emission always added
/// (zero when absent). Same image as [`trace`] up to rounding; slower.
pub fn trace_general(scene: &RenderScene, ray: &Ray, sampler: &PixelSampler) -> Vec3 {
    trace_general_observed(scene, ray, sampler, &mut ())
}

/// [`trace_general`], reporting every camera-ray sample to `observer` (the ray probe).
pub fn trace_general_observed<O: MarchObserver>(
    scene: &RenderScene,
    ray: &Ray,
    sampler: &PixelSampler,
    observer: &mut O,
) -> Vec3 {
    let Some((t0, t1)) = scene.shape.intersect(ray) else { return scene.background };
    let m = &scene.medium;
    let s = &scene.settings;
    let pe = henyey_greenstein(m.g, ray.dir.dot(scene.light.dir_to_light)) * scene.light.irradiance;
    let light = GeneralLight {
        cache: scene.light_cache.as_deref().map(|depth| CachedLight { depth, sigma_t: m.sigma_t }),
        marched: MarchedLight {
            density: &m.density,
            sigma_t: m.sigma_t,
            shape: scene.shape,
            dir: scene.light.dir_to_light,
            steps: s.light_steps,
            jitter: s.jitter,
        },
    };
    let k = Kernel {
        density: &m.density,
        light,
        sigma_a: m.sigma_a,
        sigma_s: m.sigma_s,
        sigma_t: m.sigma_t,
        emission: m.emission.unwrap_or(Vec3::ZERO),
        settings: s,
    };
    let r = k.march_observed::<true, true, O>(ray, t0, t1, pe, sampler, observer);
    scene.background * r.transmittance + r.radiance
}

/// The general path's light: the scene's baked cache if it has one (a scene
/// choice, not a specialisation), else marched, even through a homogeneous medium.
struct GeneralLight<'a> {
    cache: Option<CachedLight<'a>>,
    marched: MarchedLight<'a, Density>,
}

impl LightTransmittance for GeneralLight<'_> {
    fn transmittance(&self, p: Vec3, step: u32, sampler: &PixelSampler) -> Vec3 {
        match &self.cache {
            Some(c) => c.transmittance(p, step, sampler),
            None => self.marched.transmittance(p, step, sampler),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_conserving_weight_is_continuous_and_has_the_right_limits() {
        let dx = 0.1;
        // sigma_t -> 0 gives dx; just either side of the series switch the two forms agree.
        assert_eq!(energy_conserving_weight(Vec3::ZERO, dx), Vec3::splat(dx));
        let s = SERIES_BELOW / dx;
        let a = energy_conserving_weight(Vec3::splat(s * 0.999_999), dx).x as f64;
        let b = energy_conserving_weight(Vec3::splat(s * 1.000_001), dx).x as f64;
        assert!((a - b).abs() / a < 1e-5, "{a} {b}");
        for sig in [1e-8f32, 1e-3, 1.0, 10.0, 1e6, 1e30] {
            let exact = (-(-(sig as f64) * dx as f64).exp_m1()) / sig as f64;
            let got = energy_conserving_weight(Vec3::splat(sig), dx).x as f64;
            assert!((got - exact).abs() / exact < 1e-5, "sigma {sig}: {got} vs {exact}");
        }
    }
}
