//! Motion blur from a velocity field: the medium as a camera sample sees it at
//! its own time in the shutter.
//!
//! How it works: with `render.shutter` = s > 0 (a fraction of a frame), each
//! camera sample draws one number xi from its [`STREAM_TIME`] stream and takes
//! the time u = (xi - 1/2) * s frames, centred on the frame (Blender's default
//! "center on frame"), i.e. `dt_secs = (xi - 1/2) * shutter_secs` with
//! [`Motion::shutter_secs`] = s / fps. Every density and emission lookup of that
//! sample (camera ray, shadow rays, every bounce) reads the medium at
//! `p - v(p) * dt_secs` ([`Moved`]): the point the medium at p came from (or
//! goes to), first order in the velocity, the method production renderers use
//! for a velocity grid. With s = 0 there is no [`Motion`], no extra number is
//! drawn and no velocity is read: the image is today's to the bit.
//!
//! The majorant has to bound the moved density: a lookup at p reads the field
//! within `max_abs * shutter_secs / 2` of p on each axis
//! ([`Motion::reach`]), so the majorant grid's cells take their bounds over
//! their box widened by that reach (a conservative bound: it is the box every
//! moved lookup from the cell lands in, whatever the velocity does inside it).
//!
//! On the GPU (`shaders/medium/medium.wgsl`) the same: the `motion` uniform
//! (`gpu::gpu_types::MotionParams`) behind the pipeline constant `MOTION`
//! (`SharedFeatures::motion`), the time drawn once per camera sample in
//! `render_frame()`:
//!
//! | Rust | WGSL |
//! |---|---|
//! | [`Motion`] (`shutter_secs`), with `SharedFeatures::motion` | `MotionParams` (`MotionParams.shutter_secs`), with `MOTION` |
//! | [`Motion::time`] (the `dt_secs` of [`Moved`]) | `sample_time()` into the private `dt_secs` |
//! | [`Moved`], [`crate::density::DensityField::read_point`] | `read_point()`, called by `density_at()` and `emission_radiance()` |
//! | [`VelocityField::at`] (`VelocityField::parts`: grids, offset, matrix) | `velocity_at()` over `sparse_lookup()` (`MotionParams.velocity_x`, `MotionParams.offset`, `MotionParams.linear_x`) |

use crate::density::DensityField;
use crate::density::velocity::VelocityField;
use crate::rng::{PixelSampler, STREAM_TIME};
use glam::Vec3;
use std::sync::Arc;

/// The shutter and the velocity field of a scene with motion blur.
#[derive(Clone, Debug)]
pub struct Motion {
    /// The velocity, world units per second.
    pub velocity: Arc<VelocityField>,
    /// The shutter's length in seconds: `render.shutter / animation.fps`.
    pub shutter_secs: f32,
}

impl Motion {
    /// The time of the camera sample `sampler` relative to the frame, seconds,
    /// in [-shutter_secs / 2, shutter_secs / 2).
    #[inline]
    pub fn time(&self, sampler: &PixelSampler) -> f32 {
        (sampler.stream(STREAM_TIME).get(0) - 0.5) * self.shutter_secs
    }

    /// How far, on each world axis, a lookup can be moved over the shutter:
    /// `max |v_c| * shutter_secs / 2`, padded by 1e-4 relative (the f32
    /// rounding of the velocity lookup, about 1e-7 relative, with room).
    pub fn reach(&self) -> Vec3 {
        self.velocity.max_abs() * (self.shutter_secs * 0.5) * (1.0 + 1e-4)
    }
}

/// A density field read at the time `dt_secs`: every lookup at p reads the
/// field at `p - v(p) * dt_secs`.
#[derive(Clone, Copy, Debug)]
pub struct Moved<'a, D: ?Sized> {
    /// The field at the frame's time.
    pub density: &'a D,
    /// The velocity.
    pub velocity: &'a VelocityField,
    /// The sample's time, seconds from the frame.
    pub dt_secs: f32,
}

impl<D: DensityField + ?Sized> DensityField for Moved<'_, D> {
    #[inline]
    fn density(&self, p: Vec3) -> f32 {
        self.density.density(self.read_point(p))
    }

    #[inline]
    fn read_point(&self, p: Vec3) -> Vec3 {
        p - self.velocity.at(p) * self.dt_secs
    }
}
