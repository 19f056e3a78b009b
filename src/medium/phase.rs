//! Phase functions: isotropic and Henyey-Greenstein, with the sign convention of
//! `scene-conventions.md`: `cos_theta = dot(ray_dir, dir_to_light)`, where
//! `ray_dir` points from the eye into the scene, so g > 0 (forward scattering)
//! brightens a view toward the light.
//!
//! How it works: HG is `(1 - g^2) / (4 pi (1 + g^2 - 2 g cos)^(3/2))`. The
//! denominator is computed as `(1 - g)^2 + 2 g (1 - cos)` for g >= 0 and
//! `(1 + g)^2 - 2 g (1 + cos)` for g < 0: both sums of non-negative terms, so at
//! |g| near 1 there is no cancellation and no zero or negative base. |g| = 1 is a
//! delta distribution that no finite function represents; scenes refuse it.

use glam::Vec3;
use std::f32::consts::PI;

/// 1 / (4 pi): the isotropic phase function's value.
pub const INV_4PI: f32 = 1.0 / (4.0 * PI);

/// A phase function chosen for a scene: isotropic needs no evaluation at all.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhaseFunction {
    /// 1 / (4 pi) everywhere.
    Isotropic,
    /// Henyey-Greenstein with asymmetry `g`, |g| < 1.
    HenyeyGreenstein {
        /// Mean cosine of the scattering angle.
        g: f32,
    },
}

impl PhaseFunction {
    /// The cheapest function equal to HG with this g (isotropic for g = 0).
    pub fn from_g(g: f32) -> Self {
        if g == 0.0 { Self::Isotropic } else { Self::HenyeyGreenstein { g } }
    }

    /// The asymmetry g, the mean cosine of the scattering angle (0 for isotropic).
    #[inline]
    pub fn g(&self) -> f32 {
        match *self {
            Self::Isotropic => 0.0,
            Self::HenyeyGreenstein { g } => g,
        }
    }

    /// Value for `cos_theta = dot(ray_dir, dir_to_light)`, per steradian.
    #[inline]
    pub fn eval(&self, cos_theta: f32) -> f32 {
        match *self {
            Self::Isotropic => INV_4PI,
            Self::HenyeyGreenstein { g } => henyey_greenstein(g, cos_theta),
        }
    }

    /// A direction `w` for a ray travelling along `ray_dir`, with density
    /// [`Self::pdf`] (the phase function itself: the sampler is exact, so a
    /// sampled direction's weight p / pdf is 1), from two uniform numbers in [0, 1).
    #[inline]
    pub fn sample(&self, ray_dir: Vec3, u1: f32, u2: f32) -> Vec3 {
        sample_henyey_greenstein(ray_dir, self.g(), u1, u2)
    }

    /// The density per steradian with which [`Self::sample`] returns `w` for a
    /// ray along `ray_dir`: the value at `cos_theta = dot(ray_dir, w)`.
    #[inline]
    pub fn pdf(&self, ray_dir: Vec3, w: Vec3) -> f32 {
        self.eval(ray_dir.dot(w))
    }
}

/// Henyey-Greenstein phase function; see the module docs for the stable form.
#[inline]
pub fn henyey_greenstein(g: f32, cos_theta: f32) -> f32 {
    let c = cos_theta.clamp(-1.0, 1.0);
    let denom = if g >= 0.0 {
        (1.0 - g) * (1.0 - g) + 2.0 * g * (1.0 - c)
    } else {
        (1.0 + g) * (1.0 + g) - 2.0 * g * (1.0 + c)
    };
    (1.0 - g * g) * INV_4PI / (denom * denom.sqrt())
}

/// Samples `dir_to_light`-style direction `w` for a given `ray_dir` with density
/// `henyey_greenstein(g, dot(ray_dir, w))`, from two uniform numbers in [0, 1).
/// (The single-scattering integrator evaluates rather than samples; this sampler
/// serves Monte Carlo estimators and is held to the evaluation by a chi-square test.)
pub fn sample_henyey_greenstein(ray_dir: Vec3, g: f32, u1: f32, u2: f32) -> Vec3 {
    let cos_theta = if g.abs() < 1e-3 {
        // Below |g| = 1e-3 the inversion below loses all precision; HG is within
        // 0.3% of isotropic there, and sampling isotropically is exact for g = 0.
        1.0 - 2.0 * u1
    } else {
        let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u1);
        ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
    };
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let phi = 2.0 * PI * u2;
    let (t, b) = ray_dir.any_orthonormal_pair();
    (t * (sin_theta * phi.cos()) + b * (sin_theta * phi.sin()) + ray_dir * cos_theta).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{PixelSampler, STREAM_CAMERA};
    use crate::stats::chi_square_critical;

    const GS: [f32; 5] = [-0.99, -0.5, 0.0, 0.5, 0.99];

    /// Integral over the sphere of `f(cos) * weight(cos)`, in f64, with the
    /// substitution 1 -/+ cos = e^y that resolves the peak of HG at |g| -> 1.
    fn sphere_integral(g: f32, weight: impl Fn(f64) -> f64) -> f64 {
        let n = 200_000;
        let (lo, hi) = ((1e-12f64).ln(), 2f64.ln());
        let h = (hi - lo) / n as f64;
        let mut sum = 0.0;
        for i in 0..n {
            let y = lo + (i as f64 + 0.5) * h;
            let x = y.exp();
            // Put the fine end of the grid where the peak is.
            let c = if g >= 0.0 { 1.0 - x } else { x - 1.0 };
            sum += henyey_greenstein(g, c as f32) as f64 * weight(c) * x * h;
        }
        2.0 * std::f64::consts::PI * sum
    }

    #[test]
    fn integrates_to_one() {
        for g in GS {
            let i = sphere_integral(g, |_| 1.0);
            assert!((i - 1.0).abs() < 2e-3, "g = {g}: integral {i}");
        }
    }

    #[test]
    fn mean_cosine_is_g() {
        for g in GS {
            let m = sphere_integral(g, |c| c);
            assert!((m - g as f64).abs() < 2e-3, "g = {g}: mean cosine {m}");
        }
    }

    #[test]
    fn reciprocal_and_rotation_invariant() {
        let a = Vec3::new(0.3, -0.2, 0.9).normalize();
        let b = Vec3::new(-0.5, 0.7, 0.1).normalize();
        for g in GS {
            // p(a -> b) = p(b -> a), and reversing both directions changes nothing.
            assert_eq!(henyey_greenstein(g, a.dot(b)), henyey_greenstein(g, b.dot(a)));
            assert_eq!(henyey_greenstein(g, a.dot(b)), henyey_greenstein(g, (-b).dot(-a)));
        }
    }

    #[test]
    fn sign_convention_forward_is_toward_the_light() {
        // ray_dir looking at the light (cos = 1): g > 0 is brighter than isotropic.
        assert!(henyey_greenstein(0.8, 1.0) > INV_4PI * 10.0);
        assert!(henyey_greenstein(0.8, -1.0) < INV_4PI * 0.1);
        assert!(henyey_greenstein(-0.8, -1.0) > INV_4PI * 10.0);
        assert_eq!(henyey_greenstein(0.0, 0.3), INV_4PI);
        assert_eq!(PhaseFunction::from_g(0.0), PhaseFunction::Isotropic);
    }

    #[test]
    fn the_enum_evaluates_and_samples_as_the_functions() {
        // `Medium::phase_for` gives the general kernel HG at g = 0 in place of
        // isotropic: the two must agree to the bit, or its image would change.
        for c in [-1.0f32, -0.3, 0.0, 0.7, 1.0] {
            assert_eq!(PhaseFunction::HenyeyGreenstein { g: 0.0 }.eval(c).to_bits(), INV_4PI.to_bits());
            assert_eq!(PhaseFunction::Isotropic.eval(c), INV_4PI);
        }
        let d = Vec3::new(0.2, -0.4, 0.9).normalize();
        let s = PixelSampler::new(3, 2, 1).stream(STREAM_CAMERA);
        for g in GS {
            let p = PhaseFunction::from_g(g);
            assert_eq!(p.g(), g);
            for i in 0..64 {
                let (u1, u2) = (s.get(2 * i), s.get(2 * i + 1));
                let w = p.sample(d, u1, u2);
                assert_eq!(w, sample_henyey_greenstein(d, g, u1, u2));
                assert_eq!(p.pdf(d, w), henyey_greenstein(g, d.dot(w)));
            }
        }
    }

    #[test]
    fn finite_near_the_poles() {
        for g in [-0.9999f32, 0.9999, 0.999_999, -0.999_999] {
            for c in [-1.0f32, -0.999_999, 0.0, 0.999_999, 1.0] {
                let p = henyey_greenstein(g, c);
                assert!(p.is_finite() && p > 0.0, "g {g} cos {c}: {p}");
            }
        }
    }

    #[test]
    fn sampler_mean_cosine_is_g() {
        let d = Vec3::new(0.0, 0.6, 0.8);
        for g in GS {
            let s = PixelSampler::new(0, 0, 1).stream(STREAM_CAMERA);
            let n = 200_000;
            let m: f64 = (0..n)
                .map(|i| sample_henyey_greenstein(d, g, s.get(2 * i), s.get(2 * i + 1)).dot(d) as f64)
                .sum::<f64>()
                / n as f64;
            // Standard error of the mean cosine is at most 1/sqrt(n) = 0.0022.
            assert!((m - g as f64).abs() < 0.01, "g {g}: {m}");
        }
    }

    #[test]
    fn sampler_chi_square_against_eval() {
        // 2D histogram over (cos theta, phi) of sampled directions against the
        // expected counts integrated from the evaluated phase function.
        let d = Vec3::new(1.0, 2.0, -0.5).normalize();
        let (t, b) = d.any_orthonormal_pair();
        let (nc, np) = (20usize, 8usize);
        for g in [-0.7f32, 0.0, 0.3, 0.9] {
            let n = 400_000u32;
            let s = PixelSampler::new(7, 1, 3).stream(STREAM_CAMERA);
            let mut counts = vec![0f64; nc * np];
            for i in 0..n {
                let w = sample_henyey_greenstein(d, g, s.get(2 * i), s.get(2 * i + 1));
                let c = w.dot(d).clamp(-1.0, 1.0);
                let phi = w.dot(b).atan2(w.dot(t)).rem_euclid(2.0 * PI);
                let ic = (((c + 1.0) * 0.5 * nc as f32) as usize).min(nc - 1);
                let ip = ((phi / (2.0 * PI) * np as f32) as usize).min(np - 1);
                counts[ic * np + ip] += 1.0;
            }
            let mut chi2 = 0.0;
            let mut dof = 0;
            for ic in 0..nc {
                // Expected mass in this cos band (Simpson over the band), split evenly in phi.
                let (c0, c1) = (-1.0 + 2.0 * ic as f64 / nc as f64, -1.0 + 2.0 * (ic + 1) as f64 / nc as f64);
                let m = 64;
                let mut mass = 0.0;
                for k in 0..m {
                    let c = c0 + (k as f64 + 0.5) * (c1 - c0) / m as f64;
                    mass += henyey_greenstein(g, c as f32) as f64 * (c1 - c0) / m as f64;
                }
                let expected = mass * 2.0 * std::f64::consts::PI / np as f64 * n as f64;
                for ip in 0..np {
                    if expected > 5.0 {
                        chi2 += (counts[ic * np + ip] - expected).powi(2) / expected;
                        dof += 1;
                    }
                }
            }
            let crit = chi_square_critical(dof - 1, 1e-4);
            assert!(chi2 < crit, "g {g}: chi2 {chi2} >= {crit} ({dof} bins)");
        }
    }
}
