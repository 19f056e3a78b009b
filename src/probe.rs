//! The ray probe: everything the marcher computes along one camera ray, for
//! teaching. Density, transmittance, light transmittance and each sample's
//! contribution with the running sum, plus a finely sampled density and
//! transmittance curve to compare the samples against.
//!
//! How it works: the ray through the pixel's centre is marched by the general
//! kernel (which tests hold equal to the specialised ones) with an observer that
//! records every subsegment. The samples are then put in order from the eye, and the
//! transmittance before each sample and its contribution `T_before * w * S` are
//! accumulated, so forward and backward marching show the same numbers. Frame 0's
//! random numbers place the jittered samples, so toggling jitter, the seed or the
//! step count visibly moves them.
//!
//! A volpath scene has no marched samples: the probe traces the ray's paths for
//! the first [`VOLPATH_PROBE_FRAMES`] frames instead (`probe/volpath.rs`) and
//! records the camera ray's tentative collisions and majorant segments
//! ([`VolpathProbe`]). The fine density and transmittance
//! curves are the same for both integrators; where the density's file has a
//! velocity grid the curve also carries the velocity along the ray (read on
//! the first probe, with or without motion blur; the density is shown at the
//! frame's time, the centre of any shutter).

mod volpath;

pub use volpath::{ProbeCollision, ProbeSegment, VOLPATH_PROBE_FRAMES, VolpathProbe};

use crate::camera::Ray;
use crate::density::{DensityField, optical_depth};
use crate::integrator::{KernelFeatures, KernelPath, Subsegment, trace};
use crate::render_scene::RenderScene;
use crate::scene::IntegratorKind;
use glam::Vec3;

/// A probed pixel: its coordinates and row-major index (what its random numbers
/// are keyed by).
#[derive(Clone, Copy, Debug)]
pub struct PixelPlace {
    /// (x, y) in the image.
    pub xy: (u32, u32),
    /// y * width + x.
    pub index: u32,
}

impl PixelPlace {
    /// The pixel's random numbers in `frame`, by the scene's sampler.
    pub fn sampler(self, scene: &RenderScene, frame: u32) -> crate::rng::PixelSampler {
        crate::rng::PixelSampler::for_pixel(scene.settings.sampler, self.xy, self.index, frame, scene.settings.seed)
    }
}

/// One marched sample, in order from the eye.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeSample {
    /// Ray parameter.
    pub t: f32,
    /// Density d(x).
    pub density: f32,
    /// Transmittance from t0 to the start of this subsegment.
    pub transmittance: Vec3,
    /// Transmittance toward the light.
    pub light_transmittance: Vec3,
    /// This subsegment's contribution to the pixel.
    pub contribution: Vec3,
    /// Sum of contributions up to and including this one.
    pub running_sum: Vec3,
}

/// A point of the probe's finely sampled curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Ray parameter.
    pub t: f32,
    /// Density d(x).
    pub density: f32,
    /// Transmittance from t0 to t, by a midpoint sum of one subsegment per
    /// 1/256 of the chord.
    pub transmittance: Vec3,
    /// Where the density's file has a velocity grid: the velocity's component
    /// along the ray, v(x) . dir, world units per second (positive: moving
    /// away from the eye).
    pub speed_along_ray: Option<f32>,
}

/// A probed camera ray.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// The pixel probed.
    pub pixel: (u32, u32),
    /// Entry parameter.
    pub t0: f32,
    /// Exit parameter.
    pub t1: f32,
    /// The marcher's samples (none for volpath).
    pub samples: Vec<ProbeSample>,
    /// 257 evenly spaced points from t0 to t1 with the density and the
    /// transmittance from a fine midpoint sum of the density: the "truth" the
    /// samples estimate.
    pub curve: Vec<CurvePoint>,
    /// The pixel value this ray gives (background through the volume included);
    /// for volpath, the mean of the frames traced.
    pub radiance: Vec3,
    /// cos theta between the ray and the light.
    pub cos_theta: f32,
    /// volpath's collisions and majorant along the ray, when the scene uses volpath.
    pub volpath: Option<VolpathProbe>,
}

/// Probes the centre ray of pixel (`x`, `y`) of a `width` x `height` image, or
/// `None` when the ray misses the volume.
pub fn probe_pixel(scene: &RenderScene, x: u32, y: u32, width: u32, height: u32) -> Option<Probe> {
    let ray = scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
    let (t0, t1) = scene.shape.intersect(&ray)?;
    let pixel = PixelPlace { xy: (x, y), index: y * width + x };
    let (samples, radiance, volpath) = if scene.settings.integrator == IntegratorKind::Volpath {
        let (v, radiance) = volpath::probe_volpath(scene, &ray, pixel);
        (Vec::new(), radiance, Some(v))
    } else {
        let (samples, radiance) = march_samples(scene, &ray, pixel);
        (samples, radiance, None)
    };
    let curve = fine_curve(scene, &ray, t0, t1);
    Some(Probe {
        pixel: (x, y),
        t0,
        t1,
        samples,
        curve,
        radiance,
        cos_theta: ray.dir.dot(scene.light.dir_to_light),
        volpath,
    })
}

/// The marcher's samples along `ray` in frame 0, in order from the eye, and the
/// pixel value.
fn march_samples(scene: &RenderScene, ray: &Ray, pixel: PixelPlace) -> (Vec<ProbeSample>, Vec3) {
    let sampler = pixel.sampler(scene, 0);
    let mut records: Vec<Subsegment> = Vec::new();
    let general = KernelFeatures::for_scene(scene, KernelPath::General);
    let radiance = trace(scene, &general, ray, &sampler, &mut records);
    records.sort_by_key(|r| r.index);

    let mut t = Vec3::ONE;
    let mut sum = Vec3::ZERO;
    let samples = records
        .iter()
        .map(|r| {
            let contribution = t * r.weighted_source;
            sum += contribution;
            let s = ProbeSample {
                t: r.t,
                density: r.density,
                transmittance: t,
                light_transmittance: r.light_transmittance,
                contribution,
                running_sum: sum,
            };
            t *= r.attenuation;
            s
        })
        .collect();
    (samples, radiance)
}

/// 257 evenly spaced points of [t0, t1] with the density and a fine midpoint
/// transmittance.
fn fine_curve(scene: &RenderScene, ray: &Ray, t0: f32, t1: f32) -> Vec<CurvePoint> {
    let n = 256u32;
    let dt = (t1 - t0) / n as f32;
    let density = &scene.medium.density;
    let velocity = scene.velocity.as_ref().and_then(|v| v.get());
    let mut depth = 0.0f32;
    (0..=n)
        .map(|i| {
            let t = t0 + i as f32 * dt;
            let point = CurvePoint {
                t,
                density: density.density(ray.at(t)),
                transmittance: (-(scene.medium.sigma_t * depth)).exp(),
                speed_along_ray: velocity.map(|v| v.at(ray.at(t)).dot(ray.dir)),
            };
            // Accumulate the next interval's optical depth (its midpoint): one
            // lookup per point, not a fresh integral from t0 each time.
            depth += optical_depth(density, ray, t, t + dt, 1, None);
            point
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::load::parse_scene_with_overrides;
    use crate::{AssetSource, RenderScene};

    fn scene(o: &[&str]) -> RenderScene {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        let s = parse_scene_with_overrides("[render]\nsteps = 16\n", "t", &o).unwrap();
        RenderScene::build(&s, &AssetSource::Embedded).unwrap()
    }

    #[test]
    fn contributions_sum_to_the_pixel_value() {
        for march in ["forward", "backward"] {
            let s = scene(&[&format!("render.march={march}"), "medium.density={ kind = \"noise\" }"]);
            let p = probe_pixel(&s, 32, 30, 64, 64).unwrap();
            assert_eq!(p.samples.len(), 16);
            let last = p.samples.last().unwrap();
            // radiance = background * T + sum of contributions; background is black.
            assert!(
                (p.radiance - last.running_sum).abs().max_element() < 1e-5,
                "{march}: {:?} vs {:?}",
                p.radiance,
                last.running_sum
            );
            assert!(p.samples.windows(2).all(|w| w[0].t < w[1].t));
        }
    }

    #[test]
    fn jitter_and_steps_move_the_samples() {
        let mid = probe_pixel(&scene(&["render.jitter=false"]), 32, 32, 64, 64).unwrap();
        let jit = probe_pixel(&scene(&["render.jitter=true"]), 32, 32, 64, 64).unwrap();
        assert_ne!(mid.samples[3].t, jit.samples[3].t);
        let more = probe_pixel(&scene(&["render.steps=40"]), 32, 32, 64, 64).unwrap();
        assert_eq!(more.samples.len(), 40);
        assert!(probe_pixel(&scene(&[]), 0, 0, 64, 64).is_none());
        // The fine transmittance curve starts at 1 and falls.
        assert_eq!(mid.curve[0].transmittance, Vec3::ONE);
        assert!(mid.curve.last().unwrap().transmittance.x < 0.5);
        assert!(mid.volpath.is_none(), "the ray marcher has no volpath collisions");
        assert!(mid.curve.iter().all(|c| c.speed_along_ray.is_none()), "no motion, no speed");
    }

    #[test]
    fn volpath_shows_the_camera_rays_collisions_under_its_majorant() {
        use crate::integrator::tracking::Collision;
        let s = scene(&[
            "render.integrator=\"volpath\"",
            "medium.density={ kind = \"noise\", scale = 2.0 }",
            "render.majorant_res=8",
        ]);
        let p = probe_pixel(&s, 32, 30, 64, 64).unwrap();
        assert!(p.samples.is_empty(), "volpath marches no samples");
        let v = p.volpath.as_ref().unwrap();
        assert_eq!(v.frames, VOLPATH_PROBE_FRAMES);
        // Segments tile the walked part of [t0, t1] in order, several cells of the grid.
        assert!(v.segments.len() > 2, "{:?}", v.segments);
        assert!((v.segments[0].t0 - p.t0).abs() < 1e-5);
        assert!(v.segments.windows(2).all(|w| (w[0].t1 - w[1].t0).abs() < 1e-5 && w[0].t0 < w[1].t0));
        assert!(v.segments.iter().all(|g| g.sigma_maj >= 0.0 && g.t1 <= p.t1 + 1e-5));
        // Several frames, null and real collisions, each inside a segment and under its majorant.
        assert!(v.collisions.iter().any(|c| c.frame > 0));
        assert!(v.count(Collision::Null) > 0 && v.count(Collision::Scatter) + v.count(Collision::Absorb) > 0);
        for c in &v.collisions {
            let seg = v.segments.iter().find(|g| g.t0 <= c.t && c.t <= g.t1).unwrap();
            assert!(c.sigma_t <= seg.sigma_maj * 1.0001, "{c:?} above {seg:?}");
        }
        assert!(p.radiance.is_finite() && p.radiance.min_element() >= 0.0);
        // A homogeneous medium has one majorant segment, sigma_t itself.
        let h = probe_pixel(&scene(&["render.integrator=\"volpath\""]), 32, 32, 64, 64).unwrap();
        let hv = h.volpath.unwrap();
        assert_eq!(hv.segments.len(), 1);
        assert!((hv.segments[0].sigma_maj - 1.5).abs() < 1e-6, "{:?}", hv.segments);
        assert!(hv.collisions.iter().all(|c| (c.sigma_t - 1.5).abs() < 1e-6));
        // A looser majorant: more null collisions along the same ray.
        let loose = probe_pixel(&scene(&["render.integrator=\"volpath\"", "render.majorant_scale=4"]), 32, 32, 64, 64)
            .unwrap()
            .volpath
            .unwrap();
        assert!(loose.count(Collision::Null) > hv.count(Collision::Null));
    }
}
