//! Which parts of the marcher a scene needs, decided once for both backends.
//!
//! How it works: [`KernelFeatures::for_scene`] reads a [`RenderScene`] into what
//! both integrators share ([`SharedFeatures`]: the shape, the density source,
//! whether the medium scatters and emits, HG or isotropic, the environment, pixel
//! jitter and the sampler) and the integrator chosen, with what only it reads
//! ([`IntegratorFeatures`]: the ray marcher's light strategy (closed form for a
//! homogeneous medium, the baked light depth where the scene has one, marched
//! otherwise), termination, direction, quadrature, jitter and skipping; volpath's
//! shadow-ray estimator and free-flight sampling). Both backends specialise on the result and on nothing
//! else: the CPU monomorphises its loops on it ([`super::trace`]); the GPU turns
//! it into pipeline-overridable constants (`gpu::pipeline_constants`) and keys its
//! pipeline cache with it. With [`KernelPath::General`] it keeps only what changes
//! the image (the density source, shape, light bake and integrator switches) and
//! turns everything else on, so benchmarks can measure what specialising saves.

use crate::density::Density;
use crate::emission::EmissionKind;
use crate::render_scene::RenderScene;
use crate::scene::{FreeFlight, IntegratorKind, March, Quadrature, Termination, TransmittanceEstimator};

/// Which kernel runs: the one specialised for the scene, or the general one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum KernelPath {
    /// The kernel specialised for the scene (the default).
    #[default]
    Specialized,
    /// The general kernel that does every feature's work (for comparison).
    General,
}

/// Where densities come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DensityKind {
    /// Homogeneous: no lookup.
    Constant,
    /// Procedural fBm noise.
    Noise,
    /// A voxel grid (from a file or baked).
    Grid,
    /// A sparse grid of bricks (an OpenVDB file).
    Sparse,
}

/// How transmittance toward the light is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightKind {
    /// exp(-sigma_t d chord): homogeneous media.
    ClosedForm,
    /// Marched with `light_steps` samples.
    Marched,
    /// Looked up in the baked optical-depth grid.
    Baked,
}

/// The specialisation of the render pipeline: what both integrators share, and
/// the integrator chosen with its own features. The variant of
/// [`Self::integrator`] is the one choice of integrator: [`super::trace`] and
/// the GPU's `VOLPATH` constant both read it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct KernelFeatures {
    /// What both integrators read.
    pub shared: SharedFeatures,
    /// The integrator and what only it reads.
    pub integrator: IntegratorFeatures,
}

/// What both integrators read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SharedFeatures {
    /// Box volume (else sphere).
    pub shape_box: bool,
    /// Density source.
    pub density: DensityKind,
    /// The medium scatters (sigma_s > 0).
    pub scatter: bool,
    /// The medium emits.
    pub emit: bool,
    /// Where Le comes from, when `emit` (else `Constant`: no pipeline split).
    pub emission: EmissionKind,
    /// Henyey-Greenstein (else isotropic).
    pub hg: bool,
    /// Jittered positions in pixels.
    pub pixel_jitter: bool,
    /// The background lights the medium (an environment light).
    pub env: bool,
    /// How the random numbers relate across frames and pixels.
    pub sampler: crate::rng::SamplerKind,
    /// Motion blur (`render.shutter` > 0): each camera sample draws a time
    /// and reads the medium moved to it (`medium::motion`).
    pub motion: bool,
}

/// The integrator, with the features only it reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum IntegratorFeatures {
    /// The single-scattering ray marcher.
    RayMarch(RayMarchFeatures),
    /// Null-scattering path tracing.
    Volpath(VolpathFeatures),
}

/// What only the ray marcher reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RayMarchFeatures {
    /// Light transmittance strategy.
    pub light: LightKind,
    /// Early termination.
    pub termination: Termination,
    /// Backward marching.
    pub backward: bool,
    /// Energy-conserving quadrature (else Riemann).
    pub energy_conserving: bool,
    /// Jittered samples along rays.
    pub jitter: bool,
    /// Skip subsegments in empty majorant cells (a heterogeneous density whose
    /// majorant grid has enough empty cells; the CPU only, the GPU marches
    /// every subsegment, for the same image).
    pub skip_empty: bool,
    /// Octaves of the multiple-scattering approximation (`render.octaves`;
    /// 1, today's single scattering, wherever the medium does not scatter):
    /// above 1 the marcher sums them (`ray_march::octaves`).
    pub octaves: u32,
}

impl RayMarchFeatures {
    /// The quadrature these features name.
    pub fn quadrature(&self) -> Quadrature {
        if self.energy_conserving { Quadrature::EnergyConserving } else { Quadrature::Riemann }
    }

    /// What a volpath pipeline sets the ray marcher's constants to (it never
    /// reads them; fixed values keep its pipeline cache to one entry).
    pub const UNUSED: Self = Self {
        light: LightKind::Marched,
        termination: Termination::None,
        backward: false,
        energy_conserving: true,
        jitter: true,
        skip_empty: false,
        octaves: 1,
    };
}

/// What only volpath reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VolpathFeatures {
    /// Shadow-ray transmittance estimator (heterogeneous media; else always
    /// `Ratio`, so that it never splits the pipeline cache for nothing).
    pub estimator: TransmittanceEstimator,
    /// Free-flight sampling of the path segments (heterogeneous media; else
    /// always `Delta`: a homogeneous medium has no lookup to save).
    pub free_flight: FreeFlight,
}

impl VolpathFeatures {
    /// What a ray-marching pipeline sets volpath's constants to.
    pub const UNUSED: Self = Self { estimator: TransmittanceEstimator::Ratio, free_flight: FreeFlight::Delta };
}

impl KernelFeatures {
    /// What `scene` needs on `path`.
    pub fn for_scene(scene: &RenderScene, path: KernelPath) -> Self {
        let m = &scene.medium;
        let s = &scene.settings;
        let density = match m.density {
            Density::Constant(_) => DensityKind::Constant,
            Density::Noise(_) => DensityKind::Noise,
            Density::Grid(_) => DensityKind::Grid,
            Density::Sparse(_) => DensityKind::Sparse,
        };
        let baked = scene.light_depth.is_some();
        let specialized = path == KernelPath::Specialized;
        let shared = SharedFeatures {
            shape_box: matches!(scene.shape, crate::shape::Shape::Box { .. }),
            density,
            // The general kernel does every feature's work.
            scatter: !specialized || m.scatters(),
            emit: !specialized || m.emission.is_some(),
            emission: m.emission.as_ref().map_or(EmissionKind::Constant, |e| e.kind()),
            hg: !specialized || !matches!(m.phase, crate::medium::phase::PhaseFunction::Isotropic),
            pixel_jitter: s.pixel_jitter,
            // Nothing to light, or nothing lit: the environment costs nothing.
            env: scene.background_lights && (!specialized || (m.scatters() && scene.background.max_element() > 0.0)),
            sampler: s.sampler,
            motion: m.motion.is_some(),
        };
        let integrator = match s.integrator {
            IntegratorKind::RayMarch => IntegratorFeatures::RayMarch(RayMarchFeatures {
                light: match (density, baked, specialized) {
                    (DensityKind::Constant, _, true) => LightKind::ClosedForm,
                    (_, true, _) => LightKind::Baked,
                    (_, false, _) => LightKind::Marched,
                },
                termination: s.termination,
                backward: s.march == March::Backward,
                energy_conserving: s.quadrature == Quadrature::EnergyConserving,
                jitter: s.jitter,
                skip_empty: s.skip_empty
                    && matches!(&m.majorant, crate::medium::Majorant::Grid(g)
                        if g.empty_fraction() >= crate::limits::SKIP_EMPTY_MIN_FRACTION),
                // What nothing scatters has no octave to add.
                octaves: if shared.scatter { s.octaves.count } else { 1 },
            }),
            IntegratorKind::Volpath => IntegratorFeatures::Volpath(VolpathFeatures {
                estimator: if density != DensityKind::Constant {
                    s.transmittance
                } else {
                    TransmittanceEstimator::Ratio
                },
                free_flight: if density != DensityKind::Constant { s.free_flight } else { FreeFlight::Delta },
            }),
        };
        Self { shared, integrator }
    }

    /// Which integrator runs.
    pub fn integrator_kind(&self) -> IntegratorKind {
        match self.integrator {
            IntegratorFeatures::RayMarch(_) => IntegratorKind::RayMarch,
            IntegratorFeatures::Volpath(_) => IntegratorKind::Volpath,
        }
    }

    /// The ray marcher's features, or [`RayMarchFeatures::UNUSED`] under volpath.
    pub fn ray_march(&self) -> RayMarchFeatures {
        match self.integrator {
            IntegratorFeatures::RayMarch(r) => r,
            IntegratorFeatures::Volpath(_) => RayMarchFeatures::UNUSED,
        }
    }

    /// volpath's features, or [`VolpathFeatures::UNUSED`] under the ray marcher.
    pub fn volpath(&self) -> VolpathFeatures {
        match self.integrator {
            IntegratorFeatures::Volpath(v) => v,
            IntegratorFeatures::RayMarch(_) => VolpathFeatures::UNUSED,
        }
    }
}

impl std::fmt::Display for KernelFeatures {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.shared;
        if let IntegratorFeatures::Volpath(_) = self.integrator {
            write!(f, "volpath, ")?;
        }
        write!(
            f,
            "{} {:?} density{}{}{}{}",
            if s.shape_box { "box" } else { "sphere" },
            s.density,
            if s.scatter { ", scattering" } else { "" },
            if s.emit { ", emission" } else { "" },
            if s.hg { ", HG" } else { ", isotropic" },
            if s.env { ", environment" } else { "" },
        )?;
        if s.motion {
            write!(f, ", motion blur")?;
        }
        match self.integrator {
            IntegratorFeatures::RayMarch(r) => write!(
                f,
                ", {:?} light, {:?} termination, {}, {}",
                r.light,
                r.termination,
                if r.backward { "backward" } else { "forward" },
                if r.energy_conserving { "energy-conserving" } else { "Riemann" },
            )
            .and_then(|()| if r.octaves > 1 { write!(f, ", {} octaves", r.octaves) } else { Ok(()) }),
            IntegratorFeatures::Volpath(v) => {
                write!(f, ", {:?} shadow rays", v.estimator)?;
                match v.free_flight {
                    FreeFlight::Delta => Ok(()),
                    FreeFlight::Decomposition => write!(f, ", decomposition tracking"),
                }
            }
        }
    }
}
