//! Per-subsegment arithmetic: the attenuation exp(-sigma_t dx) and the quadrature
//! weight of the subsegment's source.
//!
//! How it works: the energy-conserving weight `(1 - exp(-x)) / sigma_t` with
//! x = sigma_t dx cancels catastrophically for small x, so below
//! [`SERIES_BELOW`] it is evaluated as `dx (1 - x/2 + x^2/6 - x^3/24)`, and as
//! `dx` exactly when sigma_t = 0. A grey sigma_t (the common case) costs one
//! evaluation instead of three.
//!
//! The attenuation is Beer-Lambert's plain `exp` ([`crate::medium::attenuation`]).
//! The GPU's `attenuation()` switches to the Taylor series below the same
//! [`SERIES_BELOW`]: Vulkan allows its `exp` an error of 3 + 2|x| ulp, which compounds over thousands of thin subsegments,
//! whereas the CPU's `expf` is correctly rounded in practice. The two therefore
//! differ by rounding only, and the CPU-GPU agreement tests bound that.

use crate::limits::SERIES_BELOW;
use crate::medium::attenuation;
use crate::scene::Quadrature;
use glam::Vec3;

/// `(1 - exp(-s dx)) / s`, finite for every s >= 0.
#[inline]
fn ec_weight_1(s: f32, dx: f32) -> f32 {
    let x = s * dx;
    if x < SERIES_BELOW { dx * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0)))) } else { (1.0 - (-x).exp()) / s }
}

/// Per-channel `(1 - exp(-sigma_t dx)) / sigma_t`, finite for every sigma_t >= 0.
#[inline]
pub fn energy_conserving_weight(sigma_t: Vec3, dx: f32) -> Vec3 {
    if sigma_t.x == sigma_t.y && sigma_t.y == sigma_t.z {
        return Vec3::splat(ec_weight_1(sigma_t.x, dx));
    }
    Vec3::new(ec_weight_1(sigma_t.x, dx), ec_weight_1(sigma_t.y, dx), ec_weight_1(sigma_t.z, dx))
}

/// [`energy_conserving_weight`] given `att` = exp(-sigma_t dx), which the
/// subsegment has computed already: `(1 - att) / s` reuses it, so a subsegment
/// costs one exp instead of two. The same exp of the same x, so the same bits.
#[inline]
fn energy_conserving_weight_from(sigma_t: Vec3, dx: f32, att: Vec3) -> Vec3 {
    let w = |s: f32, a: f32| {
        let x = s * dx;
        if x < SERIES_BELOW { dx * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0)))) } else { (1.0 - a) / s }
    };
    if sigma_t.x == sigma_t.y && sigma_t.y == sigma_t.z {
        return Vec3::splat(w(sigma_t.x, att.x));
    }
    Vec3::new(w(sigma_t.x, att.x), w(sigma_t.y, att.y), w(sigma_t.z, att.z))
}

/// A subsegment's attenuation and the weight its source is multiplied by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Factors {
    /// exp(-sigma_t dx).
    pub attenuation: Vec3,
    /// The quadrature weight w.
    pub weight: Vec3,
}

/// The factors of a subsegment of length `dx` at density `d`, with `sigma_t` the
/// extinction at density 1.
#[inline]
pub fn factors(sigma_t: Vec3, d: f32, dx: f32, quadrature: Quadrature) -> Factors {
    let sigma_t = sigma_t * d;
    let att = attenuation(sigma_t * dx);
    let weight = match quadrature {
        Quadrature::Riemann => att * dx,
        Quadrature::EnergyConserving => energy_conserving_weight_from(sigma_t, dx, att),
    };
    Factors { attenuation: att, weight }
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
        // Chromatic sigma_t: each channel on its own.
        let w = energy_conserving_weight(Vec3::new(0.0, 1.0, 1e6), dx);
        assert_eq!(w.x, dx);
        assert!((w.y as f64 - (-(-0.1f64).exp_m1())).abs() < 1e-6);
        assert!((w.z - 1e-6).abs() < 1e-9);
    }

    #[test]
    fn the_weight_from_the_attenuation_is_the_same_bits() {
        for (sig, dx) in [(0.0f32, 0.1f32), (1e-6, 0.1), (0.3, 0.02), (2.0, 0.5), (1e6, 0.1), (1e30, 1.0)] {
            for s in [Vec3::splat(sig), Vec3::new(sig, 2.0 * sig + 0.1, 0.5 * sig)] {
                let f = factors(s, 1.0, dx, Quadrature::EnergyConserving);
                assert_eq!(f.weight, energy_conserving_weight(s, dx), "sigma {s} dx {dx}");
            }
        }
    }

    #[test]
    fn riemann_weight_is_the_attenuation_times_dx() {
        let f = factors(Vec3::splat(2.0), 0.5, 0.25, Quadrature::Riemann);
        assert_eq!(f.attenuation, Vec3::splat((-0.25f32).exp()));
        assert_eq!(f.weight, f.attenuation * 0.25);
    }
}
