//! The render worker's ray probe: which scene and pixel to probe, and the
//! probe published in the snapshot. A child module of `worker`.
//!
//! How it works: the worker tells its [`ProbeTarget`] the scene of every full
//! job it builds (a preview's scene has small bakes, so its probe would not be
//! the image's that refines on release) and the pinned pixel, from each job
//! and from each pin command. [`ProbeTarget::update`] probes when the pair
//! (generation, pixel) differs from the one the snapshot's probe was computed
//! for, so a pin moved or cleared costs one probe and never restarts the
//! accumulation; it runs on the worker's thread (between batches, or while a
//! CPU frame renders on a thread of its own), never on the UI's.

use super::ProbeResult;
use crate::backend::ImageSize;
use crate::probe::probe_pixel;
use crate::render_scene::RenderScene;
use std::sync::Arc;

/// The latest full job's scene, the pinned pixel, and what was probed.
#[derive(Default)]
pub(super) struct ProbeTarget {
    /// The pixel pinned (full-image coordinates), if any.
    pub pixel: Option<(u32, u32)>,
    /// The latest full job's generation, built scene and image size.
    scene: Option<(u64, Arc<RenderScene>, ImageSize)>,
}

impl ProbeTarget {
    /// Records the built scene of full job `generation`, rendered at `size`.
    pub fn scene_built(&mut self, generation: u64, scene: Arc<RenderScene>, size: ImageSize) {
        self.scene = Some((generation, scene, size));
    }

    /// Probes the pinned pixel into `snapshot.probe` when the scene or the
    /// pixel changed since its probe (clears it when unpinned); returns true
    /// when the probe changed.
    pub fn update(&self, snapshot: &mut super::Snapshot) -> bool {
        let want = match (&self.scene, self.pixel) {
            (Some((generation, scene, size)), Some(pixel)) => Some((*generation, pixel, scene, *size)),
            _ => None,
        };
        let have = snapshot.probe.as_ref().map(|p| (p.generation, p.pixel));
        if want.as_ref().map(|w| (w.0, w.1)) == have {
            return false;
        }
        snapshot.probe = want.map(|(generation, pixel, scene, size)| {
            // A pixel pinned before the resolution shrank may lie outside the image.
            let inside = pixel.0 < size.width && pixel.1 < size.height;
            let probe = inside.then(|| probe_pixel(scene, pixel.0, pixel.1, size.width, size.height)).flatten();
            Arc::new(ProbeResult { generation, pixel, probe })
        });
        true
    }
}
