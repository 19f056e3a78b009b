//! Tracking against a majorant: free-flight sampling (delta tracking) and the
//! three transmittance estimators of volpath's shadow rays.
//!
//! How it works: [`track`] walks the [`MajorantSegment`]s of a ray with one
//! exponential optical-depth budget `tau = -ln(1 - u)`: a segment of sampling
//! density sigma and length l consumes `sigma l` of it; where the budget runs out
//! inside a segment is a tentative collision, after which a fresh budget is drawn
//! (the exponential is memoryless, so crossing a segment boundary needs no new
//! number). Segments with zero density bound cost no lookup and no number. The
//! caller decides at each tentative collision (real or null, the estimator's
//! factor) and whether to go on.
//!
//! Transmittance T = exp(-integral of sigma_t), per RGB channel, with the scalar
//! sampling density `sigma_bar = majorant * max_c sigma_t(c)` (at least every
//! channel's sigma_t):
//! - ratio tracking ([`TransmittanceEstimator::Ratio`]): T = product over tentative collisions of
//!   (1 - sigma_t(x) / sigma_bar); unbiased, never 0 unless the medium is as dense
//!   as its bound;
//! - delta tracking ([`TransmittanceEstimator::Delta`]): the binary estimator: at a tentative collision a real
//!   one with probability P = mean_c sigma_t(c) / sigma_bar ends the ray (T = 0),
//!   a null one multiplies by (1 - sigma_t(c)/sigma_bar) / (1 - P) (exactly 1 for a
//!   grey medium: T is 0 or 1);
//! - residual ratio tracking ([`TransmittanceEstimator::ResidualRatio`]): with the control sigma_c = minorant * sigma_t
//!   per segment, T = exp(-integral sigma_c) * ratio tracking of the residual
//!   sigma_t - sigma_c against (majorant - minorant) * max_c sigma_t; a medium as
//!   dense as its minorant is then exact with no collision at all.
//!
//! Ratio and residual ratio tracking play roulette once every channel of the
//! running product is below [`SHADOW_ROULETTE_BELOW`] (unbiased: survivors are
//! divided by the survival probability).
//!
//! Names are the same in Rust and in `shaders/integrator/tracking.wgsl`. WGSL has
//! no closures, so [`track`] is one step there (true at the next tentative
//! collision of a segment), and its callers write the walk over the segments out;
//! and the estimator is a pipeline constant, so the three estimators are the
//! branches of one `transmittance()`, operation for operation:
//!
//! | Rust | WGSL |
//! |---|---|
//! | [`track`] (`tau`, `sigma`, `budget`) | `track()` (`tau`, `sigma`, `budget`), called in a loop over `dda_next()` segments |
//! | [`transmittance`], with [`TransmittanceEstimator`] | `transmittance()`, with `ESTIMATOR` |
//! | [`transmittance`] with [`TransmittanceEstimator::Ratio`] | `transmittance()` with `ESTIMATOR_RATIO` |
//! | `delta_tracking` (private; [`TransmittanceEstimator::Delta`]) | the `ESTIMATOR_DELTA` branch of `transmittance()` |
//! | [`transmittance`] with [`TransmittanceEstimator::ResidualRatio`] | `transmittance()` with `ESTIMATOR_RESIDUAL_RATIO` |
//! | `ratio_tracking_with` (`CONTROL`: residual ratio tracking) | the other branch, with `ESTIMATOR == ESTIMATOR_RESIDUAL_RATIO` where Rust has CONTROL |
//! | `tr`, `control_depth`, `max_sigma_t`, `residual`, `p_real`, `sigma_t` | `tr`, `control_depth`, `max_sigma_t`, `residual`, `p_real`, `sigma_t` |
//! | `shadow_roulette` | the test against `SHADOW_ROULETTE_BELOW` (then `SHADOW_ROULETTE_SURVIVE`) in `transmittance()` |
//! | [`MajorantSegment`], [`MajorantSource::segments`] | `MajorantSegment`, `dda_new()` and `dda_next()` |
//! | [`crate::medium::MediumView::sigma_bar`], [`crate::medium::MediumView::density_at`] | `sigma_bar()`, `density_at()` |
//! | [`exponential`] | `exponential()` |
//! | [`Cursor`], [`Cursor::next`] | `Cursor`, `cursor_next()` |
//! | [`Collision`], [`RayRole`], [`TrackObserver`] | none: the GPU has no observer (the probes run on the CPU) |

use crate::camera::Ray;
use crate::density::DensityField;
use crate::limits::{MAX_DENSITY, SHADOW_ROULETTE_BELOW, SHADOW_ROULETTE_SURVIVE};
use crate::medium::MediumView;
use crate::medium::majorant::{MajorantSegment, MajorantSource};
use crate::medium::sampling::exponential;
use crate::rng::Cursor;
use crate::scene::TransmittanceEstimator;
use glam::Vec3;

/// What happened at a tentative collision.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Collision {
    /// A null collision: the path goes on unchanged.
    Null,
    /// Absorption: the path ends.
    Absorb,
    /// Real scattering: a new direction.
    Scatter,
    /// A shadow ray's tentative collision (its factor multiplied in).
    Shadow,
    /// A shadow ray's real collision (delta tracking): T = 0.
    Blocked,
}

/// Which ray of a path a tracker is walking.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayRole {
    /// Path segment after `bounce` scattering events (0: the camera ray).
    Path {
        /// Scattering events before this segment.
        bounce: u32,
    },
    /// The shadow ray toward the directional light from vertex `bounce`.
    Shadow {
        /// The scattering vertex it leaves (1: the first).
        bounce: u32,
    },
    /// The environment shadow ray from the last vertex.
    Environment {
        /// The scattering vertex it leaves.
        bounce: u32,
    },
}

/// A ray whose transmittance an estimator finds: the ray, the span of it in
/// the volume, and its role in the path (for the observer).
#[derive(Clone, Copy, Debug)]
pub struct ShadowRay<'r> {
    /// The ray.
    pub ray: &'r Ray,
    /// [t0, t1] of it inside the volume.
    pub span: (f32, f32),
    /// Which ray of the path it is.
    pub role: RayRole,
}

/// Receives what trackers do; `()` receives nothing and costs nothing. The ray
/// probe draws these, the tests count density lookups with them.
pub trait TrackObserver {
    /// A majorant segment of `role`'s ray with its sampling density.
    fn segment(&mut self, _role: RayRole, _segment: &MajorantSegment, _sigma: f32) {}
    /// A tentative collision at ray parameter `t` (one density lookup).
    fn collision(&mut self, _role: RayRole, _t: f32, _what: Collision) {}
    /// A tentative collision at `t` that decomposition tracking decided by the
    /// control alone, with no density lookup ([`super::decomposition`]).
    fn control(&mut self, _role: RayRole, _t: f32, _what: Collision) {}
}

impl TrackObserver for () {}

/// Walks tentative collisions along [t0, t1] of `ray`: `sampling(segment)` is the
/// segment's sampling density; every segment goes to `observer` (as `role`) and
/// to `on_segment`; `collide(t, sigma, segment, rng, observer)` decides at each
/// tentative collision and returns false to stop. Returns true when the walk
/// reached t1.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn track<M: MajorantSource, O: TrackObserver>(
    majorant: &M,
    ray: &Ray,
    (t0, t1): (f32, f32),
    sampling: impl Fn(&MajorantSegment) -> f32,
    rng: &mut Cursor,
    role: RayRole,
    observer: &mut O,
    mut on_segment: impl FnMut(&MajorantSegment),
    mut collide: impl FnMut(f32, f32, &MajorantSegment, &mut Cursor, &mut O) -> bool,
) -> bool {
    // The budget is drawn when first needed: a ray through empty cells draws nothing.
    let mut tau = -1.0f32;
    for seg in majorant.segments(ray, t0, t1) {
        let sigma = sampling(&seg);
        observer.segment(role, &seg, sigma);
        on_segment(&seg);
        // Skips zero, and a NaN (which compares as neither).
        if sigma.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let mut t = seg.t0;
        loop {
            if tau < 0.0 {
                tau = exponential(rng.next());
            }
            let budget = sigma * (seg.t1 - t);
            if tau >= budget {
                tau -= budget;
                break;
            }
            t += tau / sigma;
            tau = -1.0;
            if !collide(t, sigma, &seg, rng, observer) {
                return false;
            }
        }
    }
    true
}

/// Roulette on a shadow ray's running estimate: false kills the ray.
#[inline]
fn shadow_roulette(t: &mut Vec3, rng: &mut Cursor) -> bool {
    if t.max_element() < SHADOW_ROULETTE_BELOW {
        if rng.next() < SHADOW_ROULETTE_SURVIVE {
            *t /= SHADOW_ROULETTE_SURVIVE;
        } else {
            *t = Vec3::ZERO;
            return false;
        }
    }
    true
}

/// Delta tracking of T (binary for a grey medium) over the shadow ray.
#[inline]
fn delta_tracking<D: DensityField + ?Sized, M: MajorantSource, O: TrackObserver>(
    medium: &MediumView<D>,
    majorant: &M,
    shadow: ShadowRay,
    rng: &mut Cursor,
    observer: &mut O,
) -> Vec3 {
    let ShadowRay { ray, span, role } = shadow;
    let mut tr = Vec3::ONE;
    let through = track(
        majorant,
        ray,
        span,
        |s| medium.sigma_bar(s.max),
        rng,
        role,
        observer,
        |_| {},
        |t, sigma, _, rng, observer| {
            let sigma_t = medium.sigma_t * medium.density_at(ray.at(t));
            // The real-collision probability of `sampling::real_collision_probability`,
            // written as the sum over 3 sigma_bar: the same value, but a rounding
            // of its own that the delta estimator's images (CPU and GPU) keep.
            let p_real = (sigma_t.element_sum() / (3.0 * sigma)).min(1.0);
            if rng.next() < p_real {
                observer.collision(role, t, Collision::Blocked);
                return false;
            }
            tr *= (Vec3::ONE - sigma_t / sigma).max(Vec3::ZERO) / (1.0 - p_real);
            observer.collision(role, t, Collision::Shadow);
            true
        },
    );
    if through { tr } else { Vec3::ZERO }
}

/// Ratio tracking, of the residual over the minorant control when `CONTROL`
/// (residual ratio tracking), else of the whole extinction (plain ratio
/// tracking: a control of zero, with no work spent on it).
#[inline]
fn ratio_tracking_with<const CONTROL: bool, D: DensityField + ?Sized, M: MajorantSource, O: TrackObserver>(
    medium: &MediumView<D>,
    majorant: &M,
    shadow: ShadowRay,
    rng: &mut Cursor,
    observer: &mut O,
) -> Vec3 {
    let ShadowRay { ray, span, role } = shadow;
    let mut tr = Vec3::ONE;
    let mut control_depth = 0.0f32;
    let max_sigma_t = medium.sigma_t.max_element();
    // The sampling density: the majorant's, less the control's (minorant * max
    // sigma_t) for the residual. The majorant scale applies to the majorant alone,
    // so a scale of 1 on a homogeneous segment leaves the residual nothing to sample.
    let sampling = |s: &MajorantSegment| {
        if CONTROL { (medium.sigma_bar(s.max) - s.min * max_sigma_t).max(0.0) } else { medium.sigma_bar(s.max) }
    };
    let alive = track(
        majorant,
        ray,
        span,
        sampling,
        rng,
        role,
        observer,
        |s| {
            if CONTROL {
                control_depth += s.min * (s.t1 - s.t0);
            }
        },
        |t, sigma, s, rng, observer| {
            let d = medium.density_at(ray.at(t));
            let residual = if CONTROL { d - s.min } else { d };
            // In [0, 1] while the bounds hold ((d - min) sigma_t(c) <= (max - min)
            // max sigma_t); the clamp absorbs rounding.
            tr *= (Vec3::ONE - medium.sigma_t * (residual / sigma)).max(Vec3::ZERO);
            observer.collision(role, t, Collision::Shadow);
            shadow_roulette(&mut tr, rng)
        },
    );
    if !alive {
        return Vec3::ZERO;
    }
    if CONTROL {
        tr *= crate::medium::attenuation(medium.sigma_t * control_depth.min(MAX_DENSITY));
    }
    tr
}

/// T along `shadow` by the estimator `estimator` names.
#[inline]
pub fn transmittance<D: DensityField + ?Sized, M: MajorantSource, O: TrackObserver>(
    estimator: TransmittanceEstimator,
    medium: &MediumView<D>,
    majorant: &M,
    shadow: ShadowRay,
    rng: &mut Cursor,
    observer: &mut O,
) -> Vec3 {
    match estimator {
        TransmittanceEstimator::Ratio => ratio_tracking_with::<false, D, M, O>(medium, majorant, shadow, rng, observer),
        TransmittanceEstimator::Delta => delta_tracking(medium, majorant, shadow, rng, observer),
        TransmittanceEstimator::ResidualRatio => {
            ratio_tracking_with::<true, D, M, O>(medium, majorant, shadow, rng, observer)
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::density::{ConstantDensity, Grid, optical_depth};
    use crate::medium::majorant::{ConstantMajorant, MajorantGrid};
    use crate::rng::PixelSampler;
    use crate::shape::Shape;
    use glam::UVec3;
    use std::sync::Arc;

    /// A medium of extinction `sigma_t` as the trackers see it
    /// (only the density, sigma_t and the sampling scale matter to them).
    fn tracked<D: DensityField + ?Sized>(density: &D, sigma_t: Vec3, sigma_scale: f32) -> MediumView<'_, D> {
        MediumView {
            density,
            sigma_a: sigma_t,
            sigma_s: Vec3::ZERO,
            sigma_t,
            sigma_scale,
            phase: crate::medium::phase::PhaseFunction::Isotropic,
            emission: None,
        }
    }

    /// Density a + b s at distance s along `ray` from its origin (decomposition's
    /// tests use it too).
    pub(crate) struct Linear {
        pub(crate) ray: Ray,
        pub(crate) a: f32,
        pub(crate) b: f32,
    }

    impl DensityField for Linear {
        fn density(&self, p: Vec3) -> f32 {
            self.a + self.b * (p - self.ray.origin).dot(self.ray.dir)
        }
    }

    const ESTIMATORS: [TransmittanceEstimator; 3] =
        [TransmittanceEstimator::Ratio, TransmittanceEstimator::Delta, TransmittanceEstimator::ResidualRatio];

    /// Mean and standard error of `n` estimates (per channel), with independent streams.
    fn estimate<D: DensityField, M: MajorantSource>(
        e: TransmittanceEstimator,
        medium: &MediumView<D>,
        majorant: &M,
        ray: &Ray,
        span: (f32, f32),
        n: u32,
    ) -> (Vec3, Vec3) {
        let (mut sum, mut sq) = (glam::DVec3::ZERO, glam::DVec3::ZERO);
        for i in 0..n {
            let mut rng = Cursor::new(PixelSampler::new(i, 0, 5).stream(1));
            let shadow = ShadowRay { ray, span, role: RayRole::Shadow { bounce: 1 } };
            let t = transmittance(e, medium, majorant, shadow, &mut rng, &mut ()).as_dvec3();
            sum += t;
            sq += t * t;
        }
        let mean = sum / n as f64;
        let var = (sq / n as f64 - mean * mean).max(glam::DVec3::ZERO) * (n as f64 / (n as f64 - 1.0));
        (mean.as_vec3(), (var / n as f64).map(f64::sqrt).as_vec3())
    }

    fn check_unbiased<D: DensityField, M: MajorantSource>(
        what: &str,
        medium: &MediumView<D>,
        majorant: &M,
        ray: &Ray,
        span: (f32, f32),
        exact: Vec3,
    ) -> [f32; 3] {
        let n = 100_000;
        let mut errors = [0.0; 3];
        for (k, e) in ESTIMATORS.into_iter().enumerate() {
            let (mean, se) = estimate(e, medium, majorant, ray, span, n);
            for c in 0..3 {
                let tol = 4.0 * se[c] + 1e-6;
                assert!(
                    (mean[c] - exact[c]).abs() < tol,
                    "{what}, {e:?}, channel {c}: {} vs exact {} (se {})",
                    mean[c],
                    exact[c],
                    se[c]
                );
            }
            errors[k] = se.max_element();
        }
        errors
    }

    fn ray() -> Ray {
        Ray { origin: Vec3::new(0.1, -0.2, 0.3), dir: Vec3::new(1.0, 2.0, 0.5).normalize() }
    }

    #[test]
    fn unbiased_on_a_homogeneous_segment() {
        let sigma_t = Vec3::new(0.5, 1.0, 2.0);
        let d = 0.8;
        let density = ConstantDensity(d);
        let (span, len) = ((0.25, 1.75), 1.5);
        let exact = (-sigma_t * d * len).exp();
        // A majorant twice the density, so that ratio and delta tracking have
        // null collisions to work with (a tight grey bound is exact at once).
        let medium = tracked(&density, sigma_t, sigma_t.max_element() * 2.0);
        let [ratio, delta, residual] =
            check_unbiased("homogeneous", &medium, &ConstantMajorant::homogeneous(d), &ray(), span, exact);
        assert!(ratio < delta, "ratio tracking ({ratio}) should be less noisy than delta tracking ({delta})");
        // The control is the whole answer on a homogeneous segment but for the
        // doubled majorant's residual: still better than plain ratio tracking.
        assert!(residual < ratio, "residual {residual} vs ratio {ratio}");
        // At scale 1, residual ratio tracking is exact: no collision at all.
        let tight = MediumView { sigma_scale: sigma_t.max_element(), ..medium };
        let (mean, se) = estimate(
            TransmittanceEstimator::ResidualRatio,
            &tight,
            &ConstantMajorant::homogeneous(d),
            &ray(),
            span,
            100,
        );
        assert!((mean - exact).abs().max_element() < 1e-6 && se.max_element() == 0.0, "{mean} {exact}");
    }

    #[test]
    fn unbiased_on_a_density_linear_along_the_ray() {
        let r = ray();
        let (a, b, len) = (0.3f32, 1.2f32, 2.0f32);
        let density = Linear { ray: r, a, b };
        let sigma_t = Vec3::new(1.0, 0.6, 0.3);
        let medium = tracked(&density, sigma_t, sigma_t.max_element());
        // exp(-sigma_t (a d + b d^2 / 2)) over [0, d].
        let exact = (-sigma_t * (a * len + b * len * len / 2.0)).exp();
        let bound = ConstantMajorant { max: a + b * len, min: a };
        let [ratio, delta, _] = check_unbiased("linear", &medium, &bound, &r, (0.0, len), exact);
        assert!(ratio < delta, "ratio {ratio} vs delta {delta}");
    }

    /// A 12 x 9 x 10 grid with a floor of 0.5 (so the minorant control has
    /// something to remove) plus bumps, its majorant grid, and a ray across it
    /// with its span (decomposition's tests use it too).
    pub(crate) fn floor_grid() -> (Arc<Grid>, MajorantGrid, Ray, (f32, f32)) {
        let res = UVec3::new(12, 9, 10);
        let s = PixelSampler::new(9, 9, 9).stream(2);
        let data = (0..res.x * res.y * res.z).map(|i| 0.5 + 3.0 * s.get(i).powi(3)).collect();
        let (min, max) = (Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 1.2, 0.8));
        let grid = Arc::new(Grid::new(res, data, min, max).unwrap());
        let shape = Shape::Box { min, max };
        let majorant = MajorantGrid::build(&crate::density::Density::Grid(grid.clone()), shape, 5).unwrap();
        let r = Ray { origin: Vec3::new(-0.9, -0.8, -0.7), dir: Vec3::new(1.0, 1.1, 0.9).normalize() };
        let span = shape.intersect(&r).unwrap();
        (grid, majorant, r, span)
    }

    #[test]
    fn unbiased_on_a_grid_through_its_majorant_grid() {
        let (grid, majorant, r, span) = floor_grid();
        let depth = optical_depth(grid.as_ref(), &r, span.0, span.1, 200_000, None) as f64;
        let sigma_t = Vec3::new(0.4, 0.7, 1.0);
        let exact = (-sigma_t.as_dvec3() * depth).exp().as_vec3();
        let medium = tracked(grid.as_ref(), sigma_t, sigma_t.max_element());
        let [ratio, delta, residual] = check_unbiased("grid", &medium, &&majorant, &r, span, exact);
        assert!(ratio < delta, "ratio {ratio} vs delta {delta}");
        assert!(residual < ratio, "residual {residual} vs ratio {ratio}");
    }

    #[test]
    fn free_flight_follows_the_exponential() {
        // Distances to the first tentative collision in a homogeneous bound of
        // sigma 2 over [0, 10]: mean 1/2, and P(t > 1) = e^-2.
        let n = 200_000u32;
        let (mut sum, mut beyond) = (0.0f64, 0u32);
        for i in 0..n {
            let mut rng = Cursor::new(PixelSampler::new(i, 1, 1).stream(0));
            let mut first = f32::NAN;
            track(
                &ConstantMajorant::homogeneous(1.0),
                &ray(),
                (0.0, 10.0),
                |s| s.max * 2.0,
                &mut rng,
                RayRole::Path { bounce: 0 },
                &mut (),
                |_| {},
                |t, _, _, _, _| {
                    first = t;
                    false
                },
            );
            sum += first as f64;
            beyond += (first > 1.0) as u32;
        }
        let mean = sum / n as f64;
        // Standard error 0.5 / sqrt(n) = 0.0011.
        assert!((mean - 0.5).abs() < 0.0045, "{mean}");
        let p = beyond as f64 / n as f64;
        assert!((p - (-2.0f64).exp()).abs() < 4.0 * (0.135 * 0.865 / n as f64).sqrt(), "{p}");
    }
}
