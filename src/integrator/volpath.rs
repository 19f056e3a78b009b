//! volpath: unbiased null-scattering path tracing of the radiative transfer
//! equation, peer of the ray marcher (the same scenes, the same physics at
//! `max_bounces = 1`, noise instead of bias).
//!
//! How it works, per camera sample (the estimator of pbrt-v4's VolPathIntegrator
//! and Mitsuba 3's volpath, for RGB without wavelength sampling):
//! 1. Delta tracking ([`super::tracking::track`]) samples tentative collisions
//!    against sigma_bar = majorant * max_c sigma_t(c). At each, with sigma_a,
//!    sigma_s and sigma_n = sigma_bar - sigma_t per channel:
//!    - emission adds `beta * sigma_a Le / sigma_bar` (counted at every tentative
//!      collision, which samples the emission integral with density
//!      sigma_bar T_maj);
//!    - a real collision is chosen with probability P_r = mean(sigma_t) /
//!      sigma_bar, a null one with P_n = 1 - P_r (the channel mean: every channel
//!      with a non-zero coefficient has a non-zero probability, so chromatic
//!      media are unbiased), and the throughput beta is multiplied by
//!      sigma_s / (sigma_bar P_r) or sigma_n / (sigma_bar P_n). A real collision
//!      scatters, carrying the albedo in beta, instead of being absorbed with
//!      probability P_a: absorption would throw the sample away, the weight keeps
//!      it (only a medium with no scattering at all absorbs, ending the path). A
//!      null collision goes on along the ray. For a grey medium of albedo 1 every
//!      weight is 1 and beta never changes.
//!
//!    With `render.free_flight = "decomposition"` each tentative collision first
//!    picks the part of the medium it belongs to, the minorant's control (no
//!    lookup) or the residual above it, and the step above runs against that part
//!    and its rate ([`super::decomposition::component`]).
//! 2. At a scattering vertex (one more bounce, if `max_bounces` allows it):
//!    next-event estimation toward the directional light, `beta * p(ray_dir,
//!    dir_to_light) * E * T`, with T from the scene's shadow-ray estimator (ratio
//!    tracking by default; closed form for a homogeneous medium); then a new
//!    direction from the phase function's sampler (HG or isotropic), whose
//!    weight p / pdf is 1.
//! 3. A path leaving the volume adds `beta * background` if it is the camera ray
//!    (the background seen through the medium) or if `background_lights`: the
//!    environment is reached by phase sampling. At the last allowed bounce the
//!    environment is instead estimated by a shadow ray along the sampled
//!    direction (same expectation, less variance than a binary escape).
//! 4. After [`PATH_ROULETTE_AFTER`] bounces, Russian roulette survives with
//!    q = min(1, max_c beta_free), and the survivors' beta (and beta_free) are
//!    divided by q. beta_free is beta with every albedo factor left out (a real
//!    collision multiplies it by sigma_t / (sigma_bar P_r) instead of sigma_s /
//!    (sigma_bar P_r)), so which paths survive depends on sigma_t and g only,
//!    never on how sigma_t splits into absorption and scattering. Why not beta,
//!    as before: roulette on beta is unbiased too (1/q is in the weights), and
//!    reweighting its image to another albedo stays unbiased, but its paths
//!    change with the albedo, and reweighting up (a' > a) multiplies the few
//!    long paths that survived a's roulette by (a'/a)^k, a variance that grows
//!    with the order. With q free of the albedo a render at a, reweighted to a'
//!    ([`crate::order_accumulator`]), follows the paths of a render at a' with
//!    the same seed and equals it to rounding, with its variance; the tests hold
//!    it to that. The price: a grey medium (beta_free = 1) is never rouletted,
//!    so a dim, low-albedo medium traces its long paths to the end
//!    (`render.max_bounces` or escape) where beta would have cut them.
//!
//! Every contribution also goes to an [`OrderSink`] with its scattering order
//! (the number of real collisions before it) and kind: light (next-event
//! estimates, background, environment), and emission reported without its
//! (1 - albedo) factor ([`super::orders`]). The plain render passes `()`.
//!
//! `max_bounces = 0` leaves emission and the attenuated background; 1 is single
//! scattering, the ray marcher's physics. Random numbers follow the layout of
//! [`crate::rng`] (one stream per bounce and purpose).
//!
//! Names are the same in Rust and in `shaders/integrator/volpath.wgsl` (the path
//! loop; the tracking it does is `shaders/integrator/tracking.wgsl`, see
//! [`super::tracking`], the medium and majorant are `shaders/medium/`, see
//! [`crate::medium`]). The GPU specialises on the density and the majorant with
//! pipeline constants, so [`trace`] and [`Volpath::trace`] are one function;
//! where a bare name would clash in WGSL's one namespace the type becomes a prefix:
//!
//! | Rust | WGSL |
//! |---|---|
//! | [`Volpath`] (what is fixed for a scene) | `scene: SceneParams` (`scene.dir_to_light`, `scene.irradiance`, `scene.background`, `scene.max_bounces`) and the constants `SHAPE_BOX`, `ENV`, `EMIT`, `HG`, `ESTIMATOR` |
//! | [`trace`], [`Volpath::trace`] | `volpath_trace()` |
//! | `Volpath::shadow` | `volpath_shadow()` |
//! | `radiance`, `beta`, `beta_free`, `ray`, `bounce`, `mean_t`, `scatters` | `radiance`, `beta`, `beta_free`, `ray`, `bounce`, `mean_t`, `scatters` |
//! | the null weight `w` | `w` |
//! | [`OrderSink`] (`sink.add(...)` beside each `radiance +=`), [`Contribution`] | `order_add()` behind the constant `ORDERS` (integrator/orders.wgsl), `CONTRIBUTION_LIGHT`, `CONTRIBUTION_EMISSION` |
//! | [`super::tracking::track`] with the closure at each tentative collision | a loop over `dda_next()` segments, and over `track()` within each, whose body is the closure |
//! | the closure's `sigma_bar`, `p_real`, `p_a`, `p_s`, `p_n`, `absorbed` | `sigma_bar`, `p_real`, `p_a`, `p_s`, `p_n`, `absorbed` |
//! | the closure's [`super::decomposition::component`] (`at`, `sigma_bar`) | `component()` (`c.density`, `sigma_bar`), with `FREE_FLIGHT` |
//! | `vertex` (the scattering point, if any) | `scattered` with `p` |
//! | [`crate::medium::MediumView::sigma_bar`] | `sigma_bar()` |
//! | [`crate::medium::sampling::real_collision_probability`] | `real_collision_probability()` |
//! | [`crate::emission::Emission::radiance`] | `emission_radiance()` |
//! | [`crate::medium::phase::PhaseFunction::eval`] | `phase_eval()` |
//! | [`crate::medium::phase::PhaseFunction::sample`] | `sample_henyey_greenstein()` (g = 0 without `HG`) |
//! | `to_light`, `env`, `dir_rng`, `dir`, `b` | `to_light`, `env`, `dir_rng`, `dir`, `b` |
//! | [`crate::rng::Cursor`], [`crate::rng::Cursor::next`] | `Cursor`, `cursor_next()` |
//! | [`crate::rng::path_stream`] | `path_stream()` |
//! | [`PATH_ROULETTE_AFTER`] | `PATH_ROULETTE_AFTER` |

use super::decomposition::{Component, Observed, component};
use super::features::{SharedFeatures, VolpathFeatures};
use super::orders::{Contribution, OrderSink};
use super::tracking::{Collision, RayRole, ShadowRay, TrackObserver, track, transmittance};
use crate::camera::Ray;
use crate::density::{ConstantDensity, Density, DensityField};
use crate::limits::PATH_ROULETTE_AFTER;
use crate::medium::majorant::{ConstantMajorant, MajorantSource};
use crate::medium::motion::Moved;
use crate::medium::sampling::real_collision_probability;
use crate::medium::{Majorant, MediumView};
use crate::render_scene::RenderScene;
use crate::rng::{Cursor, PATH_DIRECTION, PATH_ENV, PATH_FLIGHT, PATH_SHADOW, PixelSampler, path_stream};
use crate::scene::{FreeFlight, TransmittanceEstimator};
use crate::shape::Shape;
use glam::Vec3;

/// What is fixed for a scene (the WGSL side's `scene` uniform and constants).
pub struct Volpath<'a, D: ?Sized, M> {
    /// The medium with its density as a concrete type (coefficients, phase
    /// function, emission).
    pub medium: MediumView<'a, D>,
    /// The majorant.
    pub majorant: M,
    /// The volume.
    pub shape: Shape,
    /// Toward the directional light.
    pub dir_to_light: Vec3,
    /// Its irradiance; zero skips next-event estimation.
    pub irradiance: Vec3,
    /// Background radiance.
    pub background: Vec3,
    /// The background lights the medium.
    pub background_lights: bool,
    /// Scattering events allowed per path.
    pub max_bounces: u32,
    /// Shadow-ray estimator (ignored for a homogeneous medium: closed form).
    pub estimator: TransmittanceEstimator,
    /// Free-flight sampling of the path segments.
    pub free_flight: FreeFlight,
}

impl<D: DensityField + ?Sized, M: MajorantSource> Volpath<'_, D, M> {
    /// Transmittance along `ray` to the volume's exit.
    #[inline]
    fn shadow<O: TrackObserver>(&self, ray: &Ray, rng: &mut Cursor, role: RayRole, observer: &mut O) -> Vec3 {
        let Some(span) = self.shape.intersect(ray) else {
            return Vec3::ONE;
        };
        if D::CONSTANT {
            let d = self.medium.density_at(ray.origin);
            return crate::medium::attenuation(self.medium.sigma_t * (d * (span.1 - span.0)));
        }
        transmittance(self.estimator, &self.medium, &self.majorant, ShadowRay { ray, span, role }, rng, observer)
    }

    /// Radiance arriving at the camera along `camera_ray`; each contribution
    /// also goes to `sink` with its scattering order (`&mut ()`: none).
    pub fn trace<O: TrackObserver, S: OrderSink>(
        &self,
        camera_ray: &Ray,
        sampler: &PixelSampler,
        observer: &mut O,
        sink: &mut S,
    ) -> Vec3 {
        let mut radiance = Vec3::ZERO;
        let mut beta = Vec3::ONE;
        // beta with every albedo factor left out: what roulette reads.
        let mut beta_free = Vec3::ONE;
        let mut ray = *camera_ray;
        let mut bounce = 0u32;
        let medium = &self.medium;
        let sigma_t = medium.sigma_t;
        let mean_t = sigma_t.element_sum() / 3.0;
        let scatters = medium.sigma_s.max_element() > 0.0;
        loop {
            let role = RayRole::Path { bounce };
            let scattered = match self.shape.intersect(&ray) {
                None => None,
                Some(span) => {
                    let mut rng = Cursor::new(sampler.stream(path_stream(bounce, PATH_FLIGHT)));
                    let mut vertex = None;
                    let mut absorbed = false;
                    track(
                        &self.majorant,
                        &ray,
                        span,
                        |s| medium.sigma_bar(s.max),
                        &mut rng,
                        role,
                        observer,
                        |_| {},
                        |t, sigma_bar, seg, rng, observer| {
                            let p = ray.at(t);
                            // The part of the medium tracked: all of it for delta tracking.
                            let Component { at, sigma_bar, control } =
                                component(self.free_flight, medium, p, seg, sigma_bar, rng);
                            let observer = &mut Observed { observer, control };
                            if let Some(e) = medium.emission {
                                // Le where the density was read (moved by motion blur, else p).
                                let le = e.radiance(medium.density.read_point(p));
                                radiance += beta * at.sigma_a * le / sigma_bar;
                                if S::ACTIVE {
                                    sink.add(bounce, Contribution::Emission, beta * at.sigma_t * le / sigma_bar);
                                }
                            }
                            // Real collisions scatter, weighted by the albedo, rather
                            // than being absorbed with probability P_a: the sample is
                            // not thrown away (emission is counted above either way).
                            // Only a medium that does not scatter at all absorbs.
                            let p_real = real_collision_probability(mean_t * at.density, sigma_bar);
                            let (p_a, p_s) = if scatters { (0.0, p_real) } else { (p_real, 0.0) };
                            let p_n = 1.0 - p_a - p_s;
                            let u = rng.next();
                            if u < p_a {
                                absorbed = true;
                                observer.collision(role, t, Collision::Absorb);
                                false
                            } else if u < p_a + p_s {
                                beta *= at.sigma_s / (sigma_bar * p_s);
                                beta_free *= at.sigma_t / (sigma_bar * p_s);
                                vertex = Some(p);
                                observer.collision(role, t, Collision::Scatter);
                                false
                            } else {
                                // p_n > 0 here: u < 1 = p_a + p_s + p_n.
                                let w = (Vec3::splat(sigma_bar) - at.sigma_t).max(Vec3::ZERO) / (sigma_bar * p_n);
                                beta *= w;
                                beta_free *= w;
                                observer.collision(role, t, Collision::Null);
                                true
                            }
                        },
                    );
                    if absorbed {
                        return radiance;
                    }
                    vertex
                }
            };
            let Some(p) = scattered else {
                if bounce == 0 || self.background_lights {
                    let l = beta * self.background;
                    radiance += l;
                    sink.add(bounce, Contribution::Light, l);
                }
                return radiance;
            };
            if bounce == self.max_bounces {
                // One more scattering event than allowed: its light is not counted.
                return radiance;
            }
            bounce += 1;
            // Streams of the vertex just made are those of the segment before it.
            let b = bounce - 1;
            if self.irradiance.max_element() > 0.0 {
                let mut rng = Cursor::new(sampler.stream(path_stream(b, PATH_SHADOW)));
                let to_light = Ray { origin: p, dir: self.dir_to_light };
                let tr = self.shadow(&to_light, &mut rng, RayRole::Shadow { bounce }, observer);
                let l = beta * medium.phase.eval(ray.dir.dot(self.dir_to_light)) * self.irradiance * tr;
                radiance += l;
                sink.add(bounce, Contribution::Light, l);
            }
            if bounce == self.max_bounces && !self.background_lights {
                // No light arrives along a next direction that may not scatter again.
                return radiance;
            }
            let dir_rng = sampler.stream(path_stream(b, PATH_DIRECTION));
            let u = dir_rng.get_2d(0);
            let dir = medium.phase.sample(ray.dir, u.0, u.1);
            if bounce == self.max_bounces {
                // The environment along that direction, by a shadow ray.
                let mut rng = Cursor::new(sampler.stream(path_stream(b, PATH_ENV)));
                let env = Ray { origin: p, dir };
                let tr = self.shadow(&env, &mut rng, RayRole::Environment { bounce }, observer);
                let l = beta * self.background * tr;
                sink.add(bounce, Contribution::Light, l);
                return radiance + l;
            }
            if bounce >= PATH_ROULETTE_AFTER {
                // On the albedo-free throughput: the same paths at every albedo.
                let q = beta_free.max_element().min(1.0);
                // u >= q ends the path (q is never NaN: beta_free is finite).
                if dir_rng.get(2) >= q {
                    return radiance;
                }
                beta /= q;
                beta_free /= q;
            }
            ray = Ray { origin: p, dir };
        }
    }
}

/// volpath for `scene`: the density field and the majorant become concrete types.
pub fn trace<O: TrackObserver, S: OrderSink>(
    scene: &RenderScene,
    shared: &SharedFeatures,
    features: &VolpathFeatures,
    ray: &Ray,
    sampler: &PixelSampler,
    observer: &mut O,
    sink: &mut S,
) -> Vec3 {
    let m = &scene.medium;
    let s = &scene.settings;
    let phase = m.phase_for(shared.hg);
    macro_rules! go {
        ($density:expr, $majorant:expr) => {
            Volpath {
                medium: m.view($density, phase, shared.emit),
                majorant: $majorant,
                shape: scene.shape,
                dir_to_light: scene.light.dir_to_light,
                irradiance: scene.light.irradiance,
                background: scene.background,
                background_lights: shared.env,
                max_bounces: s.max_bounces,
                estimator: features.estimator,
                free_flight: features.free_flight,
            }
            .trace(ray, sampler, observer, sink)
        };
    }
    if let (Some(motion), Density::Sparse(g)) = (&m.motion, &m.density) {
        // Motion blur: the sample's density at its time in the shutter.
        let moved = Moved { density: g.as_ref(), velocity: &motion.velocity, dt_secs: motion.time(sampler) };
        return match &m.majorant {
            Majorant::Grid(mg) => go!(&moved, mg.as_ref()),
            Majorant::Uniform(c) => go!(&moved, *c),
        };
    }
    match (&m.density, &m.majorant) {
        (Density::Constant(d), _) => go!(&ConstantDensity(*d), ConstantMajorant::homogeneous(*d)),
        (Density::Grid(g), Majorant::Grid(mg)) => go!(g.as_ref(), mg.as_ref()),
        (Density::Noise(n), Majorant::Grid(mg)) => go!(n.as_ref(), mg.as_ref()),
        (Density::Grid(g), Majorant::Uniform(c)) => go!(g.as_ref(), *c),
        (Density::Noise(n), Majorant::Uniform(c)) => go!(n.as_ref(), *c),
        (Density::Sparse(g), Majorant::Grid(mg)) => go!(g.as_ref(), mg.as_ref()),
        (Density::Sparse(g), Majorant::Uniform(c)) => go!(g.as_ref(), *c),
    }
}
