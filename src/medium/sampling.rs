//! The samples integrators draw from a medium, each beside its pdf: free-flight
//! optical depths (exponential) and the choice between a real and a null
//! collision. Directions are sampled by the phase function itself
//! ([`super::phase::PhaseFunction::sample`], with its `pdf`).
//!
//! How it works: a free flight through a medium of sampling density sigma_bar
//! has optical depth tau = sigma_bar * t distributed as exp(-tau); inverting its
//! CDF 1 - exp(-tau) gives tau = -ln(1 - u). At a tentative collision against
//! sigma_bar the collision is real with probability P_r = sigma_t / sigma_bar
//! (the channel mean of sigma_t for RGB, so that every channel with a non-zero
//! coefficient has a non-zero probability) and null with 1 - P_r.

/// An optical depth with density exp(-tau) ([`exponential_pdf`]): -ln(1 - u)
/// for u in [0, 1), so finite (at most 16.6 for the 24-bit numbers of `rng`).
#[inline]
pub fn exponential(u: f32) -> f32 {
    -(1.0 - u).ln()
}

/// The density of [`exponential`]'s optical depth `tau`.
#[inline]
pub fn exponential_pdf(tau: f32) -> f32 {
    (-tau).exp()
}

/// The probability that a tentative collision against `sigma_bar` is real,
/// where the medium's mean extinction over the channels is `mean_sigma_t`;
/// at most 1 (a majorant scaled below the density by rounding).
#[inline]
pub fn real_collision_probability(mean_sigma_t: f32, sigma_bar: f32) -> f32 {
    (mean_sigma_t / sigma_bar).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{PixelSampler, STREAM_CAMERA};
    use crate::stats::chi_square_critical;

    #[test]
    fn the_exponential_pdf_integrates_to_one_with_mean_one() {
        // Midpoint rule over [0, 40]: the tail beyond holds e^-40.
        let (n, top) = (400_000, 40.0f64);
        let h = top / n as f64;
        let (mut mass, mut mean) = (0.0f64, 0.0f64);
        for i in 0..n {
            let tau = (i as f64 + 0.5) * h;
            let p = f64::from(exponential_pdf(tau as f32));
            mass += p * h;
            mean += tau * p * h;
        }
        assert!((mass - 1.0).abs() < 1e-5, "{mass}");
        assert!((mean - 1.0).abs() < 1e-4, "{mean}");
    }

    #[test]
    fn exponential_samples_follow_their_pdf() {
        // Chi-square of 400k samples in 30 bins of equal probability mass
        // exp(-a) - exp(-b) = 1/30 each under the pdf.
        let (n, bins) = (400_000u32, 30usize);
        let s = PixelSampler::new(4, 1, 9).stream(STREAM_CAMERA);
        let mut counts = vec![0f64; bins];
        for i in 0..n {
            let tau = exponential(s.get(i));
            assert!(tau.is_finite() && tau >= 0.0, "{tau}");
            // The bin of tau: the CDF 1 - exp(-tau) in equal steps.
            let cdf = 1.0 - (-f64::from(tau)).exp();
            counts[((cdf * bins as f64) as usize).min(bins - 1)] += 1.0;
        }
        let expected = f64::from(n) / bins as f64;
        let chi2: f64 = counts.iter().map(|c| (c - expected).powi(2) / expected).sum();
        let crit = chi_square_critical(bins - 1, 1e-4);
        assert!(chi2 < crit, "chi2 {chi2} >= {crit}");
        // u = 0 is the smallest depth; the largest 24-bit number stays finite.
        assert_eq!(exponential(0.0), 0.0);
        assert!(exponential(1.0 - f32::EPSILON / 2.0) < 16.7);
    }

    #[test]
    fn a_real_collision_is_as_likely_as_the_extinction_is_dense() {
        assert_eq!(real_collision_probability(0.5, 2.0), 0.25);
        assert_eq!(real_collision_probability(2.0, 2.0), 1.0);
        // Rounding may put the density a hair above its bound: still a probability.
        assert_eq!(real_collision_probability(2.0000002, 2.0), 1.0);
        assert_eq!(real_collision_probability(0.0, 2.0), 0.0);
    }
}
