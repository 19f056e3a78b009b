//! The participating medium: what fills the volume, asked the same two questions
//! by every integrator, the probe, the study, the lessons and the GPU's scene
//! parameters: "what is the medium at this point" and "what bounds it along this
//! ray".
//!
//! How it works: [`Medium`] is the scene's medium in renderer units: the
//! coefficients at density 1 (sigma_a, sigma_s and their sum sigma_t), the
//! [`phase`] function, the emission, the [`Density`] field and its
//! [`Majorant`] (one bound for a homogeneous medium, a [`majorant`] grid of
//! per-cell bounds otherwise) with the factor `render.majorant_scale`. An
//! integrator compiled for one density type takes the medium through
//! [`Medium::view`], a [`MediumView`] whose density is that concrete type: its
//! [`MediumView::at`] answers the properties at a point (density clamped to
//! [`MAX_DENSITY`] there and nowhere else), and [`Medium::sigma_bar_scale`] is
//! the one place where a majorant (a density bound) becomes a sampling density
//! (`max_c sigma_t(c) * majorant_scale`). The samples integrators draw from
//! these quantities, with their pdfs, are in [`sampling`].
//!
//! Names are the same in Rust and in `shaders/medium/` (`medium.wgsl` for this
//! file, `phase.wgsl`, `sampling.wgsl`, `dda.wgsl` for [`majorant::dda`]). The
//! medium's coefficients are in the `scene` uniform, and a method becomes a
//! function with its type as a prefix where the bare name would be ambiguous
//! (`Dda::next` is `dda_next()`):
//!
//! | Rust | WGSL |
//! |---|---|
//! | [`Medium`]'s `sigma_a`, `sigma_s`, `sigma_t` (at density 1) | `scene.sigma_a`, `scene.sigma_s`, `scene.sigma_t` |
//! | [`Medium::sigma_bar_scale`], [`MediumView::sigma_scale`] | `scene.sigma_scale` |
//! | [`MediumView::density_at`] (the clamp to [`MAX_DENSITY`]) | `density_at()` (the clamp to `MAX_DENSITY`), over `noise_density()`, `grid_lookup()`, `sparse_lookup()` by `DENSITY_KIND` |
//! | [`MediumView::at`], [`MediumProperties`] | none: the integrators multiply `scene.sigma_a`, `scene.sigma_s`, `scene.sigma_t` by `density_at()` where they use them |
//! | [`MediumView::sigma_bar`] | `sigma_bar()` |
//! | [`attenuation`] (the GPU's differs, see [`crate::integrator::ray_march::quadrature`]) | `attenuation()` (with a series below `SERIES_BELOW`) |
//! | [`Medium::phase_for`] then [`phase::PhaseFunction::eval`] | `phase_eval()`, by `HG` |
//! | [`phase::INV_4PI`], [`phase::henyey_greenstein`] | `INV_4PI`, `henyey_greenstein()` |
//! | [`phase::sample_henyey_greenstein`] ([`phase::PhaseFunction::sample`]) | `sample_henyey_greenstein()` |
//! | [`phase::PhaseFunction::pdf`], [`sampling::exponential_pdf`] | none: the GPU's weights p / pdf are 1 |
//! | [`sampling::exponential`] | `exponential()` |
//! | [`sampling::real_collision_probability`] | `real_collision_probability()` |
//! | [`majorant::MajorantSegment`] (`t0`, `t1`, `max`, `min`) | `MajorantSegment` (`MajorantSegment.t0`, `MajorantSegment.t1`, `MajorantSegment.max`, `MajorantSegment.min`) |
//! | [`majorant::Dda`], [`majorant::Dda::new`], its `Iterator::next` | `Dda`, `dda_new()`, `dda_next()` |
//! | `f32::INFINITY` (a zero direction component in the DDA) | `F32_MAX` |
//! | [`majorant::MajorantGrid`], [`majorant::MajorantGrid::cell`], [`majorant::MajorantGrid::resolution`] | `scene.majorant` with `majorant_data`, `majorant_cell()`, `majorant_resolution()` |
//! | [`majorant::ConstantMajorant`] (`max`, `min`) | `scene.majorant_max`, `scene.majorant_min` |

pub mod majorant;
pub mod motion;
pub mod phase;
pub mod sampling;

use crate::density::chunk::{CHUNK, PointChunk};
use crate::density::{Density, DensityField};
use crate::emission::Emission;
use crate::limits::MAX_DENSITY;
use glam::Vec3;
use majorant::{ConstantMajorant, MajorantGrid};
use phase::PhaseFunction;
use std::sync::Arc;

/// Beer-Lambert: the transmittance exp(-tau) per channel of an optical depth
/// tau; one exp for a grey value. (The GPU's `attenuation()` takes a series for
/// tiny depths, see `integrator::ray_march::quadrature`.)
#[inline]
pub fn attenuation(optical_depth: Vec3) -> Vec3 {
    let v = optical_depth;
    if v.x == v.y && v.y == v.z {
        return Vec3::splat((-v.x).exp());
    }
    Vec3::new((-v.x).exp(), (-v.y).exp(), (-v.z).exp())
}

/// Bounds of the density for tracking (volpath; empty-space skipping).
#[derive(Clone, Debug)]
pub enum Majorant {
    /// One bound everywhere: a homogeneous medium.
    Uniform(ConstantMajorant),
    /// A grid of per-cell bounds over the volume's bounds.
    Grid(Arc<MajorantGrid>),
}

/// The medium's coefficients, phase function, emission, density and majorant.
#[derive(Clone, Debug)]
pub struct Medium {
    /// Absorption per unit length at density 1.
    pub sigma_a: Vec3,
    /// Scattering per unit length at density 1.
    pub sigma_s: Vec3,
    /// sigma_a + sigma_s.
    pub sigma_t: Vec3,
    /// Phase function (isotropic when g = 0).
    pub phase: PhaseFunction,
    /// Emitted radiance Le, if the medium emits.
    pub emission: Option<Emission>,
    /// The density field (a baked grid when the scene baked its noise).
    pub density: Density,
    /// Bounds of the density, cell by cell.
    pub majorant: Majorant,
    /// Factor on every majorant (>= 1, `render.majorant_scale`).
    pub majorant_scale: f32,
    /// Motion blur (`render.shutter` > 0): the velocity and the shutter; the
    /// majorant then bounds the moved density ([`motion`]).
    pub motion: Option<motion::Motion>,
}

impl Medium {
    /// True when there is any scattering to compute.
    pub fn scatters(&self) -> bool {
        self.sigma_s.max_element() > 0.0
    }

    /// What a majorant (a density bound) is multiplied by to give the sampling
    /// density of tracking, sigma_bar: the largest channel of sigma_t (so that
    /// sigma_bar bounds every channel) times `render.majorant_scale`.
    #[inline]
    pub fn sigma_bar_scale(&self) -> f32 {
        self.sigma_t.max_element() * self.majorant_scale
    }

    /// The phase function a kernel evaluates: the medium's, or with `hg` (the
    /// general kernel, which does every feature's work) Henyey-Greenstein with
    /// the medium's g even at g = 0, which gives 1 / (4 pi) to the bit.
    #[inline]
    pub fn phase_for(&self, hg: bool) -> PhaseFunction {
        if hg { PhaseFunction::HenyeyGreenstein { g: self.phase.g() } } else { PhaseFunction::Isotropic }
    }

    /// The medium with its density as the concrete type `D` (which must be the
    /// field of [`Self::density`]: integrators are compiled once per field),
    /// evaluating `phase` and counting emission only if `emits`.
    #[inline]
    pub fn view<'a, D: DensityField + ?Sized>(
        &'a self,
        density: &'a D,
        phase: PhaseFunction,
        emits: bool,
    ) -> MediumView<'a, D> {
        MediumView {
            density,
            sigma_a: self.sigma_a,
            sigma_s: self.sigma_s,
            sigma_t: self.sigma_t,
            sigma_scale: self.sigma_bar_scale(),
            phase,
            emission: if emits { self.emission.as_ref() } else { None },
        }
    }
}

/// The medium at one point: the coefficients scaled by the density there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MediumProperties {
    /// The density (clamped to [`MAX_DENSITY`]).
    pub density: f32,
    /// Absorption sigma_a * density.
    pub sigma_a: Vec3,
    /// Scattering sigma_s * density.
    pub sigma_s: Vec3,
    /// Extinction sigma_t * density.
    pub sigma_t: Vec3,
}

/// A [`Medium`] whose density field is the concrete type `D`: what the ray
/// marcher, volpath and the trackers hold while they run.
#[derive(Clone, Copy, Debug)]
pub struct MediumView<'a, D: ?Sized> {
    /// The density field.
    pub density: &'a D,
    /// Absorption at density 1.
    pub sigma_a: Vec3,
    /// Scattering at density 1.
    pub sigma_s: Vec3,
    /// Extinction at density 1.
    pub sigma_t: Vec3,
    /// [`Medium::sigma_bar_scale`]: a majorant times this is sigma_bar.
    pub sigma_scale: f32,
    /// The phase function the kernel evaluates ([`Medium::phase_for`]).
    pub phase: PhaseFunction,
    /// Emitted radiance, if the medium emits and the kernel counts it.
    pub emission: Option<&'a Emission>,
}

impl<D: DensityField + ?Sized> MediumView<'_, D> {
    /// The density at `p`, clamped: a field may return up to f32::MAX, and the
    /// products with sigma and a length must stay finite ([`MAX_DENSITY`]).
    #[inline]
    pub fn density_at(&self, p: Vec3) -> f32 {
        self.density.density(p).min(MAX_DENSITY)
    }

    /// [`Self::density_at`] at the first `len` points of a chunk (the field's
    /// vector path where it has one, then the same clamp).
    #[inline]
    pub fn density_chunk(&self, points: &PointChunk, len: usize, out: &mut [f32; CHUNK]) {
        self.density.density_chunk(points, len, out);
        for d in &mut out[..len] {
            *d = d.min(MAX_DENSITY);
        }
    }

    /// The properties at `p`.
    #[inline]
    pub fn at(&self, p: Vec3) -> MediumProperties {
        self.properties(self.density_at(p))
    }

    /// The properties where the (clamped) density is `density`.
    #[inline]
    pub fn properties(&self, density: f32) -> MediumProperties {
        MediumProperties {
            density,
            sigma_a: self.sigma_a * density,
            sigma_s: self.sigma_s * density,
            sigma_t: self.sigma_t * density,
        }
    }

    /// The sampling density over a majorant segment whose density bound is
    /// `bound`: sigma_bar = bound * [`Medium::sigma_bar_scale`].
    #[inline]
    pub fn sigma_bar(&self, bound: f32) -> f32 {
        bound * self.sigma_scale
    }
}
