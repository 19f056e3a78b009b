//! Wrenninge's octave approximation of multiple scattering in the ray marcher
//! ("Art-directable multiple volumetric scattering"): the single-scattering
//! source summed over N octaves i = 0..N-1, octave i with sigma_s scaled by
//! a^i, the extinction toward the light scaled by b^i and g scaled by c^i.
//!
//! How it works: with tau the optical depth from a sample toward the light
//! (sigma_t times the density integral, per channel), octave i adds
//! `a^i p(g c^i, cos theta) E exp(-b^i tau)` to the light a sample scatters
//! toward the camera, where octave 0 is single scattering. The camera ray's
//! extinction is never scaled. So the light strategy gives tau once per sample
//! ([`super::light::LightTransmittance::depth`]) and [`octave_sum`] exponentiates
//! it N times; the phase values depend only on the ray, so
//! [`OctaveSet::sun_weights`] evaluates the N of them once per ray. With the
//! environment light (`background_lights`) the octaves scale its term too, by
//! a^i and b^i: its direction is drawn from the unscaled phase function (so
//! p / pdf = 1), and c does not enter it. With N = 1 the marcher never comes
//! here ([`super::super::RayMarchFeatures::octaves`] is 1): today's kernel, the
//! same bits.
//!
//! The scene keys are `render.octaves` (1 to [`crate::limits::MAX_OCTAVES`]) and
//! `render.octave_a`, `render.octave_b`, `render.octave_c` in (0, 1], whose
//! defaults ([`DEFAULT_A`], [`DEFAULT_B`], [`DEFAULT_C`]) were fitted against
//! volpath (`volscope bench --octave-fit`, docs/benchmarks.md "Octave
//! preview"). Volpath refuses `render.octaves` above 1: it scatters as often as
//! light does, and an approximation on top of it would count orders twice.

use crate::error::SceneError;
use crate::limits::MAX_OCTAVES;
use crate::medium::attenuation;
use crate::medium::phase::henyey_greenstein;
use crate::scene::{IntegratorKind, Scene};
use glam::Vec3;

/// The constants fitted against volpath per octave count: (N, a, b, c), the
/// joint best of `volscope bench --octave-fit` over ms_cloud, vdb_plume and
/// backlit_cloud (docs/benchmarks.md "Octave preview").
pub const FITTED: [(u32, f64, f64, f64); 3] = [(2, 0.9, 0.1, 0.7), (3, 0.55, 0.1, 0.8), (4, 0.5, 0.1, 0.8)];
/// Which of [`FITTED`] the preview uses: 4 octaves, the least joint error
/// (31.2 % against 32.0 % with 3), for one more exponential per sample.
const PREVIEW: usize = 2;
/// The octave count the preview uses ([`octave_preview_of`]; the scene's
/// default is 1, single scattering).
pub const FITTED_COUNT: u32 = FITTED[PREVIEW].0;
/// The default a (sigma_s scale per octave): the fitted one of [`FITTED_COUNT`].
pub const DEFAULT_A: f64 = FITTED[PREVIEW].1;
/// The default b (extinction toward the light, scale per octave).
pub const DEFAULT_B: f64 = FITTED[PREVIEW].2;
/// The default c (g scale per octave).
pub const DEFAULT_C: f64 = FITTED[PREVIEW].3;

/// The light bake the octave preview uses where the scene has none: the
/// marched light is most of a ray-march frame, and the bake's optical depth
/// per unit extinction does not change when sigma_a, sigma_s or g do.
pub const PREVIEW_BAKE_LIGHT: u32 = 64;

/// The noise-free preview of `scene` while a control is held: the same
/// camera, medium, light and background, rendered by the ray marcher with the
/// fitted octaves ([`FITTED_COUNT`], [`DEFAULT_A`], [`DEFAULT_B`],
/// [`DEFAULT_C`]) and a light bake ([`PREVIEW_BAKE_LIGHT`]) where the scene
/// marches its light.
pub fn octave_preview_of(scene: &Scene) -> Scene {
    let mut p = scene.clone();
    let r = &mut p.render;
    r.integrator = IntegratorKind::RayMarch;
    r.octaves = FITTED_COUNT as i64;
    (r.octave_a, r.octave_b, r.octave_c) = (DEFAULT_A, DEFAULT_B, DEFAULT_C);
    if r.bake_light == 0 {
        r.bake_light = PREVIEW_BAKE_LIGHT;
    }
    p
}

/// The octave settings of a scene (`render.octaves`, `render.octave_a/b/c`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Octaves {
    /// N, 1 to [`MAX_OCTAVES`]; 1 is single scattering.
    pub count: u32,
    /// sigma_s scale per octave, in (0, 1].
    pub a: f32,
    /// Scale per octave of the extinction toward the light, in (0, 1].
    pub b: f32,
    /// g scale per octave, in (0, 1].
    pub c: f32,
}

impl Octaves {
    /// The keys as a scene gives them, checked: each refusal names its key.
    pub fn from_keys(count: i64, a: f64, b: f64, c: f64, integrator: IntegratorKind) -> Result<Self, SceneError> {
        if !(1..=MAX_OCTAVES as i64).contains(&count) {
            return Err(SceneError::invalid(
                "render.octaves",
                count,
                format!("must be an integer in [1, {MAX_OCTAVES}] (1: single scattering)"),
            ));
        }
        if count > 1 && integrator == IntegratorKind::Volpath {
            return Err(SceneError::invalid(
                "render.octaves",
                count,
                "applies to the ray marcher only (volpath scatters light itself): use 1, or render.integrator = \"ray_march\"",
            ));
        }
        let unit = |key: &str, v: f64| {
            // (0, 1]: a scale of 0 would drop the octave (ask for fewer), one
            // above 1 would make the octaves grow without bound.
            if v > 0.0 && v <= 1.0 { Ok(v as f32) } else { Err(SceneError::invalid(key, v, "must lie in (0, 1]")) }
        };
        Ok(Self {
            count: count as u32,
            a: unit("render.octave_a", a)?,
            b: unit("render.octave_b", b)?,
            c: unit("render.octave_c", c)?,
        })
    }

    /// The octaves the marcher adds, for a medium of asymmetry `g` (`None`:
    /// isotropic) lit by `irradiance` from `dir_to_light` and, where the
    /// background lights the medium, by `env_radiance`; `None` for one octave.
    pub fn set(&self, g: Option<f32>, dir_to_light: Vec3, irradiance: Vec3, env_radiance: Vec3) -> Option<OctaveSet> {
        if self.count <= 1 {
            return None;
        }
        let (a_pow, b_pow, c_pow) = (powers(self.a), powers(self.b), powers(self.c));
        Some(OctaveSet {
            count: self.count as usize,
            a_pow,
            b_pow,
            g: g.map(|g| c_pow.map(|c| g * c)),
            dir_to_light,
            irradiance,
            env_weights: a_pow.map(|a| a * env_radiance),
        })
    }
}

/// x^0, x^1, ..., x^(MAX_OCTAVES - 1), by repeated products (the WGSL side
/// multiplies in the same order).
pub fn powers(x: f32) -> [f32; MAX_OCTAVES] {
    let mut p = [1.0; MAX_OCTAVES];
    for i in 1..MAX_OCTAVES {
        p[i] = p[i - 1] * x;
    }
    p
}

/// What the marcher needs of the octaves for one scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctaveSet {
    /// N (2 to [`MAX_OCTAVES`]).
    pub count: usize,
    /// a^i.
    pub a_pow: [f32; MAX_OCTAVES],
    /// b^i.
    pub b_pow: [f32; MAX_OCTAVES],
    /// g c^i per octave (`None`: isotropic, 1 / 4pi for every octave).
    pub g: Option<[f32; MAX_OCTAVES]>,
    /// Toward the light.
    pub dir_to_light: Vec3,
    /// The light's irradiance E.
    pub irradiance: Vec3,
    /// a^i times the environment's radiance (zero where it lights nothing).
    pub env_weights: [Vec3; MAX_OCTAVES],
}

impl OctaveSet {
    /// a^i p(g c^i, cos theta) E for the camera direction `ray_dir`: the
    /// octaves' phase values, once per ray.
    pub fn sun_weights(&self, ray_dir: Vec3) -> [Vec3; MAX_OCTAVES] {
        let cos = ray_dir.dot(self.dir_to_light);
        let mut w = [Vec3::ZERO; MAX_OCTAVES];
        for (i, wi) in w.iter_mut().enumerate().take(self.count) {
            let phase = self.g.map_or(crate::medium::phase::INV_4PI, |g| henyey_greenstein(g[i], cos));
            *wi = (self.a_pow[i] * phase) * self.irradiance;
        }
        w
    }
}

/// sum over the N octaves of `weights[i] * exp(-b^i depth)`: the light that
/// reaches a sample through optical depth `depth` (per channel), each octave
/// with its weight.
#[inline]
pub fn octave_sum(set: &OctaveSet, weights: &[Vec3; MAX_OCTAVES], depth: Vec3) -> Vec3 {
    let mut sum = Vec3::ZERO;
    for (w, b) in weights.iter().zip(&set.b_pow).take(set.count) {
        sum += *w * attenuation(*b * depth);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(n: i64, a: f64, b: f64, c: f64) -> Result<Octaves, SceneError> {
        Octaves::from_keys(n, a, b, c, IntegratorKind::RayMarch)
    }

    fn key_of(e: SceneError) -> String {
        match e {
            SceneError::Invalid { key, .. } => key,
            other => format!("{other:?}"),
        }
    }

    #[test]
    fn bad_octave_keys_are_refused_with_the_key_named() {
        for n in [0, -1, MAX_OCTAVES as i64 + 1, 1000] {
            assert_eq!(key_of(keys(n, 0.5, 0.5, 0.5).unwrap_err()), "render.octaves", "{n}");
        }
        for bad in [0.0, -0.1, 1.0001, f64::NAN, f64::INFINITY] {
            assert_eq!(key_of(keys(3, bad, 0.5, 0.5).unwrap_err()), "render.octave_a", "{bad}");
            assert_eq!(key_of(keys(3, 0.5, bad, 0.5).unwrap_err()), "render.octave_b", "{bad}");
            assert_eq!(key_of(keys(3, 0.5, 0.5, bad).unwrap_err()), "render.octave_c", "{bad}");
        }
        let volpath = Octaves::from_keys(2, 0.5, 0.5, 0.5, IntegratorKind::Volpath);
        assert_eq!(key_of(volpath.unwrap_err()), "render.octaves");
        // One octave is every integrator's default.
        assert!(Octaves::from_keys(1, 0.5, 0.5, 0.5, IntegratorKind::Volpath).is_ok());
        assert!(keys(MAX_OCTAVES as i64, 1.0, 1.0, 1.0).is_ok());
    }

    #[test]
    fn one_octave_adds_nothing_and_the_sum_counts_octaves() {
        let one = keys(1, 0.5, 0.5, 0.5).unwrap();
        assert!(one.set(Some(0.8), Vec3::Y, Vec3::ONE, Vec3::ZERO).is_none());
        // a = b = c = 1: every octave is octave 0, so N octaves are N times it.
        let depth = Vec3::new(0.3, 1.0, 2.5);
        let dir = Vec3::new(0.6, 0.5, -0.6).normalize();
        let ray = Vec3::new(0.0, 0.2, -1.0).normalize();
        let e = Vec3::new(4.0, 3.9, 3.7);
        let single = (henyey_greenstein(0.8, ray.dot(dir)) * e) * attenuation(depth);
        for n in 2..=MAX_OCTAVES as u32 {
            let s = keys(n as i64, 1.0, 1.0, 1.0).unwrap().set(Some(0.8), dir, e, Vec3::ZERO).unwrap();
            let sum = octave_sum(&s, &s.sun_weights(ray), depth);
            let want = single * n as f32;
            // f32 rounding of N additions: a few ulps.
            assert!(((sum - want).abs() / want).max_element() < 1e-6, "{n}: {sum} != {want}");
        }
    }

    #[test]
    fn powers_are_repeated_products() {
        let p = powers(0.5);
        assert_eq!(p[0], 1.0);
        assert_eq!(p[3], 0.125);
    }
}
