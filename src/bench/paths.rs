//! What volpath paths cost, counted apart from the timed frames, and whether a
//! backend really runs volpath.
//!
//! How it works: [`count_paths`] traces the volpath estimator for a regular
//! [`lattice`] of pixels of frame 0, on one thread, with the rays and random
//! numbers the CPU renderer gives those pixels, through an observer that counts
//! every tentative collision (one density lookup each) by the ray it belongs to
//! and the scattering vertices within `max_bounces` ([`PathCounts`]).
//! [`check_volpath`] renders a [`CHECK_SIZE`] frame of a volpath scene and one
//! of the same scene with the ray marcher on the backend: an error, or two
//! identical images, mean the backend does not run volpath
//! ([`VolpathUnavailable`]).

use crate::backend::{self, Backend, BackendError, ImageSize};
use crate::gpu::GpuContext;
use crate::integrator::tracking::{Collision, RayRole, TrackObserver};
use crate::integrator::{IntegratorFeatures, KernelFeatures, KernelPath, MarchObserver};
use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use crate::scene::IntegratorKind;
use std::sync::Arc;

/// What the volpath paths of a set of pixels did, counted by [`count_paths`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathCounts {
    /// Paths traced (camera samples: one pixel of one frame each).
    pub paths: u64,
    /// Scattering vertices the paths went on from (real scattering collisions
    /// within `max_bounces`; the collision that would have made one vertex too
    /// many is a lookup, not a vertex).
    pub vertices: u64,
    /// Tentative collisions of the path segments (camera ray and scattered rays):
    /// one density lookup each.
    pub path_lookups: u64,
    /// Tentative collisions of the shadow rays toward the light and the
    /// environment (zero for a homogeneous medium, whose transmittance is a
    /// closed form).
    pub shadow_lookups: u64,
}

impl PathCounts {
    fn per_path(&self, n: u64) -> f64 {
        if self.paths == 0 { 0.0 } else { n as f64 / self.paths as f64 }
    }

    /// Mean scattering vertices (bounces) per path.
    pub fn bounces_per_path(&self) -> f64 {
        self.per_path(self.vertices)
    }

    /// Mean density lookups (tentative collisions of every ray) per path.
    pub fn lookups_per_path(&self) -> f64 {
        self.per_path(self.path_lookups + self.shadow_lookups)
    }

    /// Mean density lookups of the shadow rays per path.
    pub fn shadow_lookups_per_path(&self) -> f64 {
        self.per_path(self.shadow_lookups)
    }
}

/// The observer of [`count_paths`].
struct Counter {
    counts: PathCounts,
    max_bounces: u32,
}

/// Paths have no subsegments.
impl MarchObserver for Counter {
    const OBSERVES: bool = false;
}

impl TrackObserver for Counter {
    fn collision(&mut self, role: RayRole, _t: f32, what: Collision) {
        match role {
            RayRole::Path { bounce } => {
                self.counts.path_lookups += 1;
                if what == Collision::Scatter && bounce < self.max_bounces {
                    self.counts.vertices += 1;
                }
            }
            RayRole::Shadow { .. } | RayRole::Environment { .. } => self.counts.shadow_lookups += 1,
        }
    }

    fn control(&mut self, role: RayRole, _t: f32, what: Collision) {
        // Decided by decomposition tracking's control: no lookup, but a
        // scattering vertex all the same.
        if let RayRole::Path { bounce } = role
            && what == Collision::Scatter
            && bounce < self.max_bounces
        {
            self.counts.vertices += 1;
        }
    }
}

/// The pixels [`count_paths`] traces: a lattice of every `stride`-th pixel in x
/// and y, starting half a stride in, with `stride` the smallest that keeps the
/// count at or below `max_paths` (every pixel when the image is that small).
pub fn lattice(size: ImageSize, max_paths: u64) -> Vec<(u32, u32)> {
    let (w, h) = (size.width.max(1), size.height.max(1));
    let mut stride = 1u32;
    while (w.div_ceil(stride) as u64) * (h.div_ceil(stride) as u64) > max_paths.max(1) {
        stride += 1;
    }
    let start = stride / 2;
    let xs: Vec<u32> = (start..w).step_by(stride as usize).collect();
    (start..h).step_by(stride as usize).flat_map(|y| xs.iter().map(move |&x| (x, y))).collect()
}

/// Traces the volpath estimator of `scene` (whatever its `integrator` says) for
/// the pixels of [`lattice`]`(size, max_paths)` in frame 0, on this thread,
/// with the rays and random numbers the CPU renderer gives those pixels, and
/// counts what the paths did. Never call it inside a timed loop.
pub fn count_paths(scene: &RenderScene, size: ImageSize, max_paths: u64) -> PathCounts {
    let scene_features = KernelFeatures::for_scene(scene, KernelPath::Specialized);
    let features =
        KernelFeatures { integrator: IntegratorFeatures::Volpath(scene_features.volpath()), ..scene_features };
    let mut counter = Counter { counts: PathCounts::default(), max_bounces: scene.settings.max_bounces };
    for (x, y) in lattice(size, max_paths) {
        let (ray, sampler) = crate::backend::cpu::camera_sample(scene, x, y, size, 0);
        crate::integrator::trace(scene, &features, &ray, &sampler, &mut counter);
        counter.counts.paths += 1;
    }
    counter.counts
}

/// Why a backend cannot time a volpath scene.
#[derive(Debug, thiserror::Error)]
pub enum VolpathUnavailable {
    /// The backend refused the scene.
    #[error("the {backend} backend refused the volpath scene: {source}")]
    Refused {
        /// The backend.
        backend: Backend,
        /// What it said.
        #[source]
        source: BackendError,
    },
    /// The backend rendered the scene with the ray marcher.
    #[error(
        "the {backend} backend renders this volpath scene with the ray marcher (its image is bit-identical to \
         integrator = \"ray_march\"): volpath is not ported to it"
    )]
    NotPorted {
        /// The backend.
        backend: Backend,
    },
}

/// The size [`check_volpath`] renders at.
pub const CHECK_SIZE: ImageSize = ImageSize { width: 16, height: 16 };

/// Whether `backend` really renders `scene` with volpath. The CPU does; a GPU
/// backend is asked to render one [`CHECK_SIZE`] frame of the scene and one of
/// the same scene with the ray marcher (same seed): an error, or two identical
/// images, mean volpath is not available there. A scene that is not volpath
/// passes.
pub fn check_volpath(
    backend: Backend,
    gpu: Option<&GpuContext>,
    scene: &Arc<RenderScene>,
) -> Result<(), VolpathUnavailable> {
    if backend == Backend::Cpu || scene.settings.integrator != IntegratorKind::Volpath {
        return Ok(());
    }
    let refused = |source| VolpathUnavailable::Refused { backend, source };
    let frame = |s: Arc<RenderScene>| -> Result<RgbImage, BackendError> {
        let mut r = backend::open(backend, gpu, s, CHECK_SIZE)?;
        r.render_batch(1, &|| false)?;
        r.mean()
    };
    let volpath = frame(scene.clone()).map_err(refused)?;
    let mut marcher = (**scene).clone();
    marcher.settings.integrator = IntegratorKind::RayMarch;
    let marched = frame(Arc::new(marcher)).map_err(refused)?;
    if volpath.pixels == marched.pixels { Err(VolpathUnavailable::NotPorted { backend }) } else { Ok(()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lattice_covers_the_image_evenly_within_the_budget() {
        let all = lattice(ImageSize::new(8, 6), 4096);
        assert_eq!(all.len(), 48);
        let some = lattice(ImageSize::new(512, 512), 4096);
        assert!(some.len() <= 4096 && some.len() > 1000, "{}", some.len());
        // Half a stride in from each side, and spread over the whole image.
        let (min_x, max_x) = (some.iter().map(|p| p.0).min().unwrap(), some.iter().map(|p| p.0).max().unwrap());
        assert!(min_x <= 8 && max_x >= 500, "{min_x} {max_x}");
    }

    #[test]
    fn counts_are_zero_off_the_volume_and_vertices_stay_within_max_bounces() {
        let build = |o: &[&str]| {
            let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
            crate::load_preset("homogeneous_sphere", &o).unwrap()
        };
        let size = ImageSize::new(16, 16);
        let one = count_paths(&build(&["render.integrator=volpath", "render.max_bounces=1"]), size, 4096);
        assert_eq!(one.paths, 256);
        assert!(one.vertices > 0 && one.vertices <= one.paths, "{one:?}");
        // Homogeneous: the shadow rays are a closed form, no lookups.
        assert_eq!(one.shadow_lookups, 0);
        let many = count_paths(&build(&["render.integrator=volpath", "render.max_bounces=64"]), size, 4096);
        assert!(many.bounces_per_path() > one.bounces_per_path(), "{one:?} {many:?}");
        assert!(many.lookups_per_path() >= many.bounces_per_path());
        // A camera outside a volume it cannot see: no collisions at all.
        let away = count_paths(
            &build(&["render.integrator=volpath", "camera.target=[0.0, 0.0, 8.0]", "camera.fov_y_deg=5"]),
            size,
            4096,
        );
        assert_eq!((away.vertices, away.path_lookups), (0, 0));
    }
}
