//! Decomposition tracking (Kutz et al. 2017) of volpath's free flights
//! (`render.free_flight = "decomposition"`): where a majorant segment has a
//! minorant m > 0, a homogeneous part of the extinction below it collides with
//! no density lookup; only the residual above it is looked up.
//!
//! How it works. In a segment with density bounds [m, M] the extinction splits
//! into a control sigma_c = m min_c sigma_t(c), grey and constant along the
//! segment, and the residual sigma_r(x, c) = d(x) sigma_t(c) - sigma_c >= (d(x) -
//! m) sigma_t(c) >= 0. Each part is tracked at its own scalar rate: the control at
//! mu_c = sigma_c, the residual at mu_r = sigma_bar - mu_c, which bounds it (M
//! max_c sigma_t - m min_c sigma_t). Kutz et al. draw the control's distance
//! analytically (exponential in mu_c), run delta tracking of the residual up to
//! it, and keep the earlier event. Two independent exponential clocks of rates
//! mu_c and mu_r are, superposed, one clock of rate mu_c + mu_r = sigma_bar whose
//! events belong to the control with probability mu_c / sigma_bar, independently
//! of everything before (the superposition and marking of Poisson processes).
//! That is what is done here, with the same distribution of events and of
//! lookups: delta tracking's tentative collisions against sigma_bar
//! ([`super::tracking::track`], unchanged), and at each one [`component`] draws
//! which part it belongs to (one number, none where the residual's rate is 0).
//! A control collision costs no lookup; a residual one looks the density up once.
//! Where m = 0 (or a channel's sigma_t is 0) there is no control and the
//! collision is delta tracking's, number for number.
//!
//! The estimator. The collision is then volpath's step against the part it
//! belongs to, as if that part were the medium and its rate the sampling
//! density: the part's coefficients and rate replace the medium's `at` and
//! `sigma_bar` in volpath's step, which is otherwise unchanged. Both parts keep
//! the medium's albedo per channel (part sigma_s(c) = part sigma_t(c) sigma_s(c)
//! / sigma_t(c), the same for sigma_a), so their sum is the medium. Choosing the
//! part with probability mu / sigma_bar and then an event with the part's
//! probability gives every event the weight coefficient / (sigma_bar *
//! P(event)): volpath's estimator, unbiased, with
//! - the control: grey, so a real collision with certainty (P_r = 1), weighted
//!   by the albedo sigma_s(c) / sigma_t(c), absorbing where nothing scatters;
//! - the residual: real with P_r = mean_c sigma_r / mu_r, scattering weighted by
//!   sigma_s(c) sigma_r(c) / (sigma_t(c) mean_c sigma_r); a null collision by
//!   (mu_r - sigma_r(c)) / (mu_r - mean_c sigma_r) = (sigma_bar - d sigma_t(c)) /
//!   (sigma_bar - d mean_c sigma_t), delta tracking's own null weight;
//! - emission, volpath's part sigma_a Le / mu: (sigma_a(c) / sigma_t(c)) Le at a
//!   control collision, (sigma_a(c) / sigma_t(c)) sigma_r(c) Le / mu_r at a
//!   residual one; its expectation over the part is d sigma_a Le / sigma_bar,
//!   delta tracking's. Le(x) is still evaluated at control collisions (an
//!   emission grid is not the density).
//!
//! Why a grey control for a chromatic medium, not sigma_c(c) = m sigma_t(c) per
//! channel at the rate m max_c sigma_t: that control has null collisions of its
//! own, m (max - sigma_t(c)), whose weights (max - sigma_t(c)) / (max - mean)
//! (2, 1, 0 for sigma_t = 2, 3, 4) multiply along a flight: unbiased, but with
//! heavy tails (a chromatic white furnace came out 3.9 standard errors low in
//! 128 frames). The grey control's collisions are all real; the residual's null
//! weights are delta tracking's. For a grey medium the two choices are one.
//!
//! The minorant must hold (m <= d in the cell, which the majorant grid's build
//! guarantees, padded for rounding): a density below it would be counted as m.
//!
//! Observers hear a control collision through [`TrackObserver::control`], not
//! [`TrackObserver::collision`] (which counts a density lookup), by way of
//! [`Observed`].
//!
//! Names are the same in Rust and in `shaders/integrator/tracking.wgsl`:
//!
//! | Rust | WGSL |
//! |---|---|
//! | [`FreeFlight`] | `FREE_FLIGHT` (`FREE_FLIGHT_DELTA`, `FREE_FLIGHT_DECOMPOSITION`) |
//! | [`component`], [`Component`] (`at`, `sigma_bar`, `control`) | `component()`, `Component` (`Component.sigma_a`, `Component.sigma_s`, `Component.sigma_t`, `Component.density`, `Component.sigma_bar`, `Component.control`) |
//! | `mu_c`, `mu_r`, `mean_t` | `mu_c`, `mu_r`, `mean_t` |
//! | [`Observed`] | none: the GPU has no observer |

use super::tracking::{Collision, RayRole, TrackObserver};
use crate::density::DensityField;
use crate::medium::majorant::MajorantSegment;
use crate::medium::{MediumProperties, MediumView};
use crate::rng::Cursor;
use crate::scene::FreeFlight;
use glam::Vec3;

/// The part of the medium a tentative collision is tracked against.
#[derive(Clone, Copy, Debug)]
pub struct Component {
    /// The part's coefficients (the whole medium's at the point for delta
    /// tracking); its `density` is the part's mean_c sigma_t over the medium's
    /// mean_c sigma_t, what volpath's P_r = mean_t * density / rate reads.
    pub at: MediumProperties,
    /// The part's rate: its sampling density (sigma_bar for delta tracking).
    pub sigma_bar: f32,
    /// The control part: decided with no density lookup.
    pub control: bool,
}

/// The part of the medium the tentative collision at `p` against `sigma_bar`
/// (in segment `seg`) belongs to under `free_flight`: for delta tracking the
/// whole medium with one lookup; for decomposition the control (drawn from
/// `rng` with probability mu_c / sigma_bar, no lookup) or the residual.
#[inline]
pub fn component<D: DensityField + ?Sized>(
    free_flight: FreeFlight,
    medium: &MediumView<D>,
    p: Vec3,
    seg: &MajorantSegment,
    sigma_bar: f32,
    rng: &mut Cursor,
) -> Component {
    // At most sigma_bar (the majorant scale is >= 1 and m <= M); the min keeps
    // mu_r >= 0 under rounding.
    let mu_c = match free_flight {
        FreeFlight::Delta => 0.0,
        FreeFlight::Decomposition => (seg.min * medium.sigma_t.min_element()).min(sigma_bar),
    };
    if mu_c <= 0.0 {
        // No control (m = 0: every cell at a cloud's edge): delta tracking.
        return Component { at: medium.at(p), sigma_bar, control: false };
    }
    let mu_r = sigma_bar - mu_c;
    // No number where the choice is certain: no residual (a tight homogeneous
    // segment) is the control's alone.
    let control = mu_r <= 0.0 || rng.next() * sigma_bar < mu_c;
    // volpath's channel mean, the same expression: P_r = mean_t * density / rate.
    let mean_t = medium.sigma_t.element_sum() / 3.0;
    let (sigma_t, density, sigma_bar) = if control {
        // The density padded by 4 ulp so that volpath's P_r = mean_t * density /
        // mu_c rounds to at least 1 (clamped to 1): real with certainty, never
        // a null collision whose weight would be 0.
        (Vec3::splat(mu_c), mu_c / mean_t * (1.0 + 4.0 * f32::EPSILON), mu_c)
    } else {
        // At least (d - m) sigma_t(c) >= 0 while the minorant holds; the max
        // absorbs rounding.
        let d = medium.density_at(p);
        ((medium.sigma_t * d - Vec3::splat(mu_c)).max(Vec3::ZERO), (d - mu_c / mean_t).max(0.0), mu_r)
    };
    // Each part keeps the medium's albedo per channel (sigma_t(c) >= min > 0 here).
    let at = MediumProperties {
        density,
        sigma_a: sigma_t * (medium.sigma_a / medium.sigma_t),
        sigma_s: sigma_t * (medium.sigma_s / medium.sigma_t),
        sigma_t,
    };
    Component { at, sigma_bar, control }
}

/// An observer that hears the collisions of one [`Component`]: a control
/// collision goes to [`TrackObserver::control`] (no lookup), any other to
/// [`TrackObserver::collision`].
pub struct Observed<'o, O> {
    /// The observer told.
    pub observer: &'o mut O,
    /// The collision is the control's.
    pub control: bool,
}

impl<O: TrackObserver> TrackObserver for Observed<'_, O> {
    #[inline]
    fn segment(&mut self, role: RayRole, segment: &MajorantSegment, sigma: f32) {
        self.observer.segment(role, segment, sigma);
    }

    #[inline]
    fn collision(&mut self, role: RayRole, t: f32, what: Collision) {
        if self.control {
            self.observer.control(role, t, what);
        } else {
            self.observer.collision(role, t, what);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::tracking::tests::{Linear, floor_grid};
    use super::super::tracking::track;
    use super::*;
    use crate::camera::Ray;
    use crate::density::{ConstantDensity, optical_depth};
    use crate::medium::majorant::{ConstantMajorant, MajorantSource};
    use crate::medium::sampling::real_collision_probability;
    use crate::rng::PixelSampler;
    use glam::DVec3;

    /// A medium of extinction `sigma_t` whose every real collision is counted
    /// (only the density, sigma_t and the sampling scale matter to a flight).
    fn tracked<D: DensityField + ?Sized>(density: &D, sigma_t: Vec3, sigma_scale: f32) -> MediumView<'_, D> {
        MediumView {
            density,
            sigma_a: Vec3::ZERO,
            sigma_s: sigma_t,
            sigma_t,
            sigma_scale,
            phase: crate::medium::phase::PhaseFunction::Isotropic,
            emission: None,
        }
    }

    /// One free flight as volpath's path segments take it, with its real
    /// collisions weighted by sigma_t (any real event): the distance of the
    /// real collision (None: escaped), the weight, and the density lookups.
    fn flight<D: DensityField + ?Sized, M: MajorantSource>(
        free_flight: FreeFlight,
        medium: &MediumView<D>,
        majorant: &M,
        ray: &Ray,
        span: (f32, f32),
        rng: &mut Cursor,
    ) -> (Option<f32>, Vec3, u32) {
        let mean_t = medium.sigma_t.element_sum() / 3.0;
        let (mut real, mut weight, mut lookups) = (None, Vec3::ONE, 0);
        let role = RayRole::Path { bounce: 0 };
        let sampling = |s: &MajorantSegment| medium.sigma_bar(s.max);
        let on_segment = |_: &MajorantSegment| {};
        track(majorant, ray, span, sampling, rng, role, &mut (), on_segment, |t, sigma_bar, seg, rng, _: &mut ()| {
            let c = component(free_flight, medium, ray.at(t), seg, sigma_bar, rng);
            lookups += u32::from(!c.control);
            let p_real = real_collision_probability(mean_t * c.at.density, c.sigma_bar);
            if rng.next() < p_real {
                weight *= c.at.sigma_t / (c.sigma_bar * p_real);
                real = Some(t);
                return false;
            }
            weight *= (Vec3::splat(c.sigma_bar) - c.at.sigma_t).max(Vec3::ZERO) / (c.sigma_bar * (1.0 - p_real));
            true
        });
        (real, weight, lookups)
    }

    /// Over `n` flights with independent streams, per distance x in `at`, the
    /// mean and standard error of weight * [collided before x] (whose exact
    /// value is 1 - T(t0, x) per channel) and then of weight * [escaped] (T over
    /// the span); and the mean lookups per flight.
    fn estimate<D: DensityField + ?Sized, M: MajorantSource>(
        free_flight: FreeFlight,
        medium: &MediumView<D>,
        majorant: &M,
        ray: &Ray,
        span: (f32, f32),
        at: &[f32],
    ) -> (Vec<(Vec3, Vec3)>, f64) {
        let n = 100_000u32;
        let k = at.len() + 1;
        let (mut sum, mut sq, mut lookups) = (vec![DVec3::ZERO; k], vec![DVec3::ZERO; k], 0u64);
        for i in 0..n {
            let mut rng = Cursor::new(PixelSampler::new(i, 3, 11).stream(2));
            let (real, w, l) = flight(free_flight, medium, majorant, ray, span, &mut rng);
            lookups += u64::from(l);
            for j in 0..k {
                let hit = match (real, at.get(j)) {
                    (Some(t), Some(&x)) => t < x,
                    (None, None) => true,
                    _ => false,
                };
                let v = if hit { w.as_dvec3() } else { DVec3::ZERO };
                sum[j] += v;
                sq[j] += v * v;
            }
        }
        let nf = n as f64;
        let stats = (0..k)
            .map(|j| {
                let mean = sum[j] / nf;
                let var = (sq[j] / nf - mean * mean).max(DVec3::ZERO) * (nf / (nf - 1.0));
                (mean.as_vec3(), (var / nf).map(f64::sqrt).as_vec3())
            })
            .collect();
        (stats, lookups as f64 / nf)
    }

    /// Checks both free flights against the exact transmittance `tr(x)` from t0
    /// (4 standard errors per channel: a false alarm about once in 16,000 per
    /// comparison for Gaussian errors) and returns the lookups per flight
    /// (delta, decomposition).
    fn check<D: DensityField + ?Sized, M: MajorantSource>(
        what: &str,
        medium: &MediumView<D>,
        majorant: &M,
        ray: &Ray,
        span: (f32, f32),
        tr: impl Fn(f32) -> Vec3,
    ) -> (f64, f64) {
        let at: Vec<f32> = [0.1, 0.3, 0.6, 0.9].iter().map(|f| span.0 + f * (span.1 - span.0)).collect();
        let exact: Vec<Vec3> = at.iter().map(|&x| Vec3::ONE - tr(x)).chain([tr(span.1)]).collect();
        let mut lookups = [0.0; 2];
        for (k, ff) in [FreeFlight::Delta, FreeFlight::Decomposition].into_iter().enumerate() {
            let (stats, l) = estimate(ff, medium, majorant, ray, span, &at);
            for (j, ((mean, se), want)) in stats.iter().zip(&exact).enumerate() {
                for c in 0..3 {
                    assert!(
                        (mean[c] - want[c]).abs() < 4.0 * se[c] + 1e-6,
                        "{what}, {ff:?}, estimate {j} channel {c}: {} vs exact {} (se {})",
                        mean[c],
                        want[c],
                        se[c]
                    );
                }
            }
            lookups[k] = l;
        }
        (lookups[0], lookups[1])
    }

    fn ray() -> Ray {
        Ray { origin: Vec3::new(0.1, -0.2, 0.3), dir: Vec3::new(1.0, 2.0, 0.5).normalize() }
    }

    #[test]
    fn a_homogeneous_segment_collides_as_its_transmittance_says() {
        let sigma_t = Vec3::new(0.5, 1.0, 2.0);
        let d = 0.8;
        let density = ConstantDensity(d);
        let span = (0.25, 1.75);
        let tr = |x: f32| (-sigma_t * d * (x - span.0)).exp();
        // A majorant twice the density: the control (m min sigma_t) has 1/8 of
        // the tentative collisions, the residual the rest (real and null ones).
        let medium = tracked(&density, sigma_t, sigma_t.max_element() * 2.0);
        let (delta, decomposition) = check("homogeneous", &medium, &ConstantMajorant::homogeneous(d), &ray(), span, tr);
        assert!(decomposition < 0.95 * delta, "lookups: decomposition {decomposition} vs delta {delta}");
        // A tight grey bound: every collision is the control's, real, no lookup.
        let grey = tracked(&density, Vec3::splat(1.5), 1.5);
        let tr = |x: f32| Vec3::splat((-1.5 * d * (x - span.0)).exp());
        let (delta, decomposition) = check("tight grey", &grey, &ConstantMajorant::homogeneous(d), &ray(), span, tr);
        assert!(delta > 0.5 && decomposition == 0.0, "lookups: decomposition {decomposition} vs delta {delta}");
    }

    #[test]
    fn a_density_linear_along_the_ray_collides_as_its_transmittance_says() {
        let r = ray();
        let (a, b, len) = (0.3f32, 1.2f32, 2.0f32);
        let density = Linear { ray: r, a, b };
        for sigma_t in [Vec3::new(1.0, 0.6, 0.3), Vec3::splat(0.8)] {
            let medium = tracked(&density, sigma_t, sigma_t.max_element());
            // exp(-sigma_t (a x + b x^2 / 2)) over [0, x].
            let tr = |x: f32| (-sigma_t * (a * x + b * x * x / 2.0)).exp();
            let bound = ConstantMajorant { max: a + b * len, min: a };
            let (delta, decomposition) = check("linear", &medium, &bound, &r, (0.0, len), tr);
            assert!(decomposition < delta, "lookups: decomposition {decomposition} vs delta {delta}");
        }
    }

    #[test]
    fn a_grid_through_its_majorant_grid_collides_as_its_transmittance_says() {
        // A floor of 0.5 (a minorant for the control) plus bumps.
        let (grid, majorant, r, span) = floor_grid();
        let sigma_t = Vec3::new(0.4, 0.7, 1.0);
        let tr = |x: f32| {
            let depth = optical_depth(grid.as_ref(), &r, span.0, x, 50_000, None) as f64;
            (-sigma_t.as_dvec3() * depth).exp().as_vec3()
        };
        let medium = tracked(grid.as_ref(), sigma_t, sigma_t.max_element());
        let (delta, decomposition) = check("grid", &medium, &&majorant, &r, span, tr);
        assert!(decomposition < delta, "lookups: decomposition {decomposition} vs delta {delta}");
    }

    #[test]
    fn delta_tracking_is_the_whole_medium_with_no_number_drawn() {
        let density = ConstantDensity(0.7);
        let seg = MajorantSegment { t0: 0.0, t1: 1.0, max: 0.7, min: 0.7 };
        let mut rng = Cursor::new(PixelSampler::new(1, 2, 3).stream(0));
        let chromatic = tracked(&density, Vec3::new(0.2, 0.4, 0.9), 0.9);
        let c = component(FreeFlight::Delta, &chromatic, Vec3::ZERO, &seg, 0.63, &mut rng);
        assert_eq!((c.at, c.sigma_bar, c.control, rng.drawn()), (chromatic.at(Vec3::ZERO), 0.63, false, 0));
        // A tight grey bound has no residual: the control, real for certain
        // (volpath's P_r rounds to 1), and no number either.
        let grey = tracked(&density, Vec3::splat(0.9), 0.9);
        let c = component(FreeFlight::Decomposition, &grey, Vec3::ZERO, &seg, 0.63, &mut rng);
        assert_eq!((c.sigma_bar, c.control, rng.drawn()), (0.63, true, 0));
        let mean_t = grey.sigma_t.element_sum() / 3.0;
        assert_eq!(real_collision_probability(mean_t * c.at.density, c.sigma_bar), 1.0);
        // A channel of sigma_t 0 leaves no control: delta tracking.
        let clear = tracked(&density, Vec3::new(0.0, 0.4, 0.9), 0.9);
        let c = component(FreeFlight::Decomposition, &clear, Vec3::ZERO, &seg, 0.63, &mut rng);
        assert_eq!((c.at, c.sigma_bar, c.control, rng.drawn()), (clear.at(Vec3::ZERO), 0.63, false, 0));
    }
}
