//! The march along one camera ray: subsegments from t0 to t1 (or back), each one
//! sample of density, attenuation, light and source, combined forward (carrying T,
//! with termination) or backward (compositing). See the module doc of
//! [`crate::integrator`] for the maths and the Rust <-> WGSL name table.
//!
//! How it works: [`Marcher`] holds what is fixed for a scene (the density field,
//! the light strategy, the coefficients, the settings), [`MarchInputs`] what every
//! subsegment of one ray shares, and [`Marcher::subsegment`] computes one
//! [`Subsegment`]. The loop is generic over the density field and the light
//! strategy, and `SCATTER` / `EMIT` are const parameters, so each scene runs code
//! with exactly the work it needs. A constant density has the same factors on
//! every subsegment: they are computed once per ray.

use super::light::LightTransmittance;
use super::octaves::{OctaveSet, octave_sum};
use super::quadrature::{Factors, factors};
use super::skip::Occupancy;
use crate::camera::Ray;
use crate::density::DensityField;
use crate::density::chunk::{CHUNK, PointChunk};
use crate::integrator::features::RayMarchFeatures;
use crate::limits::MAX_OCTAVES;
use crate::medium::MediumView;
use crate::medium::majorant::MajorantGrid;
use crate::render_scene::IntegratorSettings;
use crate::rng::{PixelSampler, STREAM_CAMERA, STREAM_ENV_DIR, STREAM_ENV_LIGHT_BASE, STREAM_ROULETTE, Stream};
use crate::scene::Termination;
use crate::shape::Shape;
use glam::Vec3;

/// The background as a uniform environment that lights the medium
/// (`background_lights`): at each camera sample, one direction w drawn from the
/// phase function (so p / pdf = 1) adds `sigma_s L_env T(x, w)`, with T in closed
/// form for a homogeneous medium and marched with `light_steps` samples otherwise.
#[derive(Clone, Copy, Debug)]
pub struct EnvLight {
    /// The environment's radiance (the background).
    pub radiance: Vec3,
    /// The volume, whose exit along w ends the transmittance.
    pub shape: Shape,
}

/// One camera-ray subsegment as the marcher computed it (the ray probe shows these).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Subsegment {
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

/// Receives each subsegment of a march; `()` receives nothing and costs nothing.
pub trait MarchObserver {
    /// Whether it looks at what it receives (false: a skipped subsegment's
    /// sample position is not worth computing).
    const OBSERVES: bool = true;

    /// Called once per subsegment, in marching order.
    fn subsegment(&mut self, _s: &Subsegment) {}
}

impl MarchObserver for () {
    const OBSERVES: bool = false;

    #[inline(always)]
    fn subsegment(&mut self, _s: &Subsegment) {}
}

impl MarchObserver for Vec<Subsegment> {
    fn subsegment(&mut self, s: &Subsegment) {
        self.push(*s);
    }
}

/// A list of subsegments watches nothing of the trackers (volpath leaves it empty).
impl crate::integrator::TrackObserver for Vec<Subsegment> {}

/// What is fixed for a scene: the WGSL side's `scene` uniform and constants.
pub struct Marcher<'a, D: ?Sized, L> {
    /// The medium with its density as a concrete type (coefficients, phase
    /// function, emission).
    pub medium: MediumView<'a, D>,
    /// Light transmittance strategy.
    pub light: L,
    /// Integrator settings (the numbers: steps, roulette threshold and d).
    pub settings: &'a IntegratorSettings,
    /// The switches the kernel is specialised on (jitter, direction,
    /// quadrature, termination), which the GPU's pipeline constants carry too.
    pub features: RayMarchFeatures,
    /// The environment light, where the background lights the medium.
    pub env: Option<EnvLight>,
    /// The majorant grid whose empty cells the march skips
    /// (`KernelFeatures::skip_empty`), else `None`.
    pub skip: Option<&'a MajorantGrid>,
    /// The octaves of multiple scattering where `features.octaves` > 1
    /// (`super::octaves`), else `None`: single scattering.
    pub octaves: Option<OctaveSet>,
}

/// What every subsegment of one ray shares.
pub struct MarchInputs<'r> {
    /// The camera ray.
    pub ray: &'r Ray,
    /// Entry parameter.
    pub t0: f32,
    /// Subsegment length.
    pub dx: f32,
    /// A constant density and its factors (computed once per ray; unused for a
    /// varying density).
    pub constant: ConstantSubsegment,
    /// phase(cos theta) * E for this ray.
    pub phase_irradiance: Vec3,
    /// The octaves' a^i p(g c^i, cos theta) E for this ray
    /// ([`OctaveSet::sun_weights`]; zero without octaves).
    pub octave_sun: [Vec3; MAX_OCTAVES],
    /// The pixel's random numbers.
    pub sampler: &'r PixelSampler,
    /// Jitter of the camera samples.
    pub cam: Stream,
}

/// What every subsegment of a ray through a constant density shares.
#[derive(Clone, Copy, Debug)]
pub struct ConstantSubsegment {
    /// The density (clamped).
    pub density: f32,
    /// Its attenuation and weight over one subsegment.
    pub factors: Factors,
}

/// Result of marching one ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchResult {
    /// In-scattered plus emitted radiance.
    pub radiance: Vec3,
    /// Transmittance from t0 to t1 (after any roulette weighting).
    pub transmittance: Vec3,
}

/// What a march carries from subsegment to subsegment.
#[derive(Clone, Copy, Debug)]
pub struct MarchState {
    /// Radiance gathered so far.
    pub radiance: Vec3,
    /// Transmittance so far (forward) or of the part composited (backward).
    pub transmittance: Vec3,
}

impl<D: DensityField + ?Sized, L: LightTransmittance> Marcher<'_, D, L> {
    /// Subsegment `i` of the ray `m`.
    #[inline]
    pub fn subsegment<const SCATTER: bool, const EMIT: bool>(&self, m: &MarchInputs, i: u32) -> Subsegment {
        let (t, p) = self.sample_point(m, i);
        let d = if D::CONSTANT { m.constant.density } else { self.medium.density_at(p) };
        let light_depth = self.light_depth_at::<SCATTER>(m, i, p, d);
        self.subsegment_at::<SCATTER, EMIT>(m, i, t, p, d, light_depth)
    }

    /// The optical depth toward the light of sample `i` at `p` (density `d`):
    /// only where the sample scatters (0 elsewhere, never used).
    #[inline(always)]
    fn light_depth_at<const SCATTER: bool>(&self, m: &MarchInputs, i: u32, p: Vec3, d: f32) -> Vec3 {
        if SCATTER && d > 0.0 { self.light.depth(p, i, m.sampler) } else { Vec3::ZERO }
    }

    /// Subsegment `i` where the occupancy says it is empty: no lookup; its sample
    /// position only for an observer that looks.
    #[inline(always)]
    fn skipped(&self, m: &MarchInputs, i: u32, observes: bool) -> Subsegment {
        let t = if observes { self.sample_point(m, i).0 } else { 0.0 };
        Subsegment {
            index: i,
            t,
            density: 0.0,
            attenuation: Vec3::ONE,
            weighted_source: Vec3::ZERO,
            light_transmittance: Vec3::ONE,
        }
    }

    /// Subsegment `i`, or the empty one where `occupancy` rules density out.
    #[inline(always)]
    fn subsegment_or_skip<const SCATTER: bool, const EMIT: bool>(
        &self,
        m: &MarchInputs,
        i: u32,
        occupancy: &mut Option<Occupancy>,
        observes: bool,
    ) -> Subsegment {
        if occupancy.as_mut().is_some_and(|o| !o.occupied(i)) {
            self.skipped(m, i, observes)
        } else {
            self.subsegment::<SCATTER, EMIT>(m, i)
        }
    }

    /// The ray parameter and position of camera sample `i`.
    #[inline(always)]
    fn sample_point(&self, m: &MarchInputs, i: u32) -> (f32, Vec3) {
        self.sample_point_at(m, i, if self.features.jitter { m.cam.get(i) } else { 0.5 })
    }

    /// [`Self::sample_point`] at jitter `u` (0.5 without jitter).
    #[inline(always)]
    fn sample_point_at(&self, m: &MarchInputs, i: u32, u: f32) -> (f32, Vec3) {
        let t = m.t0 + (i as f32 + u) * m.dx;
        (t, m.ray.at(t))
    }

    /// Subsegment `i`, its sample at `t` (point `p`) of density `d` (clamped),
    /// with `light_depth` from [`Self::light_depth_at`].
    #[inline(always)]
    fn subsegment_at<const SCATTER: bool, const EMIT: bool>(
        &self,
        m: &MarchInputs,
        i: u32,
        t: f32,
        p: Vec3,
        d: f32,
        light_depth: Vec3,
    ) -> Subsegment {
        let empty = Subsegment {
            index: i,
            t,
            density: 0.0,
            attenuation: Vec3::ONE,
            weighted_source: Vec3::ZERO,
            light_transmittance: Vec3::ONE,
        };
        if d <= 0.0 {
            return empty;
        }
        let f = if D::CONSTANT {
            m.constant.factors
        } else {
            factors(self.medium.sigma_t, d, m.dx, self.features.quadrature())
        };
        let mut src = Vec3::ZERO;
        let light_t = if SCATTER { crate::medium::attenuation(light_depth) } else { Vec3::ONE };
        if SCATTER {
            // (w * d sigma_s) <= 1 first, so huge coefficients never meet a
            // huge phase value in one product.
            let scattered = f.weight * (self.medium.sigma_s * d);
            match &self.octaves {
                None => {
                    src += scattered * m.phase_irradiance * light_t;
                    if let Some(env) = &self.env {
                        src += scattered * env.radiance * crate::medium::attenuation(self.env_depth(env, m, p, d, i));
                    }
                }
                Some(o) => {
                    src += scattered * octave_sum(o, &m.octave_sun, light_depth);
                    if let Some(env) = &self.env {
                        src += scattered * octave_sum(o, &o.env_weights, self.env_depth(env, m, p, d, i));
                    }
                }
            }
        }
        if EMIT {
            // The general kernel runs this for a medium that emits nothing: Le
            // is then zero, which adds nothing.
            if let Some(e) = self.medium.emission {
                // Where the density was read (moved by motion blur, else p).
                src += (f.weight * (self.medium.sigma_a * d)) * e.radiance(self.medium.density.read_point(p));
            }
        }
        Subsegment {
            index: i,
            t,
            density: d,
            attenuation: f.attenuation,
            weighted_source: src,
            light_transmittance: light_t,
        }
    }

    /// Optical depth from `p` (density `d`) along the environment direction of
    /// camera sample `i` (its transmittance is `attenuation` of it).
    #[inline]
    fn env_depth(&self, env: &EnvLight, m: &MarchInputs, p: Vec3, d: f32, i: u32) -> Vec3 {
        let dirs = m.sampler.stream(STREAM_ENV_DIR);
        let (u1, u2) = dirs.get_2d(i);
        let w = self.medium.phase.sample(m.ray.dir, u1, u2);
        if D::CONSTANT {
            return self.medium.sigma_t * (d * env.shape.exit_distance(p, w));
        }
        let ray = Ray { origin: p, dir: w };
        let Some((t0, t1)) = env.shape.intersect(&ray) else {
            return Vec3::ZERO;
        };
        let s = self.settings;
        let stream = m.sampler.stream(STREAM_ENV_LIGHT_BASE.wrapping_add(i));
        let depth = crate::density::optical_depth(
            self.medium.density,
            &ray,
            t0,
            t1,
            s.light_steps,
            self.features.jitter.then_some(&stream),
        );
        self.medium.sigma_t * depth
    }

    /// Marches [t0, t1] of `ray`, reporting every subsegment to `observer`.
    /// `phase_irradiance` is phase(cos theta) * E for this ray.
    #[inline]
    pub fn march<const SCATTER: bool, const EMIT: bool, O: MarchObserver>(
        &self,
        ray: &Ray,
        (t0, t1): (f32, f32),
        phase_irradiance: Vec3,
        sampler: &PixelSampler,
        observer: &mut O,
    ) -> MarchResult {
        let s = self.settings;
        let n = s.step_count(t1 - t0);
        let dx = (t1 - t0) / n as f32;
        let constant = if D::CONSTANT {
            let d = self.medium.density_at(ray.origin);
            ConstantSubsegment { density: d, factors: factors(self.medium.sigma_t, d, dx, self.features.quadrature()) }
        } else {
            ConstantSubsegment { density: 0.0, factors: Factors { attenuation: Vec3::ONE, weight: Vec3::ZERO } }
        };
        let octave_sun = self.octaves.map_or([Vec3::ZERO; MAX_OCTAVES], |o| o.sun_weights(ray.dir));
        let cam = sampler.stream(STREAM_CAMERA);
        let m = MarchInputs { ray, t0, dx, constant, phase_irradiance, octave_sun, sampler, cam };
        let mut occupancy = self.skip.map(|g| Occupancy::new(g, ray, (t0, t1), dx, n, self.features.backward));
        let mut st = MarchState { radiance: Vec3::ZERO, transmittance: Vec3::ONE };
        match self.features.backward {
            false => {
                // A chunk's jitter numbers and positions first, then its
                // densities, then its light transmittances, then the rest of each
                // subsegment in order: the lookups of a chunk wait neither on one
                // another nor on the march's running sums, so they overlap, and a
                // grid looks them up eight at a time (`density::chunk`). A
                // constant density takes the same path (its "lookup" is the
                // constant; its factors were computed once per ray). Samples
                // after a termination within the chunk are looked up for
                // nothing; the image is the same bits.
                let roulette = sampler.stream(STREAM_ROULETTE);
                let mut jitter = [0.5f32; CHUNK];
                let mut ts = [0.0f32; CHUNK];
                let mut points = PointChunk::default();
                let mut densities = [0.0f32; CHUNK];
                let mut light_depth = [Vec3::ZERO; CHUNK];
                let mut i0 = 0;
                'march: while i0 < n {
                    let len = (n - i0).min(CHUNK as u32) as usize;
                    if self.features.jitter {
                        m.cam.get_chunk(i0, &mut jitter);
                    }
                    for (k, (t, u)) in ts.iter_mut().zip(jitter).enumerate() {
                        let (tk, p) = self.sample_point_at(&m, i0 + k as u32, u);
                        *t = tk;
                        points.set(k, p);
                    }
                    // Skipping acts on whole chunks: within one the lookups run
                    // eight at a time anyway, and a sample in an empty cell
                    // looks up 0 (the majorant bounds every value there).
                    if occupancy.as_mut().is_none_or(|o| o.any_occupied(i0, i0 + len as u32)) {
                        self.medium.density_chunk(&points, len, &mut densities);
                        if SCATTER {
                            self.light.depth_chunk(&points, &densities, (i0, len), sampler, &mut light_depth);
                        }
                    } else {
                        densities[..len].fill(0.0);
                    }
                    for k in 0..len {
                        let i = i0 + k as u32;
                        let (p, d) = (points.get(k), densities[k]);
                        let sub = self.subsegment_at::<SCATTER, EMIT>(&m, i, ts[k], p, d, light_depth[k]);
                        observer.subsegment(&sub);
                        if !forward_step(&mut st, &sub, self.features.termination, s, &roulette, i) {
                            break 'march;
                        }
                    }
                    i0 += len as u32;
                }
            }
            true => {
                for i in (0..n).rev() {
                    let sub = self.subsegment_or_skip::<SCATTER, EMIT>(&m, i, &mut occupancy, O::OBSERVES);
                    observer.subsegment(&sub);
                    backward_step(&mut st, &sub);
                }
            }
        }
        MarchResult { radiance: st.radiance, transmittance: st.transmittance }
    }
}

/// Forward marching: T carried from t0, then termination (roulette draws number
/// `i` of its stream). Returns false when the ray is terminated (cut off, or
/// killed by roulette).
#[inline(always)]
fn forward_step(
    st: &mut MarchState,
    sub: &Subsegment,
    termination: Termination,
    s: &IntegratorSettings,
    roulette: &Stream,
    i: u32,
) -> bool {
    st.radiance += st.transmittance * sub.weighted_source;
    st.transmittance *= sub.attenuation;
    if termination != Termination::None && st.transmittance.max_element() < s.roulette_threshold {
        if termination == Termination::Cutoff {
            // Treat the rest of the ray as opaque: what lies behind (medium and
            // background) is dropped, the bias roulette removes.
            st.transmittance = Vec3::ZERO;
            return false;
        }
        // Survive with probability 1/d: u < 1/d, written as u * d < 1.
        if roulette.get(i) * s.roulette_d < 1.0 {
            st.transmittance *= s.roulette_d;
        } else {
            st.transmittance = Vec3::ZERO;
            return false;
        }
    }
    true
}

/// Backward marching: composite L = L * att + w S from t1 toward t0.
#[inline]
fn backward_step(st: &mut MarchState, sub: &Subsegment) {
    st.radiance = st.radiance * sub.attenuation + sub.weighted_source;
    st.transmittance *= sub.attenuation;
}
