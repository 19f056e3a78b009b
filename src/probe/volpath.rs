//! The ray probe for volpath: the tentative collisions along the camera ray
//! (bounce 0), real (absorption, scattering) or null, and the majorant segments
//! the tracker walked, each with its sampling density sigma_maj.
//!
//! How it works: [`probe_volpath`] runs [`volpath::trace`] along the probed ray
//! once for each of the first [`VOLPATH_PROBE_FRAMES`] frames' samplers (the
//! renderer's own random numbers for that pixel and frame), with a
//! [`TrackObserver`] that keeps what happens on the camera ray and only counts
//! the tentative collisions of every other ray (shadow rays, later bounces).
//! Every frame walks the same majorant segments from t0 (the DDA depends on the
//! ray alone) and stops at its first real collision, so each segment is kept
//! once, as far as the furthest frame walked. Each collision is stored with
//! sigma_t at its point (largest channel, the one the majorant bounds), so a plot
//! shows null collisions between sigma_t and sigma_maj and real ones where
//! sigma_t / sigma_maj made them likely.

use crate::camera::Ray;
use crate::integrator::tracking::{Collision, RayRole, TrackObserver};
use crate::integrator::{self, KernelFeatures, KernelPath, MarchObserver};
use crate::medium::majorant::MajorantSegment;
use crate::render_scene::RenderScene;
use glam::Vec3;

/// Frames whose paths the probe traces: enough that several collisions show
/// along a thin ray, few enough to stay well under a millisecond per frame of
/// the UI.
pub const VOLPATH_PROBE_FRAMES: u32 = 16;

/// The camera ray's role: the path segment before any scattering.
const CAMERA: RayRole = RayRole::Path { bounce: 0 };

/// A majorant segment of the camera ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeSegment {
    /// Start (ray parameter).
    pub t0: f32,
    /// End (ray parameter).
    pub t1: f32,
    /// The sampling density of the segment: its density bound times the largest
    /// channel of sigma_t times `render.majorant_scale`.
    pub sigma_maj: f32,
}

/// A tentative collision on the camera ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeCollision {
    /// Ray parameter.
    pub t: f32,
    /// The frame whose path made it.
    pub frame: u32,
    /// Null, absorption or scattering.
    pub kind: Collision,
    /// sigma_t at the collision (largest channel).
    pub sigma_t: f32,
}

/// What volpath's tracking did along the probed ray.
#[derive(Clone, Debug, PartialEq)]
pub struct VolpathProbe {
    /// Frames traced ([`VOLPATH_PROBE_FRAMES`]).
    pub frames: u32,
    /// The majorant segments walked, in order from t0.
    pub segments: Vec<ProbeSegment>,
    /// The camera ray's tentative collisions of every frame, in the order made.
    pub collisions: Vec<ProbeCollision>,
    /// Tentative collisions (density lookups) on all other rays of those paths:
    /// shadow rays, environment rays and later bounces.
    pub other_collisions: u64,
    /// The largest channel of sigma_t at density 1 (sigma_t(t) = d(t) times it).
    pub sigma_t_max: f32,
}

impl VolpathProbe {
    /// How many of the camera ray's collisions are of `kind`.
    pub fn count(&self, kind: Collision) -> usize {
        self.collisions.iter().filter(|c| c.kind == kind).count()
    }
}

/// Keeps the camera ray's segments (once each) and collisions; counts the rest.
#[derive(Default)]
struct Recorder {
    frame: u32,
    /// Segments of the current frame's camera ray seen so far.
    walked: usize,
    segments: Vec<ProbeSegment>,
    collisions: Vec<(f32, u32, Collision)>,
    other: u64,
}

/// The probe of a volpath pixel has no subsegments to record.
impl MarchObserver for Recorder {
    const OBSERVES: bool = false;
}

impl TrackObserver for Recorder {
    fn segment(&mut self, role: RayRole, s: &MajorantSegment, sigma: f32) {
        if role != CAMERA {
            return;
        }
        // Every frame walks the same segments from t0: keep those past the
        // furthest frame so far.
        if self.walked >= self.segments.len() {
            self.segments.push(ProbeSegment { t0: s.t0, t1: s.t1, sigma_maj: sigma });
        }
        self.walked += 1;
    }

    fn collision(&mut self, role: RayRole, t: f32, what: Collision) {
        if role == CAMERA {
            self.collisions.push((t, self.frame, what));
        } else {
            self.other += 1;
        }
    }
}

/// volpath along `ray` for the first [`VOLPATH_PROBE_FRAMES`] frames of pixel
/// `pixel`; returns what its tracking did and the mean radiance of those
/// frames.
pub fn probe_volpath(scene: &RenderScene, ray: &Ray, pixel: crate::probe::PixelPlace) -> (VolpathProbe, Vec3) {
    let features = KernelFeatures::for_scene(scene, KernelPath::Specialized);
    debug_assert_eq!(features.integrator_kind(), crate::scene::IntegratorKind::Volpath);
    let mut rec = Recorder::default();
    let mut sum = Vec3::ZERO;
    for frame in 0..VOLPATH_PROBE_FRAMES {
        rec.frame = frame;
        rec.walked = 0;
        let sampler = pixel.sampler(scene, frame);
        sum += integrator::trace(scene, &features, ray, &sampler, &mut rec);
    }
    let sigma_t_max = scene.medium.sigma_t.max_element();
    let medium = scene.medium.view(&scene.medium.density, scene.medium.phase, false);
    let collisions = rec
        .collisions
        .iter()
        .map(|&(t, frame, kind)| ProbeCollision { t, frame, kind, sigma_t: medium.density_at(ray.at(t)) * sigma_t_max })
        .collect();
    let probe = VolpathProbe {
        frames: VOLPATH_PROBE_FRAMES,
        segments: rec.segments,
        collisions,
        other_collisions: rec.other,
        sigma_t_max,
    };
    (probe, sum / VOLPATH_PROBE_FRAMES as f32)
}
