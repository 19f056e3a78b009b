//! The integrators, and the one choice between them: [`ray_march`], the
//! lessons' single-scattering ray marcher (deterministic steps, bias from the
//! quadrature), and [`volpath`], null-scattering path tracing with [`tracking`]
//! and [`decomposition`] (unbiased, noise instead of bias, any number of bounces).
//!
//! How it works: [`KernelFeatures::for_scene`] decides once what a scene needs
//! ([`features`]): what both integrators share and which integrator runs, with
//! what only it reads. [`trace`] follows one camera ray with the integrator the
//! features name, reporting what it does to an [`Observer`] (`()` observes
//! nothing and costs nothing; the ray probe records subsegments or tentative
//! collisions, the bench counts lookups). Every caller that renders, probes or
//! measures goes through it: the CPU renderer, the probe, the bench and the
//! lessons. The GPU makes the same choice from the same features
//! (`gpu::pipeline_constants`, the `VOLPATH` constant). A new estimator goes
//! beside these files as a peer module with its own features variant.
//!
//! Each integrator's module doc carries its Rust <-> WGSL name table.

pub mod decomposition;
pub mod features;
pub mod orders;
pub mod ray_march;
pub mod tracking;
pub mod volpath;

pub use features::{
    DensityKind, IntegratorFeatures, KernelFeatures, KernelPath, LightKind, RayMarchFeatures, SharedFeatures,
    VolpathFeatures,
};
pub use ray_march::march::{MarchObserver, Subsegment};
pub use tracking::TrackObserver;

use crate::camera::Ray;
use crate::render_scene::RenderScene;
use crate::rng::PixelSampler;
use glam::Vec3;

/// What watches an integrator: the ray marcher's subsegments and the trackers'
/// segments and collisions, each a no-op unless overridden.
pub trait Observer: MarchObserver + TrackObserver {}

impl<T: MarchObserver + TrackObserver> Observer for T {}

/// Radiance arriving at the ray's origin from the scene, by the integrator the
/// `features` name, reporting what it does to `observer`.
#[inline]
pub fn trace<O: Observer>(
    scene: &RenderScene,
    features: &KernelFeatures,
    ray: &Ray,
    sampler: &PixelSampler,
    observer: &mut O,
) -> Vec3 {
    match &features.integrator {
        IntegratorFeatures::RayMarch(f) => ray_march::trace(scene, &features.shared, f, ray, sampler, observer),
        IntegratorFeatures::Volpath(f) => volpath::trace(scene, &features.shared, f, ray, sampler, observer, &mut ()),
    }
}
