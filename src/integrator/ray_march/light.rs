//! Transmittance from a sample point toward the directional light, T_light(x):
//! the strategies a [`super::KernelFeatures`] chooses between.
//!
//! How it works: a homogeneous medium has it in closed form,
//! `exp(-sigma_t d chord)` with the chord to the volume's exit ([`ClosedFormLight`]);
//! a heterogeneous one marches `light_steps` samples to the exit through
//! [`crate::density::optical_depth`] ([`MarchedLight`], jittered by the stream of
//! the camera step, so each camera sample has its own light samples), or looks up
//! the baked optical depth per unit extinction ([`BakedLight`]). A medium that does
//! not scatter never asks ([`NoLight`]). Each gives the optical depth tau
//! ([`LightTransmittance::depth`]) and T_light is `attenuation(tau)`, so the
//! octaves (`super::octaves`) exponentiate the same tau N times.

use crate::camera::Ray;
use crate::density::chunk::{CHUNK, PointChunk};
use crate::density::{DensityField, Grid, optical_depth};
use crate::medium::attenuation;
use crate::rng::{PixelSampler, STREAM_LIGHT_BASE};
use crate::shape::Shape;
use glam::Vec3;

/// How the transmittance from a sample point toward the light is obtained.
pub trait LightTransmittance: Sync {
    /// The optical depth toward the light at `p` (sigma_t times the density
    /// integral, per channel) for camera step `step` (which picks the jitter
    /// stream): what the octaves exponentiate (`super::octaves`).
    fn depth(&self, p: Vec3, step: u32, sampler: &PixelSampler) -> Vec3;

    /// T_light at `p`: `attenuation` of [`Self::depth`].
    #[inline]
    fn transmittance(&self, p: Vec3, step: u32, sampler: &PixelSampler) -> Vec3 {
        attenuation(self.depth(p, step, sampler))
    }

    /// [`Self::depth`] of the first `len` points of a chunk, camera steps
    /// `first_step..`, where their density is above 0, and 0 where it is not
    /// (nothing scatters there, so the value is never used); the same values
    /// point by point. A strategy with a vector path overrides it.
    #[inline]
    fn depth_chunk(
        &self,
        points: &PointChunk,
        densities: &[f32; CHUNK],
        (first_step, len): (u32, usize),
        sampler: &PixelSampler,
        out: &mut [Vec3; CHUNK],
    ) {
        where_dense(densities, len, out, |k| self.depth(points.get(k), first_step + k as u32, sampler));
    }
}

/// `f(k)` for each of the first `len` points of a chunk whose density is above
/// 0, and 0 for the others (nothing scatters there).
#[inline(always)]
fn where_dense(densities: &[f32; CHUNK], len: usize, out: &mut [Vec3; CHUNK], f: impl Fn(usize) -> Vec3) {
    for (k, (o, &d)) in out.iter_mut().zip(densities).enumerate().take(len) {
        *o = if d > 0.0 { f(k) } else { Vec3::ZERO };
    }
}

/// Homogeneous medium: exp(-sigma_t * chord) in closed form.
pub struct ClosedFormLight {
    /// d * sigma_t.
    pub sigma_t: Vec3,
    /// The volume.
    pub shape: Shape,
    /// Toward the light.
    pub dir: Vec3,
}

impl LightTransmittance for ClosedFormLight {
    #[inline]
    fn depth(&self, p: Vec3, _step: u32, _s: &PixelSampler) -> Vec3 {
        self.sigma_t * self.shape.exit_distance(p, self.dir)
    }
}

/// Heterogeneous medium: march `steps` samples (jittered or midpoint) to the exit.
pub struct MarchedLight<'a, D: ?Sized> {
    /// The density field.
    pub density: &'a D,
    /// sigma_t at density 1.
    pub sigma_t: Vec3,
    /// The volume.
    pub shape: Shape,
    /// Toward the light.
    pub dir: Vec3,
    /// Light subsegments.
    pub steps: u32,
    /// Jittered light samples.
    pub jitter: bool,
}

impl<D: DensityField + ?Sized> LightTransmittance for MarchedLight<'_, D> {
    #[inline]
    fn depth(&self, p: Vec3, step: u32, sampler: &PixelSampler) -> Vec3 {
        let ray = Ray { origin: p, dir: self.dir };
        let Some((t0, t1)) = self.shape.intersect(&ray) else {
            return Vec3::ZERO;
        };
        let stream = sampler.stream(STREAM_LIGHT_BASE.wrapping_add(step));
        let depth = optical_depth(self.density, &ray, t0, t1, self.steps, self.jitter.then_some(&stream));
        self.sigma_t * depth
    }
}

/// Baked optical depth toward the light, looked up trilinearly.
pub struct BakedLight<'a> {
    /// Optical depth per unit sigma_t (`RenderScene::light_depth`).
    pub light_depth: &'a Grid,
    /// sigma_t at density 1.
    pub sigma_t: Vec3,
}

impl LightTransmittance for BakedLight<'_> {
    #[inline]
    fn depth(&self, p: Vec3, _step: u32, _s: &PixelSampler) -> Vec3 {
        self.sigma_t * self.light_depth.lookup(p)
    }

    /// The chunk's depths in one vector lookup ([`Grid::lookup_chunk`]), scaled
    /// by sigma_t where they are used.
    #[inline]
    fn depth_chunk(
        &self,
        points: &PointChunk,
        densities: &[f32; CHUNK],
        (_first_step, len): (u32, usize),
        _s: &PixelSampler,
        out: &mut [Vec3; CHUNK],
    ) {
        let mut depth = [0.0; CHUNK];
        self.light_depth.lookup_chunk(points, len, &mut depth);
        where_dense(densities, len, out, |k| self.sigma_t * depth[k]);
    }
}

/// No scattering: nothing to compute (depth 0, never multiplied into anything).
pub struct NoLight;

impl LightTransmittance for NoLight {
    #[inline]
    fn depth(&self, _p: Vec3, _step: u32, _s: &PixelSampler) -> Vec3 {
        Vec3::ZERO
    }
}
