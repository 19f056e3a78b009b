//! Which parts of the marcher a scene needs: the key of a specialised pipeline.
//!
//! How it works: [`KernelFeatures::for_scene`] reads a [`RenderScene`] the way
//! `integrator::trace` picks its CPU kernel (constant, noise or grid density;
//! closed-form, marched or baked light; scattering, emission, HG or isotropic)
//! and adds the integrator switches. [`KernelFeatures::constants`] turns it into
//! the pipeline-overridable constants of `shaders/render.wgsl`. With
//! [`KernelPath::General`] it keeps only what changes the image (the density
//! source, shape and integrator switches) and turns everything else on, as the
//! CPU's `trace_general` does, so benchmarks can measure what specialising saves.

use crate::density::Density;
use crate::render_scene::RenderScene;
use crate::renderer::KernelPath;
use crate::scene::{March, Quadrature, Termination};

/// Where densities come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DensityKind {
    /// Homogeneous: no lookup.
    Constant = 0,
    /// Procedural fBm noise.
    Noise = 1,
    /// A voxel grid (from a file or baked).
    Grid = 2,
}

/// How transmittance toward the light is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightKind {
    /// exp(-sigma_t d chord): homogeneous media.
    ClosedForm = 0,
    /// Marched with `light_steps` samples.
    Marched = 1,
    /// Looked up in the baked optical-depth grid.
    Baked = 2,
}

/// The specialisation of the render pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct KernelFeatures {
    /// Box volume (else sphere).
    pub shape_box: bool,
    /// Density source.
    pub density: DensityKind,
    /// Light transmittance strategy.
    pub light: LightKind,
    /// The medium scatters (sigma_s > 0).
    pub scatter: bool,
    /// The medium emits.
    pub emit: bool,
    /// Henyey-Greenstein (else isotropic).
    pub hg: bool,
    /// Early termination.
    pub termination: Termination,
    /// Backward marching.
    pub backward: bool,
    /// Energy-conserving quadrature (else Riemann).
    pub energy_conserving: bool,
    /// Jittered samples along rays.
    pub jitter: bool,
    /// Jittered positions in pixels.
    pub pixel_jitter: bool,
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
        };
        let baked = scene.light_cache.is_some();
        let base = Self {
            shape_box: matches!(scene.shape, crate::shape::Shape::Box { .. }),
            density,
            light: LightKind::Marched,
            scatter: true,
            emit: true,
            hg: true,
            termination: s.termination,
            backward: s.march == March::Backward,
            energy_conserving: s.quadrature == Quadrature::EnergyConserving,
            jitter: s.jitter,
            pixel_jitter: s.pixel_jitter,
        };
        match path {
            KernelPath::General => Self { light: if baked { LightKind::Baked } else { LightKind::Marched }, ..base },
            KernelPath::Specialized => Self {
                light: match (density, baked) {
                    (DensityKind::Constant, _) => LightKind::ClosedForm,
                    (_, true) => LightKind::Baked,
                    (_, false) => LightKind::Marched,
                },
                scatter: m.scatters(),
                emit: m.emission.is_some(),
                hg: !matches!(m.phase, crate::phase::PhaseFunction::Isotropic),
                ..base
            },
        }
    }

    /// The values of the overridable constants in shaders/render.wgsl.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        let termination = match self.termination {
            Termination::None => 0.0,
            Termination::Cutoff => 1.0,
            Termination::Roulette => 2.0,
        };
        vec![
            ("SHAPE_BOX", b(self.shape_box)),
            ("DENSITY_KIND", self.density as u32 as f64),
            ("LIGHT_KIND", self.light as u32 as f64),
            ("SCATTER", b(self.scatter)),
            ("EMIT", b(self.emit)),
            ("HG", b(self.hg)),
            ("TERMINATION", termination),
            ("BACKWARD", b(self.backward)),
            ("ENERGY_CONSERVING", b(self.energy_conserving)),
            ("JITTER", b(self.jitter)),
            ("PIXEL_JITTER", b(self.pixel_jitter)),
        ]
    }

    /// Specialisations that take every value of every constant, each enum value
    /// with every other enum value and with all on/off flags both on, both off and
    /// alternating (for shader validation).
    pub fn covering_set() -> Vec<Self> {
        let mut v = Vec::new();
        for density in [DensityKind::Constant, DensityKind::Noise, DensityKind::Grid] {
            for light in [LightKind::ClosedForm, LightKind::Marched, LightKind::Baked] {
                for termination in [Termination::None, Termination::Cutoff, Termination::Roulette] {
                    for bits in [0u32, 0xFF, 0xAA, 0x55] {
                        let bit = |i: u32| bits & (1 << i) != 0;
                        v.push(Self {
                            shape_box: bit(0),
                            density,
                            light,
                            scatter: bit(1),
                            emit: bit(2),
                            hg: bit(3),
                            termination,
                            backward: bit(4),
                            energy_conserving: bit(5),
                            jitter: bit(6),
                            pixel_jitter: bit(7),
                        });
                    }
                }
            }
        }
        v
    }
}

impl std::fmt::Display for KernelFeatures {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {:?} density, {:?} light{}{}{}, {:?} termination, {}, {}",
            if self.shape_box { "box" } else { "sphere" },
            self.density,
            self.light,
            if self.scatter { ", scattering" } else { "" },
            if self.emit { ", emission" } else { "" },
            if self.hg { ", HG" } else { ", isotropic" },
            self.termination,
            if self.backward { "backward" } else { "forward" },
            if self.energy_conserving { "energy-conserving" } else { "Riemann" },
        )
    }
}
